//! How the viewer starts: [`Startup`] (the settings read, the model to open, the benchmark and
//! frame log asked for) and the app made from it.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use crate::app::VenaApp;
use crate::app_state::AppState;
use crate::display::Display;
use crate::frame_log::{Benchmark, FrameLog};
use crate::settings::{Settings, SettingsStore};
use crate::view_input::ViewControl;
use crate::view3d::View3d;

/// How the viewer starts: made once by [`Startup::new`], which reads the settings (so a notice
/// about a damaged file reaches the window that opens).
pub struct Startup {
    /// The model to open; `None` opens the built-in sample.
    pub file: Option<PathBuf>,
    pub store: SettingsStore,
    pub settings: Settings,
    /// What reading the settings had to say, shown once the window is up.
    pub notice: Option<String>,
    /// Benchmark mode: draw this many frames once the model is shown, print the frame time, quit.
    pub benchmark_frames: Option<u32>,
    /// Append a line of JSON per frame to this file.
    pub frame_log: Option<PathBuf>,
    /// Why the viewer had to stop, for the caller to report (a benchmark whose model failed).
    pub failure: Arc<Mutex<Option<String>>>,
}

impl Startup {
    pub fn new(store: SettingsStore, file: Option<PathBuf>) -> Startup {
        let (settings, notice) = store.load();
        Startup { file, store, settings, notice, benchmark_frames: None, frame_log: None, failure: Arc::default() }
    }
}

impl VenaApp {
    pub fn new(cc: &eframe::CreationContext<'_>, startup: Startup) -> VenaApp {
        // The view's likely size: the window's, less the menu and status bars.
        let ppp = cc.egui_ctx.pixels_per_point();
        let [w, h] = startup.settings.window.size;
        let size = [(w * ppp).round().max(1.0) as u32, ((h - 50.0).max(1.0) * ppp).round() as u32];
        let view = cc.wgpu_render_state.as_ref().map(|state| View3d::new(state, size, &cc.egui_ctx));
        let gpu = view.as_ref().map(|v| v.ctx.clone());
        let mut errors = Vec::new();
        let frame_log = startup.frame_log.as_deref().and_then(|p| match FrameLog::create(p) {
            Ok(log) => Some(log),
            Err(e) => {
                errors.push(format!("The frame log {} could not be written: {e}", p.display()));
                None
            }
        });
        let mut app = VenaApp {
            state: AppState { errors, ..AppState::new(startup.settings, startup.store) },
            features: crate::features::Features::default(),
            thumbnail_pending: None,
            view,
            gpu,
            control: ViewControl::default(),
            key_presses: Default::default(),
            help_open: false,
            licences_open: false,
            open_path_open: false,
            open_path_text: String::new(),
            save_pending: None,
            save_job: None,
            file_dialog: None,
            path_for_compare: false,
            display: Display::default(),
            last_frame: None,
            frame_ms: 0.0,
            view_size: [1, 1],
            view_rect: egui::Rect::NOTHING,
            view_corner: [0, 0],
            frames_drawn: 0,
            quit: false,
            benchmark: startup.benchmark_frames.map(Benchmark::new),
            failure: startup.failure,
            frame_log,
            title: String::new(),
            moving_until: None,
            frame_draw_ms: 0.0,
            last_action: None,
        };
        if let Some(n) = startup.notice {
            app.notify(n);
        }
        app.state.models.follow_settings(app.state.settings.subdivision);
        app.open(startup.file, &cc.egui_ctx);
        app
    }
}
