//! Load errors: one line that names the file, where in it, and what is wrong.

use std::fmt;
use std::path::PathBuf;

use crate::warning::Location;

/// A file could not be turned into a mesh.
#[derive(Debug, thiserror::Error)]
pub struct LoadError {
    pub path: PathBuf,
    pub location: Location,
    pub kind: ErrorKind,
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}: {}", self.path.display(), self.location.suffix(), self.kind)
    }
}

/// What went wrong; tests match on these, users read their messages.
#[derive(Debug, thiserror::Error)]
pub enum ErrorKind {
    #[error("cannot read the file: {0}")]
    Io(#[from] std::io::Error),
    #[error("is a directory, not a mesh file")]
    IsDirectory,
    #[error("is not a regular file")]
    NotAFile,
    #[error("the file is empty")]
    Empty,
    #[error(
        "unrecognised file type{}: Vena reads surface models (.obj, .stl, .ply, .vtk, .vtp) and segmentation \
         volumes (.nii, .nii.gz, .nrrd, .nhdr, .seg.nrrd, .mha, .mhd, .vti)",
        extension_hint(.extension)
    )]
    UnknownFormat { extension: Option<String> },
    #[error("'{token}' is not a valid number")]
    BadNumber { token: String },
    #[error("{0}")]
    Syntax(String),
    #[error("a face needs at least 3 vertices, this one has {corners}")]
    FaceTooSmall { corners: usize },
    #[error("{what} index 0 is invalid (indices start at 1)")]
    ZeroIndex { what: &'static str },
    #[error("{what} index {index} is out of range: there {} {count} {what}{}", if *.count == 1 { "is" } else { "are" }, if *.count == 1 { "" } else { "s" })]
    IndexOutOfRange { what: &'static str, index: i64, count: u64 },
    #[error("the file is truncated: {0}")]
    Truncated(String),
    #[error("the header claims {claimed} {what}, but the file has room for at most {room}")]
    ImpossibleCount { what: &'static str, claimed: u64, room: u64 },
    #[error("no triangles to show: {0}")]
    NoTriangles(String),
    #[error("{0}")]
    Unsupported(String),
    #[error("{0}")]
    TooLarge(String),
    #[error("loading was cancelled")]
    Cancelled,
}

fn extension_hint(extension: &Option<String>) -> String {
    match extension {
        Some(e) if e.eq_ignore_ascii_case("hdr") || e.eq_ignore_ascii_case("img") => {
            format!(" '.{e}' (an Analyze .hdr/.img pair: save it as NIfTI, .nii, with 3D Slicer or nibabel)")
        }
        Some(e) => format!(" '.{e}'"),
        None => " (no extension, and the contents match no known format)".to_owned(),
    }
}

impl ErrorKind {
    pub(crate) fn at(self, path: impl Into<PathBuf>, location: Location) -> LoadError {
        LoadError { path: path.into(), location, kind: self }
    }

    pub(crate) fn syntax(msg: impl Into<String>) -> Self {
        ErrorKind::Syntax(msg.into())
    }
}

/// An error inside a reader, before the file name and line are known.
#[derive(Debug)]
pub(crate) struct ParseError {
    /// Byte offset into the (decoded) text or binary data.
    pub offset: Option<u64>,
    pub kind: ErrorKind,
}

impl ParseError {
    pub fn at(offset: usize, kind: ErrorKind) -> Self {
        Self { offset: Some(offset as u64), kind }
    }

    pub fn whole(kind: ErrorKind) -> Self {
        Self { offset: None, kind }
    }
}

impl From<ErrorKind> for ParseError {
    fn from(kind: ErrorKind) -> Self {
        ParseError::whole(kind)
    }
}

pub(crate) type ParseResult<T> = Result<T, ParseError>;
