//! `data` owns datasets on disk: the LeRobot v3 layout (parquet + `meta/info.json`), the
//! [`Episode`] type that demonstrations are stored as, and normalisation-ready statistics. It
//! reads back exactly what it writes and rejects anything malformed with an error naming the
//! file and the field; it never panics on user data and never writes a half-finished dataset.

mod episode;
mod error;
mod foreign;
mod integrity;
mod lerobot;
mod stats;

pub use episode::{ActionSource, Episode, FeatureKeys, FeatureNames, ACTION, COMMAND, GRASP_POS, STATE, TACTILE};
pub use error::DataError;
pub use foreign::{read_lerobot, read_style_file, ForeignOptions, StyleSource};
pub use integrity::{dataset_files, fingerprint, read_regular, sha256_file, MAX_FEATURE_DIM, RANGE_FACTOR};
pub use lerobot::{
    timestamp, Dataset, FeatureInfo, Info, StyleAxisInfo, TacStyleInfo, CODEBASE_VERSION, DATA_PATH, EPISODES_DIR,
    EPISODES_PATH, INFO_PATH, STATS_PATH, TASKS_PATH,
};
pub use stats::FeatureStats;

/// Builds a dataset from simulator recordings of one task.
pub fn dataset_from_recordings(recordings: &[base::Recording], seed: u64) -> Result<Dataset, DataError> {
    let first = recordings.first().ok_or_else(|| DataError::Invalid {
        path: std::path::PathBuf::from("<recordings>"),
        message: "no recordings".into(),
    })?;
    let fps = first.fps.round() as u32;
    Ok(Dataset {
        fps,
        robot_type: "fairino_fr5_sim".into(),
        names: FeatureNames { state: first.state_names.clone(), tactile: first.tactile_names.clone() },
        keys: FeatureKeys::default(),
        meta: TacStyleInfo {
            task: Some(first.task),
            style_unit: first.task.style_unit().into(),
            seed,
            style_axes: first
                .axes
                .iter()
                .map(|a| StyleAxisInfo { name: a.name.clone(), unit: a.unit.clone() })
                .collect(),
        },
        episodes: recordings.iter().enumerate().map(|(i, r)| Episode::from_recording(i, r)).collect(),
        recorded_commands: true,
    })
}

/// Writes `dataset` into `dir` without validating it first, as a foreign or faulty writer might.
/// Only for testing the reader's checks.
#[doc(hidden)]
pub fn write_unvalidated(dataset: &Dataset, dir: &std::path::Path) -> Result<(), DataError> {
    dataset.write_into(dir)
}

/// One seed per item from one run seed (the same splitter the demonstrator uses).
pub use base::derive_seed;

/// Whether `dir` is a dataset in our layout (its `info.json` carries the `tacstyle` metadata).
pub fn is_own_layout(dir: &std::path::Path) -> bool {
    read_regular(&dir.join(INFO_PATH))
        .ok()
        .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
        .is_some_and(|v| v.get("tacstyle").is_some_and(|t| t.is_object()))
}

/// Opens a dataset for training: one in our layout (with its `tacstyle` metadata) is read with the
/// strict reader when `opts` asks for nothing else; any other LeRobot v3 dataset (lerobot's own
/// writer, its edit tools) with [`read_lerobot`].
pub fn open(dir: &std::path::Path, opts: &ForeignOptions) -> Result<Dataset, DataError> {
    let ours = is_own_layout(dir);
    let default = ForeignOptions::default();
    let plain = opts.state_key == default.state_key
        && opts.tactile_key == default.tactile_key
        && opts.style == StyleSource::Columns
        && opts.task.is_none();
    if ours && plain && own_action(&opts.action) {
        let mut dataset = Dataset::read(dir)?;
        dataset.learn_from(&opts.action);
        return Ok(dataset);
    }
    read_lerobot(dir, opts)
}

/// Whether our own layout holds `source` itself: the next state, the demonstrator's commanded
/// joint targets ([`COMMAND`], absolute) or the next-state step ([`ACTION`], a delta). Read so,
/// the episodes keep their style axes, measured styles and seeds.
fn own_action(source: &ActionSource) -> bool {
    match source {
        ActionSource::NextState => true,
        ActionSource::Absolute(k) => k == COMMAND,
        ActionSource::Delta(k) => k == ACTION,
    }
}
