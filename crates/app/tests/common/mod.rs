//! Helpers the viewer tests share: the test corpus (tests/data) and dropping files on the window.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use vena_app::settings::SettingsStore;
use vena_app::{Startup, VenaApp};

/// The test corpus, tests/data at the repository root.
pub fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data")
}

/// A file of the test corpus, which must exist.
pub fn corpus(rel: &str) -> PathBuf {
    let p = corpus_dir().join(rel);
    assert!(p.is_file(), "missing {}", p.display());
    p
}

#[derive(Debug)]
struct Dropped(PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

/// Drops `path` on the window, as a file manager would, and runs a frame.
pub fn drop_file(h: &mut Harness<'_, VenaApp>, path: &Path) {
    h.input_mut().dropped_files.push(Arc::new(Dropped(path.to_path_buf())));
    h.step();
}

/// The window size of the viewer tests, in points.
pub const SIZE: egui::Vec2 = egui::Vec2::new(800.0, 600.0);

/// The viewer on `file` (the sample when none), once its first picture is drawn.
pub fn harness(file: Option<PathBuf>, settings: SettingsStore) -> Harness<'static, VenaApp> {
    let mut h = Harness::builder().wgpu().with_size(SIZE).build_eframe(move |cc| {
        assert!(cc.wgpu_render_state.is_some(), "the viewer tests need a GPU adapter (lavapipe: mesa-vulkan-drivers)");
        VenaApp::new(cc, Startup::new(settings, file))
    });
    wait_until(&mut h, |app| {
        app.state.models.load.is_none() && app.state.models.base.is_some() && app.frames_drawn > 0
    });
    settle(&mut h);
    h
}

/// Lets the viewer finish reacting (a few frames; it repaints on its own while notices are shown),
/// and the view finish the full picture it draws in parts.
pub fn settle(h: &mut Harness<'_, VenaApp>) {
    h.run_steps(4);
    let start = Instant::now();
    // With a model, until its picture is on screen and finished (the first waits for the
    // renderer, whose shaders compile in a worker).
    while h.state().shown().is_some() && h.state().on_screen().is_none_or(|s| s.drawing) {
        assert!(start.elapsed() < Duration::from_secs(120), "timed out waiting for the full picture");
        h.step();
    }
}

pub fn wait_until(h: &mut Harness<'_, VenaApp>, done: impl Fn(&VenaApp) -> bool) {
    let start = Instant::now();
    while !done(h.state()) {
        assert!(start.elapsed() < Duration::from_secs(120), "timed out waiting for the viewer");
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
    h.step();
}
