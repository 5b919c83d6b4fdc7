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
//! temporary name and hashed on the way, outside any transaction (a long copy blocks no other
//! writer), then renamed into the store inside the short transaction that names it; a removal
//! deletes a stored file only under the same lock, after checking that no case names it.

mod error;
pub mod exchange;
mod files;
pub mod hooks;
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
    pub notes: Vec<NewNote>,
    pub files: Vec<NewFile>,
    pub annotations: Annotations,
    /// When the case was made (an import keeps it); default now.
    pub created: Option<String>,
}

/// A note to add with a new case.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NewNote {
    pub text: String,
    /// When it was written (an import keeps it; ISO 8601 UTC, as the library writes them, else
    /// now).
    pub created: Option<String>,
}

impl From<&str> for NewNote {
    fn from(text: &str) -> NewNote {
        NewNote { text: text.to_owned(), created: None }
    }
}

impl From<String> for NewNote {
    fn from(text: String) -> NewNote {
        NewNote { text, created: None }
    }
}

/// Whether `s` is a time as the library writes them (`2026-12-21T23:07:22.123Z`), so that a
/// time from an imported file is kept only when it is one.
pub fn is_timestamp(s: &str) -> bool {
    let b = s.as_bytes();
    let digits = |r: std::ops::Range<usize>| b.get(r).is_some_and(|d| d.iter().all(u8::is_ascii_digit));
    let fixed = b.len() >= 20
        && digits(0..4)
        && b[4] == b'-'
        && digits(5..7)
        && b[7] == b'-'
        && digits(8..10)
        && b[10] == b'T'
        && digits(11..13)
        && b[13] == b':'
        && digits(14..16)
        && b[16] == b':'
        && digits(17..19);
    if !fixed {
        return false;
    }
    // The first 19 bytes are ASCII, so byte 19 starts a character.
    s[19..].strip_suffix('Z').is_some_and(|f| {
        f.is_empty()
            || (f.len() >= 2 && f.len() <= 10 && f.starts_with('.') && f[1..].bytes().all(|c| c.is_ascii_digit()))
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn only_the_librarys_own_times_are_timestamps() {
        for good in ["2026-12-21T23:07:22.123Z", "2026-12-21T23:07:22Z", "1999-01-01T00:00:00.5Z"] {
            assert!(super::is_timestamp(good), "{good}");
        }
        for bad in [
            "",
            "2026-12-21",
            "2026-12-21T23:07:22",
            "2026-12-21T23:07:22.Z",
            "'; DROP",
            "2026-12-21T23:07:22.1234567890123Z",
            "２０２６-12-21T23:07:22Z",
        ] {
            assert!(!super::is_timestamp(bad), "{bad}");
        }
    }
}

/// A model file to add to a case.
#[derive(Debug, Clone, Default)]
pub struct NewFile {
    pub path: PathBuf,
    /// Left in place (its absolute path and hash are kept) instead of copied in.
    pub link: bool,
    /// The name to keep; by default the path's file name.
    pub name: Option<String>,
    /// Its coordinate system; by default what its header says.
    pub space: Option<space::Space>,
    /// The BLAKE3 hash (hex) and size its bytes must have, as an import's `case.json` says. It
    /// is checked on the copy itself, and a symbolic link is refused: the directory it comes
    /// from is not trusted.
    pub expect: Option<(String, u64)>,
}

impl NewFile {
    /// A file to copy into the library.
    pub fn copy(path: impl Into<PathBuf>) -> NewFile {
        NewFile { path: path.into(), ..Default::default() }
    }

    /// A file to leave where it is.
    pub fn link(path: impl Into<PathBuf>) -> NewFile {
        NewFile { path: path.into(), link: true, ..Default::default() }
    }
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
    /// name, file name, landmark or comment; newest change first. Words are runs of letters and
    /// digits: punctuation separates them, and a search without a word lists every case.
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
    /// Appends landmarks and measurements (a markups import) in one change, keeping whatever
    /// else was saved to the case meanwhile.
    fn add_annotations(&mut self, id: CaseId, annotations: &Annotations) -> Result<(), CaseError>;
    fn remove(&mut self, id: CaseId) -> Result<(), CaseError>;
    /// Where a case's file can be read now, after its hash is checked (a copied file against
    /// damage, a linked one against being replaced).
    fn open_file(&self, file: &CaseFile) -> Result<PathBuf, CaseError>;
    /// Where a case's file lies, its hash not checked: for a caller that checks the bytes as it
    /// reads them (an export copies and hashes in one pass).
    fn locate(&self, file: &CaseFile) -> Result<PathBuf, CaseError>;
    /// The database's integrity, every file's hash (each case that uses a file is told of its
    /// damage), stored files no case uses and partial copies left by interrupted adds.
    fn check(&self) -> Result<CheckReport, CaseError>;
    /// Removes stored files no case uses and partial copies whose writer is gone; returns one
    /// line for each thing removed.
    fn clean(&mut self) -> Result<Vec<String>, CaseError>;
}
