//! What can go wrong reading a volume or making its surface: one line each, with the file.

use std::path::PathBuf;

#[derive(Debug)]
pub struct VolumeError {
    pub path: PathBuf,
    pub kind: ErrorKind,
}

/// The message as a terminal may show it: a header line quoted back from a hostile file (terminal
/// escapes, 32 KB of NUL bytes) must neither act on the terminal nor bury the message.
impl std::fmt::Display for VolumeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&printable(&format!("{}: {}", self.path.display(), self.kind)))
    }
}

impl std::error::Error for VolumeError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.kind)
    }
}

/// The most characters of a message that are shown.
const MAX_MESSAGE: usize = 400;

fn printable(text: &str) -> String {
    vena_mesh::text::printable(text, MAX_MESSAGE)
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
    /// More than this machine can build.
    #[error("too large: {0}")]
    TooLarge(String),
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
