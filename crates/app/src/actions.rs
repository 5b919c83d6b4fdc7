//! What each [`Action`] does, and the keys that ask for them: one dispatch for keys and menus.

use std::path::{Path, PathBuf};

use vena_camera::FlyInput;

use crate::anatomy::Known;
use crate::app::VenaApp;
use crate::bindings::{Action, BINDINGS, FLY_KEYS, FlyAxis};
use crate::edit::Edit;
use crate::loader::{Job, JobError};
use crate::model::Grouping;
use crate::panels::PanelId;
use crate::settings::StereoSettings;
use vena_anatomy::field::{ColourSource, SurfaceField};

impl VenaApp {
    pub(crate) fn coloured_by_branch(&self) -> bool {
        self.features.colouring.field == Some(ColourSource::Computed(SurfaceField::Branch))
    }

    /// Colours the surface by branch (computing the centrelines first, shown, when there are none)
    /// or not.
    pub(crate) fn colour_by_branch(&mut self, on: bool, ctx: &egui::Context) {
        if on
            && let Some(model) = self.state.models.shown()
            && matches!(self.features.anatomy.of(model.shape), Known::No)
        {
            self.compute_centrelines(ctx);
        }
        self.features.colouring.choose(on.then_some(ColourSource::Computed(SurfaceField::Branch)));
    }

    /// Starts computing the centrelines of the model on screen.
    pub(crate) fn compute_centrelines(&mut self, ctx: &egui::Context) {
        match self.state.models.shown() {
            Some(model) => self.features.anatomy.compute(model, ctx),
            None => self.state.errors.push("Open a model first: there is nothing to find centrelines in.".to_owned()),
        }
    }

    /// Asks for an action: it is carried out where the frame drains the queue (this frame, when
    /// it is pushed before the 3D view is laid out; else the next).
    pub fn push(&mut self, action: Action) {
        self.state.push(action);
    }

    /// Carries out the queued actions, in order, and returns them for the frame log.
    pub(crate) fn drain_actions(&mut self, ctx: &egui::Context) -> Vec<Action> {
        let queued = std::mem::take(&mut self.state.actions);
        for action in &queued {
            self.apply(action.clone(), ctx);
        }
        queued
    }

    /// What an action does: the one place each is carried out.
    fn apply(&mut self, action: Action, ctx: &egui::Context) {
        let aspect = self.aspect();
        match action {
            Action::OpenFile(path) => self.open(Some(path), ctx),
            Action::OpenRecent(n) => match self.state.settings.recent.get(n).cloned() {
                Some(path) => self.open(Some(path), ctx),
                None => self.state.errors.push(format!("There is no recent file {}.", n + 1)),
            },
            Action::OpenSample => self.open(None, ctx),
            Action::OpenPathDialog => {
                self.path_for_compare = false;
                self.open_path_open = true;
            }
            Action::ShowLicences => self.licences_open = true,
            Action::ShowPanel(panel) => {
                if matches!(panel, PanelId::Branches | PanelId::Sections) && self.features.anatomy.result.is_none() {
                    self.compute_centrelines(ctx);
                }
                self.set_panel_open(panel, true);
            }
            Action::SetAntiAliasing(aa) => self.state.settings.render.aa = aa,
            Action::ColourBy(source) => self.features.colouring.choose(source),
            Action::ColourMap(map) => self.features.colouring.set_map(map),
            Action::GroupsFrom(grouping) => self.features.groups.wanted = grouping,
            Action::Open => {
                self.path_for_compare = false;
                self.file_dialog(ctx);
            }
            Action::OpenFolder => {
                self.path_for_compare = false;
                self.folder_dialog(ctx);
            }
            Action::CompareDialog => {
                if self.state.models.base.is_some() {
                    self.path_for_compare = true;
                    self.file_dialog(ctx);
                } else {
                    self.state.errors.push("Open a model first: there is nothing to compare.".to_owned());
                }
            }
            Action::CompareWith(path) => self.compare_with(path, ctx),
            Action::Reload => {
                let path = self.state.models.base.as_ref().and_then(|m| m.path.clone());
                self.open(path, ctx);
            }
            Action::SaveImage => self.save_image(None),
            Action::Quit => {
                self.quit = true;
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            Action::Shading(m) => self.state.settings.render.shading = m,
            Action::View(v) => {
                if let Some(s) = &mut self.state.scene {
                    s.standard_view(v, aspect);
                }
            }
            Action::Fit => {
                if let Some(s) = &mut self.state.scene {
                    s.fit(aspect);
                }
            }
            Action::ToggleOrthographic => {
                self.state.settings.orthographic = !self.state.settings.orthographic;
                if let Some(s) = &mut self.state.scene {
                    s.set_orthographic(self.state.settings.orthographic);
                }
            }
            // The models make the edges in a worker on the next poll.
            Action::ToggleWireframe => self.state.settings.render.wireframe = !self.state.settings.render.wireframe,
            Action::ToggleHud => self.state.settings.hud = !self.state.settings.hud,
            Action::ToggleHelp => self.help_open = !self.help_open,
            Action::ToggleFullscreen => {
                self.state.settings.window.fullscreen = !self.state.settings.window.fullscreen;
                ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(self.state.settings.window.fullscreen));
            }
            Action::CancelLoad => {
                // An unfinished measurement's clicks first (what the hand is doing in the view),
                // then the topmost window or panel; then the first feature's work in flight, else
                // the model's own.
                if !self.features.annotations.pending.is_empty() {
                    self.features.annotations.pending.clear();
                } else if !self.close_topmost() && !self.features.all_mut().into_iter().any(|f| f.cancel()) {
                    self.state.models.cancel();
                }
            }
            Action::Centrelines => match &self.features.anatomy.result {
                Some(r) if self.state.models.shown().is_some_and(|m| m.shape == r.shape) => {
                    self.features.anatomy.show = !self.features.anatomy.show;
                }
                _ => self.compute_centrelines(ctx),
            },
            Action::BranchColours => self.colour_by_branch(!self.coloured_by_branch(), ctx),
            Action::ComputeCentrelines => self.compute_centrelines(ctx),
            Action::Set(edit) => self.set(edit, ctx),
            Action::GroupsPanel => self.features.groups.open = !self.features.groups.open,
            Action::AnnotationsPanel => self.features.annotations.open = !self.features.annotations.open,
            Action::Tool(t) => {
                self.features.annotations.cancel();
                self.features.annotations.tool = t;
            }
            Action::Undo => self.features.annotations.undo(),
            Action::Redo => self.features.annotations.redo(),
            Action::SaveView => self.save_view(None),
            Action::RestoreView(k) => self.restore_view(k),
            Action::GoToBranch { branch, at } => {
                let place = self.features.anatomy.result.as_ref().and_then(|r| r.centrelines.place(branch, at));
                match (place, self.state.scene.as_mut()) {
                    (Some((point, radius)), Some(scene)) => scene.look_at(point, 12.0 * radius),
                    _ => self.state.errors.push(format!("There is no branch {branch} to look at.")),
                }
            }
            Action::SectionsPanel => {
                let open = !self.features.sections.open;
                if open && self.features.anatomy.result.is_none() {
                    self.compute_centrelines(ctx);
                }
                self.features.sections.open = open;
            }
            Action::SectionsOf(branch) => {
                if self.features.anatomy.result.is_none() {
                    self.compute_centrelines(ctx);
                }
                self.features.sections.show_branch(branch);
            }
            Action::LookAlongSection { branch, at } => {
                match (self.features.sections.place(branch, at), self.state.scene.as_mut()) {
                    (Some((centre, direction, radius)), Some(scene)) => {
                        scene.look_along(centre, direction, 12.0 * radius)
                    }
                    _ => self.state.errors.push(format!("Branch {branch} has no section to look along.")),
                }
            }
            Action::SlicesPanel => {
                self.features.slices.open = !self.features.slices.open;
                if self.features.slices.open && self.features.slices.volume.is_none() {
                    self.state.notify(
                        "The slices are of a volume: open a DICOM folder, NIfTI, NRRD, MetaImage or VTI file."
                            .to_owned(),
                    );
                }
            }
            Action::SlicesMove { plane, to } => self.features.slices.move_plane(plane, to),
            Action::SlicesThrough(p) => self.features.slices.through(glam::DVec3::from_array(p)),
            Action::SegmentSeed { point, stop } => {
                let p = glam::DVec3::from_array(point);
                if stop { self.features.slices.stops.push(p) } else { self.features.slices.seeds.push(p) }
            }
            Action::SegmentClear => {
                self.features.slices.seeds.clear();
                self.features.slices.stops.clear();
            }
            Action::Segment => {
                let slices = &self.features.slices;
                match (self.state.models.base.as_ref(), slices.volume.clone()) {
                    (Some(base), Some(volume)) if !slices.seeds.is_empty() => {
                        let job = crate::slices::segment_job(
                            base,
                            volume,
                            slices.seeds.clone(),
                            slices.stops.clone(),
                            self.gpu.clone(),
                            ctx.clone(),
                        );
                        let path = base.path.clone();
                        self.state.models.open_job(job, path);
                    }
                    _ => self.state.errors.push(
                        "Segmenting needs a volume and a seed: open a CT or MR, then Shift+click inside the vessel on a slice."
                            .to_owned(),
                    ),
                }
            }
            Action::SlicesPreset(k) => match vena_volume::slice::Preset::ALL.get(k) {
                Some(&p) => self.features.slices.set_preset(p),
                None => self.state.errors.push(format!("There is no window preset {k}.")),
            },
            Action::CasesPanel => self.features.cases.open = !self.features.cases.open,
            Action::SaveCase => self.save_case(ctx),
            Action::ToggleClipping => {
                self.features.clipping.on = !self.features.clipping.on;
                if self.features.clipping.on {
                    self.features.clipping.open = true;
                }
            }
            Action::CentrelineMarks => {
                if self.features.anatomy.result.is_none() {
                    self.compute_centrelines(ctx);
                }
                self.features.anatomy.marks = !self.features.anatomy.marks;
            }
            Action::CycleColourBy => {
                let all = self.state.models.shown().map(|m| ColourSource::all(&m.mesh)).unwrap_or_default();
                let next = match &self.features.colouring.field {
                    None => all.first().cloned(),
                    Some(f) => all.iter().position(|g| g == f).and_then(|i| all.get(i + 1).cloned()),
                };
                self.features.colouring.choose(next);
            }
            Action::BranchList => {
                if self.features.anatomy.result.is_none() {
                    self.compute_centrelines(ctx);
                }
                self.features.anatomy.list_open = !self.features.anatomy.list_open;
            }
            Action::SubdivideMore => {
                self.state.models.follow_settings(self.state.settings.subdivision);
                if let Err(e) = self.state.models.subdivide_more(self.gpu.as_ref(), ctx) {
                    self.state.errors.push(e);
                }
            }
            Action::SubdivideLess => self.state.models.subdivide_less(),
            Action::ShowBase => self.state.models.show_base(),
            Action::ToggleStereo => self.state.settings.stereo.on = !self.state.settings.stereo.on,
            Action::SwapEyes => self.state.settings.stereo.swap_eyes = !self.state.settings.stereo.swap_eyes,
        }
    }

    /// Saves the view at its full resolution through the headless path; to `path`, or to a new
    /// file in the pictures folder.
    /// Saves the view's full picture, at the view's resolution, to `path` (a default name when
    /// `None`): once the full picture is finished (at once if it is on screen), written in a worker.
    pub fn save_image(&mut self, path: Option<PathBuf>) {
        if self.view.is_none() || self.state.models.shown().is_none() || self.state.scene.is_none() {
            self.state.errors.push("There is no picture to save yet.".to_owned());
            return;
        }
        self.save_pending = Some(path.unwrap_or_else(default_image_path));
    }

    /// Hands the finished picture to a worker that writes it, and reports what the worker did.
    pub(crate) fn save_when_ready(&mut self, ctx: &egui::Context) {
        if let Some(result) = self.save_job.as_ref().and_then(Job::poll) {
            self.save_job = None;
            match result {
                Ok(path) => self.notify(format!("Saved {}", path.display())),
                Err(e) => self.state.errors.push(e.to_string()),
            }
        }
        let (Some(path), None) = (&self.save_pending, &self.save_job) else { return };
        let (Some(view), Some(model), Some(scene)) = (&self.view, self.state.models.shown(), &self.state.scene) else {
            self.save_pending = None;
            return;
        };
        let options = self.frame_options(scene, model);
        let Some(picture) = view.read_full(model, scene, &options, self.view_size) else {
            // Not finished yet: the view is drawing it (or the view moves, or edges are coming).
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
            return;
        };
        let path = path.clone();
        self.save_pending = None;
        let what = path.display().to_string();
        self.save_job = Some(Job::spawn(what, "Saving", ctx.clone(), move |_, _| {
            let before = format!("Could not save {}: ", path.display());
            let picture = picture.map_err(|e| JobError::failed(format!("{before}{e}")))?;
            picture.save(&path).map_err(|e| JobError::within(e, before, ""))?;
            Ok(path)
        }));
    }

    /// The platform's file dialog, in a worker: it can take long to appear (or never answer,
    /// without a desktop portal), and the window must keep drawing meanwhile.
    fn file_dialog(&mut self, ctx: &egui::Context) {
        if self.file_dialog.is_none() {
            self.file_dialog = Some(Job::spawn("the file dialog", "Waiting for", ctx.clone(), |_, _| {
                use vena_open::{Kind, dialog_extensions};
                Ok(rfd::FileDialog::new()
                    .add_filter("Surface models", &dialog_extensions(Kind::Mesh))
                    .add_filter("Segmentations and images (volumes)", &dialog_extensions(Kind::Volume))
                    .add_filter("All files", &["*"])
                    .pick_file())
            }));
        }
    }

    /// The folder dialog (a DICOM series is a folder of files).
    fn folder_dialog(&mut self, ctx: &egui::Context) {
        if self.file_dialog.is_none() {
            self.file_dialog = Some(Job::spawn("the folder dialog", "Waiting for", ctx.clone(), |_, _| {
                Ok(rfd::FileDialog::new().set_title("Open a DICOM folder").pick_folder())
            }));
        }
    }

    /// Opens (or compares with) what the file dialog picked; without a choice (or a dialog), the
    /// "open a path" window.
    pub(crate) fn poll_file_dialog(&mut self, ctx: &egui::Context) {
        let Some(result) = self.file_dialog.as_ref().and_then(Job::poll) else { return };
        self.file_dialog = None;
        match result {
            Ok(Some(path)) => self.open_picked(path, ctx),
            Ok(None) | Err(_) => self.open_path_open = true,
        }
    }

    /// A path the dialog or the "open a path" window gave: opened, or compared with.
    pub(crate) fn open_picked(&mut self, path: PathBuf, ctx: &egui::Context) {
        if self.path_for_compare {
            self.push(Action::CompareWith(path));
        } else {
            self.open(Some(path), ctx);
        }
    }

    /// Measures the model as loaded against the surface in `path`, in a worker; the comparison
    /// replaces it on screen once made (File > Reload brings the model back alone).
    fn compare_with(&mut self, path: PathBuf, ctx: &egui::Context) {
        let Some(base) = self.state.models.base.as_ref() else {
            self.state.errors.push("Open a model first: there is nothing to compare.".to_owned());
            return;
        };
        let job = crate::compare::start(base, path, self.gpu.clone(), ctx.clone());
        let named = base.path.clone();
        self.state.models.open_job(job, named);
    }

    /// Keys run their actions unless text is being typed; Ctrl shortcuts run even then (Ctrl+Q
    /// quits from a text field too). A button or slider that has focus after a click does not
    /// take the keys away.
    pub(crate) fn keyboard(&mut self, ctx: &egui::Context) {
        let typing = ctx.text_edit_focused();
        let pressed = ctx.input(|i| self.key_presses.fresh(&i.events));
        for (key, modifiers) in pressed {
            let ctrl = modifiers.command || modifiers.ctrl;
            if typing && !ctrl {
                continue;
            }
            // Shift+N is its own command; a key without a Shift binding takes Shift as it is
            // (Shift+= is how + is typed).
            let with = |shift: bool| {
                BINDINGS.iter().find(|b| {
                    b.key == key
                        && (b.modifiers.command || b.modifiers.ctrl) == ctrl
                        && b.modifiers.alt == modifiers.alt
                        && b.modifiers.shift == shift
                })
            };
            if let Some(b) = with(modifiers.shift).or_else(|| with(false)) {
                self.push(b.action.clone());
            }
        }
    }
}

/// The free camera's input from held keys.
pub(crate) fn fly_keys(ctx: &egui::Context) -> FlyInput {
    if ctx.text_edit_focused() {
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

/// A new file name in the pictures folder (or the home or current folder).
fn default_image_path() -> PathBuf {
    let dir = directories::UserDirs::new()
        .and_then(|u| u.picture_dir().map(Path::to_path_buf).or_else(|| Some(u.home_dir().to_path_buf())))
        .unwrap_or_else(|| PathBuf::from("."));
    let stamp =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or_default();
    dir.join(format!("vena-{stamp}.png"))
}

impl VenaApp {
    /// Gives the model as loaded the groups the Groups panel asks for, once it can: when it is
    /// oriented and, for branches, has its centrelines (computed first). A grouping that failed
    /// or was cancelled goes back to what the model has.
    pub(crate) fn follow_grouping(&mut self, ctx: &egui::Context) {
        let Some(base) = self.state.models.base.as_ref() else { return };
        let (wanted, now) = (self.features.groups.wanted, self.state.models.grouping().unwrap_or_default());
        if self.features.groups.asked == Some(wanted) {
            if !self.state.models.regrouping() && now != wanted {
                self.features.groups.wanted = now;
                self.features.groups.asked = Some(now);
            }
            return;
        }
        if now == wanted {
            self.features.groups.asked = Some(wanted);
            return;
        }
        if !base.oriented {
            return;
        }
        let centrelines = if wanted == Grouping::Branches {
            let shown = self.state.models.shown().map_or(base.shape, |m| m.shape);
            let known = match self.features.anatomy.of(shown) {
                Known::No => self.features.anatomy.of(base.shape),
                k => k,
            };
            match known {
                Known::Done(c) => Some(c),
                Known::Coming => return,
                Known::No if !std::mem::replace(&mut self.features.groups.computing, true) => {
                    self.features.anatomy.compute(base, ctx);
                    return;
                }
                Known::No => {
                    // The centrelines failed or were cancelled.
                    self.features.groups.computing = false;
                    self.features.groups.wanted = now;
                    self.features.groups.asked = Some(now);
                    return;
                }
            }
        } else {
            None
        };
        self.features.groups.computing = false;
        self.state.models.regroup(wanted, centrelines, self.gpu.as_ref(), ctx);
        self.features.groups.asked = Some(wanted);
    }
}

impl VenaApp {
    /// Sets the value a widget chose ([`Edit`]).
    fn set(&mut self, edit: Edit, ctx: &egui::Context) {
        let (settings, f) = (&mut self.state.settings, &mut self.features);
        match edit {
            Edit::Lod(on) => settings.render.lod = on,
            Edit::Opacity(o) => settings.render.opacity = o.clamp(0.05, 1.0),
            Edit::CameraSpeed(s) => settings.camera_speed = s,
            Edit::Colours { model, background, wireframe, vertex_colours } => {
                let r = &mut settings.render;
                (r.material.colour, r.background, r.wireframe_colour, r.material.vertex_colours) =
                    (model, background, wireframe, vertex_colours);
            }
            Edit::StereoMode(mode) => {
                settings.stereo.mode = mode;
                settings.stereo.on = true;
            }
            Edit::EyeSeparation(s) => settings.stereo.separation = s,
            Edit::Convergence(c) => settings.stereo.convergence = c,
            Edit::StereoDefaults => {
                let s = &mut settings.stereo;
                *s = StereoSettings { on: s.on, mode: s.mode, ..Default::default() };
            }
            Edit::Subdivision(s) => settings.subdivision = s,
            Edit::ShowCentrelines(on) => f.anatomy.show = on,
            Edit::MarkCentrelineEnds(on) => f.anatomy.marks = on,
            Edit::WindowSize([w, h]) => {
                settings.window.fullscreen = false;
                ctx.send_viewport_cmd(egui::ViewportCommand::Fullscreen(false));
                ctx.send_viewport_cmd(egui::ViewportCommand::InnerSize(egui::vec2(w, h)));
            }
            Edit::ClipOn(on) => f.clipping.on = on,
            Edit::ClipPlane { normal, offset } => {
                f.clipping.normal = glam::Vec3::from(normal).normalize_or(glam::Vec3::NEG_Z);
                f.clipping.offset = offset.clamp(-1.0, 1.0);
            }
            Edit::ClipOffset(o) => f.clipping.offset = o.clamp(-1.0, 1.0),
            Edit::GroupColours(on) => f.groups.by_group = on,
            Edit::Group { k, visible, colour, opacity } => {
                if let Some(c) = f.groups.choices.get_mut(k) {
                    *c = crate::groups::Choice { visible, colour, opacity: opacity.clamp(0.0, 1.0) };
                }
            }
            Edit::IsolateGroup(k) if k < f.groups.choices.len() => f.groups.isolate(k),
            Edit::IsolateGroup(_) => {}
            Edit::AllGroups(shown) => f.groups.show_all(shown),
            Edit::SelectLandmark(k) if k < f.annotations.landmarks.len() => f.annotations.selected = Some(k),
            Edit::SelectLandmark(_) => {}
            Edit::RenameLandmark { k, label, comment } if k < f.annotations.landmarks.len() => {
                f.annotations.rename(k, label, comment);
            }
            Edit::RenameLandmark { .. } => {}
            Edit::DeleteLandmark(k) if k < f.annotations.landmarks.len() => f.annotations.delete_landmark(k),
            Edit::DeleteMeasurement(k) if k < f.annotations.measurements.len() => f.annotations.delete_measurement(k),
            Edit::DeleteView(k) if k < f.annotations.views.len() => {
                f.annotations.views.remove(k);
                f.annotations.unsaved = true;
            }
            Edit::DeleteLandmark(_) | Edit::DeleteMeasurement(_) | Edit::DeleteView(_) => {}
            Edit::Markups { export, path } => {
                f.annotations.markups_path = path;
                f.annotations.markups(export, &mut self.state);
            }
            Edit::OpenCase(id) => f.cases.open_case(id, ctx),
            Edit::PanelOpen { panel, open } => self.set_panel_open(panel, open),
            Edit::PanelFloats { panel, floats } => settings.dock.set_floating(panel, floats),
            Edit::DisplayWindow => self.display.open = true,
        }
    }
}

impl VenaApp {
    /// Closes the topmost window (help, licences, the path dialog, the display window), else the
    /// last floating panel, else the last docked one; whether one was open.
    fn close_topmost(&mut self) -> bool {
        for open in [&mut self.help_open, &mut self.licences_open, &mut self.open_path_open, &mut self.display.open] {
            if std::mem::take(open) {
                return true;
            }
        }
        let open: Vec<PanelId> = PanelId::ALL.into_iter().filter(|&p| self.panel_open(p)).collect();
        let floats = |p: &&PanelId| self.state.settings.dock.floats(**p);
        let Some(&panel) = open.iter().rev().find(floats).or(open.last()) else { return false };
        self.set_panel_open(panel, false);
        true
    }
}
