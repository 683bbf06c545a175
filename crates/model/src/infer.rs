//! Closed-loop inference: a loaded checkpoint that turns observations into joint targets, reusing
//! the keys and values of past steps (one control step costs one block of two tokens, not a
//! re-encoding of the whole history; see `kernel`).

use std::path::Path;

use burn::tensor::{Device, Tensor, TensorData};

use crate::checkpoint::{CheckpointMeta, MODEL_FILE};
use crate::kernel::{KvCache, PolicyKernel, WeightPrecision};
use crate::net::{block_causal_mask_k, TacStyleNet};
use crate::ModelError;

/// A policy ready to run: checkpoint, network and the state of the current rollout.
pub struct PolicyRunner {
    pub meta: CheckpointMeta,
    net: TacStyleNet,
    kernel: PolicyKernel,
    precision: WeightPrecision,
    device: Device,
    cache: Option<KvCache>,
    z: Vec<f32>,
    /// Joint targets (physical units): integrated from the predicted steps, or the observed state
    /// plus the step for a policy trained on recorded actions.
    target: Vec<f64>,
    /// Normalised history, for the full-recompute path.
    history_states: Vec<f32>,
    history_tactile: Vec<f32>,
    steps: usize,
}

fn check(field: &'static str, values: &[f64], expected: usize) -> Result<(), ModelError> {
    if values.len() != expected {
        return Err(ModelError::Dimension { field, expected, got: values.len() });
    }
    if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(ModelError::NonFinite { field, index, value });
    }
    Ok(())
}

impl PolicyRunner {
    /// Loads a checkpoint folder; the kernel keeps the weights in `f32`.
    pub fn load(dir: &Path) -> Result<Self, ModelError> {
        Self::load_with(dir, WeightPrecision::F32)
    }

    /// The same with the kernel's per-step weights at `precision` (`act_full` keeps `f32`).
    pub fn load_with(dir: &Path, precision: WeightPrecision) -> Result<Self, ModelError> {
        let meta = CheckpointMeta::load(dir)?;
        if meta.config.preset.model.image_dim > 0 {
            return Err(ModelError::Checkpoint(format!(
                "{}: the policy takes image features, which the runner does not feed yet",
                dir.display()
            )));
        }
        let device = Device::default();
        let c = &meta.config;
        let mut net = TacStyleNet::new(&c.preset.model, c.state_dim, c.tactile_dim, &device);
        crate::checkpoint::load_weights(&mut net, &dir.join(MODEL_FILE))?;
        let kernel = PolicyKernel::with_precision(&net, precision)?;
        Ok(Self {
            meta,
            net,
            kernel,
            precision,
            device,
            cache: None,
            z: Vec::new(),
            target: Vec::new(),
            history_states: Vec::new(),
            history_tactile: Vec::new(),
            steps: 0,
        })
    }

    /// How the kernel stores its per-step weights.
    pub fn weight_precision(&self) -> WeightPrecision {
        self.precision
    }

    /// Policy steps a rollout should run (the training horizon).
    pub fn rollout_steps(&self) -> usize {
        self.meta.config.rollout_steps
    }

    /// Starts a rollout with style `z` from the robot's current state.
    pub fn reset(&mut self, z: &[f64], state: &[f64]) -> Result<(), ModelError> {
        let c = &self.meta.config;
        check("z", z, c.preset.model.style_dim)?;
        check("state", state, c.state_dim)?;
        self.z = z.iter().map(|&v| v as f32).collect();
        let mut cache = self.kernel.start(&self.z)?;
        // The front pad: zero steps in normalised space, as in training.
        let pad = c.preset.model.pad_len;
        let (zs, zt) = (vec![0.0; c.state_dim], vec![0.0; c.tactile_dim]);
        for _ in 0..pad {
            self.kernel.step(&mut cache, &zs, &zt, None)?;
        }
        self.cache = Some(cache);
        self.history_states = vec![0.0; pad * c.state_dim];
        self.history_tactile = vec![0.0; pad * c.tactile_dim];
        self.target = state.to_vec();
        self.steps = 0;
        Ok(())
    }

    fn inputs(&self, state: &[f64], tactile: &[f64]) -> Result<(Vec<f32>, Vec<f32>), ModelError> {
        let c = &self.meta.config;
        check("state", state, c.state_dim)?;
        // A policy trained without tactile readings ignores those it is given.
        let tactile: &[f64] = if c.tactile_dim == 0 { &[] } else { tactile };
        check("tactile", tactile, c.tactile_dim)?;
        let n = &self.meta.normalization;
        Ok((n.state_f64(state), n.tactile_f64(tactile)))
    }

    fn apply(&mut self, state: &[f64], a: Vec<f32>) -> Result<Vec<f64>, ModelError> {
        if a.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::NonFiniteAction { step: self.steps });
        }
        let delta = self.meta.normalization.action_to_physical(&a);
        if !self.meta.config.features.action.is_next_state() {
            // Trained on recorded actions (steps from the observed state to the commanded one):
            // the target is the observed state plus the step.
            self.target = state.to_vec();
        }
        // Trained on next-state steps: the targets integrate them, as the reference does.
        for (t, d) in self.target.iter_mut().zip(delta) {
            *t += d;
        }
        self.steps += 1;
        Ok(self.target.clone())
    }

    /// One control step with the cache: observation in, absolute joint targets out. A policy
    /// trained without tactile readings ignores `tactile`.
    pub fn act(&mut self, state: &[f64], tactile: &[f64]) -> Result<Vec<f64>, ModelError> {
        let (s, t) = self.inputs(state, tactile)?;
        let cache = self.cache.as_mut().ok_or_else(|| ModelError::Checkpoint("act() before reset()".into()))?;
        self.history_states.extend_from_slice(&s);
        self.history_tactile.extend_from_slice(&t);
        let a = self.kernel.step(cache, &s, &t, None)?;
        self.apply(state, a)
    }

    /// The same step without the cache: re-encodes the whole history, as the reference does.
    /// Kept for benchmarks and to check the cache against.
    pub fn act_full(&mut self, state: &[f64], tactile: &[f64]) -> Result<Vec<f64>, ModelError> {
        let (s, t) = self.inputs(state, tactile)?;
        let (ds, dt) = (s.len(), t.len());
        self.history_states.extend_from_slice(&s);
        self.history_tactile.extend_from_slice(&t);
        let l = self.history_states.len() / ds;
        let st = Tensor::<3>::from_data(TensorData::new(self.history_states.clone(), [1, l, ds]), &self.device);
        let tt = Tensor::<3>::from_data(TensorData::new(self.history_tactile.clone(), [1, l, dt]), &self.device);
        let z = Tensor::<2>::from_data(TensorData::new(self.z.clone(), [1, self.z.len()]), &self.device);
        let mask = block_causal_mask_k(l, self.net.tokens_per_step(), &self.device);
        let out = self.net.forward(st, tt, z, &mask);
        let a = out.narrow(1, l - 1, 1).into_data().try_to_vec::<f32>();
        self.apply(state, a.map_err(|e| ModelError::Checkpoint(format!("{e:?}")))?)
    }
}
