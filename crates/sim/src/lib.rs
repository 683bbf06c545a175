//! `sim` owns the physics: the MuJoCo scenes (MJCF kept as data files in `assets/`), the [`Env`]
//! interface shared by demonstrators, policy rollouts and later real robots, the scripted
//! demonstrators, and each task's style measure in physical units. It knows nothing of datasets,
//! models or language; it must never normalise tactile readings (they are newtons).

// Index loops read better than iterator chains in the small fixed-size numerics here.
#![allow(clippy::needless_range_loop)]

pub mod arm;
pub mod demo;
pub mod env;
pub mod fold;
pub mod ik;
pub mod math;
pub mod wipe;

pub use base::{FOLD_TACTILE_WINDOW, SWEEP_THRESHOLD};
pub use demo::{
    derive_seed, fold_label, FoldDemoConfig, FoldDemonstrator, Recorder, Recording, WipeDemoConfig, WipeDemonstrator,
};
pub use env::{Env, JointLimits, Observation, SimError, Task};
pub use fold::{fold_style, FoldEnv, FoldSceneConfig, FOLD_LEVELS, TAXELS};
pub use wipe::{wipe_style, WipeEnv, WipeSceneConfig, TABLE_TOP};

/// Largest perturbation of the start position (m per axis) a scene accepts: more puts the
/// grasp outside the workspace the demonstrations cover.
pub const MAX_START_NOISE: f64 = 0.1;
