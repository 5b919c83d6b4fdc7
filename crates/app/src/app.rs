//! The viewer's state and its frame: `eframe::App` for [`VenaApp`]. The work of a frame lives in
//! its own files — the models and their jobs (models.rs), actions (actions.rs), menus and status
//! bar (menus.rs), the view and its input (view_panel.rs, view_input.rs), dialogs and notices
//! (dialogs.rs), the benchmark (benchmark.rs) and the frame log (frame_log.rs); how it starts is
//! startup.rs.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use vena_mesh::{LoadOptions, NormalsSource, Orientation};
use vena_render::GpuContext;

use crate::app_state::AppState;
use crate::display::Display;
use crate::features::Features;
use crate::frame_log::{Benchmark, Frame, FrameLog, Spans};
use crate::model::Event;
use crate::scene::Scene;
use crate::view_input::ViewControl;
use crate::view3d::View3d;

/// Frames further apart than this (ms) are not a frame rate: the viewer was idle between them.
const IDLE_GAP_MS: f32 = 250.0;

pub struct VenaApp {
    /// The settings, models, scene, messages and action queue (app_state.rs).
    pub state: AppState,
    /// Centrelines, colour by value, groups, clipping, annotations and cases (feature.rs).
    pub features: Features,
    /// The saved view waiting for its thumbnail.
    pub(crate) thumbnail_pending: Option<usize>,
    pub(crate) view: Option<View3d>,
    pub(crate) gpu: Option<GpuContext>,
    pub control: ViewControl,
    /// Which keys are down, to tell a press from auto-repeat.
    pub(crate) key_presses: crate::view_input::KeyPresses,
    pub help_open: bool,
    pub licences_open: bool,
    pub open_path_open: bool,
    pub(crate) open_path_text: String,
    /// Where to save the view's picture once its full picture is finished.
    pub(crate) save_pending: Option<PathBuf>,
    /// The picture being written (encoding a PNG takes a while), in a worker.
    pub(crate) save_job: Option<crate::loader::Job<PathBuf>>,
    /// The platform's file dialog, while it is open (in a worker).
    pub(crate) file_dialog: Option<crate::loader::Job<Option<PathBuf>>>,
    /// The file dialog and the "open a path" window pick the surface to compare with, not a
    /// model to open.
    pub(crate) path_for_compare: bool,
    pub(crate) display: Display,
    pub(crate) last_frame: Option<Instant>,
    /// Smoothed time between frames, in milliseconds, while frames follow each other; 0 at rest.
    pub frame_ms: f32,
    pub(crate) view_size: [u32; 2],
    /// Where the 3D view was last laid out, in points.
    pub view_rect: egui::Rect,
    /// Where the view's top-left pixel was last on the monitor, in physical pixels.
    pub view_corner: [i32; 2],
    /// Frames in which the view was drawn (tests wait for it).
    pub frames_drawn: u64,
    pub(crate) quit: bool,
    pub(crate) benchmark: Option<Benchmark>,
    pub(crate) failure: Arc<Mutex<Option<String>>>,
    pub(crate) frame_log: Option<FrameLog>,
    pub(crate) title: String,
    /// The 3D drawing of the last frame, in milliseconds.
    pub(crate) frame_draw_ms: f32,
    /// The view counts as moving (coarse, fast pictures) until then.
    pub(crate) moving_until: Option<Instant>,
    /// The last action carried out, for the frame log: a slow frame says what started its work.
    pub(crate) last_action: Option<crate::bindings::Action>,
}

impl VenaApp {
    pub(crate) fn notify(&mut self, text: impl Into<String>) {
        self.state.notify(text);
    }

    /// Starts loading `path` (or the sample, also when `path` names it); the current model stays
    /// until the new one is ready.
    pub fn open(&mut self, path: Option<PathBuf>, ctx: &egui::Context) {
        let path = path.filter(|p| !vena_mesh::samples::names_sample(p));
        let options = LoadOptions {
            orientation: Orientation::Outward,
            normals: NormalsSource::Compute,
            ..LoadOptions::default()
        };
        self.state.models.open(path, options, self.gpu.clone(), ctx);
    }

    /// What the 3D view shows now: the picture's triangles and level, and whether it is the full
    /// picture (a large model's full picture is drawn over several frames, after its stand-in).
    pub fn on_screen(&self) -> Option<crate::view3d::OnScreen> {
        self.view.as_ref().and_then(View3d::on_screen)
    }

    /// The model on screen.
    pub fn shown(&self) -> Option<&crate::model::Model> {
        self.state.shown()
    }

    pub(crate) fn aspect(&self) -> f32 {
        self.view_size[0].max(1) as f32 / self.view_size[1].max(1) as f32
    }

    /// Acts on what the models' jobs finished.
    fn poll_models(&mut self, ctx: &egui::Context) {
        self.state.models.follow_settings(self.state.settings.subdivision);
        let (wireframe, lod) = (self.state.settings.render.wireframe, self.state.settings.render.lod);
        for event in self.state.models.poll(wireframe, lod, self.gpu.as_ref(), ctx) {
            match event {
                Event::Opened => {
                    for feature in self.features.all_mut() {
                        feature.model_opened();
                    }
                    let Some(model) = self.state.models.base.as_ref() else { continue };
                    let fov = self.state.settings.fov_y_degrees.to_radians();
                    self.state.scene =
                        Some(Scene::new(&model.bounds, fov, self.aspect(), self.state.settings.orthographic));
                    // Once, as it opens: its numbers say "model units" from now on.
                    let unknown = model.units.unknown_note().zip(model.path.as_deref());
                    let note = unknown.map(|(note, p)| format!("{}: {note}.", crate::model::display_name(p)));
                    if let Some(p) = model.path.clone() {
                        self.state.settings.remember(&p);
                    }
                    if let Some(note) = note {
                        self.state.notify(note);
                    }
                    self.case_arrived();
                }
                Event::Error(e) => {
                    // A benchmark cannot go on without its model: stop and report why.
                    if self.benchmark.take().is_some() {
                        self.fail(e.replace("\n\n", " "), ctx);
                    }
                    self.state.errors.push(e);
                }
                Event::Notice(n) => self.notify(n),
            }
        }
        self.follow_grouping(ctx);
        for feature in self.features.all_mut() {
            feature.poll(&mut self.state, ctx);
        }
        // What one feature's work means for another: the app's glue.
        self.poll_cases(ctx);
        let centrelines = self.features.anatomy.result.as_ref().map(|r| &r.centrelines);
        self.features.sections.follow(centrelines, self.state.models.shown(), ctx);
        self.features.slices.follow(self.state.models.base.as_ref());
        let anatomy = &self.features.anatomy;
        let coloured =
            self.features.colouring.update(self.state.models.shown_mut(), self.gpu.as_ref(), |g| anatomy.of(g), ctx);
        self.state.report(coloured);
    }

    /// Where the reason the viewer stopped is kept (see [`crate::startup::Startup::failure`]).
    pub fn failure(&self) -> Arc<Mutex<Option<String>>> {
        self.failure.clone()
    }

    /// Stops the viewer for a reason the caller reports (the window closes, `run` returns it).
    pub(crate) fn fail(&mut self, why: String, ctx: &egui::Context) {
        if let Ok(mut f) = self.failure.lock() {
            *f = Some(why);
        }
        self.quit = true;
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }

    pub fn save_settings(&mut self) {
        self.state.save_settings();
    }

    fn keep_window_size(&mut self, ctx: &egui::Context) {
        if let Some(size) = ctx.input(|i| i.viewport().inner_rect.map(|r| r.size()))
            && !self.state.settings.window.fullscreen
            && size.x > 100.0
            && size.y > 100.0
        {
            self.state.settings.window.size = [size.x, size.y];
        }
        let title = match self.shown() {
            Some(m) => format!("Vena — {}", m.name()),
            None => "Vena".to_owned(),
        };
        if self.title != title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }
    }
}

impl eframe::App for VenaApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let now = Instant::now();
        let since_last = self.last_frame.map(|last| (now - last).as_secs_f32() * 1e3);
        if let Some(ms) = since_last {
            // A long gap is the viewer waiting for input, not a slow frame: it says nothing of speed.
            self.frame_ms = match ms {
                ms if ms > IDLE_GAP_MS => 0.0,
                ms if self.frame_ms == 0.0 => ms,
                ms => self.frame_ms * 0.9 + ms * 0.1,
            };
        }
        self.last_frame = Some(now);
        let mut spans = Spans::start();
        self.poll_models(&ctx);
        spans.mark("models", 0.0);
        self.poll_file_dialog(&ctx);
        let dropped: Vec<PathBuf> = ctx.input(|i| i.raw.dropped_files.iter().map(|f| f.path().to_path_buf()).collect());
        if let Some(p) = dropped.into_iter().next() {
            self.push(crate::bindings::Action::OpenFile(p));
        }
        self.keyboard(&ctx);
        if self.state.models.busy()
            || self.features.all().iter().any(|f| f.working().is_some())
            || self.thumbnail_pending.is_some()
        {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
        self.keep_window_size(&ctx);
        self.benchmark_step(&ctx);
        spans.mark("input", 0.0);
        egui::Panel::top("menu").show(ui, |ui| self.menu_bar(ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        self.dock(ui);
        spans.mark("panels", 0.0);
        let actions = self.drain_actions(&ctx);
        if let Some(last) = actions.last() {
            self.last_action = Some(last.clone());
        }
        spans.mark("actions", 0.0);
        let draw_ms = egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| self.view_panel(ui)).inner;
        spans.mark("view", draw_ms);
        self.frame_draw_ms = draw_ms;
        self.save_when_ready(&ctx);
        self.thumbnails_step();
        spans.mark("saving", 0.0);
        self.windows(&ctx);
        self.display.window(&ctx, frame, &mut self.state);
        spans.mark("windows", 0.0);
        if self.quit {
            self.save_settings();
        }
        if !self.state.actions.is_empty() {
            // Asked for after the drain (a floating panel's button): carried out next frame.
            ctx.request_repaint();
        }
        if let Some(log) = &mut self.frame_log {
            let on_screen = self.view.as_ref().and_then(View3d::on_screen);
            let ui_ms = now.elapsed().as_secs_f32() * 1e3;
            let state = match on_screen {
                _ if self.state.models.busy() => self.state.models.state(),
                Some(s) if s.drawing => "drawing",
                _ if self.save_pending.is_some() || self.save_job.is_some() => "saving",
                _ => "idle",
            };
            // The keys of the frame, so that a log can time what followed a key press.
            let keys: Vec<String> = ctx.input(|i| {
                i.events
                    .iter()
                    .filter_map(|e| match e {
                        egui::Event::Key { key, pressed: true, .. } => Some(key.name().to_owned()),
                        _ => None,
                    })
                    .collect()
            });
            log.record(&Frame {
                frame_ms: since_last.unwrap_or(0.0),
                draw_ms,
                gpu_ms: self.view.as_mut().and_then(|v| v.gpu_ms.take()),
                ui_ms,
                on_screen,
                state,
                drew: self.view.as_ref().and_then(|v| v.drew),
                spans: &spans.parts,
                after: self.last_action.as_ref(),
                keys: &keys,
                actions: &actions,
            });
        }
    }

    fn on_exit(&mut self) {
        self.save_settings();
    }
}
