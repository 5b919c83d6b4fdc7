//! The viewer: menus, status bar, the 3D view and its input, background loading, settings.

use std::path::{Path, PathBuf};
use std::time::Instant;

use egui::{Key, Modifiers, PointerButton, Sense};
use glam::Vec2;
use vena_camera::FlyInput;
use vena_mesh::{LoadOptions, NormalsSource, Orientation};
use vena_render::{GpuContext, RenderOptions, ShadingMode, StereoMode};

use crate::bindings::{Action, BINDINGS, FLY_KEYS, FlyAxis, key_text, shortcut};
use crate::display::Display;
use crate::hud::{self, PadPart};
use crate::loader::{LoadJob, Model, display_name};
use crate::scene::Scene;
use crate::settings::{Settings, SettingsStore, StereoSettings};
use crate::view3d::{View3d, pixel_rect};

/// How the viewer starts.
#[derive(Debug, Clone, Default)]
pub struct Startup {
    /// The model to open; `None` opens the built-in sample.
    pub file: Option<PathBuf>,
    pub settings: Option<SettingsStore>,
    /// Benchmark mode: draw this many frames once the model is shown, print the frame time, quit.
    pub benchmark_frames: Option<u32>,
}

/// The benchmark of `vena --frames N`.
#[derive(Debug, Clone, Copy)]
struct Benchmark {
    frames: u32,
    /// 0: the view moving (what turning the model feels like); 1: every frame in full detail.
    phase: u32,
    done: u32,
    started: Option<Instant>,
    draw_ms: f32,
}

/// How often the window's place on the monitor is read while interlaced stereo is on.
const WINDOW_POSITION_POLL: std::time::Duration = std::time::Duration::from_millis(100);

/// How long after the last motion the view is drawn in full again.
const MOTION_SETTLE: std::time::Duration = std::time::Duration::from_millis(250);

/// Which button started a drag in the view, and where it was last.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Drag {
    Rotate,
    Pan(egui::Pos2),
    Look(egui::Pos2),
    Pad(usize),
}

pub struct VenaApp {
    pub settings: Settings,
    store: SettingsStore,
    pub scene: Option<Scene>,
    /// The model as loaded (subdivision level 0).
    pub model: Option<Model>,
    /// Its subdivided levels, 1 onwards, kept so that going back and forth is instant.
    pub levels: Vec<Model>,
    /// The level shown.
    pub level: usize,
    pub job: Option<LoadJob>,
    /// A subdivision running in the background.
    pub subdivide_job: Option<LoadJob>,
    view: Option<View3d>,
    gpu: Option<GpuContext>,
    drag: Option<Drag>,
    /// The HUD pad being pressed, and where.
    pub pad_active: Option<(usize, PadPart)>,
    pub help_open: bool,
    pub licences_open: bool,
    pub open_path_open: bool,
    open_path_text: String,
    pub display: Display,
    /// Messages for the user: errors stay until dismissed.
    pub errors: Vec<String>,
    pub notices: Vec<(String, Instant)>,
    last_frame: Option<Instant>,
    /// Smoothed time between frames, in milliseconds.
    pub frame_ms: f32,
    view_size: [u32; 2],
    /// Where the 3D view was last laid out, in points.
    pub view_rect: egui::Rect,
    /// Where the view's top-left pixel was last on the monitor, in physical pixels.
    pub view_corner: [i32; 2],
    /// Set when the view has been shown at least once (tests wait for it).
    pub frames_drawn: u64,
    quit: bool,
    benchmark: Option<Benchmark>,
    title: String,
    /// The view counts as moving (coarse, fast pictures) until then.
    moving_until: Option<Instant>,
}

impl VenaApp {
    pub fn new(cc: &eframe::CreationContext<'_>, startup: Startup) -> VenaApp {
        let store = startup.settings.unwrap_or_else(SettingsStore::default_location);
        let (settings, notice) = store.load();
        let view = cc.wgpu_render_state.as_ref().map(View3d::new);
        let gpu = view.as_ref().map(|v| v.ctx.clone());
        let mut app = VenaApp {
            settings,
            store,
            scene: None,
            model: None,
            levels: Vec::new(),
            level: 0,
            job: None,
            subdivide_job: None,
            view,
            gpu,
            drag: None,
            pad_active: None,
            help_open: false,
            licences_open: false,
            open_path_open: false,
            open_path_text: String::new(),
            display: Display::default(),
            errors: Vec::new(),
            notices: Vec::new(),
            last_frame: None,
            frame_ms: 0.0,
            view_size: [1, 1],
            view_rect: egui::Rect::NOTHING,
            view_corner: [0, 0],
            frames_drawn: 0,
            quit: false,
            title: String::new(),
            moving_until: None,
            benchmark: startup.benchmark_frames.map(|frames| Benchmark {
                frames,
                phase: 0,
                done: 0,
                started: None,
                draw_ms: 0.0,
            }),
        };
        if let Some(n) = notice {
            app.notify(n);
        }
        app.open(startup.file, &cc.egui_ctx);
        app
    }

    fn notify(&mut self, text: impl Into<String>) {
        self.notices.push((text.into(), Instant::now()));
    }

    fn load_options(&self) -> LoadOptions {
        LoadOptions { orientation: Orientation::Outward, normals: NormalsSource::Compute, ..LoadOptions::default() }
    }

    /// Starts loading `path` (or the sample); the current model stays until the new one is ready.
    pub fn open(&mut self, path: Option<PathBuf>, ctx: &egui::Context) {
        if let Some(job) = &self.job {
            job.cancel();
        }
        self.job = Some(LoadJob::start(path, self.load_options(), self.gpu.clone(), ctx.clone()));
    }

    /// The model on screen: the loaded one or one of its subdivided levels.
    pub fn shown(&self) -> Option<&Model> {
        match self.level {
            0 => self.model.as_ref(),
            l => self.levels.get(l - 1),
        }
    }

    fn shown_mut(&mut self) -> Option<&mut Model> {
        match self.level {
            0 => self.model.as_mut(),
            l => self.levels.get_mut(l - 1),
        }
    }

    /// Forgets the subdivided levels (a new model, or other subdivision settings).
    fn drop_levels(&mut self) {
        if let Some(job) = self.subdivide_job.take() {
            job.cancel();
        }
        self.levels.clear();
        self.level = 0;
    }

    fn poll_subdivision(&mut self) {
        let Some(job) = &self.subdivide_job else { return };
        let Some(result) = job.poll() else { return };
        self.subdivide_job = None;
        match result {
            Ok(model) if model.level as usize == self.levels.len() + 1 => {
                self.levels.push(model);
                self.level = self.levels.len();
                self.prepare_wireframe();
            }
            Ok(_) => {}
            Err(e) if e.ends_with("cancelled") => {}
            Err(e) => self.errors.push(format!("Could not subdivide.\n\n{e}")),
        }
    }

    fn aspect(&self) -> f32 {
        self.view_size[0].max(1) as f32 / self.view_size[1].max(1) as f32
    }

    fn poll_job(&mut self) {
        let Some(job) = &self.job else { return };
        let Some(result) = job.poll() else { return };
        let path = job.path.clone();
        self.job = None;
        match result {
            Ok(model) => {
                let bounds = model.stats.bounds;
                let fov = self.settings.render.fov_y_degrees.to_radians();
                self.scene = Some(Scene::new(&bounds, fov, self.aspect(), self.settings.orthographic));
                if let Some(p) = &model.path {
                    self.settings.remember(p);
                }
                self.drop_levels();
                for w in model.mesh.warnings.iter().take(3) {
                    let n = format!("{}: {w}", model.name());
                    self.notify(n);
                }
                self.model = Some(model);
            }
            Err(e) if e.ends_with("loading was cancelled") => {}
            Err(e) => {
                let what = path.as_deref().map_or_else(|| "the sample".to_owned(), display_name);
                self.errors.push(format!("Could not open {what}.\n\n{e}"));
            }
        }
    }

    /// Runs an action from a key or a menu.
    pub fn act(&mut self, action: Action, ctx: &egui::Context) {
        let aspect = self.aspect();
        match action {
            Action::Open => {
                let picked = rfd::FileDialog::new()
                    .add_filter("Surface models", &["obj", "stl", "ply", "vtk", "vtp"])
                    .add_filter("All files", &["*"])
                    .pick_file();
                match picked {
                    Some(p) => self.open(Some(p), ctx),
                    None => self.open_path_open = true,
                }
            }
            Action::Reload => {
                let path = self.model.as_ref().and_then(|m| m.path.clone());
                self.open(path, ctx);
            }
            Action::SaveImage => self.save_image(None),
            Action::Quit => {
                self.quit = true;
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            Action::Shading(m) => self.settings.render.shading = m,
            Action::View(v) => {
                if let Some(s) = &mut self.scene {
                    s.standard_view(v, aspect);
                }
            }
            Action::Fit => {
                if let Some(s) = &mut self.scene {
                    s.fit(aspect);
                }
            }
            Action::ToggleOrthographic => {
                self.settings.orthographic = !self.settings.orthographic;
                if let Some(s) = &mut self.scene {
                    s.set_orthographic(self.settings.orthographic);
                }
            }
            Action::ToggleWireframe => {
                self.settings.render.wireframe = !self.settings.render.wireframe;
                self.prepare_wireframe();
            }
            Action::ToggleHud => self.settings.hud = !self.settings.hud,
            Action::ToggleHelp => self.help_open = !self.help_open,
            Action::ToggleFullscreen => {
                self.settings.window.fullscreen = !self.settings.window.fullscreen;
                ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(self.settings.window.fullscreen));
            }
            Action::CancelLoad => {
                if let Some(job) = &self.job {
                    job.cancel();
                }
                if let Some(job) = self.subdivide_job.take() {
                    job.cancel();
                }
            }
            Action::SubdivideMore => {
                if self.level < self.levels.len() {
                    self.level += 1;
                    self.prepare_wireframe();
                } else if self.subdivide_job.is_none()
                    && let Some(base) = self.shown()
                {
                    let options = self.settings.subdivision.options();
                    let next = self.level as u32 + 1;
                    let est = vena_mesh::subdivide::estimate(&base.mesh, options.scheme, 1);
                    let available = vena_mesh::subdivide::available_memory().unwrap_or(u64::MAX);
                    if est.peak_bytes > available / 2 {
                        self.errors.push(format!(
                            "Level {next} would have {} triangles and need about {} MB while it is made, more than the {} MB \
                             this viewer can spare now.",
                            est.triangles,
                            est.peak_bytes >> 20,
                            (available / 2) >> 20
                        ));
                    } else {
                        self.subdivide_job =
                            Some(crate::loader::subdivide(base, next, options, self.gpu.clone(), ctx.clone()));
                    }
                }
            }
            Action::ToggleStereo => self.settings.stereo.on = !self.settings.stereo.on,
            Action::SwapEyes => self.settings.stereo.swap_eyes = !self.settings.stereo.swap_eyes,
            Action::SubdivideLess => {
                if let Some(job) = self.subdivide_job.take() {
                    job.cancel();
                } else if self.level > 0 {
                    self.level -= 1;
                    self.prepare_wireframe();
                }
            }
        }
    }

    fn prepare_wireframe(&mut self) {
        if !self.settings.render.wireframe {
            return;
        }
        let ctx = self.gpu.clone();
        if let (Some(model), Some(ctx)) = (self.shown_mut(), ctx) {
            let mesh = model.mesh.clone();
            if let Some(gpu) = &mut model.gpu {
                gpu.prepare_wireframe(&ctx, &mesh);
            }
        }
    }

    /// Saves the view at its full resolution through the headless path; to `path`, or to a new
    /// file in the pictures folder.
    pub fn save_image(&mut self, path: Option<PathBuf>) {
        let path = path.unwrap_or_else(default_image_path);
        let model = match self.level {
            0 => self.model.as_ref(),
            l => self.levels.get(l - 1),
        };
        let (Some(view), Some(model), Some(scene)) = (&mut self.view, model, &self.scene) else {
            self.errors.push("There is no picture to save yet.".to_owned());
            return;
        };
        let options = view_options(&self.settings, scene, self.view_corner);
        let result = view
            .capture(model, scene, &options, self.view_size)
            .and_then(|img| img.save(&path).map_err(|e| e.to_string()));
        match result {
            Ok(()) => self.notify(format!("Saved {}", path.display())),
            Err(e) => self.errors.push(format!("Could not save {}: {e}", path.display())),
        }
    }

    fn keyboard(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let pressed: Vec<(Key, Modifiers)> = ctx.input(|i| {
            i.events
                .iter()
                .filter_map(|e| match e {
                    egui::Event::Key { key, pressed: true, repeat: false, modifiers, .. } => Some((*key, *modifiers)),
                    _ => None,
                })
                .collect()
        });
        for (key, modifiers) in pressed {
            let ctrl = modifiers.command || modifiers.ctrl;
            if let Some(b) = BINDINGS.iter().find(|b| {
                b.key == key && (b.modifiers.command || b.modifiers.ctrl) == ctrl && b.modifiers.alt == modifiers.alt
            }) {
                self.act(b.action, ctx);
            }
        }
    }

    /// The free camera's input from held keys.
    fn fly_keys(&self, ctx: &egui::Context) -> FlyInput {
        if ctx.egui_wants_keyboard_input() {
            return FlyInput::default();
        }
        ctx.input(|i| {
            let mut input = FlyInput::default();
            if i.modifiers.command || i.modifiers.ctrl || i.modifiers.alt {
                return input;
            }
            for (key, axis, sign, _) in FLY_KEYS {
                if i.key_down(*key) {
                    match axis {
                        FlyAxis::Forward => input.translate.z += sign,
                        FlyAxis::Right => input.translate.x += sign,
                        FlyAxis::Up => input.translate.y += sign,
                        FlyAxis::Yaw => input.rotate.x += sign,
                        FlyAxis::Pitch => input.rotate.y += sign,
                        FlyAxis::Roll => input.rotate.z += sign,
                    }
                }
            }
            input
        })
    }

    fn menu_bar(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                self.menu_item(ui, Action::Open, &ctx);
                if ui.button("Open a path…").clicked() {
                    self.open_path_open = true;
                }
                ui.menu_button("Recent", |ui| {
                    if self.settings.recent.is_empty() {
                        ui.label("(none yet)");
                    }
                    for p in self.settings.recent.clone() {
                        if ui.button(p.display().to_string()).clicked() {
                            self.open(Some(p), &ctx);
                            ui.close();
                        }
                    }
                });
                if ui.button("Open the built-in sample").clicked() {
                    self.open(None, &ctx);
                    ui.close();
                }
                self.menu_item(ui, Action::Reload, &ctx);
                ui.separator();
                self.menu_item(ui, Action::SaveImage, &ctx);
                ui.separator();
                self.menu_item(ui, Action::Quit, &ctx);
            });
            ui.menu_button("View", |ui| {
                ui.menu_button("Shading", |ui| {
                    for m in ShadingMode::ALL {
                        let text = format!(
                            "{}    {}",
                            m.description(),
                            shortcut(Action::Shading(m)).map(key_text).unwrap_or_default()
                        );
                        if ui.radio(self.settings.render.shading == m, text).clicked() {
                            self.act(Action::Shading(m), &ctx);
                            ui.close();
                        }
                    }
                });
                ui.menu_button("Standard views", |ui| {
                    for v in vena_camera::StandardView::ALL {
                        self.menu_item(ui, Action::View(v), &ctx);
                    }
                });
                self.menu_item(ui, Action::Fit, &ctx);
                ui.separator();
                let mut ortho = self.settings.orthographic;
                if ui.checkbox(&mut ortho, "Orthographic projection  (O)").changed() {
                    self.act(Action::ToggleOrthographic, &ctx);
                }
                let mut wire = self.settings.render.wireframe;
                if ui.checkbox(&mut wire, "Wireframe  (L)").changed() {
                    self.act(Action::ToggleWireframe, &ctx);
                }
                let mut hud = self.settings.hud;
                if ui.checkbox(&mut hud, "Move and turn pads (HUD)  (H)").changed() {
                    self.act(Action::ToggleHud, &ctx);
                }
                ui.menu_button("Anti-aliasing", |ui| {
                    for (n, label) in [(1, "Off"), (4, "4× MSAA")] {
                        if ui.radio(self.settings.render.msaa == n, label).clicked() {
                            self.settings.render.msaa = n;
                            ui.close();
                        }
                    }
                });
                ui.menu_button("Colours", |ui| crate::display::colour_menu(ui, &mut self.settings.render));
                ui.horizontal(|ui| {
                    ui.label("Camera speed");
                    ui.add(
                        egui::Slider::new(&mut self.settings.camera_speed, 0.05..=5.0)
                            .logarithmic(true)
                            .suffix(" radii/s"),
                    );
                });
                ui.separator();
                self.menu_item(ui, Action::ToggleFullscreen, &ctx);
                if ui.button("Display and window size…").clicked() {
                    self.display.open = true;
                    ui.close();
                }
            });
            ui.menu_button("Subdivide", |ui| self.subdivide_menu(ui, &ctx));
            ui.menu_button("Stereo", |ui| self.stereo_menu(ui, &ctx));
            ui.menu_button("Help", |ui| {
                self.menu_item(ui, Action::ToggleHelp, &ctx);
                if ui.button("Licences").clicked() {
                    self.licences_open = true;
                    ui.close();
                }
            });
            let mut on = self.settings.stereo.on;
            let hint = format!(
                "{}  ({})",
                Action::ToggleStereo.label(),
                shortcut(Action::ToggleStereo).map(key_text).unwrap_or_default()
            );
            if ui.toggle_value(&mut on, "Stereo 3D").on_hover_text(hint).changed() {
                self.act(Action::ToggleStereo, &ctx);
            }
        });
    }

    fn stereo_menu(&mut self, ui: &mut egui::Ui, ctx: &egui::Context) {
        let mut on = self.settings.stereo.on;
        let label = format!("Stereo 3D  ({})", shortcut(Action::ToggleStereo).map(key_text).unwrap_or_default());
        if ui.checkbox(&mut on, label).changed() {
            self.act(Action::ToggleStereo, ctx);
        }
        ui.separator();
        let s = &mut self.settings.stereo;
        for mode in StereoMode::ALL.into_iter().filter(|m| m.is_stereo()) {
            if ui.radio(s.mode == mode, mode.description()).clicked() {
                s.mode = mode;
                s.on = true;
            }
        }
        ui.separator();
        ui.label("Eye separation (× the default; below 0 swaps the eyes)");
        ui.add(egui::Slider::new(&mut s.separation, StereoSettings::SEPARATION_RANGE).step_by(0.05));
        ui.label("Convergence distance (× the distance to the model's centre)");
        ui.add(egui::Slider::new(&mut s.convergence, StereoSettings::CONVERGENCE_RANGE).logarithmic(true));
        let mut swap = s.swap_eyes;
        let label = format!("Swap eyes  ({})", shortcut(Action::SwapEyes).map(key_text).unwrap_or_default());
        if ui.checkbox(&mut swap, label).changed() {
            self.act(Action::SwapEyes, ctx);
        }
        if ui.button("Defaults").clicked() {
            self.settings.stereo =
                StereoSettings { on: self.settings.stereo.on, mode: self.settings.stereo.mode, ..Default::default() };
        }
        if let Some(scene) = &self.scene {
            let stereo = self.settings.stereo.stereo(&scene.camera, scene.radius, [0, 0]);
            if let (Some(sep), Some(conv)) = (stereo.eye_separation, stereo.convergence) {
                ui.weak(format!("Now: eyes {sep:.3} apart, converging at {conv:.3} (model units)"));
            }
        }
    }

    fn subdivide_menu(&mut self, ui: &mut egui::Ui, ctx: &egui::Context) {
        ui.label(format!("Level {} of {} made", self.level, self.levels.len()));
        self.menu_item(ui, Action::SubdivideMore, ctx);
        self.menu_item(ui, Action::SubdivideLess, ctx);
        if ui.button("Back to the model as loaded").clicked() {
            self.level = 0;
            ui.close();
        }
        ui.separator();
        let before = self.settings.subdivision;
        let s = &mut self.settings.subdivision;
        ui.radio_value(&mut s.loop_scheme, false, "Original scheme (6 triangles per triangle)");
        ui.radio_value(&mut s.loop_scheme, true, "Loop (4 triangles per triangle)");
        ui.add_enabled_ui(!s.loop_scheme, |ui| {
            ui.radio_value(&mut s.textbook_rule, false, "  Vertex rule: the original's (mean of edge points)");
            ui.radio_value(&mut s.textbook_rule, true, "  Vertex rule: textbook (mean of edge midpoints)");
        });
        ui.checkbox(&mut s.crease_groups, "Keep group borders sharp");
        if self.settings.subdivision != before {
            // Levels made another way are no longer what the menu says.
            self.drop_levels();
        }
    }

    fn menu_item(&mut self, ui: &mut egui::Ui, action: Action, ctx: &egui::Context) {
        let mut button = egui::Button::new(action.label());
        if let Some(b) = shortcut(action) {
            button = button.shortcut_text(key_text(b));
        }
        if ui.add(button).clicked() {
            self.act(action, ctx);
            ui.close();
        }
    }

    fn status_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            match self.shown() {
                Some(m) => {
                    ui.label(m.name());
                    ui.separator();
                    ui.label(format!(
                        "{} vertices, {} triangles",
                        thousands(m.mesh.vertex_count()),
                        thousands(m.mesh.triangle_count())
                    ));
                }
                None => {
                    ui.label("no model");
                }
            }
            ui.separator();
            ui.label(self.settings.render.shading.description());
            if self.settings.stereo.on {
                ui.separator();
                ui.label(format!("stereo: {}", self.settings.stereo.mode.description()));
            }
            ui.separator();
            let draw = self.view.as_ref().map_or(0.0, |v| v.draw_ms);
            ui.label(format!("frame {:.1} ms (draw {:.1} ms)", self.frame_ms, draw));
            for job in [&self.job, &self.subdivide_job].into_iter().flatten() {
                ui.separator();
                let (stage, fraction) = job.progress();
                ui.label(format!("{stage} {}…", job.label()));
                ui.add(egui::ProgressBar::new(fraction).desired_width(160.0).show_percentage());
                if ui.button("Cancel").clicked() {
                    job.cancel();
                }
            }
        });
    }

    fn view_panel(&mut self, ui: &mut egui::Ui) {
        let ppp = ui.ctx().pixels_per_point();
        let available = ui.available_rect_before_wrap();
        let (rect, size) = pixel_rect(available, ppp);
        self.view_size = size;
        self.view_rect = rect;
        let response = ui.allocate_rect(rect, Sense::click_and_drag());
        let aspect = self.aspect();
        let pads = hud::pads(rect);
        let ndc = |p: egui::Pos2| {
            Vec2::new((p.x - rect.left()) / rect.width() * 2.0 - 1.0, 1.0 - (p.y - rect.top()) / rect.height() * 2.0)
        };
        let pointer = ui.input(|i| i.pointer.interact_pos());
        let dt = ui.input(|i| i.stable_dt).clamp(0.0, 0.1);

        // Drags: which button started them decides what they do.
        if response.drag_started() {
            // Where the button went down, not where the drag was recognised a few pixels later.
            let p = ui.input(|i| i.pointer.press_origin()).or(response.interact_pointer_pos()).unwrap_or(rect.center());
            self.drag = if ui.input(|i| i.pointer.button_down(PointerButton::Middle)) {
                Some(Drag::Pan(p))
            } else if ui.input(|i| i.pointer.button_down(PointerButton::Secondary)) {
                Some(Drag::Look(p))
            } else if let Some((pad, _)) = self.settings.hud.then(|| hud::hit(&pads, p)).flatten() {
                Some(Drag::Pad(pad))
            } else {
                if let Some(s) = &mut self.scene {
                    s.begin_rotate(ndc(p), aspect);
                }
                Some(Drag::Rotate)
            };
        }
        // A press on a pad acts at once, before any drag threshold.
        if self.settings.hud
            && response.is_pointer_button_down_on()
            && self.drag.is_none()
            && let Some(p) = pointer
            && let Some((pad, _)) = hud::hit(&pads, p)
        {
            self.drag = Some(Drag::Pad(pad));
        }
        self.pad_active = None;
        if let (Some(drag), Some(p)) = (self.drag, pointer)
            && let Some(scene) = &mut self.scene
        {
            match drag {
                Drag::Rotate => scene.rotate_to(ndc(p), aspect),
                Drag::Pan(last) => {
                    scene.pan(ndc(last), ndc(p), aspect);
                    self.drag = Some(Drag::Pan(p));
                }
                Drag::Look(last) => {
                    scene.look(ndc(p) - ndc(last));
                    self.drag = Some(Drag::Look(p));
                }
                Drag::Pad(i) => {
                    let part = match pads[i].hit(p) {
                        PadPart::Outside => {
                            // Keep the direction when the pointer slides off the pad.
                            let d = p - pads[i].centre;
                            let o = egui::vec2(d.x, -d.y) / pads[i].circle_radius;
                            PadPart::Circle(o.normalized())
                        }
                        part => part,
                    };
                    self.pad_active = Some((i, part));
                    let input = pads[i].input(part);
                    scene.fly(&input, dt, self.settings.camera_speed);
                }
            }
        }
        if !ui.input(|i| i.pointer.any_down()) {
            if let (Some(Drag::Rotate), Some(s)) = (self.drag, &mut self.scene) {
                s.end_rotate();
            }
            self.drag = None;
        }
        // The wheel dollies towards the point under the cursor.
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0
            && response.hovered()
            && let (Some(s), Some(p)) = (&mut self.scene, ui.input(|i| i.pointer.hover_pos()))
        {
            s.dolly(ndc(p), aspect, scroll / 50.0);
        }
        // Held keys fly the camera.
        let mut input = self.fly_keys(ui.ctx());
        if !input.is_idle() {
            let fast = if ui.input(|i| i.modifiers.shift) { 4.0 } else { 1.0 };
            input.translate *= fast;
            if let Some(s) = &mut self.scene {
                s.fly(&input, dt, self.settings.camera_speed);
            }
        }
        if !input.is_idle() || self.pad_active.is_some() || scroll != 0.0 {
            ui.ctx().request_repaint();
        }
        if !input.is_idle() || self.drag.is_some() || scroll != 0.0 || self.benchmark.is_some_and(|b| b.phase == 0) {
            self.moving_until = Some(Instant::now() + MOTION_SETTLE);
        }

        let painter = ui.painter_at(rect);
        let model = match self.level {
            0 => self.model.as_ref(),
            l => self.levels.get(l - 1),
        };
        match (&mut self.view, model, &self.scene) {
            (Some(view), Some(model), Some(scene)) => {
                let moving = self.moving_until.is_some_and(|t| Instant::now() < t);
                // Interlaced rows and columns count from the monitor's corner: where the view is on it.
                let window = ui.ctx().input(|i| i.viewport().inner_rect).map_or(egui::Pos2::ZERO, |r| r.min);
                let corner = ((window.to_vec2() + rect.min.to_vec2()) * ppp).round();
                self.view_corner = [corner.x as i32, corner.y as i32];
                if self.settings.stereo.on && self.settings.stereo.mode.uses_screen_parity() {
                    // Moving the window sends no event that repaints: look again shortly, so that
                    // the rows follow the window (the picture is redrawn only if they must).
                    ui.ctx().request_repaint_after(WINDOW_POSITION_POLL);
                }
                let options = view_options(&self.settings, scene, self.view_corner);
                view.paint(&painter, rect, size, model, scene, &options, moving);
                if let Some(e) = view.error.take()
                    && !self.errors.contains(&e)
                {
                    self.errors.push(e);
                }
                if moving {
                    // Come back for the full picture once the motion stops.
                    ui.ctx().request_repaint_after(MOTION_SETTLE);
                }
                self.frames_drawn += 1;
            }
            _ => {
                painter.rect_filled(rect, 0.0, egui::Color32::from_gray(20));
                let text = if self.job.is_some() {
                    "Loading…"
                } else {
                    "Open a model with File > Open (Ctrl+O) or drop one here"
                };
                painter.text(
                    rect.center(),
                    egui::Align2::CENTER_CENTER,
                    text,
                    egui::FontId::proportional(16.0),
                    egui::Color32::GRAY,
                );
            }
        }
        if self.settings.hud {
            hud::paint(&painter, &pads, self.pad_active);
        }
    }

    fn windows(&mut self, ctx: &egui::Context) {
        crate::help::help_window(ctx, &mut self.help_open);
        crate::help::licences_window(ctx, &mut self.licences_open);
        let mut open_path = None;
        if self.open_path_open {
            let mut open = true;
            egui::Window::new("Open a path").open(&mut open).collapsible(false).show(ctx, |ui| {
                ui.label("Path of an OBJ, STL, PLY, VTK or VTP file:");
                let edit = ui.text_edit_singleline(&mut self.open_path_text);
                if ui.button("Open").clicked() || (edit.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter))) {
                    open_path = Some(PathBuf::from(self.open_path_text.trim()));
                }
            });
            self.open_path_open = open && open_path.is_none();
        }
        if let Some(p) = open_path {
            self.open(Some(p), ctx);
        }
        if !self.errors.is_empty() {
            let mut dismiss = false;
            egui::Window::new("Problem").collapsible(false).resizable(false).show(ctx, |ui| {
                ui.label(&self.errors[0]);
                if ui.button("OK").clicked() {
                    dismiss = true;
                }
            });
            if dismiss {
                self.errors.remove(0);
            }
        }
        self.notices.retain(|(_, t)| t.elapsed().as_secs() < 8);
        if !self.notices.is_empty() {
            egui::Area::new(egui::Id::unique("notices")).anchor(egui::Align2::RIGHT_TOP, egui::vec2(-10.0, 30.0)).show(
                ctx,
                |ui| {
                    for (n, _) in &self.notices {
                        egui::Frame::popup(ui.style()).show(ui, |ui| {
                            ui.set_max_width(420.0);
                            ui.label(n);
                        });
                    }
                },
            );
            ctx.request_repaint_after(std::time::Duration::from_millis(500));
        }
    }

    /// In benchmark mode: turn the model a little each frame and time the frames, first as the
    /// view moves (a large model drawn as its stand-in), then in full detail.
    fn benchmark_step(&mut self, ctx: &egui::Context) {
        let Some(b) = &mut self.benchmark else { return };
        let model = match self.level {
            0 => self.model.as_ref(),
            l => self.levels.get(l - 1),
        };
        let (Some(scene), Some(model)) = (&mut self.scene, model) else { return };
        ctx.request_repaint();
        if b.phase == 1 {
            self.moving_until = None;
        }
        if b.started.is_none() {
            b.started = Some(Instant::now());
            return;
        }
        scene.model_rotation = glam::Quat::from_rotation_y(0.01) * scene.model_rotation;
        b.done += 1;
        b.draw_ms += self.view.as_ref().map_or(0.0, |v| v.draw_ms);
        if b.done < b.frames {
            return;
        }
        let elapsed = b.started.map_or(0.0, |s| s.elapsed().as_secs_f32() * 1e3);
        let per = elapsed / b.done as f32;
        let [w, h] = self.view_size;
        let what = match (b.phase, model.proxy.is_some()) {
            (0, true) => format!("moving (stand-in of {} triangles, 1 sample)", model.proxy_triangles),
            (0, false) => "moving".to_owned(),
            _ => format!("full detail ({}× MSAA)", self.settings.render.sample_count()),
        };
        println!(
            "viewer frame time, {what}: {per:.1} ms ({:.1} frames/s; 3D draw {:.1} ms) over {} frames, {w}×{h} view, {} triangles",
            1e3 / per,
            b.draw_ms / b.done as f32,
            b.done,
            model.mesh.triangle_count()
        );
        if b.phase == 0 {
            *b = Benchmark { phase: 1, done: 0, started: None, draw_ms: 0.0, ..*b };
            return;
        }
        self.benchmark = None;
        self.quit = true;
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }

    pub fn save_settings(&mut self) {
        if let Err(e) = self.store.save(&self.settings) {
            eprintln!("vena: could not save the settings: {e}");
        }
    }
}

impl eframe::App for VenaApp {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        let now = Instant::now();
        if let Some(last) = self.last_frame {
            let ms = (now - last).as_secs_f32() * 1e3;
            self.frame_ms = if self.frame_ms == 0.0 { ms } else { self.frame_ms * 0.9 + ms * 0.1 };
        }
        self.last_frame = Some(now);
        self.poll_job();
        self.poll_subdivision();
        let dropped: Vec<PathBuf> = ctx.input(|i| i.raw.dropped_files.iter().map(|f| f.path().to_path_buf()).collect());
        if let Some(p) = dropped.into_iter().next() {
            self.open(Some(p), &ctx);
        }
        self.keyboard(&ctx);
        if self.job.is_some() || self.subdivide_job.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
        if let Some(size) = ctx.input(|i| i.viewport().inner_rect.map(|r| r.size()))
            && !self.settings.window.fullscreen
            && size.x > 100.0
            && size.y > 100.0
        {
            self.settings.window.size = [size.x, size.y];
        }
        let title = match self.shown() {
            Some(m) => format!("Vena — {}", m.name()),
            None => "Vena".to_owned(),
        };
        if self.title != title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.title = title;
        }

        self.benchmark_step(&ctx);
        egui::Panel::top("menu").show(ui, |ui| self.menu_bar(ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| self.view_panel(ui));
        self.windows(&ctx);
        self.display.window(&ctx, frame, &mut self.settings);
        if self.quit {
            self.save_settings();
        }
    }

    fn on_exit(&mut self) {
        self.save_settings();
    }
}

/// What the 3D view draws with: the chosen look, and stereo for the current camera with the
/// view's top-left corner at `corner` on the monitor.
fn view_options(settings: &Settings, scene: &Scene, corner: [i32; 2]) -> RenderOptions {
    RenderOptions { stereo: settings.stereo.stereo(&scene.camera, scene.radius, corner), ..settings.render.clone() }
}

fn thousands(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A new file name in the pictures folder (or the home or current folder).
fn default_image_path() -> PathBuf {
    let dir = directories::UserDirs::new()
        .and_then(|u| u.picture_dir().map(Path::to_path_buf).or_else(|| Some(u.home_dir().to_path_buf())))
        .unwrap_or_else(|| PathBuf::from("."));
    let stamp =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or_default();
    dir.join(format!("vena-{stamp}.png"))
}
