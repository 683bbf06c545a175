//! `sim` owns the physics: the MuJoCo scenes (MJCF kept as data files in `assets/`), the [`Env`]
//! interface shared by demonstrators, policy rollouts and later real robots, the scripted
//! demonstrators, and each task's style measure in physical units. It knows nothing of datasets,
//! models or language; it must never normalise tactile readings (they are newtons).

// Index loops read better than iterator chains in the small fixed-size numerics here.
#![allow(clippy::needless_range_loop)]

mod arm;
mod demo;
mod env;
mod fold;
mod ik;
mod math;
mod view;
mod wipe;

pub use base::{derive_seed, Recording, Task, FOLD_TACTILE_WINDOW, SWEEP_THRESHOLD};
pub use demo::{
    each_style, fold_label, scene_summary, time_default_demonstrations, wipe_speed_label, FoldDemoConfig,
    FoldDemonstrator, Recorder, WipeDemoConfig, WipeDemonstrator,
};
pub use env::{Env, JointLimits, Observation, SceneView, SimError};
pub use fold::{fold_orientation, fold_style, FoldEnv, FoldSceneConfig, FOLD_LEVELS, TAXELS, TAXEL_COLS, TAXEL_ROWS};
pub use math::{Mat3, Vec3};
pub use wipe::{wipe_speed, wipe_style, WipeEnv, WipeSceneConfig, HOME_JOINTS_DEG, TABLE_TOP, WIPE_ORIENTATION};

/// Largest perturbation of the start position (m per axis) a scene accepts: more puts the
/// grasp outside the workspace the demonstrations cover.
pub const MAX_START_NOISE: f64 = 0.1;
