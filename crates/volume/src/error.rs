//! What can go wrong reading a volume or making its surface: one line each, with the file.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
#[error("{}: {kind}", path.display())]
pub struct VolumeError {
    pub path: PathBuf,
    pub kind: ErrorKind,
}

#[derive(Debug, thiserror::Error)]
pub enum ErrorKind {
    #[error("cannot read the file: {0}")]
    Io(#[from] std::io::Error),
    #[error("{0}")]
    Header(String),
    #[error("{0}")]
    Unsupported(String),
    #[error("the data is shorter than the header says: {got} of {expected} bytes")]
    Truncated { got: u64, expected: u64 },
    #[error("{0}")]
    NoSurface(String),
    #[error("cancelled")]
    Cancelled,
}

impl ErrorKind {
    pub fn at(self, path: impl Into<PathBuf>) -> VolumeError {
        VolumeError { path: path.into(), kind: self }
    }
}

pub(crate) fn header(msg: impl Into<String>) -> ErrorKind {
    ErrorKind::Header(msg.into())
}
