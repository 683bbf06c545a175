//! `model` owns learning: normalisation of demonstrations, the GRU style encoder and the
//! transformer policy (burn; pure-Rust `flex` CPU backend by default, `cuda` as a feature),
//! the losses (behaviour cloning + λ·L_prop), training with resumable checkpoints
//! (safetensors + JSON), and cached incremental inference. It knows nothing of MuJoCo: a rollout
//! is a caller looping `Env::step(PolicyRunner::act(obs))`.

pub mod bench;
mod checkpoint;
mod config;
mod error;
pub mod fused;
mod infer;
mod kernel;
mod net;
mod prep;
mod rows;
mod train;

pub use checkpoint::{
    check_safetensors_bytes, read_json, write_json, AxisCalibration, CheckpointConfig, CheckpointMeta, DemoLatent,
    LabelledStyle, LatentAxis, Latents, Snapshot, StyleLatent, TextConditioning, TrainingState, CONFIG_FILE,
    LATENTS_FILE, MODEL_FILE, NORMALIZATION_FILE, STATE_FILE, SWEEP_FILE,
};
pub use config::{LrSchedule, Method, ModelConfig, Preset, StylePool, Target, TrainConfig};
pub use error::ModelError;
pub use infer::{Policy, PolicyRunner, PolicySession};
pub use kernel::{KvCache, PolicyKernel, WeightPrecision};
pub use net::{block_causal_mask, block_causal_mask_k, Block, InputMlp, TacStyleNet};
pub use prep::{Normalization, Prepared, PreparedAxis};
pub use train::{
    init_network, losses, prepare_output, train, Batch, EpochLog, TextTraining, TrainOptions, TrainSummary,
    STATE_FLOOR, TACTILE_FLOOR,
};
