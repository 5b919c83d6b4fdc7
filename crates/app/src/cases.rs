//! The Cases panel (K): the case library searched by any field or note, each case with its
//! thumbnail; opening a case brings back its model, its last view and display settings and its
//! annotations; saving keeps them; a new case is made from the open file. Copying a file in and
//! checking a stored file's hash run in workers (each with its own connection to the library).

use std::path::PathBuf;

use vena_cases::{Annotations, Case, CaseId, CaseStore, CaseSummary, Library, NewCase, NewFile};

use crate::loader::{Job, JobError};

/// The saved view a case's save keeps as where the user left it.
pub const LAST_VIEW: &str = "Last view";

#[derive(Default)]
pub struct Cases {
    pub open: bool,
    /// The library's directory: `--library`/`VENA_LIBRARY`, else the platform's data directory.
    pub dir: Option<PathBuf>,
    pub search: String,
    pub(crate) searched: Option<String>,
    pub list: Vec<CaseSummary>,
    /// The case the open model belongs to.
    pub current: Option<(CaseId, String)>,
    /// The file the marks on screen belong to.
    pub(crate) marks_for: Option<PathBuf>,
    /// A case being opened, waiting for its model to load.
    pub(crate) arriving: Option<Case>,
    job: Option<Job<Arrived>>,
    pub new_name: String,
    pub(crate) thumbnails: crate::thumbnails::Thumbnails,
    /// Whether the marks on screen changed since the case was saved (the annotations say; the
    /// app copies it here each frame).
    pub(crate) marks_changed: bool,
    /// Each listed case's thumbnail, once read.
    pub(crate) thumbnail_bytes: std::collections::HashMap<CaseId, Option<Vec<u8>>>,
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

    pub(crate) fn library(&self) -> Result<Library, String> {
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
            let lib = Library::open(&dir.map_err(JobError::failed)?).map_err(JobError::of)?;
            let case = lib.case(id).map_err(JobError::of)?;
            let file = case.files.first().ok_or_else(|| JobError::failed(format!("Case {id} has no model file.")))?;
            let path = lib.open_file(file).map_err(|e| JobError::within(e, "", "."))?;
            Ok(Arrived::Open(Box::new(case), path))
        }));
    }

    /// Makes a case of `path` in a worker (the file is copied in under its hash).
    pub fn new_case(&mut self, path: PathBuf, name: String, annotations: Annotations, ctx: &egui::Context) {
        let dir = self.dir();
        self.job = Some(Job::spawn("the new case", "Copying the model into the library", ctx.clone(), move |_, _| {
            let mut lib = Library::open(&dir.map_err(JobError::failed)?).map_err(JobError::of)?;
            let new =
                NewCase { name: name.clone(), files: vec![NewFile::copy(path)], annotations, ..Default::default() };
            let id = lib.add_case(&new).map_err(|e| JobError::within(e, "No case made: ", "."))?;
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

impl crate::feature::Feature for Cases {
    /// A write to the library is never given up half way: no Cancel.
    fn working(&self) -> Option<crate::feature::Working> {
        self.job().map(|(label, progress)| crate::feature::Working::of(label, progress, false))
    }

    crate::feature::panel_shown_by!(crate::panels::PanelId::Cases, open);

    fn panel_ui(&mut self, ui: &mut egui::Ui, state: &mut crate::AppState) {
        self.panel_contents(ui, state);
    }

    fn menus(&self) -> &'static [crate::feature::Menu] {
        &[crate::feature::Menu::Mark]
    }

    fn menu_ui(&mut self, _menu: crate::feature::Menu, ui: &mut egui::Ui, state: &mut crate::AppState) {
        use crate::bindings::Action;
        let save = if self.current.is_some() { "Save the case" } else { "New case from the open file" };
        let shown = state.shown().is_some();
        crate::feature::menu_items(
            ui,
            state,
            &[(true, "Cases…", Action::CasesPanel), (shown, save, Action::SaveCase)],
            2,
        );
    }
}
