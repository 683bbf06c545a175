//! `model` owns learning: normalisation of demonstrations, the GRU style encoder and the
//! transformer policy (burn; pure-Rust `flex` CPU backend by default, `cuda` as a feature),
//! the losses (behaviour cloning + λ·L_prop), training with resumable checkpoints
//! (safetensors + JSON), and cached incremental inference. It knows nothing of MuJoCo: a rollout
//! is a caller looping `Env::step(PolicyRunner::act(obs))`.

pub mod bench;
pub mod checkpoint;
pub mod config;
pub mod fused;
pub mod infer;
pub mod kernel;
pub mod net;
pub mod prep;
pub mod train;

use std::path::{Path, PathBuf};

pub use checkpoint::{AxisCalibration, CheckpointConfig, CheckpointMeta, LabelledStyle, Latents, TextConditioning};
pub use config::{Method, ModelConfig, Preset, TrainConfig};
pub use infer::PolicyRunner;
pub use kernel::{KvCache, PolicyKernel, WeightPrecision};
pub use prep::{Normalization, Prepared};
pub use train::{train, EpochLog, TextTraining, TrainOptions, TrainSummary};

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
