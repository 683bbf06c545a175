//! One module per command (its arguments and its run function); `main.rs` only parses and
//! dispatches.

pub(crate) mod bench;
pub(crate) mod demos;
pub(crate) mod inspect;
pub(crate) mod language;
pub(crate) mod reproduce;
pub(crate) mod rollout;
pub(crate) mod serve;
pub(crate) mod sweep;
pub(crate) mod tour;
pub(crate) mod train;

use anyhow::{bail, Result};

/// Sets the size of the compute pool (rayon) for this process.
pub(crate) fn set_threads(n: usize) -> Result<()> {
    if n == 0 {
        bail!("--threads must be at least 1");
    }
    // More threads than cores only adds switching (10⁵ threads took 49 s for a 1-s job).
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let n = if n > cores {
        tracing::warn!("--threads {n}: this machine has {cores} cores, using {cores}");
        cores
    } else {
        n
    };
    // A second call (tests in one process) keeps the first pool; that is fine.
    let _ = rayon::ThreadPoolBuilder::new().num_threads(n).build_global();
    Ok(())
}

/// Checks, before any work, that a result can be written to `path`: not a folder, and in a
/// folder that exists.
pub(crate) fn check_output_file(path: &std::path::Path, flag: &str) -> Result<()> {
    if path.is_dir() {
        bail!("{flag} {}: is a folder, not a file", path.display());
    }
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    if !parent.is_dir() {
        bail!("{flag} {}: the folder {} does not exist", path.display(), parent.display());
    }
    Ok(())
}
