//! From a dataset to training tensors: normalisation statistics (computed on the training set and
//! stored with the checkpoint), padding as the reference does it, and the trajectory distances of
//! the proportionality loss.

use serde::{Deserialize, Serialize};

use crate::config::ModelConfig;
use crate::ModelError;

/// Normalisation of states (per-dimension mean, one scalar scale: the largest per-dimension std,
/// as the reference) and tactile forces (per-dimension mean and std).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Normalization {
    pub state_mean: Vec<f64>,
    pub state_scale: f64,
    pub tactile_mean: Vec<f64>,
    pub tactile_std: Vec<f64>,
    /// Per-dimension std of the normalised training states and tactile (scales training noise).
    pub state_norm_std: Vec<f64>,
    pub tactile_norm_std: Vec<f64>,
    /// Per-dimension std of the normalised next-state deltas: actions are divided by it so that
    /// the regression targets are of unit scale (the reference regresses the raw deltas, ~0.05).
    pub action_std: Vec<f64>,
    pub state_floor: f64,
    pub tactile_floor: f64,
}

/// Floor of the action scale (normalised state units per step).
pub const ACTION_FLOOR: f64 = 1e-3;

fn mean_std(rows: &[&[f32]], d: usize) -> (Vec<f64>, Vec<f64>) {
    let n = rows.len().max(1) as f64;
    let mut mean = vec![0.0; d];
    for r in rows {
        for k in 0..d {
            mean[k] += r[k] as f64 / n;
        }
    }
    let mut var = vec![0.0; d];
    for r in rows {
        for k in 0..d {
            var[k] += (r[k] as f64 - mean[k]).powi(2) / n;
        }
    }
    (mean, var.iter().map(|v| v.sqrt()).collect())
}

impl Normalization {
    pub fn fit(episodes: &[data::Episode], state_floor: f64, tactile_floor: f64) -> Result<Self, ModelError> {
        let states: Vec<&[f32]> = episodes.iter().flat_map(|e| e.state.iter().map(|r| r.as_slice())).collect();
        let tactile: Vec<&[f32]> = episodes.iter().flat_map(|e| e.tactile.iter().map(|r| r.as_slice())).collect();
        let (Some(s0), Some(t0)) = (states.first(), tactile.first()) else {
            return Err(ModelError::Data("no frames to compute normalisation statistics from".into()));
        };
        let (ds, dt) = (s0.len(), t0.len());
        let (state_mean, state_std) = mean_std(&states, ds);
        let state_scale = state_std.iter().cloned().fold(0.0, f64::max).max(state_floor);
        let (tactile_mean, tactile_std) = mean_std(&tactile, dt);
        let tactile_std: Vec<f64> = tactile_std.iter().map(|s| s.max(tactile_floor)).collect();
        let mut n = Self {
            state_mean,
            state_scale,
            tactile_mean,
            tactile_std,
            state_norm_std: vec![],
            tactile_norm_std: vec![],
            action_std: vec![],
            state_floor,
            tactile_floor,
        };
        let ns: Vec<Vec<f32>> = states.iter().map(|r| n.state(r)).collect();
        let nt: Vec<Vec<f32>> = tactile.iter().map(|r| n.tactile(r)).collect();
        n.state_norm_std = mean_std(&ns.iter().map(|r| r.as_slice()).collect::<Vec<_>>(), ds).1;
        let deltas: Vec<Vec<f32>> = episodes
            .iter()
            .flat_map(|e| {
                let ns: Vec<Vec<f32>> = e.state.iter().map(|r| n.state(r)).collect();
                match &e.commanded {
                    // The steps to the next recorded state (the last frame's "stop" left out).
                    None => (1..ns.len())
                        .map(|t| ns[t].iter().zip(&ns[t - 1]).map(|(a, b)| a - b).collect::<Vec<f32>>())
                        .collect::<Vec<_>>(),
                    Some(c) => c
                        .iter()
                        .zip(&ns)
                        .map(|(c, s)| n.state(c).iter().zip(s).map(|(a, b)| a - b).collect::<Vec<f32>>())
                        .collect(),
                }
            })
            .collect();
        n.action_std = if deltas.is_empty() {
            vec![1.0; ds]
        } else {
            // Dimensions that barely move (a joint the task does not use, the held gripper) keep
            // a floor of a tenth of the largest scale, so their jitter is not blown up to unit size.
            let std = mean_std(&deltas.iter().map(|r| r.as_slice()).collect::<Vec<_>>(), ds).1;
            let floor = (0.1 * std.iter().cloned().fold(0.0, f64::max)).max(ACTION_FLOOR);
            std.iter().map(|s| s.max(floor)).collect()
        };
        n.tactile_norm_std = mean_std(&nt.iter().map(|r| r.as_slice()).collect::<Vec<_>>(), dt).1;
        Ok(n)
    }

    /// Checks a loaded normalisation against the model's sizes: every vector of its length, every
    /// value finite, every scale positive (a zero or NaN scale would turn observations into NaN).
    pub fn check(&self, state_dim: usize, tactile_dim: usize) -> Result<(), String> {
        let vectors: [(&str, &[f64], usize, bool); 6] = [
            ("state_mean", &self.state_mean, state_dim, false),
            ("state_norm_std", &self.state_norm_std, state_dim, false),
            ("action_std", &self.action_std, state_dim, true),
            ("tactile_mean", &self.tactile_mean, tactile_dim, false),
            ("tactile_std", &self.tactile_std, tactile_dim, true),
            ("tactile_norm_std", &self.tactile_norm_std, tactile_dim, false),
        ];
        for (name, v, len, scale) in vectors {
            if v.len() != len {
                return Err(format!("{name} has {} values, the model has {len} dimensions", v.len()));
            }
            if let Some(x) = v
                .iter()
                .find(|x| !x.is_finite() || (scale && **x <= 0.0) || (!scale && name.ends_with("_std") && **x < 0.0))
            {
                return Err(format!("{name} holds {x}"));
            }
        }
        for (name, x) in [
            ("state_scale", self.state_scale),
            ("state_floor", self.state_floor),
            ("tactile_floor", self.tactile_floor),
        ] {
            if !(x.is_finite() && x > 0.0) {
                return Err(format!("{name} is {x}, it must be a positive number"));
            }
        }
        Ok(())
    }

    pub fn state(&self, x: &[f32]) -> Vec<f32> {
        x.iter().zip(&self.state_mean).map(|(&v, m)| ((v as f64 - m) / self.state_scale) as f32).collect()
    }

    pub fn state_f64(&self, x: &[f64]) -> Vec<f32> {
        x.iter().zip(&self.state_mean).map(|(&v, m)| ((v - m) / self.state_scale) as f32).collect()
    }

    pub fn tactile(&self, x: &[f32]) -> Vec<f32> {
        x.iter()
            .zip(self.tactile_mean.iter().zip(&self.tactile_std))
            .map(|(&v, (m, s))| ((v as f64 - m) / s) as f32)
            .collect()
    }

    pub fn tactile_f64(&self, x: &[f64]) -> Vec<f32> {
        x.iter().zip(self.tactile_mean.iter().zip(&self.tactile_std)).map(|(&v, (m, s))| ((v - m) / s) as f32).collect()
    }

    /// The reference's loss scale relative to ours: the mean over action dimensions of
    /// `action_std²`. The reference regresses the raw normalised-state deltas, so its BC term is
    /// the mean of `action_std_k² · e_k²` where ours is the mean of `e_k²` (`e` the error in our
    /// scaled units); for errors of similar size in every dimension its BC term is ours times
    /// this factor.
    pub fn bc_scale(&self) -> f64 {
        if self.action_std.is_empty() {
            return 1.0;
        }
        self.action_std.iter().map(|s| s * s).sum::<f64>() / self.action_std.len() as f64
    }

    /// λ in our loss units for a λ given in the paper's (the reference's) units: the total
    /// `BC_ref + λ·L_prop` equals `bc_scale · (BC_ours + λ_internal·L_prop)`, so
    /// `λ_internal = λ / bc_scale` keeps the ratio of the two terms, which is all Adam sees.
    pub fn internal_lambda(&self, lambda_paper: f64) -> f64 {
        lambda_paper / self.bc_scale().max(f64::MIN_POSITIVE)
    }

    /// A model action (scaled normalised state delta) in physical units.
    pub fn action_to_physical(&self, a: &[f32]) -> Vec<f64> {
        a.iter().zip(&self.action_std).map(|(&v, s)| v as f64 * s * self.state_scale).collect()
    }
}

/// The training set as padded, normalised arrays (row-major, one sample = one demonstration).
#[derive(Clone, Debug)]
pub struct Prepared {
    pub n: usize,
    /// Padded sequence length: pad_len + T_max + end_pad − 1.
    pub len: usize,
    pub state_dim: usize,
    pub tactile_dim: usize,
    /// [n, len, state_dim]: normalised states (zero on the front pad).
    pub states: Vec<f32>,
    /// [n, len, tactile_dim].
    pub tactile: Vec<f32>,
    /// [n, len, state_dim]: normalised next-state deltas over `Normalization::action_std`.
    pub actions: Vec<f32>,
    /// [n, n]: mean distance between time-aligned normalised states (L_prop's d).
    pub distances: Vec<f32>,
    /// Style value of each demonstration.
    pub styles: Vec<f64>,
    pub labels: Vec<String>,
    /// Longest demonstration (frames).
    pub max_frames: usize,
    /// Baselines: one text embedding per demonstration (replaces z).
    pub cond: Option<Vec<Vec<f32>>>,
    /// A dataset over several styles ([`Prepared::with_axes`]): the named axes z follows.
    pub axes: Vec<PreparedAxis>,
    /// [n, n, k]: per-axis L_prop distances, |v_a,i − v_a,j| over the axis's span in the
    /// dataset (empty for one style, where `distances` is L_prop's d).
    pub axis_distances: Vec<f32>,
}

/// Linear resampling of a sequence of vectors to `len` steps.
pub fn resample(rows: &[Vec<f32>], len: usize) -> Vec<Vec<f32>> {
    let t = rows.len();
    if t == 1 || len == 1 {
        return vec![rows[0].clone(); len];
    }
    (0..len)
        .map(|i| {
            let pos = i as f64 * (t - 1) as f64 / (len - 1) as f64;
            let lo = pos.floor() as usize;
            let hi = (lo + 1).min(t - 1);
            let w = (pos - lo as f64) as f32;
            rows[lo].iter().zip(&rows[hi]).map(|(a, b)| a * (1.0 - w) + b * w).collect()
        })
        .collect()
}

impl Prepared {
    pub fn new(
        episodes: &[data::Episode],
        norm: &Normalization,
        cfg: &ModelConfig,
        align_len: usize,
    ) -> Result<Self, ModelError> {
        if episodes.is_empty() {
            return Err(ModelError::Data("the dataset has no episodes".into()));
        }
        let state_dim = episodes[0].state[0].len();
        let tactile_dim = episodes[0].tactile[0].len();
        let max_frames = episodes.iter().map(|e| e.len()).max().unwrap_or(0);
        // Reference layout: repeat the last frame to T_max + end_pad, take deltas (one fewer
        // step), prepend pad_len zero steps.
        let body = max_frames + cfg.end_pad;
        let len = cfg.pad_len + body - 1;
        let n = episodes.len();
        let mut states = vec![0.0f32; n * len * state_dim];
        let mut tactile = vec![0.0f32; n * len * tactile_dim];
        let mut actions = vec![0.0f32; n * len * state_dim];
        let mut aligned = Vec::with_capacity(n);
        for (i, e) in episodes.iter().enumerate() {
            if e.is_empty() {
                return Err(ModelError::Data(format!("episode {} is empty", e.index)));
            }
            if !e.style_value.is_finite() {
                return Err(ModelError::Data(format!("episode {} has style value {}", e.index, e.style_value)));
            }
            let ns: Vec<Vec<f32>> = e.state.iter().map(|r| norm.state(r)).collect();
            let nt: Vec<Vec<f32>> = e.tactile.iter().map(|r| norm.tactile(r)).collect();
            let at = |v: &Vec<Vec<f32>>, t: usize| v[t.min(v.len() - 1)].clone();
            for t in 0..body - 1 {
                let row = cfg.pad_len + t;
                let (s, tac) = (at(&ns, t), at(&nt, t));
                let s_next = match &e.commanded {
                    None => at(&ns, t + 1),
                    Some(_) => norm.state(e.target_state(t)),
                };
                let so = (i * len + row) * state_dim;
                let to = (i * len + row) * tactile_dim;
                for k in 0..state_dim {
                    states[so + k] = s[k];
                    actions[so + k] = ((s_next[k] - s[k]) as f64 / norm.action_std[k]) as f32;
                }
                tactile[to..to + tactile_dim].copy_from_slice(&tac);
            }
            aligned.push(resample(&ns, align_len));
        }
        let mut distances = vec![0.0f32; n * n];
        for i in 0..n {
            for j in i + 1..n {
                let d: f32 = aligned[i]
                    .iter()
                    .zip(&aligned[j])
                    .map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f32>().sqrt())
                    .sum::<f32>()
                    / align_len as f32;
                distances[i * n + j] = d;
                distances[j * n + i] = d;
            }
        }
        Ok(Self {
            n,
            len,
            state_dim,
            tactile_dim,
            states,
            tactile,
            actions,
            distances,
            styles: episodes.iter().map(|e| e.style_value).collect(),
            labels: episodes.iter().map(|e| e.style_label.clone()).collect(),
            max_frames,
            cond: None,
            axes: Vec::new(),
            axis_distances: Vec::new(),
        })
    }

    /// The number of named style axes L_prop follows (0: one style, the trajectory distance).
    pub fn axes(&self) -> usize {
        self.axes.len()
    }

    /// Makes L_prop follow each of the dataset's named style axes (`names`, as in the dataset's
    /// `style_axes`) on its own latent dimension: d_a(i, j) = |v_a,i − v_a,j| / span_a, where
    /// v_a is what the episode showed on axis a (its measured value where every episode has
    /// one, else the value it was asked for) and span_a that axis's spread in the dataset.
    ///
    /// Why not the trajectory distance per axis: it is taken between time-aligned trajectories,
    /// and resampling every demonstration to the same length removes exactly what a speed axis
    /// is — and no per-axis split of one distance says which dimension carries which style. The
    /// per-axis values the dataset records do, and an axis then follows its own style
    /// proportionally while the others stay put.
    pub fn with_axes(mut self, episodes: &[data::Episode], names: &[String]) -> Result<Self, ModelError> {
        if names.is_empty() || episodes.len() != self.n {
            return Err(ModelError::Data("style axes: no axis named, or episodes of another dataset".into()));
        }
        let mut axes = Vec::with_capacity(names.len());
        for name in names {
            let mut found = Vec::with_capacity(episodes.len());
            for e in episodes {
                match e.axes.iter().find(|x| &x.name == name) {
                    None => {
                        return Err(ModelError::Data(format!(
                            "episode {} has no value on the style axis '{name}'",
                            e.index
                        )))
                    }
                    Some(x) if !x.value.is_finite() => {
                        return Err(ModelError::Data(format!("episode {} has style {name} = {}", e.index, x.value)))
                    }
                    Some(x) => found.push(x),
                }
            }
            let measured = found.iter().all(|x| x.measured.is_finite());
            let values: Vec<f64> = found.iter().map(|x| if measured { x.measured } else { x.value }).collect();
            let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if hi - lo <= 1e-12 * hi.abs().max(lo.abs()) {
                return Err(ModelError::Data(format!(
                    "the style axis '{name}' does not vary in this dataset (every episode at {lo}): it cannot be learned"
                )));
            }
            axes.push(PreparedAxis {
                name: name.clone(),
                unit: found[0].unit.clone(),
                asked: found.iter().map(|x| x.value).collect(),
                labels: found.iter().map(|x| x.label.clone()).collect(),
                values,
                span: hi - lo,
            });
        }
        let (n, k) = (self.n, axes.len());
        let mut d = vec![0.0f32; n * n * k];
        for i in 0..n {
            for j in 0..n {
                for (a, x) in axes.iter().enumerate() {
                    d[(i * n + j) * k + a] = ((x.values[i] - x.values[j]).abs() / x.span) as f32;
                }
            }
        }
        self.axes = axes;
        self.axis_distances = d;
        Ok(self)
    }
}

/// One named style axis of the training set, as L_prop and the latents see it.
#[derive(Clone, Debug)]
pub struct PreparedAxis {
    pub name: String,
    pub unit: String,
    /// Per demonstration: the value it was asked to show, and its label.
    pub asked: Vec<f64>,
    pub labels: Vec<String>,
    /// Per demonstration: what L_prop compares (measured where every episode has a measure).
    pub values: Vec<f64>,
    /// max − min of `values`.
    pub span: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resampling_keeps_end_points_and_interpolates() {
        let rows = vec![vec![0.0], vec![1.0], vec![2.0]];
        let r = resample(&rows, 5);
        let v: Vec<f32> = r.iter().map(|x| x[0]).collect();
        assert_eq!(v, vec![0.0, 0.5, 1.0, 1.5, 2.0]);
    }
}

#[cfg(test)]
mod lambda_tests {
    use super::*;

    fn norm_with(action_std: Vec<f64>) -> Normalization {
        let d = action_std.len();
        Normalization {
            state_mean: vec![0.0; d],
            state_scale: 1.0,
            tactile_mean: vec![],
            tactile_std: vec![],
            state_norm_std: vec![1.0; d],
            tactile_norm_std: vec![],
            action_std,
            state_floor: 0.01,
            tactile_floor: 0.01,
        }
    }

    #[test]
    fn lambda_in_paper_units_keeps_the_reference_ratio_of_the_two_terms() {
        let norm = norm_with(vec![0.02, 0.01, 0.04]);
        let scale = (0.02f64.powi(2) + 0.01f64.powi(2) + 0.04f64.powi(2)) / 3.0;
        assert!((norm.bc_scale() - scale).abs() < 1e-15);
        // The same prediction error, the same size in every scaled dimension: our BC term is the
        // mean of e², the reference's (raw normalised deltas) the mean of (std_k·e)².
        let e = 0.3f64;
        let bc_ours = e * e;
        let bc_ref: f64 = norm.action_std.iter().map(|s| (s * e).powi(2)).sum::<f64>() / 3.0;
        let (lambda, prop) = (0.1, 0.7);
        let ref_ratio = lambda * prop / bc_ref;
        let ours_ratio = norm.internal_lambda(lambda) * prop / bc_ours;
        assert!((ref_ratio - ours_ratio).abs() < 1e-9 * ref_ratio, "{ref_ratio} vs {ours_ratio}");
        // Unit-scale actions need no conversion; λ = 0 stays 0.
        assert_eq!(norm_with(vec![1.0, 1.0]).internal_lambda(0.25), 0.25);
        assert_eq!(norm.internal_lambda(0.0), 0.0);
    }
}
