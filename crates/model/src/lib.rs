//! `model` owns learning: normalisation of demonstrations, the GRU style encoder and the
//! transformer policy (burn; pure-Rust `flex` CPU backend by default, `cuda` as a feature),
//! the losses (behaviour cloning + λ·L_prop), training with resumable checkpoints
//! (safetensors + JSON), and cached incremental inference. It knows nothing of MuJoCo: a rollout
//! is a caller looping `Env::step(PolicyRunner::act(obs))`.

pub mod bench;
pub mod checkpoint;
pub mod config;
mod error;
pub mod fused;
pub mod infer;
pub mod kernel;
pub mod net;
pub mod prep;
mod rows;
pub mod train;

pub use checkpoint::{AxisCalibration, CheckpointConfig, CheckpointMeta, LabelledStyle, Latents, TextConditioning};
pub use config::{Method, ModelConfig, Preset, TrainConfig};
pub use error::ModelError;
pub use infer::{Policy, PolicyRunner, PolicySession};
pub use kernel::{KvCache, PolicyKernel, WeightPrecision};
pub use prep::{Normalization, Prepared};
pub use train::{train, EpochLog, TextTraining, TrainOptions, TrainSummary};
