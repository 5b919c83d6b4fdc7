//! `vena-app` owns the interactive viewer: the eframe window, menus and status bar, the 3D view
//! (drawn by vena-render at the view's physical pixel size), the arcball, free camera and HUD pads,
//! background loading, settings, help and licences. Only the `vena` binary depends on it, so the
//! headless paths never link egui or winit.

pub mod app;
pub mod bindings;
pub mod display;
pub mod help;
pub mod hud;
pub mod licences;
pub mod loader;
pub mod scene;
pub mod settings;
pub mod view3d;

use std::path::PathBuf;

pub use app::{Startup, VenaApp};
pub use settings::{Settings, SettingsStore};

/// Opens the viewer window; returns when it is closed. With `frames`, draws that many frames of
/// the model turning, prints the mean frame time and closes (a benchmark).
pub fn run(file: Option<PathBuf>, frames: Option<u32>) -> anyhow::Result<()> {
    let store = SettingsStore::default_location();
    let (settings, _) = store.load();
    let [w, h] = settings.window.size;
    let viewport = egui::ViewportBuilder::default()
        .with_title("Vena")
        .with_app_id("vena")
        .with_inner_size([w.max(320.0), h.max(240.0)])
        .with_min_inner_size([320.0, 240.0])
        .with_fullscreen(settings.window.fullscreen)
        .with_drag_and_drop(true);
    let options = eframe::NativeOptions {
        viewport,
        renderer: eframe::Renderer::Wgpu,
        // The 3D view must reach the screen unchanged (pixel-exact stereo rows): no dithering.
        dithering: false,
        persist_window: false,
        wgpu_options: eframe::egui_wgpu::WgpuConfiguration {
            // The 3D view is the heavy part of a frame: let the GPU queue two frames, and do not
            // wait for vertical blank when there is none to wait for (virtual displays).
            surface: eframe::egui_wgpu::SurfaceConfig {
                present_mode: wgpu::PresentMode::AutoNoVsync,
                ..eframe::egui_wgpu::SurfaceConfig::HIGH_THROUGHPUT
            },
            ..Default::default()
        },
        ..Default::default()
    };
    let startup = Startup { file, settings: Some(store), benchmark_frames: frames };
    eframe::run_native("Vena", options, Box::new(move |cc| Ok(Box::new(VenaApp::new(cc, startup)))))
        .map_err(|e| anyhow::anyhow!("the window could not be opened: {e}"))
}
