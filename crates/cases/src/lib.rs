//! `vena-cases` owns the case library: cases (a name, free-form fields, notes), their model files
//! (copied in by content hash, stored once, verified when opened, or linked in place), landmarks,
//! measurements and saved views, in an embedded SQLite database with versioned migrations; and
//! the exchange formats: a case directory (`case.json`, documented in `exchange.rs`) and 3D
//! Slicer's markups JSON. Storage sits behind one narrow trait, [`CaseStore`], so a server
//! database can be added without touching its callers. It depends on no other Vena crate: what
//! a saved view holds is the viewer's business, kept here as JSON.
//!
//! **Nothing lost.** Every change is one transaction, begun `IMMEDIATE` so two writers queue
//! rather than fail; the database runs in WAL mode with `synchronous = FULL`, so a change
//! reported as saved survives the process being killed and power loss. A file is copied to a
//! temporary name, flushed to disk and renamed before the transaction that names it commits.

mod error;
pub mod exchange;
mod files;
mod library;
pub mod markups;
mod schema;
pub mod space;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub use error::CaseError;
pub use library::{Library, default_dir};
pub use schema::SCHEMA_VERSION;

pub type CaseId = i64;

/// A point the user marked on a model, in that model file's own coordinates.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Landmark {
    pub label: String,
    #[serde(default)]
    pub comment: String,
    pub position: [f64; 3],
    /// Which of the case's files it lies on (0: the first).
    #[serde(default)]
    pub file: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MeasurementKind {
    /// Straight distance between two points.
    Distance,
    /// Distance along the surface between two points.
    SurfaceDistance,
    /// The vessel's diameter at one point.
    Diameter,
    /// The angle at the second of three points.
    Angle,
}

impl MeasurementKind {
    pub fn name(self) -> &'static str {
        match self {
            MeasurementKind::Distance => "distance",
            MeasurementKind::SurfaceDistance => "surface-distance",
            MeasurementKind::Diameter => "diameter",
            MeasurementKind::Angle => "angle",
        }
    }

    pub fn parse(s: &str) -> Option<MeasurementKind> {
        [Self::Distance, Self::SurfaceDistance, Self::Diameter, Self::Angle].into_iter().find(|k| k.name() == s)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measurement {
    pub kind: MeasurementKind,
    pub label: String,
    #[serde(default)]
    pub comment: String,
    pub points: Vec<[f64; 3]>,
    pub value: f64,
    /// "mm", "deg", or the model's own unit.
    pub unit: String,
    #[serde(default)]
    pub file: u32,
}

/// A camera bookmark with the display settings it was made with, as the viewer describes them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedView {
    pub name: String,
    pub state: serde_json::Value,
    /// A small PNG.
    #[serde(skip)]
    pub thumbnail: Option<Vec<u8>>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Note {
    pub created: String,
    pub text: String,
}

/// How a case's model file is kept.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Storage {
    /// Copied into the library under its hash.
    Copied,
    /// Left where it was.
    Linked(PathBuf),
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CaseFile {
    /// The file's own name, as it was added.
    pub name: String,
    /// BLAKE3 of its bytes, hex.
    pub hash: String,
    pub size: u64,
    pub storage: Storage,
    /// The coordinate system its coordinates are in (`LPS` unless the file says `SPACE=RAS`).
    pub space: space::Space,
}

/// Everything about one case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Case {
    pub id: CaseId,
    pub name: String,
    pub created: String,
    pub modified: String,
    pub fields: BTreeMap<String, String>,
    pub notes: Vec<Note>,
    pub files: Vec<CaseFile>,
    pub landmarks: Vec<Landmark>,
    pub measurements: Vec<Measurement>,
    pub views: Vec<SavedView>,
    #[serde(skip)]
    pub thumbnail: Option<Vec<u8>>,
}

/// A case as a list shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseSummary {
    pub id: CaseId,
    pub name: String,
    pub modified: String,
    pub fields: BTreeMap<String, String>,
    pub files: Vec<String>,
    pub notes: u32,
    pub landmarks: u32,
}

/// A case to make.
#[derive(Debug, Clone, Default)]
pub struct NewCase {
    pub name: String,
    pub fields: BTreeMap<String, String>,
    pub notes: Vec<String>,
    /// Model files, each copied in or (`true`) linked in place.
    pub files: Vec<(PathBuf, bool)>,
    pub annotations: Annotations,
}

/// What the viewer keeps of a case when it saves: everything it edits, replaced at once.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Annotations {
    pub landmarks: Vec<Landmark>,
    pub measurements: Vec<Measurement>,
    pub views: Vec<SavedView>,
    pub thumbnail: Option<Vec<u8>>,
}

/// What `check` found.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct CheckReport {
    pub cases: u64,
    pub files_checked: u64,
    /// Problems, one line each; empty when all is well.
    pub problems: Vec<String>,
}

/// The case library's operations: the one seam between Vena and where cases are kept.
pub trait CaseStore {
    fn add_case(&mut self, new: &NewCase) -> Result<CaseId, CaseError>;
    /// Every case, or those where each word of `search` starts a word of any field, note,
    /// name, file name, landmark or comment; newest change first.
    fn list(&self, search: Option<&str>) -> Result<Vec<CaseSummary>, CaseError>;
    fn case(&self, id: CaseId) -> Result<Case, CaseError>;
    /// The case's thumbnail (a small PNG), without the rest of it.
    fn thumbnail(&self, id: CaseId) -> Result<Option<Vec<u8>>, CaseError>;
    fn add_note(&mut self, id: CaseId, text: &str) -> Result<(), CaseError>;
    fn add_landmark(&mut self, id: CaseId, landmark: &Landmark) -> Result<(), CaseError>;
    fn set_fields(
        &mut self,
        id: CaseId,
        name: Option<&str>,
        fields: &BTreeMap<String, String>,
    ) -> Result<(), CaseError>;
    fn add_file(&mut self, id: CaseId, path: &Path, link: bool) -> Result<CaseFile, CaseError>;
    fn save_annotations(&mut self, id: CaseId, annotations: &Annotations) -> Result<(), CaseError>;
    fn remove(&mut self, id: CaseId) -> Result<(), CaseError>;
    /// Where a case's file can be read now: a copied file after its hash is checked, a linked
    /// one if it is still there.
    fn open_file(&self, file: &CaseFile) -> Result<PathBuf, CaseError>;
    /// The database's integrity and every stored file's hash.
    fn check(&self) -> Result<CheckReport, CaseError>;
}
