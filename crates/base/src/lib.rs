//! `base` owns what every crate shares and none should own: the task table ([`Task`]: names,
//! style units, the tactile summary of an episode), the demonstration record the simulator
//! produces and the dataset stores ([`Recording`]), seed splitting ([`derive_seed`]) and atomic
//! file writes ([`write_atomic`]). It depends on serde only, so `data` and `model` build without
//! MuJoCo.

mod files;
mod recording;
mod task;

pub use files::{process_alive, remove_stale_temps, tmp_path, write_atomic};
pub use recording::{Recording, StyleAxis};
pub use task::{optional_task, task_name, Task, FOLD_TACTILE_WINDOW, NO_TASK, SWEEP_THRESHOLD};

/// Derives independent per-episode seeds from one dataset seed (SplitMix64).
pub fn derive_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15u64.wrapping_mul(index.wrapping_add(1)));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
