use std::path::{Path, PathBuf};

/// Everything that can be wrong with a dataset on disk. Each variant names the file and, where it
/// applies, the field.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}: not valid JSON for a LeRobot dataset: {message}")]
    Json { path: PathBuf, message: String },
    #[error("{path}: cannot read parquet: {message}")]
    Parquet { path: PathBuf, message: String },
    #[error("{path}: missing field '{field}'")]
    MissingField { path: PathBuf, field: String },
    #[error("{path}: field '{field}' has shape {got:?}, expected {expected:?}")]
    Shape { path: PathBuf, field: String, expected: Vec<usize>, got: Vec<usize> },
    #[error("{path}: field '{field}' has type {got}, expected {expected}")]
    Type { path: PathBuf, field: String, expected: String, got: String },
    #[error("{path}: field '{field}' holds a non-finite value ({value}) at row {row}")]
    NonFinite { path: PathBuf, field: String, row: usize, value: f64 },
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
}

impl DataError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        DataError::Io { path: path.to_path_buf(), source }
    }
    pub(crate) fn invalid(path: &Path, message: impl Into<String>) -> Self {
        DataError::Invalid { path: path.to_path_buf(), message: message.into() }
    }
    pub(crate) fn parquet(path: &Path, e: impl std::fmt::Display) -> Self {
        DataError::Parquet { path: path.to_path_buf(), message: e.to_string() }
    }
    pub(crate) fn missing(path: &Path, field: &str) -> Self {
        DataError::MissingField { path: path.to_path_buf(), field: field.to_string() }
    }
}
