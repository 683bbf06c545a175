//! Model and training configuration, with the shipped presets.

use serde::{Deserialize, Serialize};

use crate::ModelError;

/// Architecture of the style encoder and the policy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelConfig {
    pub d_model: usize,
    pub n_heads: usize,
    pub n_layers: usize,
    pub d_ff: usize,
    pub dropout: f64,
    pub gru_hidden: usize,
    /// Dimension of the style latent z.
    pub style_dim: usize,
    /// Temporal stride of the style encoder's input.
    pub stride: usize,
    /// Zero steps before each demonstration (the reference's PAD_LEN).
    pub pad_len: usize,
    /// Copies of the last frame after each demonstration, teaching the policy to stop.
    pub end_pad: usize,
    /// Size of an optional per-step image-feature vector (a third token per step). 0 (the
    /// default) means no image input: no token, no parameters, no cost.
    #[serde(default)]
    pub image_dim: usize,
    /// The named style axes the latent's dimensions follow, one per dimension in order (`train`
    /// fills it in from a dataset over several styles, `data::StyleAxisInfo`); empty for one
    /// style, the paper's case, where z follows the trajectory distance.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub style_axes: Vec<String>,
    /// How the style encoder summarises a demonstration's GRU states (`None`: `last`, the
    /// reference's, for one style; `mean` for a latent over several styles, see `StylePool`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub style_pool: Option<StylePool>,
}

/// How the style encoder turns the GRU's states over a demonstration into z.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StylePool {
    /// The last state (the reference's): what the demonstration ended like.
    Last,
    /// The mean over every (strided) step. A demonstration is padded to the longest by repeating
    /// its last frame, so a fast one ends in a long still tail; the last state then has to carry
    /// the motion's pace through that tail, while the mean sees how much of the sequence was
    /// motion. Used for a latent over several styles (a pace axis among them).
    Mean,
}

impl ModelConfig {
    /// The pooling in effect: as set, else `mean` for a latent over several named styles and
    /// `last` otherwise.
    pub fn pool(&self) -> StylePool {
        self.style_pool.unwrap_or(if self.style_axes.is_empty() { StylePool::Last } else { StylePool::Mean })
    }
}

/// `ours`: behaviour cloning + λ·L_prop; `ours-p`: λ = 0; `baseline`: the style token comes from
/// a frozen text embedding of the trajectory's preference label instead of a learned z.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    Ours,
    OursP,
    Baseline,
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "ours" => Ok(Method::Ours),
            "ours-p" => Ok(Method::OursP),
            "baseline" => Ok(Method::Baseline),
            other => Err(format!("unknown method '{other}' (expected ours, ours-p or baseline)")),
        }
    }
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Ours => "ours",
            Method::OursP => "ours-p",
            Method::Baseline => "baseline",
        }
    }
}

/// How the model is trained.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    pub epochs: usize,
    /// The least number of optimizer steps: a dataset with fewer demonstrations trains for more
    /// epochs (see [`TrainConfig::epochs_for`]). `None`: exactly `epochs`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_steps: Option<usize>,
    pub batch_size: usize,
    pub lr: f64,
    /// `constant`, or `cosine`: from `lr` down to `lr_min` over the run.
    #[serde(default)]
    pub lr_schedule: LrSchedule,
    #[serde(default)]
    pub lr_min: f64,
    /// λ of the proportionality loss for `ours` (`ours-p` uses 0).
    pub lambda_prop: f64,
    /// Training noise on normalised states and tactile, times their per-dimension std.
    pub state_noise: f64,
    pub tactile_noise: f64,
    /// Training noise on the style latent the policy is conditioned on (not on the z L_prop
    /// compares), times the batch's per-dimension std of z: the policy must act alike for
    /// nearby z. 0: none.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub z_noise: f64,
    /// Demonstrations are resampled to this many steps to compare them in L_prop.
    pub align_len: usize,
    /// Epochs between resumable checkpoints.
    pub checkpoint_every: usize,
    /// What the policy learns to predict where nothing else is asked for (`train --action-key`):
    /// `next_state` (the reference's target) or `commanded`, the joint targets the demonstrator
    /// sent, where the dataset records them (ours do; one recorded elsewhere keeps the next
    /// state). Either way the policy predicts a step from the current state.
    #[serde(default, skip_serializing_if = "Target::is_next_state")]
    pub target: Target,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The action a policy learns (see [`TrainConfig::target`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Target {
    #[default]
    NextState,
    Commanded,
}

impl Target {
    pub fn is_next_state(&self) -> bool {
        *self == Self::NextState
    }
}

/// Learning-rate schedule.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LrSchedule {
    #[default]
    Constant,
    Cosine,
}

impl TrainConfig {
    /// Epochs for a dataset of `episodes` demonstrations: `epochs`, or more when that gives fewer
    /// than `min_steps` optimizer steps (one step per batch of `batch_size`).
    pub fn epochs_for(&self, episodes: usize) -> usize {
        let batches = episodes.div_ceil(self.batch_size.max(1)).max(1);
        match self.min_steps {
            Some(steps) => self.epochs.max(steps.div_ceil(batches)),
            None => self.epochs,
        }
    }

    /// Train for exactly `epochs` epochs (no `min_steps`).
    pub fn set_epochs(&mut self, epochs: usize) {
        self.epochs = epochs;
        self.min_steps = None;
    }

    /// Learning rate of epoch `epoch` (0-based).
    pub fn lr_at(&self, epoch: usize) -> f64 {
        match self.lr_schedule {
            LrSchedule::Constant => self.lr,
            LrSchedule::Cosine => {
                let p = epoch as f64 / self.epochs.max(1) as f64;
                self.lr_min + 0.5 * (self.lr - self.lr_min) * (1.0 + (std::f64::consts::PI * p).cos())
            }
        }
    }
}

/// A preset: model and training configuration together.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preset {
    pub model: ModelConfig,
    pub train: TrainConfig,
}

pub const REFERENCE_PRESET: &str = include_str!("../presets/reference.toml");
pub const DEFAULT_PRESET: &str = include_str!("../presets/default.toml");

impl Preset {
    /// A shipped preset by name (`default` or `reference`) or a TOML file path.
    pub fn load(name_or_path: &str) -> Result<Self, ModelError> {
        let text = match name_or_path {
            "default" => DEFAULT_PRESET.to_string(),
            "reference" => REFERENCE_PRESET.to_string(),
            path => std::fs::read_to_string(path).map_err(|e| ModelError::Config(format!("{path}: {e}")))?,
        };
        Self::parse(&text).map_err(|e| match e {
            ModelError::Config(m) => ModelError::Config(format!("{name_or_path}: {m}")),
            other => other,
        })
    }

    /// A preset from TOML text, validated.
    pub fn parse(text: &str) -> Result<Self, ModelError> {
        let preset: Preset = toml::from_str(text).map_err(|e| ModelError::Config(e.to_string()))?;
        preset.validate()?;
        Ok(preset)
    }

    pub fn validate(&self) -> Result<(), ModelError> {
        let m = &self.model;
        let t = &self.train;
        let check = |ok: bool, what: &str| if ok { Ok(()) } else { Err(ModelError::Config(what.to_string())) };
        check(
            m.d_model > 0 && m.n_heads > 0 && m.d_model.is_multiple_of(m.n_heads),
            "d_model must be a positive multiple of n_heads",
        )?;
        check(m.n_layers > 0 && m.d_ff > 0 && m.gru_hidden > 0, "n_layers, d_ff and gru_hidden must be positive")?;
        check(m.style_dim > 0, "style_dim must be positive")?;
        check(
            m.style_axes.is_empty() || m.style_axes.len() == m.style_dim,
            "style_axes must name every latent dimension (as many names as style_dim) or none",
        )?;
        check(m.stride > 0, "stride must be positive")?;
        check((0.0..1.0).contains(&m.dropout), "dropout must be in [0, 1)")?;
        check(t.epochs > 0 && t.batch_size > 0, "epochs and batch_size must be positive")?;
        check(t.lr.is_finite() && t.lr > 0.0, "lr must be positive")?;
        check(t.lr_min.is_finite() && t.lr_min >= 0.0 && t.lr_min <= t.lr, "lr_min must be in [0, lr]")?;
        check(t.lambda_prop.is_finite() && t.lambda_prop >= 0.0, "lambda_prop must be non-negative")?;
        check(t.align_len >= 2, "align_len must be at least 2")?;
        check(t.checkpoint_every > 0, "checkpoint_every must be positive")?;
        // Upper bounds: a preset (or a checkpoint's config.json) asking for more would allocate
        // without end or run for days; none of the shipped presets is near them.
        check(
            m.d_model <= 4096 && m.n_heads <= 256 && m.n_layers <= 64,
            "d_model ≤ 4096, n_heads ≤ 256, n_layers ≤ 64",
        )?;
        check(m.d_ff <= 65536 && m.gru_hidden <= 4096, "d_ff ≤ 65536 and gru_hidden ≤ 4096")?;
        check(m.style_dim <= 4096 && m.image_dim <= 65536, "style_dim ≤ 4096 and image_dim ≤ 65536")?;
        check(m.stride <= 1024 && m.pad_len <= 4096 && m.end_pad <= 4096, "stride ≤ 1024, pad_len and end_pad ≤ 4096")?;
        check(t.epochs <= 1_000_000 && t.batch_size <= 100_000, "epochs ≤ 10⁶ and batch_size ≤ 10⁵")?;
        check(t.min_steps.is_none_or(|s| s <= 100_000_000), "min_steps ≤ 10⁸")?;
        check(t.align_len <= 100_000, "align_len ≤ 10⁵")?;
        check(
            t.state_noise.is_finite() && t.state_noise >= 0.0 && t.tactile_noise.is_finite() && t.tactile_noise >= 0.0,
            "state_noise and tactile_noise must be non-negative",
        )?;
        check(t.z_noise.is_finite() && t.z_noise >= 0.0, "z_noise must be non-negative")?;
        check(t.lr <= 10.0, "lr must be at most 10")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_parse_and_reference_matches_the_paper() {
        let r = Preset::load("reference").unwrap();
        assert_eq!((r.model.d_model, r.model.n_layers, r.model.n_heads, r.model.d_ff), (256, 4, 4, 1024));
        assert_eq!((r.model.gru_hidden, r.model.stride, r.train.batch_size, r.train.epochs), (128, 4, 5, 4000));
        assert_eq!((r.train.lr, r.train.lambda_prop), (1e-4, 0.1));
        // The reference learns the next state; the default preset the commanded targets.
        assert_eq!(r.train.target, Target::NextState);
        assert_eq!(Preset::load("default").unwrap().train.target, Target::Commanded);
        assert!(Preset::load("nonexistent.toml").is_err());
    }

    #[test]
    fn a_smaller_dataset_trains_more_epochs_for_the_same_number_of_steps() {
        let mut t = Preset::load("default").unwrap().train;
        t.epochs = 150;
        t.batch_size = 5;
        t.min_steps = Some(900);
        // 30 demonstrations: 6 batches an epoch, 150 epochs are 900 steps already.
        assert_eq!(t.epochs_for(30), 150);
        // 15 demonstrations (fold): 3 batches an epoch, 300 epochs; 14 rounds up the same way.
        assert_eq!(t.epochs_for(15), 300);
        assert_eq!(t.epochs_for(14), 300);
        // More demonstrations never train fewer epochs than asked.
        assert_eq!(t.epochs_for(1000), 150);
        assert_eq!(t.epochs_for(0), 900);
        t.set_epochs(3);
        assert_eq!(t.epochs_for(15), 3);
    }
}
