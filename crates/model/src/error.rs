//! The crate's error type: every failure of loading, training or inference, in words.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("invalid configuration: {0}")]
    Config(String),
    #[error("unusable training data: {0}")]
    Data(String),
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    #[error("training diverged at epoch {epoch} (loss {loss})")]
    Diverged { epoch: usize, loss: f64 },
    #[error("observation {field} has {got} values, the model expects {expected}")]
    Dimension { field: &'static str, expected: usize, got: usize },
    #[error("observation {field} value {index} is not finite ({value})")]
    NonFinite { field: &'static str, index: usize, value: f64 },
    #[error("the policy produced a non-finite action at step {step}")]
    NonFiniteAction { step: usize },
}

impl ModelError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        ModelError::Io { path: path.to_path_buf(), source }
    }
}
