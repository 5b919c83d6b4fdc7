//! The Cases panel (K): the case library searched by any field or note, each case with its
//! thumbnail; opening a case brings back its model, its last view and display settings and its
//! annotations; saving keeps them; a new case is made from the open file. Copying a file in and
//! checking a stored file's hash run in workers (each with its own connection to the library).

use std::path::PathBuf;

use vena_cases::{Annotations, Case, CaseId, CaseStore, CaseSummary, Library, NewCase, NewFile, SavedView};

use crate::app::VenaApp;
use crate::loader::{Job, JobError};

/// The saved view a case's save keeps as where the user left it.
pub const LAST_VIEW: &str = "Last view";

#[derive(Default)]
pub struct Cases {
    pub open: bool,
    /// The library's directory: `--library`/`VENA_LIBRARY`, else the platform's data directory.
    pub dir: Option<PathBuf>,
    pub search: String,
    searched: Option<String>,
    pub list: Vec<CaseSummary>,
    /// The case the open model belongs to.
    pub current: Option<(CaseId, String)>,
    /// The file the marks on screen belong to.
    pub(crate) marks_for: Option<PathBuf>,
    /// A case being opened, waiting for its model to load.
    pub(crate) arriving: Option<Case>,
    job: Option<Job<Arrived>>,
    pub new_name: String,
    thumbnails: crate::annotations_window::Thumbnails,
    /// Each listed case's thumbnail, once read.
    thumbnail_bytes: std::collections::HashMap<CaseId, Option<Vec<u8>>>,
}

pub(crate) enum Arrived {
    /// A case read and its model file checked: open this file, then put the case's marks back.
    Open(Box<Case>, PathBuf),
    /// A new case made from the open file.
    Made(CaseId, String),
}

impl Cases {
    fn dir(&self) -> Result<PathBuf, String> {
        self.dir
            .clone()
            .or_else(vena_cases::default_dir)
            .ok_or_else(|| "There is no data directory for the case library: set VENA_LIBRARY.".to_owned())
    }

    fn library(&self) -> Result<Library, String> {
        let dir = self.dir()?;
        Library::open(&dir).map_err(|e| format!("The case library cannot be opened: {e}."))
    }

    /// Searches again (the search text changed, or the library did).
    pub fn refresh(&mut self) -> Result<(), String> {
        let lib = self.library()?;
        let q = self.search.trim();
        self.list = lib.list((!q.is_empty()).then_some(q)).map_err(|e| e.to_string())?;
        // Thumbnails of the first cases listed (they are small; the rest wait for a search).
        self.thumbnail_bytes.clear();
        for s in self.list.iter().take(50) {
            self.thumbnail_bytes.insert(s.id, lib.thumbnail(s.id).ok().flatten());
        }
        self.searched = Some(self.search.clone());
        Ok(())
    }

    pub fn job(&self) -> Option<(&str, (String, f32))> {
        self.job.as_ref().map(|j| (j.label(), j.progress()))
    }

    pub fn busy(&self) -> bool {
        self.job.is_some()
    }

    /// Reads case `id` and checks its model in a worker.
    pub fn open_case(&mut self, id: CaseId, ctx: &egui::Context) {
        let dir = self.dir();
        self.job = Some(Job::spawn("the case", "Checking the case's model", ctx.clone(), move |_, _| {
            let lib = Library::open(&dir.map_err(JobError::Failed)?).map_err(|e| JobError::Failed(e.to_string()))?;
            let case = lib.case(id).map_err(|e| JobError::Failed(e.to_string()))?;
            let file = case.files.first().ok_or_else(|| JobError::Failed(format!("Case {id} has no model file.")))?;
            let path = lib.open_file(file).map_err(|e| JobError::Failed(format!("{e}.")))?;
            Ok(Arrived::Open(Box::new(case), path))
        }));
    }

    /// Makes a case of `path` in a worker (the file is copied in under its hash).
    pub fn new_case(&mut self, path: PathBuf, name: String, annotations: Annotations, ctx: &egui::Context) {
        let dir = self.dir();
        self.job = Some(Job::spawn("the new case", "Copying the model into the library", ctx.clone(), move |_, _| {
            let mut lib =
                Library::open(&dir.map_err(JobError::Failed)?).map_err(|e| JobError::Failed(e.to_string()))?;
            let new =
                NewCase { name: name.clone(), files: vec![NewFile::copy(path)], annotations, ..Default::default() };
            let id = lib.add_case(&new).map_err(|e| JobError::Failed(format!("No case made: {e}.")))?;
            Ok(Arrived::Made(id, name))
        }));
    }

    pub(crate) fn poll(&mut self) -> Option<Result<Arrived, String>> {
        let result = self.job.as_ref()?.poll()?;
        self.job = None;
        self.searched = None;
        Some(result.map_err(|e| e.to_string()))
    }
}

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

impl crate::feature::Feature for Cases {
    /// A write to the library is never given up half way: no Cancel.
    fn working(&self) -> Option<crate::feature::Working> {
        self.job().map(|(label, progress)| crate::feature::Working::of(label, progress, false))
    }
}
