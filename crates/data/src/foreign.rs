//! Datasets recorded elsewhere: the LeRobot v3 layout as lerobot itself writes it — every data
//! and episode file of every chunk, vectors as fixed-size or variable-length lists of float32 or
//! float64, integer and float columns of any width that holds the value, string or large string,
//! extra features and columns ignored, no TacStyle metadata — read into the same [`Dataset`] the
//! rest of the system trains on. The user names the features (`state_key`, `tactile_key`) and where
//! each episode's style comes from ([`StyleSource`]).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use arrow_array::{
    Array, FixedSizeListArray, Float32Array, Float64Array, Int16Array, Int32Array, Int64Array, Int8Array,
    LargeListArray, LargeStringArray, ListArray, RecordBatch, StringArray, StringViewArray, UInt16Array, UInt32Array,
    UInt64Array, UInt8Array,
};

use crate::episode::{recorded_targets, ActionSource, Episode, FeatureKeys, FeatureNames};
use crate::error::DataError;
use crate::integrity::{self, MAX_FEATURE_DIM};
use crate::lerobot::{read_parquet_file, Dataset, TacStyleInfo, EPISODES_DIR, INFO_PATH, TASKS_PATH};

/// Where each episode's style comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum StyleSource {
    /// Our per-episode columns (`style_value`, `style_label`) in the episodes files.
    Columns,
    /// Each episode's task sentence is its style label; the style value is the task's index in
    /// `meta/tasks.parquet` (a category, not an order: the latent orders the styles).
    Task,
    /// A side file: CSV with a header naming `episode_index` and `style_value` and/or
    /// `style_label`, or JSON lines / a JSON array of objects with those keys.
    File(PathBuf),
    /// A numeric column of the episodes files.
    Column(String),
}

/// What to read from a foreign dataset.
#[derive(Clone, Debug)]
pub struct ForeignOptions {
    pub state_key: String,
    /// `None`: read without tactile readings (a policy without tactile tokens).
    pub tactile_key: Option<String>,
    pub style: StyleSource,
    /// What the policy learns to predict: the next recorded state (default) or a recorded action.
    pub action: ActionSource,
    /// The simulated task the frames belong to (`wipe`, `fold`), for rollouts and evaluation;
    /// `None` leaves it unknown (training works, `rollout` says what is missing).
    pub task: Option<base::Task>,
}

impl Default for ForeignOptions {
    fn default() -> Self {
        Self {
            state_key: crate::STATE.into(),
            tactile_key: Some(crate::TACTILE.into()),
            style: StyleSource::Columns,
            action: ActionSource::NextState,
            task: None,
        }
    }
}

/// One episode's metadata as read.
struct EpisodeMeta {
    length: usize,
    tasks: Vec<String>,
    columns: BTreeMap<String, f64>,
    label: Option<String>,
}

/// Reads a LeRobot v3 dataset written by any writer (lerobot's own included).
pub fn read_lerobot(dir: &Path, opts: &ForeignOptions) -> Result<Dataset, DataError> {
    let info_path = dir.join(INFO_PATH);
    let info: serde_json::Value = serde_json::from_slice(&integrity::read_regular(&info_path)?)
        .map_err(|e| DataError::Json { path: info_path.clone(), message: e.to_string() })?;
    let version = info.get("codebase_version").and_then(|v| v.as_str()).unwrap_or("");
    if version != crate::CODEBASE_VERSION {
        return Err(DataError::invalid(
            &info_path,
            format!("codebase_version is '{version}', this reader supports '{}'", crate::CODEBASE_VERSION),
        ));
    }
    let fps = info.get("fps").and_then(|v| v.as_f64()).unwrap_or(0.0);
    if !((1.0..=10_000.0).contains(&fps) && fps.fract() == 0.0) {
        return Err(DataError::invalid(
            &info_path,
            format!("fps must be a whole number of frames per second, got {fps}"),
        ));
    }
    let features =
        info.get("features").and_then(|f| f.as_object()).ok_or_else(|| DataError::missing(&info_path, "features"))?;
    let feature = |key: &str| -> Result<(usize, Vec<String>), DataError> {
        let f = features.get(key).ok_or_else(|| {
            let vectors: Vec<&String> = features
                .iter()
                .filter(|(_, v)| v.get("shape").and_then(|s| s.as_array()).is_some_and(|s| s.len() == 1))
                .map(|(k, _)| k)
                .collect();
            DataError::invalid(&info_path, format!("no feature '{key}' (the vector features are {vectors:?})"))
        })?;
        let shape: Vec<u64> = f
            .get("shape")
            .and_then(|s| s.as_array())
            .map(|s| s.iter().filter_map(|d| d.as_u64()).collect())
            .unwrap_or_default();
        let dtype = f.get("dtype").and_then(|d| d.as_str()).unwrap_or("");
        if shape.len() != 1
            || !(1..=MAX_FEATURE_DIM as u64).contains(&shape[0])
            || !matches!(dtype, "float32" | "float64")
        {
            return Err(DataError::invalid(
                &info_path,
                format!("features.{key} is {dtype} of shape {shape:?}: a float vector of 1 to {MAX_FEATURE_DIM} entries is needed"),
            ));
        }
        let d = shape[0] as usize;
        // A list of names, or (as older lerobot datasets write them) an object holding one list
        // of them: {"motors": ["shoulder_pan", …]}.
        let list = |n: &serde_json::Value| {
            n.as_array().map(|n| n.iter().filter_map(|x| x.as_str().map(String::from)).collect::<Vec<_>>())
        };
        let names = f
            .get("names")
            .and_then(|n| match n.as_object() {
                Some(o) if o.len() == 1 => o.values().next().and_then(list),
                _ => list(n),
            })
            .filter(|n| n.len() == d)
            .unwrap_or_else(|| (0..d).map(|i| format!("{key}[{i}]")).collect());
        Ok((d, names))
    };
    let (state_dim, state_names) = feature(&opts.state_key)?;
    let (tactile_dim, tactile_names) = match &opts.tactile_key {
        Some(k) => feature(k).map_err(|e| match e {
            DataError::Invalid { path, message } => DataError::Invalid {
                path,
                message: format!(
                    "{message}; --tactile-key NAME reads another float vector feature as the touch readings, --tactile-key none trains a policy without tactile readings"
                ),
            },
            e => e,
        })?,
        None => (0, Vec::new()),
    };
    // The recorded action the policy learns from, when asked for: a vector of the state's size.
    let action_key = match &opts.action {
        ActionSource::NextState => None,
        ActionSource::Delta(k) | ActionSource::Absolute(k) => {
            let (d, _) = feature(k)?;
            if d != state_dim {
                return Err(DataError::invalid(
                    &info_path,
                    format!(
                        "features.{k} has {d} entries, the state '{}' {state_dim}: an action must be a step or a target of the state",
                        opts.state_key
                    ),
                ));
            }
            Some(k.as_str())
        }
    };

    // Tasks.
    let tasks_path = dir.join(TASKS_PATH);
    let mut tasks: BTreeMap<i64, String> = BTreeMap::new();
    for b in &read_parquet_file(&tasks_path)? {
        let idx = ints(&tasks_path, b, "task_index")?;
        let text = match strings(&tasks_path, b, "task") {
            Ok(t) => t,
            Err(_) => strings(&tasks_path, b, "__index_level_0__")?,
        };
        tasks.extend(idx.into_iter().zip(text));
    }

    // Episodes: every file under meta/episodes, in order.
    let mut metas: BTreeMap<i64, EpisodeMeta> = BTreeMap::new();
    let style_column = match &opts.style {
        StyleSource::Columns => Some("style_value".to_string()),
        StyleSource::Column(c) => Some(c.clone()),
        _ => None,
    };
    for rel in parquet_files(dir, EPISODES_DIR)? {
        let path = dir.join(&rel);
        for b in &read_parquet_file(&path)? {
            let idx = ints(&path, b, "episode_index")?;
            let len = ints(&path, b, "length")?;
            let ep_tasks = string_lists(&path, b, "tasks").unwrap_or_else(|_| vec![Vec::new(); b.num_rows()]);
            let style = match &style_column {
                Some(c) if b.column_by_name(c).is_some() => Some(floats(&path, b, c)?),
                _ => None,
            };
            let labels =
                if b.column_by_name("style_label").is_some() { Some(strings(&path, b, "style_label")?) } else { None };
            for r in 0..b.num_rows() {
                let length = usize::try_from(len[r])
                    .ok()
                    .filter(|&l| l > 0)
                    .ok_or_else(|| DataError::invalid(&path, format!("episode {} has length {}", idx[r], len[r])))?;
                let mut columns = BTreeMap::new();
                if let (Some(c), Some(s)) = (&style_column, &style) {
                    columns.insert(c.clone(), s[r]);
                }
                let meta = EpisodeMeta {
                    length,
                    tasks: ep_tasks[r].clone(),
                    columns,
                    label: labels.as_ref().map(|l| l[r].clone()),
                };
                if metas.insert(idx[r], meta).is_some() {
                    return Err(DataError::invalid(&path, format!("episode {} is listed twice", idx[r])));
                }
            }
        }
    }
    if metas.is_empty() {
        return Err(DataError::invalid(&dir.join(EPISODES_DIR), "no episodes"));
    }

    // Frames: every data file, in order; rows grouped by episode and checked against the
    // episodes' lengths before anything is allocated for them.
    type Row = (i64, Vec<f32>, Vec<f32>, i64, Option<Vec<f32>>);
    let mut frames: BTreeMap<i64, Vec<Row>> = BTreeMap::new();
    let mut rows_total = 0usize;
    for rel in parquet_files(dir, "data")? {
        let path = dir.join(&rel);
        for b in &read_parquet_file(&path)? {
            let ei = ints(&path, b, "episode_index")?;
            let fi = ints(&path, b, "frame_index")?;
            let ti = ints(&path, b, "task_index").unwrap_or_else(|_| vec![-1; b.num_rows()]);
            let states = vectors(&path, b, &opts.state_key, state_dim, rows_total)?;
            let tactile = match &opts.tactile_key {
                Some(k) => vectors(&path, b, k, tactile_dim, rows_total)?,
                None => vec![Vec::new(); b.num_rows()],
            };
            let mut actions = match action_key {
                Some(k) => vectors(&path, b, k, state_dim, rows_total)?.into_iter().map(Some).collect(),
                None => vec![None; b.num_rows()],
            };
            for (r, (s, t)) in states.into_iter().zip(tactile).enumerate() {
                let m = metas.get(&ei[r]).ok_or_else(|| {
                    DataError::invalid(&path, format!("row {}: episode_index {} has no episode", rows_total + r, ei[r]))
                })?;
                let list = frames.entry(ei[r]).or_default();
                if list.len() >= m.length {
                    return Err(DataError::invalid(
                        &path,
                        format!("episode {} has more frames than its length {}", ei[r], m.length),
                    ));
                }
                list.push((fi[r], s, t, ti[r], actions[r].take()));
            }
            rows_total += b.num_rows();
        }
    }

    // Styles.
    let side = match &opts.style {
        StyleSource::File(p) => Some(read_style_file(p)?),
        _ => None,
    };
    let mut episodes = Vec::with_capacity(metas.len());
    for (position, (&index, m)) in metas.iter().enumerate() {
        let mut rows = frames.remove(&index).unwrap_or_default();
        rows.sort_by_key(|r| r.0);
        if rows.len() != m.length || rows.iter().enumerate().any(|(t, r)| r.0 != t as i64) {
            return Err(DataError::invalid(
                &dir.join("data"),
                format!(
                    "episode {index}: {} frames with frame_index 0..{} expected, {} found",
                    m.length,
                    m.length,
                    rows.len()
                ),
            ));
        }
        let task_text = m
            .tasks
            .first()
            .cloned()
            .or_else(|| rows.first().and_then(|r| tasks.get(&r.3).cloned()))
            .unwrap_or_default();
        let task_index = tasks.iter().find(|(_, t)| **t == task_text).map(|(i, _)| *i);
        let missing = |what: &str| {
            DataError::invalid(
                &dir.join(EPISODES_DIR),
                format!(
                    "episode {index} has no {what}: pass --style-from task, --style-file FILE or --style-column NAME"
                ),
            )
        };
        let (style_value, style_label) = match &opts.style {
            StyleSource::Columns | StyleSource::Column(_) => {
                let c = style_column.as_deref().unwrap_or("style_value");
                let v = *m.columns.get(c).ok_or_else(|| missing(&format!("style column '{c}'")))?;
                (v, m.label.clone().unwrap_or_else(|| format!("{c} {v}")))
            }
            StyleSource::Task => {
                // An episode recorded over several tasks has no one style to read from them.
                // (The frames' distinct task indices first: no string per frame.)
                let indices: BTreeSet<i64> = rows.iter().map(|r| r.3).collect();
                let mut several: BTreeSet<&str> = m.tasks.iter().map(String::as_str).collect();
                several.extend(indices.iter().filter_map(|i| tasks.get(i)).map(String::as_str));
                if several.len() > 1 {
                    let quoted: Vec<String> = several.iter().take(4).map(|t| format!("\"{t}\"")).collect();
                    return Err(DataError::invalid(
                        &dir.join(EPISODES_DIR),
                        format!(
                            "episode {index} holds frames of {} tasks ({}{}): --style-from task needs one task \
                             sentence per episode; give its style with --style-file FILE or --style-column NAME",
                            several.len(),
                            quoted.join(", "),
                            if several.len() > 4 { ", …" } else { "" }
                        ),
                    ));
                }
                let i = task_index.ok_or_else(|| missing("task sentence"))?;
                (i as f64, task_text.clone())
            }
            StyleSource::File(p) => {
                let (v, l) = side
                    .as_ref()
                    .and_then(|s| s.get(&index))
                    .cloned()
                    .ok_or_else(|| DataError::invalid(p, format!("no style for episode {index}")))?;
                let v = match (v, task_index) {
                    (Some(v), _) => v,
                    (None, Some(i)) => i as f64,
                    (None, None) => return Err(DataError::invalid(p, format!("episode {index}: no style value"))),
                };
                (v, l.unwrap_or_else(|| if task_text.is_empty() { format!("style {v}") } else { task_text.clone() }))
            }
        };
        if !style_value.is_finite() {
            return Err(DataError::invalid(
                &dir.join(EPISODES_DIR),
                format!("episode {index}: style value {style_value}"),
            ));
        }
        let recorded: Option<Vec<Vec<f32>>> = rows.iter().map(|r| r.4.clone()).collect();
        let (state, tactile): (Vec<Vec<f32>>, Vec<Vec<f32>>) = rows.into_iter().map(|r| (r.1, r.2)).unzip();
        let n = state.len();
        // The step each frame learns, and the state it commands when a recorded action says so.
        let step = |target: &[f32], s: &[f32]| -> Vec<f32> { target.iter().zip(s).map(|(a, b)| a - b).collect() };
        let (action, commanded): (Vec<Vec<f32>>, Option<Vec<Vec<f32>>>) = match recorded {
            Some(a) => {
                let (steps, c) = recorded_targets(a, &state, matches!(opts.action, ActionSource::Delta(_)));
                (steps, Some(c))
            }
            None => ((0..n).map(|t| step(&state[(t + 1).min(n - 1)], &state[t])).collect(), None),
        };
        episodes.push(Episode {
            index: position,
            task: task_text,
            style_value,
            style_label,
            style_measured: f64::NAN,
            seed: index as u64,
            axes: Vec::new(),
            command: commanded.clone().unwrap_or_else(|| state.clone()),
            grasp_pos: Vec::new(),
            state,
            tactile,
            action,
            commanded,
        });
    }
    // With a simulated task, the unit rollouts are measured in (what `sweep` and `eval` report).
    // Task sentences stay categories whatever the task.
    let sim_unit = opts.task.filter(|_| opts.style != StyleSource::Task).map(|t| t.style_unit().to_string());
    let style_unit = sim_unit.unwrap_or_else(|| match &opts.style {
        StyleSource::Columns => "style_value".to_string(),
        StyleSource::Column(c) => c.clone(),
        StyleSource::Task => "task sentence (category: the task's index)".to_string(),
        StyleSource::File(p) => format!("style value from {}", p.display()),
    });
    let ds = Dataset {
        fps: fps as u32,
        robot_type: info.get("robot_type").and_then(|r| r.as_str()).unwrap_or("").to_string(),
        names: FeatureNames { state: state_names, tactile: tactile_names },
        keys: FeatureKeys {
            state: opts.state_key.clone(),
            tactile: opts.tactile_key.clone(),
            action: opts.action.clone(),
        },
        meta: TacStyleInfo { task: opts.task, style_unit, seed: 0, style_axes: Vec::new() },
        episodes,
        recorded_commands: false,
    };
    let data_dir = dir.join("data");
    integrity::check_ranges(&data_dir, &opts.state_key, &ds.names.state, &ds.episodes, |e| &e.state)?;
    if let Some(k) = &opts.tactile_key {
        integrity::check_ranges(&data_dir, k, &ds.names.tactile, &ds.episodes, |e| &e.tactile)?;
    }
    if let Some(k) = action_key {
        integrity::check_ranges(&data_dir, k, &ds.names.state, &ds.episodes, |e| {
            e.commanded.as_deref().unwrap_or(&[])
        })?;
    }
    Ok(ds)
}

/// The `.parquet` files under `dir/sub`, sorted (chunk, then file).
fn parquet_files(dir: &Path, sub: &str) -> Result<Vec<PathBuf>, DataError> {
    let root = dir.join(sub);
    let files: Vec<PathBuf> = integrity::dataset_files(&root)?
        .into_iter()
        .filter(|f| f.extension().is_some_and(|e| e == "parquet"))
        .map(|f| Path::new(sub).join(f))
        .collect();
    if files.is_empty() {
        return Err(DataError::invalid(&root, "holds no parquet files"));
    }
    Ok(files)
}

fn get<'a>(path: &Path, b: &'a RecordBatch, name: &str) -> Result<&'a dyn Array, DataError> {
    b.column_by_name(name).map(|c| c.as_ref()).ok_or_else(|| DataError::missing(path, name))
}

fn type_error(path: &Path, name: &str, expected: &str, got: &dyn Array) -> DataError {
    DataError::Type {
        path: path.into(),
        field: name.into(),
        expected: expected.into(),
        got: got.data_type().to_string(),
    }
}

/// An integer column of any width (values that do not fit an i64 are an error).
fn ints(path: &Path, b: &RecordBatch, name: &str) -> Result<Vec<i64>, DataError> {
    let c = get(path, b, name)?;
    if c.null_count() > 0 {
        return Err(DataError::invalid(path, format!("field '{name}' has empty values")));
    }
    let a = c.as_any();
    macro_rules! try_int {
        ($($t:ty),*) => {$(
            if let Some(x) = a.downcast_ref::<$t>() {
                return x.values().iter().map(|&v| i64::try_from(v).map_err(|_| DataError::invalid(path, format!("field '{name}' holds {v}, too large")))).collect();
            }
        )*};
    }
    try_int!(Int64Array, Int32Array, Int16Array, Int8Array, UInt64Array, UInt32Array, UInt16Array, UInt8Array);
    Err(type_error(path, name, "an integer", c))
}

/// A float column (float32 or float64).
fn floats(path: &Path, b: &RecordBatch, name: &str) -> Result<Vec<f64>, DataError> {
    let c = get(path, b, name)?;
    if c.null_count() > 0 {
        return Err(DataError::invalid(path, format!("field '{name}' has empty values")));
    }
    if let Some(x) = c.as_any().downcast_ref::<Float64Array>() {
        return Ok(x.values().to_vec());
    }
    if let Some(x) = c.as_any().downcast_ref::<Float32Array>() {
        return Ok(x.values().iter().map(|&v| v as f64).collect());
    }
    ints(path, b, name)
        .map(|v| v.into_iter().map(|x| x as f64).collect())
        .map_err(|_| type_error(path, name, "a number", c))
}

fn string_values(path: &Path, name: &str, c: &dyn Array) -> Result<Vec<String>, DataError> {
    let a = c.as_any();
    if let Some(x) = a.downcast_ref::<StringArray>() {
        return Ok((0..x.len()).map(|i| x.value(i).to_string()).collect());
    }
    if let Some(x) = a.downcast_ref::<LargeStringArray>() {
        return Ok((0..x.len()).map(|i| x.value(i).to_string()).collect());
    }
    if let Some(x) = a.downcast_ref::<StringViewArray>() {
        return Ok((0..x.len()).map(|i| x.value(i).to_string()).collect());
    }
    Err(type_error(path, name, "text", c))
}

fn strings(path: &Path, b: &RecordBatch, name: &str) -> Result<Vec<String>, DataError> {
    string_values(path, name, get(path, b, name)?)
}

/// A list-of-strings column (episodes' `tasks`).
fn string_lists(path: &Path, b: &RecordBatch, name: &str) -> Result<Vec<Vec<String>>, DataError> {
    let c = get(path, b, name)?;
    let rows = |n: usize, value: &dyn Fn(usize) -> std::sync::Arc<dyn Array>| -> Result<Vec<Vec<String>>, DataError> {
        (0..n).map(|i| string_values(path, name, value(i).as_ref())).collect()
    };
    if let Some(x) = c.as_any().downcast_ref::<ListArray>() {
        return rows(x.len(), &|i| x.value(i));
    }
    if let Some(x) = c.as_any().downcast_ref::<LargeListArray>() {
        return rows(x.len(), &|i| x.value(i));
    }
    Err(type_error(path, name, "a list of text", c))
}

/// A vector column stored as a fixed-size or variable-length list of float32 or float64, each
/// row `dim` long.
fn vectors(path: &Path, b: &RecordBatch, name: &str, dim: usize, first_row: usize) -> Result<Vec<Vec<f32>>, DataError> {
    let c = get(path, b, name)?;
    let a = c.as_any();
    let (values, offsets): (&dyn Array, Vec<(usize, usize)>) = if let Some(x) = a.downcast_ref::<FixedSizeListArray>() {
        let w = x.value_length() as usize;
        (x.values().as_ref(), (0..x.len()).map(|i| (x.value_offset_at(i), w)).collect())
    } else if let Some(x) = a.downcast_ref::<ListArray>() {
        let o = x.value_offsets();
        (x.values().as_ref(), (0..x.len()).map(|i| (o[i] as usize, (o[i + 1] - o[i]) as usize)).collect())
    } else if let Some(x) = a.downcast_ref::<LargeListArray>() {
        let o = x.value_offsets();
        (x.values().as_ref(), (0..x.len()).map(|i| (o[i] as usize, (o[i + 1] - o[i]) as usize)).collect())
    } else {
        return Err(type_error(path, name, "a list of floats", c));
    };
    let read: Box<dyn Fn(usize) -> f32> = if let Some(v) = values.as_any().downcast_ref::<Float32Array>() {
        let v = v.clone();
        Box::new(move |i| v.value(i))
    } else if let Some(v) = values.as_any().downcast_ref::<Float64Array>() {
        let v = v.clone();
        Box::new(move |i| v.value(i) as f32)
    } else {
        return Err(type_error(path, name, "a list of floats", c));
    };
    let total = values.len();
    let mut out = Vec::with_capacity(offsets.len());
    for (r, (start, len)) in offsets.into_iter().enumerate() {
        let row = first_row + r;
        if c.is_null(r) {
            return Err(DataError::invalid(path, format!("field '{name}' is empty at row {row}")));
        }
        if len != dim || start + len > total {
            return Err(DataError::Shape {
                path: path.into(),
                field: name.into(),
                expected: vec![dim],
                got: vec![len],
            });
        }
        let v: Vec<f32> = (start..start + len).map(&read).collect();
        if let Some(&x) = v.iter().find(|x| !x.is_finite()) {
            return Err(DataError::NonFinite { path: path.into(), field: name.into(), row, value: x as f64 });
        }
        out.push(v);
    }
    Ok(out)
}

/// Per episode index: the style value and/or label a side file gives.
pub type StyleTable = BTreeMap<i64, (Option<f64>, Option<String>)>;

/// A side file of styles: episode index → (value, label).
pub fn read_style_file(path: &Path) -> Result<StyleTable, DataError> {
    let text =
        String::from_utf8(integrity::read_regular(path)?).map_err(|_| DataError::invalid(path, "is not UTF-8 text"))?;
    let mut out = BTreeMap::new();
    let trimmed = text.trim_start();
    let value_of = |v: &serde_json::Value, line: usize| -> Result<(i64, Option<f64>, Option<String>), DataError> {
        let i = v
            .get("episode_index")
            .and_then(|x| x.as_i64())
            .ok_or_else(|| DataError::invalid(path, format!("entry {line}: no integer episode_index")))?;
        let val = v.get("style_value").and_then(|x| x.as_f64());
        let label = v.get("style_label").and_then(|x| x.as_str()).map(String::from);
        if val.is_none() && label.is_none() {
            return Err(DataError::invalid(path, format!("entry {line}: neither style_value nor style_label")));
        }
        Ok((i, val, label))
    };
    if trimmed.starts_with('[') || trimmed.starts_with('{') {
        let entries: Vec<serde_json::Value> = if trimmed.starts_with('[') {
            serde_json::from_str(trimmed).map_err(|e| DataError::Json { path: path.into(), message: e.to_string() })?
        } else {
            trimmed
                .lines()
                .filter(|l| !l.trim().is_empty())
                .map(|l| {
                    serde_json::from_str(l).map_err(|e| DataError::Json { path: path.into(), message: e.to_string() })
                })
                .collect::<Result<_, _>>()?
        };
        for (n, e) in entries.iter().enumerate() {
            let (i, v, l) = value_of(e, n + 1)?;
            out.insert(i, (v, l));
        }
        return Ok(out);
    }
    // CSV with a header.
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<String> = lines.next().unwrap_or("").split(',').map(|h| h.trim().to_string()).collect();
    let col = |n: &str| header.iter().position(|h| h == n);
    let ei =
        col("episode_index").ok_or_else(|| DataError::invalid(path, "the header names no episode_index column"))?;
    let (vi, li) = (col("style_value"), col("style_label"));
    if vi.is_none() && li.is_none() {
        return Err(DataError::invalid(path, "the header names neither style_value nor style_label"));
    }
    for (n, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let at = |k: usize| cells.get(k).copied().unwrap_or("");
        let i: i64 = at(ei)
            .parse()
            .map_err(|_| DataError::invalid(path, format!("line {}: episode_index '{}'", n + 2, at(ei))))?;
        let v = match vi {
            Some(k) => Some(
                at(k)
                    .parse::<f64>()
                    .map_err(|_| DataError::invalid(path, format!("line {}: style_value '{}'", n + 2, at(k))))?,
            ),
            None => None,
        };
        let l = li.map(|k| at(k).to_string()).filter(|s| !s.is_empty());
        out.insert(i, (v, l));
    }
    Ok(out)
}
