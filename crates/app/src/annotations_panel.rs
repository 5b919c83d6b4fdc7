//! The Annotations panel (T): the tool a click uses, the landmarks (select, rename, comment,
//! delete), the measurements, undo and redo, Slicer markups in and out, and the saved views
//! (save, restore exactly, delete) with their thumbnails.

use crate::annotations::{Annotations, Tool, value_text};
use crate::app_state::AppState;
use crate::bindings::Action;
use crate::edit::Edit;

impl Annotations {
    /// Restores saved view `k`: camera, projection, model turn and display settings.
    pub fn restore_view(&self, k: usize, state: &mut AppState) {
        let (Some(view), Some(scene)) = (self.views.get(k), state.scene.as_mut()) else { return };
        if let Err(e) = crate::view_state::apply(&view.state, scene, &mut state.settings.render) {
            state.errors.push(format!("The view '{}' cannot be restored: {e}.", view.name));
        }
    }

    /// Exports the landmarks to, or imports markups from, the path in the panel, in the open
    /// file's coordinate system (what its header says; LPS when it says nothing).
    pub(crate) fn markups(&mut self, export: bool, state: &mut AppState) {
        let path = std::path::PathBuf::from(self.markups_path.trim());
        let space =
            state.shown().and_then(|m| m.path.as_deref()).map(vena_cases::space::Space::of_file).unwrap_or_default();
        let done = if export {
            self.export_markups(&path, space).map(|()| format!("Wrote {} ({})", path.display(), space.name()))
        } else {
            self.import_markups(&path, space)
        };
        match done {
            Ok(message) => state.notify(message),
            Err(e) => state.errors.push(e),
        }
    }

    /// The panel; what the app does (saving a view with its thumbnail, restoring one into the
    /// camera) it asks for with an action.
    pub(crate) fn panel_contents(&mut self, ui: &mut egui::Ui, state: &mut AppState) {
        let ctx = ui.ctx().clone();
        let mut restore = None;
        let mut save_view = false;
        let mut markups = None;
        let mut asked = Vec::new();
        ui.label("A click in the view:");
        for t in Tool::ALL {
            if ui.radio(self.tool == t, t.label()).clicked() && self.tool != t {
                asked.push(Action::Tool(t));
            }
        }
        if !self.pending.is_empty() {
            ui.label(format!("{} point(s) placed; Esc starts again", self.pending.len()));
        }
        ui.horizontal(|ui| {
            if ui.add_enabled(self.can_undo(), egui::Button::new("Undo (Ctrl+Z)")).clicked() {
                asked.push(Action::Undo);
            }
            if ui.add_enabled(self.can_redo(), egui::Button::new("Redo (Ctrl+Y)")).clicked() {
                asked.push(Action::Redo);
            }
        });
        ui.separator();
        ui.strong(format!("Landmarks ({})", self.landmarks.len()));
        let mut delete = None;
        let mut edit = None;
        egui::ScrollArea::vertical().id_salt("landmarks").max_height(220.0).show(ui, |ui| {
            for k in 0..self.landmarks.len() {
                let l = &self.landmarks[k];
                let selected = self.selected == Some(k);
                ui.horizontal(|ui| {
                    if ui.selectable_label(selected, format!("{}", k + 1)).clicked() {
                        asked.push(Action::Set(Edit::SelectLandmark(k)));
                    }
                    let (mut label, mut comment) = (l.label.clone(), l.comment.clone());
                    let r1 = ui.add(egui::TextEdit::singleline(&mut label).desired_width(70.0).id_salt(("label", k)));
                    let r2 =
                        ui.add(egui::TextEdit::singleline(&mut comment).hint_text("comment").id_salt(("comment", k)));
                    if r1.changed() || r2.changed() {
                        edit = Some((k, label, comment));
                    }
                    if ui.small_button("Delete").on_hover_text("Delete this landmark").clicked() {
                        delete = Some(k);
                    }
                });
            }
        });
        if let Some((k, label, comment)) = edit {
            asked.push(Action::Set(Edit::RenameLandmark { k, label, comment }));
        }
        if let Some(k) = delete {
            asked.push(Action::Set(Edit::DeleteLandmark(k)));
        }
        ui.separator();
        ui.strong(format!("Measurements ({})", self.measurements.len()));
        let mut delete = None;
        for (k, m) in self.measurements.iter().enumerate() {
            ui.horizontal(|ui| {
                ui.label(format!("{}: {} {}", m.label, m.kind.name().replace('-', " "), value_text(m)));
                if ui.small_button("Delete").clicked() {
                    delete = Some(k);
                }
            });
            if !m.comment.is_empty() {
                ui.weak(&m.comment);
            }
        }
        if let Some(k) = delete {
            asked.push(Action::Set(Edit::DeleteMeasurement(k)));
        }
        ui.separator();
        ui.horizontal(|ui| {
            ui.label("Slicer markups:");
            ui.add(
                egui::TextEdit::singleline(&mut self.markups_path)
                    .hint_text("path/to/points.mrk.json")
                    .desired_width(170.0),
            );
            if ui.button("Import").clicked() {
                markups = Some(false);
            }
            if ui.add_enabled(!self.landmarks.is_empty(), egui::Button::new("Export")).clicked() {
                markups = Some(true);
            }
        });
        ui.separator();
        ui.strong(format!("Saved views ({})", self.views.len()));
        let mut delete = None;
        for (k, v) in self.views.iter().enumerate() {
            ui.horizontal(|ui| {
                if let Some(png) = &v.thumbnail
                    && let Some(t) = self.thumbnails.texture(&ctx, png)
                {
                    ui.add(egui::Image::new(&t).max_width(64.0));
                }
                if ui.button(&v.name).on_hover_text("Restore this view").clicked() {
                    restore = Some(k);
                }
                if ui.small_button("Delete").clicked() {
                    delete = Some(k);
                }
            });
        }
        if let Some(k) = delete {
            asked.push(Action::Set(Edit::DeleteView(k)));
        }
        if ui.button("Save this view (Ctrl+B)").clicked() {
            save_view = true;
        }
        if let Some(export) = markups {
            asked.push(Action::Set(Edit::Markups { export, path: self.markups_path.clone() }));
        }
        for action in asked {
            state.push(action);
        }
        if save_view {
            state.push(Action::SaveView);
        }
        if let Some(k) = restore {
            state.push(Action::RestoreView(k));
        }
    }
}
