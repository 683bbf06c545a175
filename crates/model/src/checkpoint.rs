//! The checkpoint folder: `model.safetensors`, `config.json`, `normalization.json`,
//! `latents.json`, plus `training_state.json` and `optimizer.bin` for `--resume`. Every file is
//! written to a temporary name and renamed into place.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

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
    pub task: String,
    pub style_unit: String,
    pub state_dim: usize,
    pub tactile_dim: usize,
    pub state_names: Vec<String>,
    pub tactile_names: Vec<String>,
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
}

/// A monotone map from the position along the style axis (0 at `z_min`, 1 at `z_max`) to z,
/// linear between the knots.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisCalibration {
    /// How it was measured (e.g. "trajectory distance along an 11-point z sweep").
    pub method: String,
    /// Strictly increasing, from z_min to z_max.
    pub z: Vec<f64>,
    /// Strictly increasing, from 0 to 1.
    pub position: Vec<f64>,
}

/// Progress of a training run, for `--resume`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainingState {
    pub epochs_done: usize,
    pub epochs_total: usize,
    pub finished: bool,
    /// Parameter ids in visiting order (the optimizer state is keyed by them).
    pub param_ids: Vec<u64>,
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ModelError> {
    let tmp = tmp_path(path);
    std::fs::write(&tmp, bytes).map_err(|e| ModelError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| ModelError::io(path, e))
}

pub fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(format!(".tmp-{}", std::process::id()));
    path.with_file_name(name)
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

/// SHA-256 over a dataset folder's files (sorted by path).
pub fn fingerprint(dir: &Path) -> Result<String, ModelError> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).map_err(|e| ModelError::io(&d, e))? {
            let p = e.map_err(|e| ModelError::io(&d, e))?.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                files.push(p);
            }
        }
    }
    files.sort();
    let mut h = Sha256::new();
    for f in files {
        let rel = f.strip_prefix(dir).unwrap_or(&f).to_string_lossy().into_owned();
        h.update(rel.as_bytes());
        h.update(std::fs::read(&f).map_err(|e| ModelError::io(&f, e))?);
    }
    Ok(format!("{:x}", h.finalize()))
}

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
        let config: CheckpointConfig = read_json(&dir.join(CONFIG_FILE))?;
        let normalization: Normalization = read_json(&dir.join(NORMALIZATION_FILE))?;
        let latents: Latents = read_json(&dir.join(LATENTS_FILE))?;
        if normalization.state_mean.len() != config.state_dim || normalization.tactile_mean.len() != config.tactile_dim
        {
            return Err(ModelError::Checkpoint(format!(
                "{}: normalization.json does not match the dimensions in config.json",
                dir.display()
            )));
        }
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
