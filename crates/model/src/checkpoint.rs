//! The checkpoint folder: `model.safetensors`, `config.json`, `normalization.json`,
//! `latents.json`, plus `training_state.json` and `optimizer.bin` for `--resume`. Every file is
//! written to a temporary name and renamed into place.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::{Method, Preset};
use crate::prep::Normalization;
use crate::ModelError;

pub const MODEL_FILE: &str = "model.safetensors";
pub const CONFIG_FILE: &str = "config.json";
pub const NORMALIZATION_FILE: &str = "normalization.json";
pub const LATENTS_FILE: &str = "latents.json";
pub const STATE_FILE: &str = "training_state.json";
pub const OPTIMIZER_FILE: &str = "optimizer.bin";
/// The z → style map measured after training (`tacstyle sweep`).
pub const SWEEP_FILE: &str = "sweep.json";

/// `config.json`: everything needed to rebuild and judge the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckpointConfig {
    pub format: String,
    pub method: Method,
    pub seed: u64,
    pub preset: Preset,
    /// λ of the proportionality loss in the paper's (the reference's) units, as in the preset
    /// (0 for ours-p and the baselines).
    pub lambda_prop: f64,
    /// The λ the loss was computed with: `lambda_prop / bc_scale` (see `bc_scale`).
    #[serde(default)]
    pub lambda_prop_internal: f64,
    /// Our BC term times this is the reference's (`Normalization::bc_scale`: the mean squared
    /// action scale, since our actions are divided by their per-dimension std).
    #[serde(default = "one")]
    pub bc_scale: f64,
    /// The simulated task the policy acts in; `unknown` (none) for frames from elsewhere.
    #[serde(with = "base::optional_task")]
    pub task: Option<base::Task>,
    pub style_unit: String,
    pub state_dim: usize,
    pub tactile_dim: usize,
    pub state_names: Vec<String>,
    pub tactile_names: Vec<String>,
    /// The dataset features the policy reads and learns from (left out for our own names: the
    /// observation `observation.state`/`observation.tactile`, the target the next state).
    #[serde(default, skip_serializing_if = "data::FeatureKeys::is_default")]
    pub features: data::FeatureKeys,
    /// Padded training sequence length and the longest demonstration.
    pub seq_len: usize,
    pub max_frames: usize,
    /// Policy steps of a rollout (the training horizon: no step is out of distribution).
    pub rollout_steps: usize,
    pub fps: u32,
    /// SHA-256 over the dataset's files.
    pub dataset_fingerprint: String,
    pub dataset_episodes: usize,
    /// Baselines only: how the style token is conditioned on text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub text: Option<TextConditioning>,
}

fn one() -> f64 {
    1.0
}

/// A baseline's text conditioning: the frozen encoder, and which styles carried labels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TextConditioning {
    /// Encoder description (folder name, layers, dims).
    pub encoder: String,
    /// Embedding size (the style token's input size).
    pub dim: usize,
    /// Number of labelled styles (5, 3 or 2 in the paper).
    pub labels: usize,
    /// The labelled styles and the labels their trajectories were given.
    pub labelled: Vec<LabelledStyle>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LabelledStyle {
    pub style_value: f64,
    pub labels: Vec<String>,
}

/// One training demonstration's latent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DemoLatent {
    pub episode: usize,
    pub style_value: f64,
    pub style_label: String,
    pub z: Vec<f64>,
    /// A dataset over several styles: the value asked on each axis (`Latents::axes`' order).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub axes: Vec<f64>,
}

/// Per-style mean latent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StyleLatent {
    pub style_value: f64,
    pub style_label: String,
    pub mean_z: Vec<f64>,
}

/// `latents.json`: z of every training demonstration (encoder in eval mode) and the range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Latents {
    /// Range of the first latent dimension.
    pub z_min: f64,
    pub z_max: f64,
    /// Labels and style values of the demonstrations at each end of the range.
    pub z_min_label: String,
    pub z_max_label: String,
    pub z_min_style: f64,
    pub z_max_style: f64,
    /// Range per latent dimension.
    pub z_min_all: Vec<f64>,
    pub z_max_all: Vec<f64>,
    pub styles: Vec<StyleLatent>,
    pub demos: Vec<DemoLatent>,
    /// Learned β of the proportionality loss.
    pub beta: f64,
    /// The label-free calibration of the style axis measured on this model (`tacstyle sweep`),
    /// used by every reasoner unless `--calibration none`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<AxisCalibration>,
    /// A latent over several named styles: one axis per dimension of z, in order (empty for one
    /// style; then the fields above describe the one axis).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub axes: Vec<LatentAxis>,
}

/// One named style axis of a latent over several styles: z's dimension `dim`, its range over
/// the training demonstrations and the demonstrations at its two ends, as `Latents` gives them
/// for a one-style latent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LatentAxis {
    /// The style's name in the dataset (`height`, `speed`) and its unit.
    pub name: String,
    pub unit: String,
    pub dim: usize,
    pub z_min: f64,
    pub z_max: f64,
    /// Label and value on this axis of the demonstrations with the lowest and highest z here.
    pub z_min_label: String,
    pub z_max_label: String,
    pub z_min_style: f64,
    pub z_max_style: f64,
    /// Per value demonstrated on this axis: its label and the mean z (every dimension).
    pub styles: Vec<StyleLatent>,
    /// Learned β of this axis's proportionality term.
    pub beta: f64,
    /// The label-free calibration of this axis, when one was measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<AxisCalibration>,
}

/// A monotone map from the position along the style axis (0 at `z_min`, 1 at `z_max`) to z,
/// linear between the knots.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisCalibration {
    /// How it was measured (e.g. "trajectory distance along an 11-point z sweep").
    pub method: String,
    /// Strictly increasing, within [z_min, z_max] (from one end to the other, or from the
    /// extreme styles' mean z when the demonstrated style groups are knots).
    pub z: Vec<f64>,
    /// Strictly increasing, from 0 to 1.
    pub position: Vec<f64>,
}

/// Progress of a training run, for `--resume`. It is the commit record of the run: written last
/// (atomically) at every checkpoint, it names the snapshot folder it belongs to and the SHA-256 of
/// that snapshot's files, so a kill at any moment leaves either the old record with its intact
/// snapshot or the new one with its own.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainingState {
    pub epochs_done: usize,
    pub epochs_total: usize,
    pub finished: bool,
    /// Parameter ids in visiting order (the optimizer state is keyed by them).
    pub param_ids: Vec<u64>,
    /// The snapshot to resume from (absent once finished, and in checkpoints of older versions,
    /// which kept `model.safetensors` and `optimizer.bin` at the top).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub snapshot: Option<Snapshot>,
}

/// A resumable snapshot: `resume/epoch-NNNNNN/` with the weights and the optimizer state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// Folder relative to the checkpoint (`resume/epoch-000007`).
    pub dir: String,
    pub model_sha256: String,
    pub optimizer_sha256: String,
}

/// Folder of the resumable snapshots inside a checkpoint.
pub const RESUME_DIR: &str = "resume";

/// [`base::write_atomic`] with the error in this crate's terms.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ModelError> {
    base::write_atomic(path, bytes).map_err(|e| ModelError::io(path, e))
}

pub fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), ModelError> {
    let mut text =
        serde_json::to_string_pretty(value).map_err(|e| ModelError::Checkpoint(format!("{}: {e}", path.display())))?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

pub fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::io(path, e))?;
    serde_json::from_str(&text).map_err(|e| ModelError::Checkpoint(format!("{}: {e}", path.display())))
}

/// SHA-256 over a dataset folder's regular files (sorted by path; directory links not followed).
pub fn fingerprint(dir: &Path) -> Result<String, ModelError> {
    data::fingerprint(dir).map_err(|e| ModelError::Data(e.to_string()))
}

/// Largest `safetensors` header we read (ours are a few kB).
const MAX_SAFETENSORS_HEADER: u64 = 16 << 20;

/// Checks a `safetensors` file's framing before anything is allocated from it: the header's
/// length within the file, every tensor's offsets within the data and consistent with its dtype
/// and shape.
pub fn check_safetensors(path: &Path) -> Result<(), ModelError> {
    use std::io::Read;
    let bad = |m: String| ModelError::Checkpoint(format!("{}: {m}", path.display()));
    let meta = std::fs::metadata(path).map_err(|e| ModelError::io(path, e))?;
    if !meta.is_file() {
        return Err(bad("is not a regular file".into()));
    }
    let size = meta.len();
    let mut f = std::fs::File::open(path).map_err(|e| ModelError::io(path, e))?;
    let mut len = [0u8; 8];
    f.read_exact(&mut len).map_err(|_| bad("shorter than a safetensors header".into()))?;
    let n = u64::from_le_bytes(len);
    header_fits(n, size).map_err(bad)?;
    let mut header = vec![0u8; n as usize];
    f.read_exact(&mut header).map_err(|e| ModelError::io(path, e))?;
    check_safetensors_header(&header, size - 8 - n).map_err(bad)
}

/// A header of `n` bytes fits a file of `size` bytes (which holds at least the 8-byte length).
fn header_fits(n: u64, size: u64) -> Result<(), String> {
    if n > MAX_SAFETENSORS_HEADER || n > size - 8 {
        return Err(format!("header length {n} does not fit the file ({size} bytes)"));
    }
    Ok(())
}

/// [`check_safetensors`] on a file's bytes in memory.
pub fn check_safetensors_bytes(bytes: &[u8]) -> Result<(), String> {
    let Some(len) = bytes.get(..8) else { return Err("shorter than a safetensors header".into()) };
    let n = u64::from_le_bytes(len.try_into().map_err(|_| "shorter than a safetensors header")?);
    let size = bytes.len() as u64;
    header_fits(n, size)?;
    check_safetensors_header(&bytes[8..8 + n as usize], size - 8 - n)
}

/// The header part of [`check_safetensors`]: JSON, offsets within `data_len`, sizes consistent.
pub fn check_safetensors_header(header: &[u8], data_len: u64) -> Result<(), String> {
    let v: serde_json::Value = serde_json::from_slice(header).map_err(|e| format!("header is not JSON: {e}"))?;
    let obj = v.as_object().ok_or("header is not a JSON object")?;
    for (name, t) in obj {
        if name == "__metadata__" {
            continue;
        }
        let dtype = t.get("dtype").and_then(|d| d.as_str()).ok_or(format!("tensor {name}: no dtype"))?;
        let width: u64 = match dtype {
            "F64" | "I64" | "U64" => 8,
            "F32" | "I32" | "U32" => 4,
            "F16" | "BF16" | "I16" | "U16" => 2,
            "I8" | "U8" | "BOOL" => 1,
            other => return Err(format!("tensor {name}: unsupported dtype {other}")),
        };
        let shape = t.get("shape").and_then(|s| s.as_array()).ok_or(format!("tensor {name}: no shape"))?;
        let mut count: u64 = 1;
        for d in shape {
            let d = d.as_u64().ok_or(format!("tensor {name}: shape entries must be non-negative integers"))?;
            count = count.checked_mul(d).ok_or(format!("tensor {name}: shape {shape:?} overflows"))?;
        }
        let off = t.get("data_offsets").and_then(|o| o.as_array()).ok_or(format!("tensor {name}: no data_offsets"))?;
        let (Some(a), Some(b)) = (off.first().and_then(|x| x.as_u64()), off.get(1).and_then(|x| x.as_u64())) else {
            return Err(format!("tensor {name}: data_offsets must be two integers"));
        };
        if off.len() != 2 || a > b || b > data_len {
            return Err(format!("tensor {name}: data_offsets [{a}, {b}] outside the {data_len} bytes of data"));
        }
        if count.checked_mul(width) != Some(b - a) {
            return Err(format!("tensor {name}: {} bytes for {count} values of {dtype}", b - a));
        }
    }
    Ok(())
}

/// Loads `path` into `net`: the file's framing checked first, then every tensor the network has
/// must be in the file and every tensor in the file must be used (a checkpoint whose
/// `config.json` says fewer layers than its weights hold is refused, not silently truncated).
pub fn load_weights(net: &mut crate::net::TacStyleNet, path: &Path) -> Result<(), ModelError> {
    use burn::store::{ModuleSnapshot, SafetensorsStore};
    check_safetensors(path)?;
    let mut store = SafetensorsStore::from_file(path);
    let r = net.load_from(&mut store).map_err(|e| ModelError::Checkpoint(format!("{}: {e:?}", path.display())))?;
    let list = |v: &[String]| v.iter().take(5).cloned().collect::<Vec<_>>().join(", ");
    if !r.errors.is_empty() {
        return Err(ModelError::Checkpoint(format!("{}: {:?}", path.display(), r.errors)));
    }
    if !r.missing.is_empty() {
        let names: Vec<String> = r.missing.iter().map(|(p, _)| p.clone()).collect();
        return Err(ModelError::Checkpoint(format!(
            "{}: {} tensors the model needs are missing (e.g. {}): the weights do not match config.json",
            path.display(),
            names.len(),
            list(&names)
        )));
    }
    if !r.unused.is_empty() {
        return Err(ModelError::Checkpoint(format!(
            "{}: {} tensors are not part of the model config.json describes (e.g. {}): the weights do not match it",
            path.display(),
            r.unused.len(),
            list(&r.unused)
        )));
    }
    Ok(())
}

fn from_json<T: for<'de> Deserialize<'de>>(dir: &Path, file: &str, bytes: &[u8]) -> Result<T, ModelError> {
    serde_json::from_slice(bytes).map_err(|e| ModelError::Checkpoint(format!("{}: {e}", dir.join(file).display())))
}

/// Largest JSON file of a checkpoint read (ours are kilobytes).
const MAX_JSON_BYTES: u64 = 64 << 20;

/// Largest episode length, state or tactile size a checkpoint may claim.
const MAX_FRAMES: usize = 1_000_000;

/// A loaded checkpoint's metadata.
#[derive(Clone, Debug)]
pub struct CheckpointMeta {
    pub dir: PathBuf,
    pub config: CheckpointConfig,
    pub normalization: Normalization,
    pub latents: Latents,
}

impl CheckpointMeta {
    pub fn load(dir: &Path) -> Result<Self, ModelError> {
        for f in [MODEL_FILE, CONFIG_FILE, NORMALIZATION_FILE, LATENTS_FILE] {
            if !dir.join(f).is_file() {
                return Err(ModelError::Checkpoint(format!("{}: missing {f}", dir.display())));
            }
        }
        let read = |f: &str| -> Result<Vec<u8>, ModelError> {
            let p = dir.join(f);
            let meta = std::fs::metadata(&p).map_err(|e| ModelError::io(&p, e))?;
            if !meta.is_file() {
                return Err(ModelError::Checkpoint(format!("{}: is not a regular file", p.display())));
            }
            if meta.len() > MAX_JSON_BYTES {
                return Err(ModelError::Checkpoint(format!(
                    "{}: {} bytes, more than a checkpoint file holds",
                    p.display(),
                    meta.len()
                )));
            }
            std::fs::read(&p).map_err(|e| ModelError::io(&p, e))
        };
        Self::parse(dir, &read(CONFIG_FILE)?, &read(NORMALIZATION_FILE)?, &read(LATENTS_FILE)?)
    }

    /// Parses and validates a checkpoint's metadata from the bytes of its JSON files (`dir` only
    /// names them in errors). Never panics, whatever the bytes: the fuzz targets call it directly.
    pub fn parse(dir: &Path, config: &[u8], normalization: &[u8], latents: &[u8]) -> Result<Self, ModelError> {
        let config: CheckpointConfig = from_json(dir, CONFIG_FILE, config)?;
        let normalization: Normalization = from_json(dir, NORMALIZATION_FILE, normalization)?;
        let latents: Latents = from_json(dir, LATENTS_FILE, latents)?;
        let bad = |m: String| ModelError::Checkpoint(format!("{}: config.json: {m}", dir.display()));
        config.preset.validate().map_err(|e| bad(e.to_string()))?;
        let m = &config.preset.model;
        if config.state_dim == 0
            || config.state_dim > data::MAX_FEATURE_DIM
            || config.tactile_dim > data::MAX_FEATURE_DIM
        {
            return Err(bad(format!(
                "state_dim {} / tactile_dim {} out of range",
                config.state_dim, config.tactile_dim
            )));
        }
        if config.features.tactile.is_none() != (config.tactile_dim == 0) {
            return Err(bad(format!(
                "tactile_dim {} does not match the tactile feature {:?}",
                config.tactile_dim, config.features.tactile
            )));
        }
        if config.max_frames == 0 || config.max_frames > MAX_FRAMES {
            return Err(bad(format!("max_frames {} is not in 1..={MAX_FRAMES}", config.max_frames)));
        }
        // Both follow from the demonstrations' length: a value that does not would make a rollout
        // run for as long as the file says.
        if config.rollout_steps != config.max_frames + m.end_pad - 1 {
            return Err(bad(format!(
                "rollout_steps {} is not max_frames + end_pad − 1 = {}",
                config.rollout_steps,
                config.max_frames + m.end_pad - 1
            )));
        }
        if config.seq_len != m.pad_len + config.max_frames + m.end_pad - 1 {
            return Err(bad(format!(
                "seq_len {} is not pad_len + max_frames + end_pad − 1 = {}",
                config.seq_len,
                m.pad_len + config.max_frames + m.end_pad - 1
            )));
        }
        if !(config.fps > 0 && config.fps <= 10_000) {
            return Err(bad(format!("fps {} is not in 1..=10000", config.fps)));
        }
        if config.text.is_none() && latents.z_min_all.len() != m.style_dim && !latents.z_min_all.is_empty() {
            return Err(bad(format!(
                "style_dim {} but latents.json has {}-d ranges",
                m.style_dim,
                latents.z_min_all.len()
            )));
        }
        normalization
            .check(config.state_dim, config.tactile_dim)
            .map_err(|m| ModelError::Checkpoint(format!("{}: {m}", dir.join(NORMALIZATION_FILE).display())))?;
        if !(latents.z_min.is_finite() && latents.z_max.is_finite()) {
            return Err(ModelError::Checkpoint(format!("{}: latents.json has a non-finite range", dir.display())));
        }
        if latents.z_min > latents.z_max {
            return Err(ModelError::Checkpoint(format!(
                "{}: latents.json has z_min {} above z_max {}",
                dir.display(),
                latents.z_min,
                latents.z_max
            )));
        }
        Ok(Self { dir: dir.to_path_buf(), config, normalization, latents })
    }
}
