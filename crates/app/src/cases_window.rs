//! The Cases panel's work on the app (K): saving the open model's marks and view as a case,
//! opening a case (its model, view, display settings and annotations), and the panel itself.
//! The library's state and its workers are [`crate::cases`].

use vena_cases::{Annotations, CaseStore, SavedView};

use crate::app::VenaApp;
use crate::cases::{Arrived, LAST_VIEW};

impl VenaApp {
    /// What the marks and the current view are, as a case keeps them.
    fn case_annotations(&mut self) -> Annotations {
        let mut views: Vec<SavedView> =
            self.annotations.views.iter().filter(|v| v.name != LAST_VIEW).cloned().collect();
        if let Some(scene) = &self.scene {
            let state = crate::view_state::state(scene, &self.settings.render);
            views.insert(0, SavedView { name: LAST_VIEW.to_owned(), state, thumbnail: None });
        }
        Annotations {
            landmarks: self.annotations.landmarks.clone(),
            measurements: self.annotations.measurements.clone(),
            views,
            thumbnail: self.capture_thumbnail(),
        }
    }

    /// Saves the marks and view into the current case, or makes a case of the open file.
    pub fn save_case(&mut self, ctx: &egui::Context) {
        let annotations = self.case_annotations();
        match self.cases.current.clone() {
            Some((id, name)) => {
                let saved = self
                    .cases
                    .library()
                    .and_then(|mut lib| lib.save_annotations(id, &annotations).map_err(|e| e.to_string()));
                match saved {
                    Ok(()) => {
                        self.annotations.unsaved = false;
                        self.cases.searched = None;
                        self.notify(format!("Saved the case '{name}'"));
                    }
                    Err(e) => self.errors.push(format!("The case was not saved: {e}")),
                }
            }
            None => match self.shown().and_then(|m| m.path.clone()) {
                Some(path) => {
                    let name = if self.cases.new_name.trim().is_empty() {
                        crate::loader::display_name(&path)
                    } else {
                        self.cases.new_name.trim().to_owned()
                    };
                    self.cases.new_case(path, name, annotations, ctx);
                }
                None => self.errors.push("The built-in sample cannot be a case: open a model file first.".to_owned()),
            },
        }
    }

    /// Acts on what the library's workers finished; once a case's model is open, puts its marks back.
    pub(crate) fn poll_cases(&mut self, ctx: &egui::Context) {
        match self.cases.poll() {
            Some(Ok(Arrived::Open(case, path))) => {
                self.cases.current = Some((case.id, case.name.clone()));
                self.cases.arriving = Some(*case);
                self.open(Some(path), ctx);
            }
            Some(Ok(Arrived::Made(id, name))) => {
                self.cases.current = Some((id, name.clone()));
                self.annotations.unsaved = false;
                self.notify(format!("Made the case '{name}' (id {id})"));
            }
            Some(Err(e)) => self.errors.push(e),
            None => {}
        }
        if self.cases.open
            && self.cases.searched.as_deref() != Some(self.cases.search.as_str())
            && let Err(e) = self.cases.refresh()
        {
            self.cases.searched = Some(self.cases.search.clone());
            self.errors.push(e);
        }
    }

    /// Called when a model has opened: the marks of the case it came from; the same marks when the
    /// same file was opened again (reloaded); else none, saying so when unsaved marks go.
    pub(crate) fn case_arrived(&mut self) {
        let path = self.shown().and_then(|m| m.path.clone());
        match self.cases.arriving.take() {
            Some(case) => {
                self.annotations.set(case.landmarks, case.measurements, case.views);
                if let Some(k) = self.annotations.views.iter().position(|v| v.name == LAST_VIEW) {
                    self.restore_view(k);
                }
            }
            None if path.is_some() && path == self.cases.marks_for => {}
            None => {
                let a = &self.annotations;
                if a.unsaved && !(a.landmarks.is_empty() && a.measurements.is_empty() && a.views.is_empty()) {
                    self.notify("The marks of the previous model were not saved in a case and are gone.");
                }
                self.annotations.set(Vec::new(), Vec::new(), Vec::new());
                self.cases.current = None;
            }
        }
        self.cases.marks_for = path;
    }

    pub(crate) fn cases_panel(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let mut to_open = None;
        let mut save = false;
        let c = &mut self.cases;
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
                ui.label(format!("Open: case {id}, {name}{}", if self.annotations.unsaved { " (changed)" } else { "" }))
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
            self.save_case(&ctx);
        }
        if let Some(id) = to_open {
            self.cases.open_case(id, &ctx);
        }
    }
}
