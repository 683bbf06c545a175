//! The LeRobot v3 layout: `meta/info.json`, `meta/stats.json`, `meta/tasks.parquet`,
//! `meta/episodes/chunk-000/file-000.parquet` and `data/chunk-000/file-000.parquet` (one row
//! group per episode), written atomically and read back with full validation.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::{ListBuilder, StringBuilder};
use arrow_array::{
    Array, ArrayRef, FixedSizeListArray, Float32Array, Float64Array, Int64Array, ListArray, RecordBatch, StringArray,
    UInt64Array,
};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;
use serde::{Deserialize, Serialize};

use crate::episode::{
    recorded_targets, ActionSource, Episode, FeatureKeys, FeatureNames, ACTION, COMMAND, GRASP_POS, STATE, TACTILE,
};
use crate::error::DataError;
use crate::integrity;
use crate::stats::FeatureStats;

pub const CODEBASE_VERSION: &str = "v3.0";
pub const INFO_PATH: &str = "meta/info.json";
pub const STATS_PATH: &str = "meta/stats.json";
pub const TASKS_PATH: &str = "meta/tasks.parquet";
pub const EPISODES_PATH: &str = "meta/episodes/chunk-000/file-000.parquet";
pub const DATA_PATH: &str = "data/chunk-000/file-000.parquet";
/// Folder of the episode metadata files (one or more chunks and files).
pub const EPISODES_DIR: &str = "meta/episodes";
pub const DATA_PATH_TEMPLATE: &str = "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet";

/// One entry of `info.json`'s `features`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeatureInfo {
    pub dtype: String,
    pub shape: Vec<usize>,
    pub names: Option<Vec<String>>,
}

/// TacStyle's own keys in `info.json` (LeRobot ignores unknown keys).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TacStyleInfo {
    /// The simulated task (`wipe`, `fold`); `unknown` (none) for a dataset read from elsewhere.
    #[serde(with = "base::optional_task")]
    pub task: Option<base::Task>,
    /// Unit of the episodes' `style_value`.
    pub style_unit: String,
    /// Seed the demonstrations were generated with.
    pub seed: u64,
    /// The style axes of demonstrations over several styles (each episode then stores a value,
    /// label and measured value per axis); empty for one style.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub style_axes: Vec<StyleAxisInfo>,
}

/// One style axis of a dataset: its name (the episodes' columns `style_<name>_value`, `_label`,
/// `_measured`) and unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StyleAxisInfo {
    pub name: String,
    pub unit: String,
}

/// `meta/info.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Info {
    pub codebase_version: String,
    pub robot_type: Option<String>,
    pub total_episodes: usize,
    pub total_frames: usize,
    pub total_tasks: usize,
    pub chunks_size: usize,
    pub data_files_size_in_mb: usize,
    pub video_files_size_in_mb: usize,
    pub fps: u32,
    pub splits: BTreeMap<String, String>,
    pub data_path: String,
    pub video_path: Option<String>,
    pub features: BTreeMap<String, FeatureInfo>,
    pub tacstyle: Option<TacStyleInfo>,
    /// SHA-256 of the parquet and stats files, set by our writer and verified by our reader when
    /// present (LeRobot ignores the key; parquet pages carry no checksums from either writer).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tacstyle_sha256: Option<BTreeMap<String, String>>,
}

/// The files whose content hashes `info.json` records.
const HASHED_FILES: [&str; 4] = [STATS_PATH, TASKS_PATH, EPISODES_PATH, DATA_PATH];

/// A dataset in memory.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    pub fps: u32,
    pub robot_type: String,
    pub names: FeatureNames,
    /// The features read (our names for our own layout).
    pub keys: FeatureKeys,
    pub meta: TacStyleInfo,
    pub episodes: Vec<Episode>,
    /// Whether each episode's `command` holds the joint targets its recorder sent (our own
    /// layout, and recordings), so a policy can learn them ([`Dataset::learn_from`]); `false`
    /// where `command` is a stand-in (a dataset recorded elsewhere).
    pub recorded_commands: bool,
}

const VECTOR_FEATURES: [&str; 5] = [STATE, TACTILE, GRASP_POS, ACTION, COMMAND];
const SCALAR_COLUMNS: [&str; 5] = ["timestamp", "frame_index", "episode_index", "index", "task_index"];

impl Dataset {
    /// Makes the policy learn from `source` of our own layout (see [`crate::open`]), as
    /// [`crate::read_lerobot`] would from the same files: the commanded joint targets
    /// ([`COMMAND`], absolute), the stored next-state step ([`ACTION`], a delta whose last frame
    /// is "stop") or the next recorded state. Other features are left as they are (the caller
    /// checks with `own_action` first).
    pub fn learn_from(&mut self, source: &ActionSource) {
        let delta = match source {
            ActionSource::Absolute(k) if k == COMMAND => false,
            ActionSource::Delta(k) if k == ACTION => true,
            _ => {
                self.episodes.iter_mut().for_each(|e| e.commanded = None);
                self.keys.action = ActionSource::NextState;
                return;
            }
        };
        for e in &mut self.episodes {
            let recorded = if delta { e.action.clone() } else { e.command.clone() };
            let (steps, commanded) = recorded_targets(recorded, &e.state, delta);
            e.action = steps;
            e.commanded = Some(commanded);
        }
        self.keys.action = source.clone();
    }

    pub fn total_frames(&self) -> usize {
        self.episodes.iter().map(Episode::len).sum()
    }

    fn dims(&self) -> [usize; 5] {
        let s = self.names.state.len();
        [s, self.names.tactile.len(), 3, s, s]
    }

    fn rows<'a>(e: &'a Episode, feature: &str) -> &'a [Vec<f32>] {
        match feature {
            STATE => &e.state,
            TACTILE => &e.tactile,
            GRASP_POS => &e.grasp_pos,
            ACTION => &e.action,
            _ => &e.command,
        }
    }

    fn tasks(&self) -> Vec<String> {
        let mut tasks: Vec<String> = Vec::new();
        for e in &self.episodes {
            if !tasks.contains(&e.task) {
                tasks.push(e.task.clone());
            }
        }
        tasks
    }

    /// `info.json` for this dataset.
    pub fn info(&self) -> Info {
        let mut features = BTreeMap::new();
        let dims = self.dims();
        let names: [Option<Vec<String>>; 5] = [
            Some(self.names.state.clone()),
            Some(self.names.tactile.clone()),
            Some(vec!["x".into(), "y".into(), "z".into()]),
            Some(self.names.state.clone()),
            Some(self.names.state.clone()),
        ];
        for ((f, d), n) in VECTOR_FEATURES.iter().zip(dims).zip(names) {
            features.insert(f.to_string(), FeatureInfo { dtype: "float32".into(), shape: vec![d], names: n });
        }
        features.insert("timestamp".into(), FeatureInfo { dtype: "float32".into(), shape: vec![1], names: None });
        for k in ["frame_index", "episode_index", "index", "task_index"] {
            features.insert(k.into(), FeatureInfo { dtype: "int64".into(), shape: vec![1], names: None });
        }
        let n = self.episodes.len();
        Info {
            codebase_version: CODEBASE_VERSION.into(),
            robot_type: Some(self.robot_type.clone()),
            total_episodes: n,
            total_frames: self.total_frames(),
            total_tasks: self.tasks().len(),
            chunks_size: 1000,
            data_files_size_in_mb: 100,
            video_files_size_in_mb: 500,
            fps: self.fps,
            splits: BTreeMap::from([("train".to_string(), format!("0:{n}"))]),
            data_path: DATA_PATH_TEMPLATE.into(),
            video_path: None,
            features,
            tacstyle: Some(self.meta.clone()),
            tacstyle_sha256: None,
        }
    }

    /// Global statistics (`stats.json`).
    pub fn stats(&self) -> BTreeMap<String, FeatureStats> {
        let mut out = BTreeMap::new();
        for f in VECTOR_FEATURES {
            let rows = self.episodes.iter().flat_map(|e| Self::rows(e, f).iter());
            if let Some(s) = FeatureStats::compute(rows) {
                out.insert(f.to_string(), s);
            }
        }
        for (name, per_episode) in self.scalar_rows() {
            if let Some(s) = FeatureStats::compute(per_episode.iter().flatten()) {
                out.insert(name.to_string(), s);
            }
        }
        out
    }

    /// The scalar columns of the data file, per episode, as lerobot keeps statistics of them:
    /// timestamp, frame_index, episode_index, index, task_index.
    fn scalar_rows(&self) -> [(&'static str, Vec<Vec<[f32; 1]>>); 5] {
        let tasks = self.tasks();
        let mut global = 0usize;
        let mut cols: [(&'static str, Vec<Vec<[f32; 1]>>); 5] = SCALAR_COLUMNS.map(|n| (n, Vec::new()));
        for e in &self.episodes {
            let n = e.len();
            let ti = tasks.iter().position(|t| *t == e.task).unwrap_or(0);
            cols[0].1.push((0..n).map(|t| [timestamp(t, self.fps)]).collect());
            cols[1].1.push((0..n).map(|t| [t as f32]).collect());
            cols[2].1.push(vec![[e.index as f32]; n]);
            cols[3].1.push((global..global + n).map(|i| [i as f32]).collect());
            cols[4].1.push(vec![[ti as f32]; n]);
            global += n;
        }
        cols
    }

    /// Checks the in-memory dataset before writing: shapes, finiteness, indices.
    pub fn validate(&self, path: &Path) -> Result<(), DataError> {
        if self.fps == 0 {
            return Err(DataError::invalid(path, "fps must be positive"));
        }
        let dims = self.dims();
        check_axis_names(path, &self.meta.style_axes)?;
        for (i, e) in self.episodes.iter().enumerate() {
            if e.index != i {
                return Err(DataError::invalid(path, format!("episode {i} has index {}", e.index)));
            }
            if e.is_empty() {
                return Err(DataError::invalid(path, format!("episode {i} has no frames")));
            }
            if !e.style_value.is_finite() {
                return Err(DataError::invalid(path, format!("episode {i} has style value {}", e.style_value)));
            }
            self.check_axes(path, i, e)?;
            for (f, d) in VECTOR_FEATURES.iter().zip(dims) {
                let rows = Self::rows(e, f);
                if rows.len() != e.len() {
                    return Err(DataError::invalid(
                        path,
                        format!("episode {i}: '{f}' has {} rows, not {}", rows.len(), e.len()),
                    ));
                }
                for (t, r) in rows.iter().enumerate() {
                    if r.len() != d {
                        return Err(DataError::Shape {
                            path: path.into(),
                            field: f.to_string(),
                            expected: vec![d],
                            got: vec![r.len()],
                        });
                    }
                    if let Some(&v) = r.iter().find(|v| !v.is_finite()) {
                        return Err(DataError::NonFinite {
                            path: path.into(),
                            field: f.to_string(),
                            row: t,
                            value: v as f64,
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// Episode `i`'s style axes against `meta.style_axes`: the same names and units in the same
    /// order, finite values (measured values may be NaN: not measured).
    fn check_axes(&self, path: &Path, i: usize, e: &Episode) -> Result<(), DataError> {
        let want = &self.meta.style_axes;
        let names = |v: Vec<&str>| if v.is_empty() { "none".to_string() } else { v.join(", ") };
        let same =
            e.axes.len() == want.len() && e.axes.iter().zip(want).all(|(a, w)| a.name == w.name && a.unit == w.unit);
        if !same {
            return Err(DataError::invalid(
                path,
                format!(
                    "episode {i} has style axes [{}] where the dataset has [{}]",
                    names(e.axes.iter().map(|a| a.name.as_str()).collect()),
                    names(want.iter().map(|a| a.name.as_str()).collect())
                ),
            ));
        }
        if let Some(a) = e.axes.iter().find(|a| !a.value.is_finite()) {
            return Err(DataError::invalid(
                path,
                format!("episode {i}: style axis '{}' has value {}", a.name, a.value),
            ));
        }
        Ok(())
    }

    /// Whether a dataset may be written to `dir` (call it before the work that makes one): a new
    /// path, or with `overwrite` an empty folder or an existing dataset. A file, or a folder
    /// holding something else, is never replaced.
    pub fn check_output(dir: &Path, overwrite: bool) -> Result<(), DataError> {
        if !dir.exists() {
            return Ok(());
        }
        if !overwrite {
            return Err(DataError::invalid(dir, "already exists (pass overwrite to replace it)"));
        }
        if !dir.is_dir() {
            return Err(DataError::invalid(dir, "exists and is not a folder: not replacing it with a dataset"));
        }
        let empty = std::fs::read_dir(dir).map_err(|e| DataError::io(dir, e))?.next().is_none();
        if !empty && !dir.join(INFO_PATH).is_file() {
            return Err(DataError::invalid(
                dir,
                format!("is a folder that holds no dataset ({INFO_PATH} missing): not replacing it"),
            ));
        }
        Ok(())
    }

    /// Writes the dataset to `dir` atomically: everything is written into a staging folder next to
    /// it, which then replaces `dir` (an existing `dir` is replaced only when `overwrite`).
    pub fn write(&self, dir: &Path, overwrite: bool) -> Result<(), DataError> {
        self.validate(dir)?;
        let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "dataset".into());
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        integrity::recover_interrupted_write(&parent, &name, dir)?;
        Self::check_output(dir, overwrite)?;
        std::fs::create_dir_all(&parent).map_err(|e| DataError::io(&parent, e))?;
        let staging = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(|e| DataError::io(&staging, e))?;
        }
        let result = self.write_into(&staging);
        if let Err(e) = result {
            let _ = std::fs::remove_dir_all(&staging);
            return Err(e);
        }
        if dir.exists() {
            let old = parent.join(format!(".{name}.old-{}", std::process::id()));
            std::fs::rename(dir, &old).map_err(|e| DataError::io(dir, e))?;
            std::fs::rename(&staging, dir).map_err(|e| DataError::io(dir, e))?;
            std::fs::remove_dir_all(&old).map_err(|e| DataError::io(&old, e))?;
        } else {
            std::fs::rename(&staging, dir).map_err(|e| DataError::io(dir, e))?;
        }
        Ok(())
    }

    pub(crate) fn write_into(&self, root: &Path) -> Result<(), DataError> {
        for sub in ["meta/episodes/chunk-000", "data/chunk-000"] {
            let p = root.join(sub);
            std::fs::create_dir_all(&p).map_err(|e| DataError::io(&p, e))?;
        }
        write_json(&root.join(STATS_PATH), &self.stats())?;
        self.write_tasks(&root.join(TASKS_PATH))?;
        self.write_episodes(&root.join(EPISODES_PATH))?;
        self.write_data(&root.join(DATA_PATH))?;
        // Last: info.json with the content hashes of everything written before it.
        let mut info = self.info();
        info.tacstyle_sha256 = Some(integrity::content_hashes(root, &HASHED_FILES)?);
        write_json(&root.join(INFO_PATH), &info)?;
        Ok(())
    }

    fn write_tasks(&self, path: &Path) -> Result<(), DataError> {
        let tasks = self.tasks();
        // pandas metadata makes `pd.read_parquet` index the frame by task string, as LeRobot expects.
        let pandas = serde_json::json!({
            "index_columns": ["task"],
            "column_indexes": [],
            "columns": [
                {"name": "task_index", "field_name": "task_index", "pandas_type": "int64", "numpy_type": "int64", "metadata": null},
                {"name": "task", "field_name": "task", "pandas_type": "unicode", "numpy_type": "object", "metadata": null}
            ],
            "creator": {"library": "tacstyle", "version": env!("CARGO_PKG_VERSION")},
            "pandas_version": "2.2.0"
        });
        let schema = Schema::new(vec![
            Field::new("task_index", DataType::Int64, true),
            Field::new("task", DataType::Utf8, true),
        ])
        .with_metadata(HashMap::from([("pandas".to_string(), pandas.to_string())]));
        let columns: Vec<ArrayRef> = vec![
            Arc::new(Int64Array::from_iter_values(0..tasks.len() as i64)),
            Arc::new(StringArray::from_iter_values(tasks.iter())),
        ];
        write_parquet(path, schema, vec![columns])
    }

    fn write_episodes(&self, path: &Path) -> Result<(), DataError> {
        let n = self.episodes.len();
        let mut from = Vec::with_capacity(n);
        let mut to = Vec::with_capacity(n);
        let mut acc = 0i64;
        for e in &self.episodes {
            from.push(acc);
            acc += e.len() as i64;
            to.push(acc);
        }
        let mut tasks = ListBuilder::new(StringBuilder::new()).with_field(element(DataType::Utf8));
        for e in &self.episodes {
            tasks.values().append_value(&e.task);
            tasks.append(true);
        }
        let zeros = || Arc::new(Int64Array::from(vec![0i64; n])) as ArrayRef;
        let mut fields = vec![
            Field::new("episode_index", DataType::Int64, true),
            Field::new("tasks", DataType::List(element(DataType::Utf8)), true),
            Field::new("length", DataType::Int64, true),
            Field::new("dataset_from_index", DataType::Int64, true),
            Field::new("dataset_to_index", DataType::Int64, true),
            Field::new("data/chunk_index", DataType::Int64, true),
            Field::new("data/file_index", DataType::Int64, true),
            Field::new("meta/episodes/chunk_index", DataType::Int64, true),
            Field::new("meta/episodes/file_index", DataType::Int64, true),
            Field::new("style_value", DataType::Float64, true),
            Field::new("style_label", DataType::Utf8, true),
            Field::new("style_measured", DataType::Float64, true),
            Field::new("seed", DataType::UInt64, true),
        ];
        let mut columns: Vec<ArrayRef> = vec![
            Arc::new(Int64Array::from_iter_values(0..n as i64)),
            Arc::new(tasks.finish()),
            Arc::new(Int64Array::from_iter_values(self.episodes.iter().map(|e| e.len() as i64))),
            Arc::new(Int64Array::from(from)),
            Arc::new(Int64Array::from(to)),
            zeros(),
            zeros(),
            zeros(),
            zeros(),
            Arc::new(Float64Array::from_iter_values(self.episodes.iter().map(|e| e.style_value))),
            Arc::new(StringArray::from_iter_values(self.episodes.iter().map(|e| e.style_label.as_str()))),
            Arc::new(Float64Array::from_iter(
                self.episodes.iter().map(|e| e.style_measured.is_finite().then_some(e.style_measured)),
            )),
            Arc::new(UInt64Array::from_iter_values(self.episodes.iter().map(|e| e.seed))),
        ];
        // The style axes of a dataset over several styles (`validate` checked that every episode
        // has them, in the order `meta.style_axes` names).
        for (a, axis) in self.meta.style_axes.iter().enumerate() {
            let name = &axis.name;
            fields.push(Field::new(format!("style_{name}_value"), DataType::Float64, true));
            fields.push(Field::new(format!("style_{name}_label"), DataType::Utf8, true));
            fields.push(Field::new(format!("style_{name}_measured"), DataType::Float64, true));
            columns.push(Arc::new(Float64Array::from_iter_values(self.episodes.iter().map(|e| e.axes[a].value))));
            columns
                .push(Arc::new(StringArray::from_iter_values(self.episodes.iter().map(|e| e.axes[a].label.as_str()))));
            columns.push(Arc::new(Float64Array::from_iter(
                self.episodes.iter().map(|e| e.axes[a].measured).map(|m| m.is_finite().then_some(m)),
            )));
        }
        // Per-episode statistics, flattened as LeRobot does: stats/<feature>/<stat>.
        let scalars = self.scalar_rows();
        let per_episode: Vec<BTreeMap<&str, FeatureStats>> = self
            .episodes
            .iter()
            .enumerate()
            .map(|(i, e)| {
                let vectors = VECTOR_FEATURES
                    .iter()
                    .filter_map(|f| FeatureStats::compute(Self::rows(e, f).iter()).map(|s| (*f, s)));
                let scalars =
                    scalars.iter().filter_map(|(f, rows)| FeatureStats::compute(rows[i].iter()).map(|s| (*f, s)));
                vectors.chain(scalars).collect()
            })
            .collect();
        for f in VECTOR_FEATURES.iter().chain(&SCALAR_COLUMNS) {
            for stat in ["min", "max", "mean", "std", "count", "q01", "q10", "q50", "q90", "q99"] {
                if stat == "count" {
                    // As lerobot writes it: a list of int64.
                    let item = element(DataType::Int64);
                    let values = per_episode
                        .iter()
                        .map(|m| Some(m[f].count.iter().map(|&x| Some(x as i64)).collect::<Vec<_>>()));
                    let list = ListArray::from_iter_primitive::<arrow_array::types::Int64Type, _, _>(values);
                    let list = renamed_child(list, item.clone());
                    fields.push(Field::new(format!("stats/{f}/{stat}"), DataType::List(item), true));
                    columns.push(Arc::new(list));
                    continue;
                }
                let item = element(DataType::Float64);
                let values = per_episode.iter().map(|m| {
                    let s = &m[f];
                    let v: Vec<Option<f64>> = match stat {
                        "min" => s.min.iter().map(|&x| Some(x)).collect(),
                        "max" => s.max.iter().map(|&x| Some(x)).collect(),
                        "mean" => s.mean.iter().map(|&x| Some(x)).collect(),
                        "std" => s.std.iter().map(|&x| Some(x)).collect(),
                        "q01" => s.q01.iter().map(|&x| Some(x)).collect(),
                        "q10" => s.q10.iter().map(|&x| Some(x)).collect(),
                        "q50" => s.q50.iter().map(|&x| Some(x)).collect(),
                        "q90" => s.q90.iter().map(|&x| Some(x)).collect(),
                        _ => s.q99.iter().map(|&x| Some(x)).collect(),
                    };
                    Some(v)
                });
                let list = ListArray::from_iter_primitive::<arrow_array::types::Float64Type, _, _>(values);
                let list = renamed_child(list, item.clone());
                fields.push(Field::new(format!("stats/{f}/{stat}"), DataType::List(item), true));
                columns.push(Arc::new(list));
            }
        }
        write_parquet(path, Schema::new(fields), vec![columns])
    }

    fn data_schema(&self) -> Schema {
        let mut fields: Vec<Field> =
            VECTOR_FEATURES.iter().zip(self.dims()).map(|(f, d)| Field::new(*f, fsl_type(d), true)).collect();
        fields.push(Field::new("timestamp", DataType::Float32, true));
        for k in ["frame_index", "episode_index", "index", "task_index"] {
            fields.push(Field::new(k, DataType::Int64, true));
        }
        // The feature types Hugging Face `datasets` reads a parquet file's columns as, stored
        // the way lerobot's writer stores them.
        let mut hf = serde_json::Map::new();
        for (f, d) in VECTOR_FEATURES.iter().zip(self.dims()) {
            hf.insert(
                f.to_string(),
                serde_json::json!({"feature": {"dtype": "float32", "_type": "Value"}, "length": d, "_type": "List"}),
            );
        }
        hf.insert("timestamp".into(), serde_json::json!({"dtype": "float32", "_type": "Value"}));
        for k in ["frame_index", "episode_index", "index", "task_index"] {
            hf.insert(k.into(), serde_json::json!({"dtype": "int64", "_type": "Value"}));
        }
        let hf = serde_json::json!({"info": {"features": hf}});
        Schema::new(fields).with_metadata(HashMap::from([("huggingface".to_string(), hf.to_string())]))
    }

    fn write_data(&self, path: &Path) -> Result<(), DataError> {
        let tasks = self.tasks();
        let mut groups = Vec::with_capacity(self.episodes.len());
        let mut global = 0i64;
        for e in &self.episodes {
            let n = e.len();
            let mut cols: Vec<ArrayRef> = Vec::new();
            for (f, d) in VECTOR_FEATURES.iter().zip(self.dims()) {
                let flat: Vec<f32> = Self::rows(e, f).iter().flatten().copied().collect();
                let values = Arc::new(Float32Array::from(flat));
                let list = FixedSizeListArray::try_new(item_field(), d as i32, values, None)
                    .map_err(|err| DataError::parquet(path, err))?;
                cols.push(Arc::new(list));
            }
            cols.push(Arc::new(Float32Array::from_iter_values((0..n).map(|t| timestamp(t, self.fps)))));
            cols.push(Arc::new(Int64Array::from_iter_values(0..n as i64)));
            cols.push(Arc::new(Int64Array::from(vec![e.index as i64; n])));
            cols.push(Arc::new(Int64Array::from_iter_values(global..global + n as i64)));
            let ti = tasks.iter().position(|t| *t == e.task).unwrap_or(0) as i64;
            cols.push(Arc::new(Int64Array::from(vec![ti; n])));
            global += n as i64;
            groups.push(cols);
        }
        write_parquet(path, self.data_schema(), groups)
    }

    /// Reads and validates a dataset written in this layout: every file is read whole (only
    /// regular files are opened), checked against the content hashes `info.json` records when it
    /// has them, then parsed by [`Dataset::parse`].
    pub fn read(dir: &Path) -> Result<Self, DataError> {
        let info = integrity::read_regular(&dir.join(INFO_PATH))?;
        let parsed: Option<Info> = serde_json::from_slice(&info).ok();
        let mut files: Vec<(&str, Vec<u8>)> = Vec::new();
        for rel in [TASKS_PATH, EPISODES_PATH, DATA_PATH] {
            files.push((rel, integrity::read_regular(&dir.join(rel))?));
        }
        if let Some(hashes) = parsed.as_ref().and_then(|i| i.tacstyle_sha256.as_ref()) {
            integrity::verify_hashes(dir, hashes, &files)?;
        }
        Self::parse(dir, &info, &files[0].1, &files[1].1, &files[2].1)
    }

    /// Parses and validates a dataset from the bytes of its files (`dir` only names them in
    /// errors). Never panics, whatever the bytes: the fuzz targets call it directly.
    #[allow(clippy::needless_range_loop)]
    pub fn parse(dir: &Path, info: &[u8], tasks: &[u8], episodes: &[u8], data: &[u8]) -> Result<Self, DataError> {
        let info_path = dir.join(INFO_PATH);
        let info: Info = serde_json::from_slice(info)
            .map_err(|e| DataError::Json { path: info_path.clone(), message: e.to_string() })?;
        if info.codebase_version != CODEBASE_VERSION {
            return Err(DataError::invalid(
                &info_path,
                format!("codebase_version is '{}', this reader supports '{CODEBASE_VERSION}'", info.codebase_version),
            ));
        }
        if info.fps == 0 {
            return Err(DataError::invalid(&info_path, "fps must be positive"));
        }
        let meta = info.tacstyle.clone().ok_or_else(|| DataError::missing(&info_path, "tacstyle"))?;
        if meta.task.is_none() {
            let names = base::Task::ALL.map(base::Task::name).join(" or ");
            return Err(DataError::invalid(&info_path, format!("tacstyle.task names no task (expected {names})")));
        }
        check_axis_names(&info_path, &meta.style_axes)?;

        let feature = |name: &str| -> Result<&FeatureInfo, DataError> {
            info.features.get(name).ok_or_else(|| DataError::missing(&info_path, &format!("features.{name}")))
        };
        let state_info = feature(STATE)?;
        let tactile_info = feature(TACTILE)?;
        let mut dims = Vec::new();
        for f in VECTOR_FEATURES {
            let fi = feature(f)?;
            if fi.shape.len() != 1 || fi.dtype != "float32" {
                return Err(DataError::Type {
                    path: info_path.clone(),
                    field: format!("features.{f}"),
                    expected: "float32 of shape [D]".into(),
                    got: format!("{} of shape {:?}", fi.dtype, fi.shape),
                });
            }
            if fi.shape[0] == 0 || fi.shape[0] > integrity::MAX_FEATURE_DIM {
                return Err(DataError::invalid(
                    &info_path,
                    format!(
                        "features.{f} has shape [{}]: a vector feature has 1 to {} entries",
                        fi.shape[0],
                        integrity::MAX_FEATURE_DIM
                    ),
                ));
            }
            dims.push(fi.shape[0]);
        }
        let names_of = |fi: &FeatureInfo, d: usize| -> Vec<String> {
            fi.names.clone().filter(|n| n.len() == d).unwrap_or_else(|| (0..d).map(|i| format!("dim_{i}")).collect())
        };
        let names = FeatureNames { state: names_of(state_info, dims[0]), tactile: names_of(tactile_info, dims[1]) };
        let expected_dims = [dims[0], dims[1], 3, dims[0], dims[0]];
        for ((f, d), e) in VECTOR_FEATURES.iter().zip(&dims).zip(expected_dims) {
            if *d != e {
                return Err(DataError::Shape {
                    path: info_path.clone(),
                    field: f.to_string(),
                    expected: vec![e],
                    got: vec![*d],
                });
            }
        }

        // Tasks.
        let tasks_path = dir.join(TASKS_PATH);
        let task_batches = read_parquet(&tasks_path, tasks)?;
        let mut tasks = BTreeMap::new();
        for b in &task_batches {
            let idx = column::<Int64Array>(&tasks_path, b, "task_index")?;
            let txt = column::<StringArray>(&tasks_path, b, "task")?;
            for i in 0..b.num_rows() {
                tasks.insert(idx.value(i), txt.value(i).to_string());
            }
        }

        // Episodes metadata.
        let ep_path = dir.join(EPISODES_PATH);
        let ep_batches = read_parquet(&ep_path, episodes)?;
        struct EpMeta {
            length: usize,
            style_value: f64,
            style_label: String,
            style_measured: f64,
            seed: u64,
            axes: Vec<base::StyleAxis>,
        }
        let axes_info = meta.style_axes.clone();
        let mut metas = Vec::new();
        for b in &ep_batches {
            let idx = column::<Int64Array>(&ep_path, b, "episode_index")?;
            let len = column::<Int64Array>(&ep_path, b, "length")?;
            let sv = column::<Float64Array>(&ep_path, b, "style_value")?;
            let sl = column::<StringArray>(&ep_path, b, "style_label")?;
            let sm = column_with_nulls::<Float64Array>(&ep_path, b, "style_measured")?;
            let seed = column::<UInt64Array>(&ep_path, b, "seed")?;
            let mut axis_columns = Vec::with_capacity(axes_info.len());
            for a in &axes_info {
                let name = &a.name;
                axis_columns.push((
                    column::<Float64Array>(&ep_path, b, &format!("style_{name}_value"))?,
                    column::<StringArray>(&ep_path, b, &format!("style_{name}_label"))?,
                    column_with_nulls::<Float64Array>(&ep_path, b, &format!("style_{name}_measured"))?,
                ));
            }
            for i in 0..b.num_rows() {
                if idx.value(i) != metas.len() as i64 {
                    return Err(DataError::invalid(
                        &ep_path,
                        format!(
                            "episode_index {} where {} was expected (indices must be contiguous from 0)",
                            idx.value(i),
                            metas.len()
                        ),
                    ));
                }
                if !sv.value(i).is_finite() {
                    return Err(DataError::invalid(
                        &ep_path,
                        format!(
                            "episode {}: style_value is {} (it must be a finite number)",
                            idx.value(i),
                            sv.value(i)
                        ),
                    ));
                }
                if len.value(i) <= 0 {
                    return Err(DataError::invalid(
                        &ep_path,
                        format!("episode {} has length {}", idx.value(i), len.value(i)),
                    ));
                }
                if let Some((a, (v, _, _))) =
                    axes_info.iter().zip(&axis_columns).find(|(_, c)| !c.0.value(i).is_finite())
                {
                    return Err(DataError::invalid(
                        &ep_path,
                        format!(
                            "episode {}: style_{}_value is {} (it must be a finite number)",
                            idx.value(i),
                            a.name,
                            v.value(i)
                        ),
                    ));
                }
                metas.push(EpMeta {
                    length: len.value(i) as usize,
                    style_value: sv.value(i),
                    style_label: sl.value(i).to_string(),
                    style_measured: if sm.is_null(i) { f64::NAN } else { sm.value(i) },
                    seed: seed.value(i),
                    axes: axes_info
                        .iter()
                        .zip(&axis_columns)
                        .map(|(a, (v, l, m))| base::StyleAxis {
                            name: a.name.clone(),
                            unit: a.unit.clone(),
                            value: v.value(i),
                            label: l.value(i).to_string(),
                            measured: if m.is_null(i) { f64::NAN } else { m.value(i) },
                        })
                        .collect(),
                });
            }
        }
        if metas.len() != info.total_episodes {
            return Err(DataError::invalid(
                &ep_path,
                format!("{} episodes, info.json says total_episodes = {}", metas.len(), info.total_episodes),
            ));
        }

        // Frames: the episodes' lengths are checked against the rows the data file really holds
        // before anything is allocated for them.
        let data_path = dir.join(DATA_PATH);
        let batches = read_parquet(&data_path, data)?;
        let rows: usize = batches.iter().map(RecordBatch::num_rows).sum();
        let mut claimed = 0usize;
        for (i, m) in metas.iter().enumerate() {
            claimed = claimed.saturating_add(m.length);
            if m.length > rows {
                return Err(DataError::invalid(
                    &ep_path,
                    format!("episode {i} has length {}, but {DATA_PATH} holds only {rows} frames", m.length),
                ));
            }
        }
        if claimed != rows {
            return Err(DataError::invalid(
                &ep_path,
                format!("the episodes' lengths add up to {claimed} frames, {DATA_PATH} holds {rows}"),
            ));
        }
        let mut episodes: Vec<Episode> = metas
            .iter()
            .enumerate()
            .map(|(i, m)| Episode {
                index: i,
                task: String::new(),
                style_value: m.style_value,
                style_label: m.style_label.clone(),
                style_measured: m.style_measured,
                seed: m.seed,
                axes: m.axes.clone(),
                state: Vec::with_capacity(m.length),
                tactile: Vec::with_capacity(m.length),
                grasp_pos: Vec::with_capacity(m.length),
                action: Vec::with_capacity(m.length),
                command: Vec::with_capacity(m.length),
                commanded: None,
            })
            .collect();
        let mut global = 0i64;
        for b in &batches {
            let mut vectors = Vec::new();
            for (f, d) in VECTOR_FEATURES.iter().zip(expected_dims) {
                vectors.push(vector_column(&data_path, b, f, d, global as usize)?);
            }
            let ts = column::<Float32Array>(&data_path, b, "timestamp")?;
            let fi = column::<Int64Array>(&data_path, b, "frame_index")?;
            let ei = column::<Int64Array>(&data_path, b, "episode_index")?;
            let gi = column::<Int64Array>(&data_path, b, "index")?;
            let ti = column::<Int64Array>(&data_path, b, "task_index")?;
            for r in 0..b.num_rows() {
                let row = global as usize;
                let e = ei.value(r);
                let ep = usize::try_from(e).ok().and_then(|e| episodes.get_mut(e)).ok_or_else(|| {
                    DataError::invalid(&data_path, format!("row {row}: episode_index {e} has no episode"))
                })?;
                if gi.value(r) != global {
                    return Err(DataError::invalid(
                        &data_path,
                        format!("row {row}: index {} is not {global}", gi.value(r)),
                    ));
                }
                if fi.value(r) != ep.len() as i64 {
                    return Err(DataError::invalid(
                        &data_path,
                        format!(
                            "row {row}: frame_index {} of episode {e} where {} was expected",
                            fi.value(r),
                            ep.len()
                        ),
                    ));
                }
                let expected_t = timestamp(ep.len(), info.fps);
                if (ts.value(r) - expected_t).abs() > 1e-4 {
                    return Err(DataError::invalid(
                        &data_path,
                        format!("row {row}: timestamp {} is not frame_index / fps = {expected_t}", ts.value(r)),
                    ));
                }
                let task = tasks.get(&ti.value(r)).ok_or_else(|| {
                    DataError::invalid(&data_path, format!("row {row}: task_index {} not in {TASKS_PATH}", ti.value(r)))
                })?;
                if ep.task.is_empty() {
                    ep.task = task.clone();
                }
                ep.state.push(vectors[0][r].clone());
                ep.tactile.push(vectors[1][r].clone());
                ep.grasp_pos.push(vectors[2][r].clone());
                ep.action.push(vectors[3][r].clone());
                ep.command.push(vectors[4][r].clone());
                global += 1;
            }
        }
        for (e, m) in episodes.iter().zip(&metas) {
            if e.len() != m.length {
                return Err(DataError::invalid(
                    &data_path,
                    format!("episode {} has {} frames, {EPISODES_PATH} says {}", e.index, e.len(), m.length),
                ));
            }
        }
        if global as usize != info.total_frames {
            return Err(DataError::invalid(
                &data_path,
                format!("{global} frames, info.json says total_frames = {}", info.total_frames),
            ));
        }
        let ds = Dataset {
            fps: info.fps,
            robot_type: info.robot_type.unwrap_or_default(),
            names,
            keys: FeatureKeys::default(),
            meta,
            episodes,
            recorded_commands: true,
        };
        for f in VECTOR_FEATURES {
            let names: &[String] = match f {
                STATE | ACTION | COMMAND => &ds.names.state,
                TACTILE => &ds.names.tactile,
                _ => &[],
            };
            integrity::check_ranges(&data_path, f, names, &ds.episodes, |e| Self::rows(e, f))?;
        }
        Ok(ds)
    }
}

/// The timestamp of frame `t`: an exact multiple of 1/fps, rounded once to float32.
pub fn timestamp(t: usize, fps: u32) -> f32 {
    (t as f64 / fps as f64) as f32
}

/// A list's child field as lerobot (pyarrow, Hugging Face `datasets`) names it.
fn element(t: DataType) -> Arc<Field> {
    Arc::new(Field::new("element", t, true))
}

/// The same list with its child field named as `field` is.
fn renamed_child(list: ListArray, field: Arc<Field>) -> ListArray {
    let (_, offsets, values, nulls) = list.into_parts();
    ListArray::new(field, offsets, values, nulls)
}

fn item_field() -> Arc<Field> {
    element(DataType::Float32)
}

fn fsl_type(d: usize) -> DataType {
    DataType::FixedSizeList(item_field(), d as i32)
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), DataError> {
    let mut text = serde_json::to_string_pretty(value)
        .map_err(|e| DataError::Json { path: path.into(), message: e.to_string() })?;
    text.push('\n');
    std::fs::write(path, text).map_err(|e| DataError::io(path, e))
}

fn write_parquet(path: &Path, schema: Schema, groups: Vec<Vec<ArrayRef>>) -> Result<(), DataError> {
    let schema = Arc::new(schema);
    let file = File::create(path).map_err(|e| DataError::io(path, e))?;
    let props = WriterProperties::builder().set_compression(Compression::SNAPPY).build();
    let mut writer =
        ArrowWriter::try_new(file, schema.clone(), Some(props)).map_err(|e| DataError::parquet(path, e))?;
    for cols in groups {
        let batch = RecordBatch::try_new(schema.clone(), cols).map_err(|e| DataError::parquet(path, e))?;
        writer.write(&batch).map_err(|e| DataError::parquet(path, e))?;
        // One row group per batch (per episode for the frame table).
        writer.flush().map_err(|e| DataError::parquet(path, e))?;
    }
    writer.close().map_err(|e| DataError::parquet(path, e))?;
    Ok(())
}

/// Reads a whole parquet file (a regular file only).
pub(crate) fn read_parquet_file(path: &Path) -> Result<Vec<RecordBatch>, DataError> {
    read_parquet(path, &integrity::read_regular(path)?)
}

/// Reads a whole parquet file from its bytes. The footer's column chunks are checked to lie
/// within the file before any is read, and the decoding runs guarded: the parquet crate asserts
/// on some malformed pages instead of returning an error, and such a file is an error here.
fn read_parquet(path: &Path, bytes: &[u8]) -> Result<Vec<RecordBatch>, DataError> {
    integrity::guarded(path, || {
        let builder = ParquetRecordBatchReaderBuilder::try_new(bytes::Bytes::copy_from_slice(bytes))
            .map_err(|e| DataError::parquet(path, e))?;
        let len = bytes.len() as i64;
        for (g, group) in builder.metadata().row_groups().iter().enumerate() {
            for c in group.columns() {
                let start = c.dictionary_page_offset().unwrap_or(c.data_page_offset());
                let size = c.compressed_size();
                if start < 0 || size < 0 || start.checked_add(size).is_none_or(|end| end > len) {
                    return Err(DataError::parquet(
                        path,
                        format!(
                            "row group {g}, column {}: bytes {start}..{start}+{size} lie outside the {len}-byte file",
                            c.column_path()
                        ),
                    ));
                }
            }
        }
        let reader = builder.build().map_err(|e| DataError::parquet(path, e))?;
        reader.collect::<Result<Vec<_>, _>>().map_err(|e| DataError::parquet(path, e))
    })
}

/// What an array type holds, in words (errors name no Rust types).
fn type_in_words<T: 'static>() -> &'static str {
    use std::any::TypeId;
    let t = TypeId::of::<T>();
    if t == TypeId::of::<Int64Array>() {
        "64-bit integers"
    } else if t == TypeId::of::<UInt64Array>() {
        "unsigned 64-bit integers"
    } else if t == TypeId::of::<Float64Array>() {
        "64-bit floats"
    } else if t == TypeId::of::<Float32Array>() {
        "32-bit floats"
    } else if t == TypeId::of::<StringArray>() {
        "text"
    } else if t == TypeId::of::<FixedSizeListArray>() {
        "a fixed-size list of 32-bit floats"
    } else {
        "another type"
    }
}

/// A column that must hold a value in every row (the fields are nullable, as lerobot writes them;
/// a null is an error, never a silent zero).
/// The names of a dataset's style axes: each usable in a column name, none twice.
fn check_axis_names(path: &Path, axes: &[StyleAxisInfo]) -> Result<(), DataError> {
    for (k, a) in axes.iter().enumerate() {
        if !base::StyleAxis::valid_name(&a.name) {
            return Err(DataError::invalid(
                path,
                format!("style axis name '{}': lowercase letters, digits and '_', a letter first", a.name),
            ));
        }
        if axes[..k].iter().any(|b| b.name == a.name) {
            return Err(DataError::invalid(path, format!("style axis '{}' is named twice", a.name)));
        }
    }
    Ok(())
}

fn column<'a, T: Array + 'static>(path: &Path, batch: &'a RecordBatch, name: &str) -> Result<&'a T, DataError> {
    let col = column_with_nulls::<T>(path, batch, name)?;
    if col.null_count() > 0 {
        return Err(DataError::invalid(path, format!("field '{name}' has {} missing values", col.null_count())));
    }
    Ok(col)
}

fn column_with_nulls<'a, T: Array + 'static>(
    path: &Path,
    batch: &'a RecordBatch,
    name: &str,
) -> Result<&'a T, DataError> {
    let col = batch.column_by_name(name).ok_or_else(|| DataError::missing(path, name))?;
    col.as_any().downcast_ref::<T>().ok_or_else(|| DataError::Type {
        path: path.into(),
        field: name.into(),
        expected: type_in_words::<T>().to_string(),
        got: col.data_type().to_string(),
    })
}

fn vector_column(
    path: &Path,
    batch: &RecordBatch,
    name: &str,
    dim: usize,
    first_row: usize,
) -> Result<Vec<Vec<f32>>, DataError> {
    let list = column::<FixedSizeListArray>(path, batch, name)?;
    let got = list.value_length() as usize;
    if got != dim {
        return Err(DataError::Shape { path: path.into(), field: name.into(), expected: vec![dim], got: vec![got] });
    }
    let values = list.values().as_any().downcast_ref::<Float32Array>().ok_or_else(|| DataError::Type {
        path: path.into(),
        field: name.into(),
        expected: "fixed_size_list<float32>".into(),
        got: list.data_type().to_string(),
    })?;
    if values.null_count() > 0 {
        return Err(DataError::invalid(path, format!("field '{name}' has {} missing entries", values.null_count())));
    }
    let mut out = Vec::with_capacity(list.len());
    for r in 0..list.len() {
        if list.is_null(r) {
            return Err(DataError::invalid(path, format!("field '{name}' is null at row {}", first_row + r)));
        }
        let start = list.value_offset_at(r);
        let row: Vec<f32> = (start..start + dim).map(|i| values.value(i)).collect();
        if let Some(&v) = row.iter().find(|v| !v.is_finite()) {
            return Err(DataError::NonFinite {
                path: path.into(),
                field: name.into(),
                row: first_row + r,
                value: v as f64,
            });
        }
        out.push(row);
    }
    Ok(out)
}
