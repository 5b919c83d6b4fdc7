//! The menu bar and the status bar. Menu names are constants, and [`MENU_PATHS`] lists every
//! menu and submenu, so the help can be checked against the menus it names.

use vena_render::{ShadingMode, StereoMode};

use crate::app::VenaApp;
use crate::bindings::{Action, key_text, shortcut, shortcut_text};
use crate::edit::Edit;
use crate::feature::Menu;
use crate::settings::StereoSettings;

pub const FILE: &str = "File";
pub const RECENT: &str = "Recent";
pub const VIEW: &str = "View";
pub const SHADING: &str = "Shading";
pub const STANDARD_VIEWS: &str = "Standard views";
pub const ANTI_ALIASING: &str = "Anti-aliasing";
pub const COLOURS: &str = "Colours";
pub const COLOUR_BY: &str = "Colour by";
pub const COLOUR_MAP: &str = "Colour map";
pub const DISPLAY_ITEM: &str = "Display and window size…";
pub const GROUPS_ITEM: &str = "Groups…";
pub const CLIPPING_ITEM: &str = "Clipping plane…";
pub const SUBDIVIDE: &str = "Subdivide";
pub const STEREO: &str = "Stereo";
pub const ANATOMY: &str = "Anatomy";
pub const MARK: &str = "Mark";
pub const HELP: &str = "Help";

/// Every menu, submenu and window-opening item as the help writes it ("View > Shading").
pub const MENU_PATHS: &[&str] = &[
    "File",
    "File > Recent",
    "View",
    "View > Shading",
    "View > Standard views",
    "View > Anti-aliasing",
    "View > Colours",
    "View > Colour by",
    "View > Colour map",
    "View > Display and window size…",
    "View > Groups…",
    "View > Clipping plane…",
    "Subdivide",
    "Stereo",
    "Anatomy",
    "Mark",
    "Help",
];

impl VenaApp {
    pub(crate) fn menu_bar(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button(FILE, |ui| self.file_menu(ui));
            ui.menu_button(VIEW, |ui| self.view_menu(ui));
            ui.menu_button(SUBDIVIDE, |ui| self.subdivide_menu(ui));
            ui.menu_button(STEREO, |ui| self.stereo_menu(ui));
            ui.menu_button(ANATOMY, |ui| self.features_menu(Menu::Anatomy, ui));
            ui.menu_button(MARK, |ui| self.features_menu(Menu::Mark, ui));
            ui.menu_button(HELP, |ui| {
                self.menu_item(ui, Action::ToggleHelp);
                if ui.button("Licences").clicked() {
                    self.push(Action::ShowLicences);
                    ui.close();
                }
            });
            let mut on = self.state.settings.stereo.on;
            let hint = format!("{}  ({})", Action::ToggleStereo.label(), shortcut_text(Action::ToggleStereo));
            if ui.toggle_value(&mut on, "Stereo 3D").on_hover_text(hint).changed() {
                self.push(Action::ToggleStereo);
            }
        });
    }

    fn file_menu(&mut self, ui: &mut egui::Ui) {
        self.menu_item(ui, Action::Open);
        self.menu_item(ui, Action::OpenFolder);
        if ui.button("Open a path…").clicked() {
            self.push(Action::OpenPathDialog);
        }
        ui.menu_button(RECENT, |ui| {
            if self.state.settings.recent.is_empty() {
                ui.label("(none yet)");
            }
            for (n, p) in self.state.settings.recent.iter().enumerate() {
                if ui.button(p.display().to_string()).clicked() {
                    self.state.actions.push(Action::OpenRecent(n));
                    ui.close();
                }
            }
        });
        if ui.button("Open the built-in sample").clicked() {
            self.push(Action::OpenSample);
            ui.close();
        }
        self.menu_item(ui, Action::Reload);
        self.menu_item(ui, Action::CompareDialog);
        ui.separator();
        self.menu_item(ui, Action::SaveImage);
        ui.separator();
        self.menu_item(ui, Action::Quit);
    }

    fn view_menu(&mut self, ui: &mut egui::Ui) {
        ui.menu_button(SHADING, |ui| {
            for m in ShadingMode::ALL {
                let text = format!("{}    {}", crate::labels::shading(m), shortcut_text(Action::Shading(m)));
                if ui.radio(self.state.settings.render.shading == m, text).clicked() {
                    self.push(Action::Shading(m));
                    ui.close();
                }
            }
        });
        ui.menu_button(COLOUR_BY, |ui| {
            if ui
                .radio(
                    self.features.colouring.field.is_none(),
                    format!("Nothing (the material colour)    {}", shortcut_text(Action::CycleColourBy)),
                )
                .clicked()
            {
                self.push(Action::ColourBy(None));
                ui.close();
            }
            let all =
                self.state.models.shown().map(|m| vena_anatomy::field::ColourSource::all(&m.mesh)).unwrap_or_default();
            for f in all {
                let chosen = self.features.colouring.field.as_ref() == Some(&f);
                if ui.radio(chosen, crate::bindings::capitalised(&f.label())).clicked() {
                    self.push(Action::ColourBy(Some(f)));
                    ui.close();
                }
            }
        });
        ui.menu_button(COLOUR_MAP, |ui| {
            if ui
                .radio(
                    self.features.colouring.map.is_none(),
                    "Automatic (diverging for signed values, categorical for labels)",
                )
                .clicked()
            {
                self.push(Action::ColourMap(None));
                ui.close();
            }
            for m in vena_render::ColourMap::ALL {
                if ui.radio(self.features.colouring.map == Some(m), m.name()).clicked() {
                    self.push(Action::ColourMap(Some(m)));
                    ui.close();
                }
            }
        });
        if ui.button(format!("{GROUPS_ITEM}    {}", shortcut_text(Action::GroupsPanel))).clicked() {
            self.push(Action::ShowPanel(crate::panels::PanelId::Groups));
            ui.close();
        }
        ui.menu_button("Groups from", |ui| {
            for g in crate::model::Grouping::ALL {
                if ui.radio(self.features.groups.wanted == g, g.label()).clicked() {
                    self.push(Action::GroupsFrom(g));
                    ui.close();
                }
            }
        });
        if ui.button(format!("{CLIPPING_ITEM}    {}", shortcut_text(Action::ToggleClipping))).clicked() {
            self.push(Action::ShowPanel(crate::panels::PanelId::Clipping));
            ui.close();
        }
        ui.menu_button(STANDARD_VIEWS, |ui| {
            for v in vena_camera::StandardView::ALL {
                self.menu_item(ui, Action::View(v));
            }
        });
        self.menu_item(ui, Action::Fit);
        ui.separator();
        for (on, action, label) in [
            (self.state.settings.orthographic, Action::ToggleOrthographic, "Orthographic projection"),
            (self.state.settings.render.wireframe, Action::ToggleWireframe, "Wireframe"),
            (self.state.settings.hud, Action::ToggleHud, "Move and turn pads (HUD)"),
        ] {
            let mut ticked = on;
            if ui.checkbox(&mut ticked, format!("{label}  ({})", shortcut_text(action.clone()))).changed() {
                self.push(action);
            }
        }
        ui.menu_button(ANTI_ALIASING, |ui| {
            for aa in vena_render::AntiAliasing::ALL {
                if ui.radio(self.state.settings.render.aa == aa, aa.label(self.state.settings.render.msaa)).clicked() {
                    self.push(Action::SetAntiAliasing(aa));
                    ui.close();
                }
            }
            // What automatic means on this adapter.
            let software = self.gpu.as_ref().is_some_and(vena_render::GpuContext::is_software);
            let now = crate::view3d::at_rest_anti_aliasing(&self.state.settings.render, software)
                .label(self.state.settings.render.msaa);
            ui.weak(format!("In use: {now}"));
        });
        let mut lod = self.state.settings.render.lod;
        if ui.checkbox(&mut lod, "Levels of detail (fewer triangles where no pixel shows them)").changed() {
            self.push(Action::Set(Edit::Lod(lod)));
        }
        ui.horizontal(|ui| {
            ui.label("Surface opacity");
            let mut opacity = self.state.settings.render.opacity;
            if ui
                .add(egui::Slider::new(&mut opacity, 0.05..=1.0))
                .on_hover_text("Less than 1 shows what is behind the surface: the centrelines, the far wall")
                .changed()
            {
                self.push(Action::Set(Edit::Opacity(opacity)));
            }
        });
        ui.menu_button(COLOURS, |ui| crate::display::colour_menu(ui, &mut self.state));
        ui.horizontal(|ui| {
            ui.label("Camera speed");
            let mut speed = self.state.settings.camera_speed;
            let slider = egui::Slider::new(&mut speed, 0.05..=5.0).logarithmic(true).suffix(" radii/s");
            if ui.add(slider).changed() {
                self.push(Action::Set(Edit::CameraSpeed(speed)));
            }
        });
        ui.separator();
        self.menu_item(ui, Action::SlicesPanel);
        self.menu_item(ui, Action::ToggleFullscreen);
        if ui.button(DISPLAY_ITEM).clicked() {
            self.push(Action::Set(Edit::DisplayWindow));
            ui.close();
        }
    }

    fn stereo_menu(&mut self, ui: &mut egui::Ui) {
        let mut on = self.state.settings.stereo.on;
        if ui.checkbox(&mut on, format!("Stereo 3D  ({})", shortcut_text(Action::ToggleStereo))).changed() {
            self.push(Action::ToggleStereo);
        }
        ui.separator();
        let mut s = self.state.settings.stereo;
        let mut asked = Vec::new();
        for mode in StereoMode::ALL.into_iter().filter(|m| m.is_stereo()) {
            if ui.radio(s.mode == mode, crate::labels::stereo(mode)).clicked() {
                asked.push(Edit::StereoMode(mode));
            }
        }
        ui.separator();
        ui.label("Eye separation (× the default; below 0 swaps the eyes)");
        if ui.add(egui::Slider::new(&mut s.separation, StereoSettings::SEPARATION_RANGE).step_by(0.05)).changed() {
            asked.push(Edit::EyeSeparation(s.separation));
        }
        ui.label("Convergence distance (× the distance to the model's centre)");
        let convergence = egui::Slider::new(&mut s.convergence, StereoSettings::CONVERGENCE_RANGE).logarithmic(true);
        if ui.add(convergence).changed() {
            asked.push(Edit::Convergence(s.convergence));
        }
        let mut swap = s.swap_eyes;
        if ui.checkbox(&mut swap, format!("Swap eyes  ({})", shortcut_text(Action::SwapEyes))).changed() {
            self.push(Action::SwapEyes);
        }
        if ui.button("Defaults").clicked() {
            asked.push(Edit::StereoDefaults);
        }
        for edit in asked {
            self.push(Action::Set(edit));
        }
        if let Some(scene) = &self.state.scene {
            let rig = self.state.settings.stereo.stereo(&scene.camera, scene.radius, [0, 0]).rig;
            if let (Some(sep), Some(conv)) = (rig.eye_separation, rig.convergence) {
                let mm = self.state.shown().map_or("model units", |m| m.units.length());
                ui.weak(format!("Now: eyes {sep:.3} {mm} apart, converging at {conv:.3} {mm}"));
            }
        }
    }

    /// A menu made of the features' entries.
    fn features_menu(&mut self, menu: Menu, ui: &mut egui::Ui) {
        let adding = self.features.all_mut().into_iter().filter(|f| f.menus().contains(&menu));
        for (k, feature) in adding.enumerate() {
            if k > 0 {
                ui.separator();
            }
            feature.menu_ui(menu, ui, &mut self.state);
        }
    }

    fn subdivide_menu(&mut self, ui: &mut egui::Ui) {
        ui.label(format!("Level {} of {} made", self.state.models.level, self.state.models.levels.len()));
        self.menu_item(ui, Action::SubdivideMore);
        self.menu_item(ui, Action::SubdivideLess);
        self.menu_item(ui, Action::ShowBase);
        ui.separator();
        // Changed settings drop the levels made the other way (the models follow them each frame).
        let mut s = self.state.settings.subdivision;
        ui.radio_value(&mut s.loop_scheme, false, "Original scheme (6 triangles per triangle)");
        ui.radio_value(&mut s.loop_scheme, true, "Loop (4 triangles per triangle)");
        ui.add_enabled_ui(!s.loop_scheme, |ui| {
            ui.radio_value(&mut s.textbook_rule, false, "  Vertex rule: the original's (mean of edge points)");
            ui.radio_value(&mut s.textbook_rule, true, "  Vertex rule: textbook (mean of edge midpoints)");
        });
        ui.checkbox(&mut s.crease_groups, "Keep group borders sharp");
        if s != self.state.settings.subdivision {
            self.push(Action::Set(Edit::Subdivision(s)));
        }
    }

    fn menu_item(&mut self, ui: &mut egui::Ui, action: Action) {
        let mut button = egui::Button::new(action.label());
        if let Some(b) = shortcut(action.clone()) {
            button = button.shortcut_text(key_text(b));
        }
        if ui.add(button).clicked() {
            self.push(action);
            ui.close();
        }
    }

    pub(crate) fn status_bar(&mut self, ui: &mut egui::Ui) {
        use vena_mesh::stats::thousands;
        ui.horizontal(|ui| {
            match self.state.models.shown() {
                Some(m) => {
                    ui.label(m.name());
                    ui.separator();
                    ui.label(format!(
                        "{} vertices, {} triangles",
                        thousands(m.mesh.vertex_count() as u64),
                        thousands(m.mesh.triangle_count() as u64)
                    ));
                }
                None => {
                    ui.label("no model");
                }
            }
            ui.separator();
            ui.label(crate::labels::shading(self.state.settings.render.shading));
            if self.state.settings.stereo.on {
                ui.separator();
                ui.label(format!("stereo: {}", crate::labels::stereo(self.state.settings.stereo.mode)));
            }
            ui.separator();
            let draw = self.view.as_ref().map_or(0.0, |v| v.draw_ms);
            ui.label(status_timing(self.frame_ms, draw));
            if self.view.as_ref().and_then(crate::view3d::View3d::on_screen).is_some_and(|s| s.drawing) {
                ui.separator();
                ui.label("drawing in full…");
            }
            if let Some(job) = &self.save_job {
                ui.separator();
                ui.label(format!("Saving {}…", job.label()));
            }
            let mut cancel = false;
            for (label, (stage, fraction)) in self.state.models.jobs() {
                cancel |= progress_row(ui, &format!("{stage} {label}…"), fraction);
            }
            let working: Vec<_> =
                self.features.all().iter().enumerate().filter_map(|(k, f)| f.working().map(|w| (k, w))).collect();
            for (k, w) in working {
                if w.cancellable {
                    if progress_row(ui, &w.what, w.fraction) {
                        self.features.all_mut()[k].cancel();
                    }
                } else {
                    ui.separator();
                    ui.label(&w.what);
                }
            }
            if cancel {
                self.state.models.cancel();
            }
        });
    }
}

/// A background job in the status bar: what it does, how far it is, and Cancel (whether clicked).
fn progress_row(ui: &mut egui::Ui, what: &str, fraction: f32) -> bool {
    ui.separator();
    ui.label(what);
    ui.add(egui::ProgressBar::new(fraction).desired_width(160.0).show_percentage());
    ui.button("Cancel").clicked()
}

/// The status bar's timing: the frame rate while frames follow each other, and at rest only what
/// the last picture took to draw (the time since the previous frame is then the user's pause).
fn status_timing(frame_ms: f32, draw_ms: f32) -> String {
    if frame_ms > 0.0 {
        format!("frame {frame_ms:.1} ms (draw {draw_ms:.1} ms)")
    } else {
        format!("draw {draw_ms:.1} ms")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every "A > B" in the help names a menu path that exists, and every "the X menu" a menu.
    #[test]
    fn every_menu_the_help_names_exists() {
        let mut texts: Vec<String> = crate::help::help_lines().into_iter().map(|(_, what)| what).collect();
        texts.extend(crate::help::NOTES.iter().map(|s| (*s).to_owned()));
        let mut named = 0;
        for text in &texts {
            for (at, _) in text.match_indices(" > ") {
                let found = MENU_PATHS
                    .iter()
                    .any(|path| path.match_indices(" > ").any(|(k, _)| at >= k && text[at - k..].starts_with(path)));
                assert!(found, "the help names a menu path that does not exist: {text}");
                named += 1;
            }
            for (at, _) in text.match_indices(" menu") {
                let before = text[..at].split_whitespace().last().unwrap_or_default();
                if text[..at].trim_end().ends_with(before) && before.chars().next().is_some_and(char::is_uppercase) {
                    assert!(
                        MENU_PATHS.contains(&before),
                        "the help names a '{before}' menu that does not exist: {text}"
                    );
                    named += 1;
                }
            }
        }
        assert!(named >= 3, "the help names menus ({named} found): the test must see them");
    }

    #[test]
    fn at_rest_the_status_bar_shows_the_draw_time_not_the_pause() {
        assert_eq!(status_timing(0.0, 12.34), "draw 12.3 ms");
        assert_eq!(status_timing(40.0, 12.34), "frame 40.0 ms (draw 12.3 ms)");
    }
}
