//! The Annotations panel (T): the tool a click uses, the landmarks (select, rename, comment,
//! delete), the measurements, undo and redo, Slicer markups in and out, and the saved views
//! (save, restore exactly, delete) with their thumbnails.

use vena_cases::SavedView;

use crate::annotations::{Tool, value_text};
use crate::app::VenaApp;
use crate::thumbnails::thumbnail;

impl VenaApp {
    /// Keeps the current view as a named saved view; its thumbnail follows once the full picture
    /// is on screen.
    pub fn save_view(&mut self, name: Option<String>) {
        let Some(scene) = &self.scene else { return };
        let name = name.unwrap_or_else(|| format!("View {}", self.annotations.views.len() + 1));
        let state = crate::view_state::state(scene, &self.settings.render);
        self.annotations.views.push(SavedView { name, state, thumbnail: None });
        self.annotations.unsaved = true;
        self.thumbnail_pending = Some(self.annotations.views.len() - 1);
    }

    /// Restores saved view `k`: camera, projection, model turn and display settings.
    pub fn restore_view(&mut self, k: usize) {
        let (Some(view), Some(scene)) = (self.annotations.views.get(k), self.scene.as_mut()) else { return };
        if let Err(e) = crate::view_state::apply(&view.state, scene, &mut self.settings.render) {
            self.errors.push(format!("The view '{}' cannot be restored: {e}.", view.name));
        }
    }

    /// The view's finished picture as a thumbnail, when one is wanted and the picture is there.
    pub(crate) fn capture_thumbnail(&mut self) -> Option<Vec<u8>> {
        let (Some(view), Some(model), Some(scene)) = (&self.view, self.models.shown(), &self.scene) else {
            return None;
        };
        let options = self.frame_options(scene, model);
        let picture = view.read_full(model, scene, &options, self.view_size)?.ok()?;
        thumbnail(&picture)
    }

    pub(crate) fn thumbnails_step(&mut self) {
        let Some(k) = self.thumbnail_pending else { return };
        if let Some(png) = self.capture_thumbnail() {
            if let Some(v) = self.annotations.views.get_mut(k) {
                v.thumbnail = Some(png);
            }
            self.thumbnail_pending = None;
        }
    }

    /// Exports the landmarks to, or imports markups from, the path in the panel, in the open
    /// file's coordinate system (what its header says; LPS when it says nothing).
    fn markups(&mut self, export: bool) {
        let path = std::path::PathBuf::from(self.markups_path.trim());
        let space =
            self.shown().and_then(|m| m.path.as_deref()).map(vena_cases::space::Space::of_file).unwrap_or_default();
        let done = if export {
            self.annotations
                .export_markups(&path, space)
                .map(|()| format!("Wrote {} ({})", path.display(), space.name()))
        } else {
            self.annotations.import_markups(&path, space)
        };
        match done {
            Ok(message) => self.notify(message),
            Err(e) => self.errors.push(e),
        }
    }

    pub(crate) fn annotations_panel(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let mut restore = None;
        let mut save_view = false;
        let mut markups = None;
        let a = &mut self.annotations;
        ui.label("A click in the view:");
        for t in Tool::ALL {
            ui.radio_value(&mut a.tool, t, t.label());
        }
        if !a.pending.is_empty() {
            ui.label(format!("{} point(s) placed; Esc starts again", a.pending.len()));
        }
        ui.horizontal(|ui| {
            if ui.add_enabled(a.can_undo(), egui::Button::new("Undo (Ctrl+Z)")).clicked() {
                a.undo();
            }
            if ui.add_enabled(a.can_redo(), egui::Button::new("Redo (Ctrl+Y)")).clicked() {
                a.redo();
            }
        });
        ui.separator();
        ui.strong(format!("Landmarks ({})", a.landmarks.len()));
        let mut delete = None;
        let mut edit = None;
        egui::ScrollArea::vertical().id_salt("landmarks").max_height(220.0).show(ui, |ui| {
            for k in 0..a.landmarks.len() {
                let l = &a.landmarks[k];
                let selected = a.selected == Some(k);
                ui.horizontal(|ui| {
                    if ui.selectable_label(selected, format!("{}", k + 1)).clicked() {
                        a.selected = Some(k);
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
            a.rename(k, label, comment);
        }
        if let Some(k) = delete {
            a.delete_landmark(k);
        }
        ui.separator();
        ui.strong(format!("Measurements ({})", a.measurements.len()));
        let mut delete = None;
        for (k, m) in a.measurements.iter().enumerate() {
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
            a.delete_measurement(k);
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
            if ui.add_enabled(!a.landmarks.is_empty(), egui::Button::new("Export")).clicked() {
                markups = Some(true);
            }
        });
        ui.separator();
        ui.strong(format!("Saved views ({})", a.views.len()));
        let mut delete = None;
        for (k, v) in a.views.iter().enumerate() {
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
            a.views.remove(k);
            a.unsaved = true;
        }
        if ui.button("Save this view (Ctrl+B)").clicked() {
            save_view = true;
        }
        if let Some(export) = markups {
            self.markups(export);
        }
        if save_view {
            self.save_view(None);
        }
        if let Some(k) = restore {
            self.restore_view(k);
        }
    }
}
