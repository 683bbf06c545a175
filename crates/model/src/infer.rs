//! Closed-loop inference: a loaded checkpoint that turns observations into joint targets, reusing
//! the keys and values of past steps (one control step costs one block of two tokens, not a
//! re-encoding of the whole history; see `kernel`).

use std::path::Path;
use std::sync::{Arc, Mutex};

use burn::tensor::{Device, Tensor, TensorData};

use crate::checkpoint::{CheckpointMeta, MODEL_FILE};
use crate::kernel::{KvCache, PolicyKernel, WeightPrecision};
use crate::net::{block_causal_mask_k, TacStyleNet};
use crate::ModelError;

/// What every control step of a checkpoint reads: its metadata and the kernel's weights. Shared
/// (behind an `Arc`) by any number of [`PolicySession`]s — a server's sessions, a runner.
pub struct Policy {
    pub meta: CheckpointMeta,
    kernel: PolicyKernel,
    precision: WeightPrecision,
    /// Caches after the style token and the front pad, for the styles started last: a reset
    /// copies one instead of running `pad_len` kernel steps (the same numbers either way).
    starts: Mutex<Vec<(Vec<u32>, KvCache)>>,
}

/// Styles whose started cache a policy keeps.
const STARTS_KEPT: usize = 32;

impl Policy {
    /// Loads a checkpoint folder with the kernel's per-step weights at `precision`.
    pub fn load(dir: &Path, precision: WeightPrecision) -> Result<Arc<Self>, ModelError> {
        let (policy, _) = Self::load_with_net(dir, precision)?;
        Ok(Arc::new(policy))
    }

    fn load_with_net(dir: &Path, precision: WeightPrecision) -> Result<(Self, TacStyleNet), ModelError> {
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
        Ok((Self { meta, kernel, precision, starts: Mutex::new(Vec::new()) }, net))
    }

    /// How the kernel stores its per-step weights.
    pub fn weight_precision(&self) -> WeightPrecision {
        self.precision
    }

    /// Checks and normalises one observation. A policy trained without tactile readings ignores
    /// those it is given.
    fn inputs(&self, state: &[f64], tactile: &[f64]) -> Result<(Vec<f32>, Vec<f32>), ModelError> {
        let c = &self.meta.config;
        check("state", state, c.state_dim)?;
        let tactile: &[f64] = if c.tactile_dim == 0 { &[] } else { tactile };
        check("tactile", tactile, c.tactile_dim)?;
        let n = &self.meta.normalization;
        Ok((n.state_f64(state), n.tactile_f64(tactile)))
    }
}

/// One rollout over a shared [`Policy`]: the style, the cache of past steps and the joint targets.
pub struct PolicySession {
    policy: Arc<Policy>,
    cache: Option<KvCache>,
    z: Vec<f32>,
    /// Joint targets (physical units): integrated from the predicted steps, or the observed state
    /// plus the step for a policy trained on recorded actions.
    target: Vec<f64>,
    steps: usize,
    /// The normalised observations since the reset (state, tactile), to restyle from.
    history: Vec<(Vec<f32>, Vec<f32>)>,
}

impl PolicySession {
    pub fn new(policy: Arc<Policy>) -> Self {
        Self { policy, cache: None, z: Vec::new(), target: Vec::new(), steps: 0, history: Vec::new() }
    }

    pub fn policy(&self) -> &Arc<Policy> {
        &self.policy
    }

    /// Whether `reset` has started a rollout.
    pub fn started(&self) -> bool {
        self.cache.is_some()
    }

    /// Control steps since the last reset.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// The style of the current rollout (empty before the first reset).
    pub fn z(&self) -> Vec<f64> {
        self.z.iter().map(|&v| v as f64).collect()
    }

    /// Starts a rollout with style `z` from the robot's current state.
    pub fn reset(&mut self, z: &[f64], state: &[f64]) -> Result<(), ModelError> {
        let p = &self.policy;
        let c = &p.meta.config;
        check("z", z, c.preset.model.style_dim)?;
        check("state", state, c.state_dim)?;
        let z: Vec<f32> = z.iter().map(|&v| v as f32).collect();
        self.cache = Some(self.started_cache(&z)?);
        self.z = z;
        self.target = state.to_vec();
        self.steps = 0;
        self.history.clear();
        Ok(())
    }

    /// A cache holding the style token of `z` and the front pad: zero steps in normalised space,
    /// as in training.
    fn started_cache(&self, z: &[f32]) -> Result<KvCache, ModelError> {
        let p = &self.policy;
        let key: Vec<u32> = z.iter().map(|v| v.to_bits()).collect();
        if let Ok(starts) = p.starts.lock() {
            if let Some((_, cache)) = starts.iter().find(|(k, _)| *k == key) {
                return Ok(cache.clone());
            }
        }
        let c = &p.meta.config;
        let mut cache = p.kernel.start(z)?;
        let (zs, zt) = (vec![0.0; c.state_dim], vec![0.0; c.tactile_dim]);
        for _ in 0..c.preset.model.pad_len {
            p.kernel.step(&mut cache, &zs, &zt, None)?;
        }
        if let Ok(mut starts) = p.starts.lock() {
            if starts.len() >= STARTS_KEPT {
                starts.remove(0);
            }
            starts.push((key, cache.clone()));
        }
        Ok(cache)
    }

    /// Changes the style in the middle of an episode: the cache is rebuilt as if the episode had
    /// run with `z` from its start (the observations replayed), and the joint targets go on from
    /// where they are. Costs one kernel step per step so far.
    pub fn restyle(&mut self, z: &[f64]) -> Result<(), ModelError> {
        if !self.started() {
            return Err(ModelError::Checkpoint("restyle() before reset()".into()));
        }
        check("z", z, self.policy.meta.config.preset.model.style_dim)?;
        let z: Vec<f32> = z.iter().map(|&v| v as f32).collect();
        let mut cache = self.started_cache(&z)?;
        for (s, t) in &self.history {
            self.policy.kernel.step(&mut cache, s, t, None)?;
        }
        self.cache = Some(cache);
        self.z = z;
        Ok(())
    }

    /// One control step with the cache: observation in, absolute joint targets out. A policy
    /// trained without tactile readings ignores `tactile`.
    pub fn act(&mut self, state: &[f64], tactile: &[f64]) -> Result<Vec<f64>, ModelError> {
        let (s, t) = self.policy.inputs(state, tactile)?;
        self.act_normalised(state, &s, &t)
    }

    fn act_normalised(&mut self, state: &[f64], s: &[f32], t: &[f32]) -> Result<Vec<f64>, ModelError> {
        let cache = self.cache.as_mut().ok_or_else(|| ModelError::Checkpoint("act() before reset()".into()))?;
        let a = self.policy.kernel.step(cache, s, t, None)?;
        self.history.push((s.to_vec(), t.to_vec()));
        self.apply(state, a)
    }

    fn apply(&mut self, state: &[f64], a: Vec<f32>) -> Result<Vec<f64>, ModelError> {
        if a.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::NonFiniteAction { step: self.steps });
        }
        let meta = &self.policy.meta;
        let delta = meta.normalization.action_to_physical(&a);
        if !meta.config.features.action.is_next_state() {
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
}

/// A policy ready to run in one process: a [`PolicySession`] over its own [`Policy`], plus the
/// network for the full-recompute path (`act_full`).
pub struct PolicyRunner {
    pub meta: CheckpointMeta,
    net: TacStyleNet,
    device: Device,
    session: PolicySession,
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
        let (policy, net) = Policy::load_with_net(dir, precision)?;
        Ok(Self {
            meta: policy.meta.clone(),
            net,
            device: Device::default(),
            session: PolicySession::new(Arc::new(policy)),
        })
    }

    /// The shared weights, for more sessions over them.
    pub fn policy(&self) -> &Arc<Policy> {
        self.session.policy()
    }

    /// How the kernel stores its per-step weights.
    pub fn weight_precision(&self) -> WeightPrecision {
        self.session.policy.precision
    }

    /// Policy steps a rollout should run (the training horizon).
    pub fn rollout_steps(&self) -> usize {
        self.meta.config.rollout_steps
    }

    /// Starts a rollout with style `z` from the robot's current state.
    pub fn reset(&mut self, z: &[f64], state: &[f64]) -> Result<(), ModelError> {
        self.session.reset(z, state)
    }

    /// One control step with the cache: observation in, absolute joint targets out. A policy
    /// trained without tactile readings ignores `tactile`.
    pub fn act(&mut self, state: &[f64], tactile: &[f64]) -> Result<Vec<f64>, ModelError> {
        self.session.act(state, tactile)
    }

    /// The style encoder's z of a whole trajectory (states and tactile readings per frame, in
    /// physical units), laid out as the training laid out its demonstrations: cut or padded
    /// (last frame repeated) to the training's longest demonstration. For a rollout of this
    /// policy it says which style the policy actually showed, in the latent's own units.
    /// `commands`: the joint targets sent at each frame, which the encoder of a policy trained on
    /// recorded actions reads with the states (`features.action` of its `config.json`); a policy
    /// trained on next states needs none and ignores them.
    pub fn encode_trajectory(
        &self,
        states: &[Vec<f64>],
        tactile: &[Vec<f64>],
        commands: Option<&[Vec<f64>]>,
    ) -> Result<Vec<f64>, ModelError> {
        let c = &self.meta.config;
        if states.is_empty() || states.len() != tactile.len() {
            return Err(ModelError::Data(format!(
                "a trajectory to encode needs one tactile reading per state, and at least one frame ({} states, {} tactile)",
                states.len(),
                tactile.len()
            )));
        }
        let frames = c.max_frames;
        let row = |v: &[Vec<f64>], t: usize| v[t.min(v.len() - 1)].iter().map(|x| *x as f32).collect::<Vec<f32>>();
        let state: Vec<Vec<f32>> = (0..frames).map(|t| row(states, t)).collect();
        // A policy trained without tactile readings ignores those it is given.
        let tact: Vec<Vec<f32>> =
            (0..frames).map(|t| if c.tactile_dim == 0 { Vec::new() } else { row(tactile, t) }).collect();
        // The encoder's action tokens are the steps the training learned: to the next state, or
        // to each frame's commanded target (past the trajectory's end, "stop": the last state).
        let commanded = match (c.features.action.is_next_state(), commands) {
            (true, _) => None,
            (false, None) => {
                return Err(ModelError::Data(format!(
                    "this policy learned {}: its style encoder reads each frame's commanded target with the state",
                    c.features.action.describe()
                )))
            }
            (false, Some(cmd)) if cmd.len() != states.len() => {
                return Err(ModelError::Data(format!(
                    "a trajectory to encode needs one commanded target per state ({} states, {} targets)",
                    states.len(),
                    cmd.len()
                )))
            }
            (false, Some(cmd)) => Some(
                (0..frames)
                    .map(|t| if t < cmd.len() { row(cmd, t) } else { row(states, states.len() - 1) })
                    .collect::<Vec<Vec<f32>>>(),
            ),
        };
        let none = Vec::new();
        for (field, rows, dim) in [
            ("state", &state, c.state_dim),
            ("tactile", &tact, c.tactile_dim),
            ("command", commanded.as_ref().unwrap_or(&none), c.state_dim),
        ] {
            if let Some(r) = rows.iter().find(|r| r.len() != dim) {
                return Err(ModelError::Dimension { field, expected: dim, got: r.len() });
            }
            if rows.iter().flatten().any(|x| !x.is_finite()) {
                return Err(ModelError::Data(format!("a trajectory to encode has a non-finite {field} reading")));
            }
        }
        let episode = data::Episode {
            index: 0,
            task: c.task.map(|t| t.to_string()).unwrap_or_default(),
            style_value: 0.0,
            style_label: String::new(),
            style_measured: f64::NAN,
            seed: 0,
            axes: Vec::new(),
            state,
            tactile: tact,
            grasp_pos: Vec::new(),
            action: Vec::new(),
            command: Vec::new(),
            commanded,
        };
        let norm = &self.meta.normalization;
        let prep = crate::prep::Prepared::new(&[episode], norm, &c.preset.model, c.preset.train.align_len)?;
        let z = crate::train::encode_prepared(&self.net, &prep, 0, norm, &c.preset, &self.device)?;
        if z.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::Data("the style encoder gave a non-finite z for this trajectory".into()));
        }
        Ok(z)
    }

    /// The same step without the cache: re-encodes the whole history, as the reference does.
    /// Kept for benchmarks and to check the cache against.
    pub fn act_full(&mut self, state: &[f64], tactile: &[f64]) -> Result<Vec<f64>, ModelError> {
        let (s, t) = self.session.policy.inputs(state, tactile)?;
        if !self.session.started() {
            return Err(ModelError::Checkpoint("act_full() before reset()".into()));
        }
        let (ds, dt) = (s.len(), t.len());
        self.session.history.push((s, t));
        // The front pad (zero steps), then every step of the episode.
        let pad = self.meta.config.preset.model.pad_len;
        let l = pad + self.session.history.len();
        let mut states = vec![0.0f32; pad * ds];
        let mut tactile = vec![0.0f32; pad * dt];
        for (s, t) in &self.session.history {
            states.extend_from_slice(s);
            tactile.extend_from_slice(t);
        }
        let st = Tensor::<3>::from_data(TensorData::new(states, [1, l, ds]), &self.device);
        let tt = Tensor::<3>::from_data(TensorData::new(tactile, [1, l, dt]), &self.device);
        let z =
            Tensor::<2>::from_data(TensorData::new(self.session.z.clone(), [1, self.session.z.len()]), &self.device);
        let mask = block_causal_mask_k(l, self.net.tokens_per_step(), &self.device);
        let out = self.net.forward(st, tt, z, &mask);
        let a = out.narrow(1, l - 1, 1).into_data().try_to_vec::<f32>();
        self.session.apply(state, a.map_err(|e| ModelError::Checkpoint(format!("{e:?}")))?)
    }
}
