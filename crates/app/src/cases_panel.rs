//! The Cases panel (K): search the library, save the open model's marks and view as a case (or
//! into its case), and open a listed case.

use crate::app_state::AppState;
use crate::bindings::Action;
use crate::cases::Cases;

impl Cases {
    /// The panel; saving a case (which takes the view's thumbnail) is asked of the app.
    pub(crate) fn panel_contents(&mut self, ui: &mut egui::Ui, state: &mut AppState) {
        let ctx = ui.ctx().clone();
        let mut to_open = None;
        let mut save = false;
        let c = &mut *self;
        ui.horizontal(|ui| {
            ui.label("Search:");
            ui.add(
                egui::TextEdit::singleline(&mut c.search)
                    .hint_text("any field, note, name or landmark")
                    .id_salt("case search"),
            );
        });
        match &c.current {
            Some((id, name)) => {
                ui.label(format!("Open: case {id}, {name}{}", if c.marks_changed { " (changed)" } else { "" }))
            }
            None => ui.label("The open model is in no case."),
        };
        ui.horizontal(|ui| {
            if c.current.is_none() {
                ui.add(
                    egui::TextEdit::singleline(&mut c.new_name).hint_text("name of the new case").desired_width(160.0),
                );
            }
            let label =
                if c.current.is_some() { "Save the case (Ctrl+S)" } else { "New case from the open file (Ctrl+S)" };
            if ui.add_enabled(!c.busy(), egui::Button::new(label)).clicked() {
                save = true;
            }
        });
        ui.separator();
        let busy = c.busy();
        let (list, bytes, thumbnails) = (&c.list, &c.thumbnail_bytes, &mut c.thumbnails);
        egui::ScrollArea::vertical().max_height(360.0).show(ui, |ui| {
            for s in list {
                ui.horizontal(|ui| {
                    if let Some(Some(png)) = bytes.get(&s.id)
                        && let Some(t) = thumbnails.texture(&ctx, png)
                    {
                        ui.add(egui::Image::new(&t).max_width(80.0));
                    }
                    if ui.add_enabled(!busy, egui::Button::new("Open")).clicked() {
                        to_open = Some(s.id);
                    }
                    let fields: Vec<String> = s.fields.iter().map(|(k, v)| format!("{k}: {v}")).collect();
                    ui.vertical(|ui| {
                        ui.strong(format!("{} — {}", s.id, s.name));
                        let mut about =
                            vec![s.files.join(", "), format!("{} notes, {} landmarks", s.notes, s.landmarks)];
                        about.extend((!fields.is_empty()).then(|| fields.join(", ")));
                        ui.weak(about.join(" · "));
                    });
                });
            }
            if list.is_empty() {
                ui.weak("No cases.");
            }
        });
        if save {
            state.push(Action::SaveCase);
        }
        if let Some(id) = to_open {
            state.push(Action::Set(crate::edit::Edit::OpenCase(id)));
        }
    }
}
