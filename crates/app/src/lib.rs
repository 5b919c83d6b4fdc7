//! `vena-app` owns the interactive viewer: the eframe window, menus and status bar, the 3D view
//! (drawn by vena-render at the view's physical pixel size), the arcball, free camera and HUD pads,
//! background loading, the vessel centrelines' display and the sections along them, colour by value, per-group display, the clipping plane, landmarks, measurements, saved views and the case library, settings, help and licences. Only the `vena` binary depends on it, so the
//! headless paths never link egui or winit.

mod actions;
pub mod anatomy;
pub mod annotations;
mod annotations_panel;
mod annotations_window;
pub mod app;
pub mod app_state;
mod benchmark;
pub mod bindings;
pub mod cases;
mod cases_panel;
mod cases_window;
pub mod clipping;
pub mod colour;
pub mod compare;
mod dialogs;
pub mod display;
pub mod dock;
pub mod edit;
pub mod feature;
pub mod features;
pub mod frame_log;
mod gpu_watch;
pub mod groups;
pub mod help;
pub mod hud;
pub mod labels;
pub mod licences;
pub mod loader;
pub mod menus;
pub mod model;
pub mod models;
pub mod panels;
pub mod scene;
pub mod sections;
pub mod settings;
pub mod slices;
pub mod startup;
pub mod thumbnails;
pub mod tool;
pub mod view3d;
pub mod view_input;
mod view_panel;
pub mod view_state;

use std::path::PathBuf;

pub use app::VenaApp;
pub use app_state::AppState;
pub use settings::{Settings, SettingsStore};
pub use startup::Startup;

/// How `vena` opens the viewer.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub file: Option<PathBuf>,
    /// Draw this many frames of the model turning, print the mean frame time and close.
    pub frames: Option<u32>,
    /// Append one JSON object per frame to this file.
    pub frame_log: Option<PathBuf>,
}

/// Opens the viewer window; returns when it is closed, with an error when the viewer had to stop
/// (a benchmark whose model could not be shown).
pub fn run(run: RunOptions) -> anyhow::Result<()> {
    let mut startup = Startup::new(SettingsStore::default_location(), run.file);
    startup.benchmark_frames = run.frames;
    startup.frame_log = run.frame_log;
    let failure = startup.failure.clone();
    let [w, h] = startup.settings.window.size;
    let viewport = egui::ViewportBuilder::default()
        .with_title("Vena")
        .with_app_id("vena")
        .with_inner_size([w.max(320.0), h.max(240.0)])
        .with_min_inner_size([320.0, 240.0])
        .with_fullscreen(startup.settings.window.fullscreen)
        .with_drag_and_drop(true);
    let mut setup = eframe::egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    // The adapter's real buffer sizes (wgpu's defaults stop at 256 MiB, a 15 M-triangle model).
    setup.device_descriptor = std::sync::Arc::new(|adapter| wgpu::DeviceDescriptor {
        label: Some("vena window device"),
        required_limits: vena_render::device_limits(adapter),
        ..Default::default()
    });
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
            wgpu_setup: eframe::egui_wgpu::WgpuSetup::CreateNew(setup),
            ..Default::default()
        },
        ..Default::default()
    };
    eframe::run_native("Vena", options, Box::new(move |cc| Ok(Box::new(VenaApp::new(cc, startup)))))
        .map_err(|e| anyhow::anyhow!("the window could not be opened: {e}"))?;
    match failure.lock().ok().and_then(|f| f.clone()) {
        Some(why) => Err(anyhow::anyhow!("{why}")),
        None => Ok(()),
    }
}
