use std::path::PathBuf;

use thiserror::Error;

use crate::CaseId;

#[derive(Debug, Error)]
pub enum CaseError {
    #[error("the case library {path}: {source}")]
    Database { path: PathBuf, source: rusqlite::Error },
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("there is no case {0} in the library")]
    NoCase(CaseId),
    #[error("{path}: the stored copy of '{name}' is damaged: its hash is {found}, not {expected}")]
    Damaged { name: String, path: PathBuf, expected: String, found: String },
    #[error(
        "'{name}' was linked at {path}, which is missing or moved: put it back or add it again (the case's annotations are kept)"
    )]
    Missing { name: String, path: PathBuf },
    #[error(
        "'{name}' linked at {path} has changed since it was added (its hash is {found}, not {expected}): \
         add it again to use the new file"
    )]
    Changed { name: String, path: PathBuf, expected: String, found: String },
    #[error("the library at {path} was made by a newer Vena (schema {found}; this one knows up to {known})")]
    Newer { path: PathBuf, found: i64, known: i64 },
    #[error("{0}")]
    Invalid(String),
    #[error("{path}: {reason}")]
    Import { path: PathBuf, reason: String },
}

impl CaseError {
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> CaseError {
        let path = path.into();
        move |source| CaseError::Io { path, source }
    }
}
