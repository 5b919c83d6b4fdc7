//! The Cases panel's work on the app (K): saving the open model's marks and view as a case,
//! opening a case (its model, view, display settings and annotations). The panel is
//! cases_panel.rs.
//! The library's state and its workers are [`crate::cases`].

use vena_cases::{Annotations, CaseStore, SavedView};

use crate::app::VenaApp;
use crate::cases::{Arrived, LAST_VIEW};

impl VenaApp {
    /// What the marks and the current view are, as a case keeps them.
    fn case_annotations(&mut self) -> Annotations {
        let mut views: Vec<SavedView> =
            self.features.annotations.views.iter().filter(|v| v.name != LAST_VIEW).cloned().collect();
        if let Some(scene) = &self.state.scene {
            let state = crate::view_state::state(scene, &self.state.settings.render);
            views.insert(0, SavedView { name: LAST_VIEW.to_owned(), state, thumbnail: None });
        }
        Annotations {
            landmarks: self.features.annotations.landmarks.clone(),
            measurements: self.features.annotations.measurements.clone(),
            views,
            thumbnail: self.capture_thumbnail(),
        }
    }

    /// Saves the marks and view into the current case, or makes a case of the open file.
    pub fn save_case(&mut self, ctx: &egui::Context) {
        let annotations = self.case_annotations();
        match self.features.cases.current.clone() {
            Some((id, name)) => {
                let saved = self
                    .features
                    .cases
                    .library()
                    .and_then(|mut lib| lib.save_annotations(id, &annotations).map_err(|e| e.to_string()));
                match saved {
                    Ok(()) => {
                        self.features.annotations.unsaved = false;
                        self.features.cases.searched = None;
                        self.notify(format!("Saved the case '{name}'"));
                    }
                    Err(e) => self.state.errors.push(format!("The case was not saved: {e}")),
                }
            }
            None => match self.shown().and_then(|m| m.path.clone()) {
                Some(path) => {
                    let name = if self.features.cases.new_name.trim().is_empty() {
                        crate::model::display_name(&path)
                    } else {
                        self.features.cases.new_name.trim().to_owned()
                    };
                    self.features.cases.new_case(path, name, annotations, ctx);
                }
                None => {
                    self.state.errors.push("The built-in sample cannot be a case: open a model file first.".to_owned())
                }
            },
        }
    }

    /// Acts on what the library's workers finished; once a case's model is open, puts its marks back.
    pub(crate) fn poll_cases(&mut self, ctx: &egui::Context) {
        self.features.cases.marks_changed = self.features.annotations.unsaved;
        match self.features.cases.poll() {
            Some(Ok(Arrived::Open(case, path))) => {
                self.features.cases.current = Some((case.id, case.name.clone()));
                self.features.cases.arriving = Some(*case);
                self.open(Some(path), ctx);
            }
            Some(Ok(Arrived::Made(id, name))) => {
                self.features.cases.current = Some((id, name.clone()));
                self.features.annotations.unsaved = false;
                self.notify(format!("Made the case '{name}' (id {id})"));
            }
            Some(Err(e)) => self.state.errors.push(e),
            None => {}
        }
        if self.features.cases.open
            && self.features.cases.searched.as_deref() != Some(self.features.cases.search.as_str())
            && let Err(e) = self.features.cases.refresh()
        {
            self.features.cases.searched = Some(self.features.cases.search.clone());
            self.state.errors.push(e);
        }
    }

    /// Called when a model has opened: the marks of the case it came from; the same marks when the
    /// same file was opened again (reloaded); else none, saying so when unsaved marks go.
    pub(crate) fn case_arrived(&mut self) {
        let path = self.shown().and_then(|m| m.path.clone());
        match self.features.cases.arriving.take() {
            Some(case) => {
                self.features.annotations.set(case.landmarks, case.measurements, case.views);
                if let Some(k) = self.features.annotations.views.iter().position(|v| v.name == LAST_VIEW) {
                    self.restore_view(k);
                }
            }
            None if path.is_some() && path == self.features.cases.marks_for => {}
            None => {
                let a = &self.features.annotations;
                if a.unsaved && !(a.landmarks.is_empty() && a.measurements.is_empty() && a.views.is_empty()) {
                    self.notify("The marks of the previous model were not saved in a case and are gone.");
                }
                self.features.annotations.set(Vec::new(), Vec::new(), Vec::new());
                self.features.cases.current = None;
            }
        }
        self.features.cases.marks_for = path;
    }
}
