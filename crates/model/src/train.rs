//! Training: behaviour cloning with corrective noise plus λ·L_prop, seeded per epoch so that an
//! interrupted run resumed from its last checkpoint ends at the same weights.

use std::path::Path;
use std::time::Instant;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::store::{ModuleSnapshot, SafetensorsStore};
use burn::tensor::{Device, Tensor, TensorData};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use serde::Serialize;

use crate::checkpoint::*;
use crate::config::{Method, Preset, Target};
use crate::net::{block_causal_mask_k, TacStyleNet};
use crate::prep::{Normalization, Prepared};
use crate::ModelError;

/// Floors of the normalisation scales (rad-scale states, newton-scale tactile).
pub const STATE_FLOOR: f64 = 0.01;
pub const TACTILE_FLOOR: f64 = 0.01;

/// What a training run is asked to do.
#[derive(Clone, Debug)]
pub struct TrainOptions {
    pub method: Method,
    pub seed: u64,
    /// Continue from the checkpoint in the output folder.
    pub resume: bool,
    /// Stop (after checkpointing) once this many epochs are done, as if interrupted.
    pub stop_after: Option<usize>,
    /// Replace a checkpoint already in the output folder (without it, that is an error).
    pub overwrite: bool,
    /// `baseline` only: the text conditioning and one embedding per episode (zeros = no label).
    pub text: Option<TextTraining>,
}

/// The frozen text embeddings a baseline is conditioned on.
#[derive(Clone, Debug)]
pub struct TextTraining {
    pub conditioning: TextConditioning,
    /// One row per dataset episode, `conditioning.dim` long.
    pub embeddings: Vec<Vec<f32>>,
}

impl TrainOptions {
    /// Options for `method` with `seed`, no resume, no stop.
    pub fn new(method: Method, seed: u64) -> Self {
        Self { method, seed, resume: false, stop_after: None, overwrite: false, text: None }
    }
}

/// One epoch's losses (means over its batches).
#[derive(Clone, Debug, Serialize)]
pub struct EpochLog {
    pub epoch: usize,
    pub epochs: usize,
    pub loss: f64,
    pub bc: f64,
    pub prop: f64,
    pub beta: f64,
    pub seconds: f64,
}

/// What a finished (or stopped) run reports.
#[derive(Clone, Debug)]
pub struct TrainSummary {
    /// `--resume`: the epoch the run continued from (`None`: it started from scratch, e.g.
    /// because it was killed before its first checkpoint).
    pub resumed_from: Option<usize>,
    pub epochs_done: usize,
    pub finished: bool,
    pub seconds: f64,
    pub last: Option<EpochLog>,
}

fn mix(seed: u64, salt: u64, epoch: usize) -> u64 {
    data::derive_seed(seed ^ salt.wrapping_mul(0x2545_F491_4F6C_DD1D), epoch as u64)
}

/// One batch on the training device: noisy inputs, corrective targets, pairwise distances.
pub struct Batch {
    pub states: Tensor<3>,
    pub tactile: Tensor<3>,
    pub targets: Tensor<3>,
    pub distances: Tensor<2>,
    /// Several named style axes: [b, b, k] per-axis distances (`Prepared::with_axes`).
    pub axis_distances: Option<Tensor<3>>,
    /// Baselines: the text embeddings that replace z.
    pub cond: Option<Tensor<2>>,
}

impl Prepared {
    /// Builds the batch `idx` with training noise drawn from `rng` (none when `noise` is false).
    pub fn batch(
        &self,
        idx: &[usize],
        norm: &Normalization,
        preset: &Preset,
        rng: &mut impl rand::Rng,
        noise: bool,
        device: &Device,
    ) -> Batch {
        let (l, ds, dt) = (self.len, self.state_dim, self.tactile_dim);
        let pad = preset.model.pad_len;
        let b = idx.len();
        let mut s = Vec::with_capacity(b * l * ds);
        let mut t = Vec::with_capacity(b * l * dt);
        let mut a = Vec::with_capacity(b * l * ds);
        for &i in idx {
            s.extend_from_slice(&self.states[i * l * ds..(i + 1) * l * ds]);
            t.extend_from_slice(&self.tactile[i * l * dt..(i + 1) * l * dt]);
            a.extend_from_slice(&self.actions[i * l * ds..(i + 1) * l * ds]);
        }
        if noise {
            for bi in 0..b {
                for step in pad..l {
                    for k in 0..ds {
                        let n: f64 = StandardNormal.sample(rng);
                        let n = (n * preset.train.state_noise * (norm.state_norm_std[k] + 1e-6)) as f32;
                        let o = (bi * l + step) * ds + k;
                        s[o] += n;
                        // The action that still reaches the clean next state.
                        a[o] -= (n as f64 / norm.action_std[k]) as f32;
                    }
                    for k in 0..dt {
                        let n: f64 = StandardNormal.sample(rng);
                        t[(bi * l + step) * dt + k] +=
                            (n * preset.train.tactile_noise * (norm.tactile_norm_std[k] + 1e-6)) as f32;
                    }
                }
            }
        }
        let mut d = vec![0.0f32; b * b];
        for (x, &i) in idx.iter().enumerate() {
            for (y, &j) in idx.iter().enumerate() {
                d[x * b + y] = self.distances[i * self.n + j];
            }
        }
        Batch {
            states: Tensor::from_data(TensorData::new(s, [b, l, ds]), device),
            tactile: Tensor::from_data(TensorData::new(t, [b, l, dt]), device),
            targets: Tensor::from_data(TensorData::new(a, [b, l, ds]), device),
            distances: Tensor::from_data(TensorData::new(d, [b, b]), device),
            axis_distances: (self.axes() > 0).then(|| {
                let k = self.axes();
                let mut d = Vec::with_capacity(b * b * k);
                for &i in idx {
                    for &j in idx {
                        let o = (i * self.n + j) * k;
                        d.extend_from_slice(&self.axis_distances[o..o + k]);
                    }
                }
                Tensor::from_data(TensorData::new(d, [b, b, k]), device)
            }),
            cond: self.cond.as_ref().map(|c| {
                let dim = c.first().map_or(0, Vec::len);
                let rows: Vec<f32> = idx.iter().flat_map(|&i| c[i].iter().copied()).collect();
                Tensor::from_data(TensorData::new(rows, [b, dim]), device)
            }),
        }
    }
}

/// Losses of one batch: (total, behaviour cloning, proportionality). `z_noise` > 0 conditions the
/// policy on z plus Gaussian noise of that many times the batch's std of z (drawn from the
/// device's generator; `TrainConfig::z_noise`).
pub fn losses(
    net: &TacStyleNet,
    batch: &Batch,
    mask: &Tensor<4>,
    pad: usize,
    lambda: f64,
    z_noise: f64,
) -> (Tensor<1>, Tensor<1>, Tensor<1>) {
    let [b, l, _] = batch.states.dims();
    let z = match &batch.cond {
        Some(c) => c.clone(),
        None => net.encode_style(batch.states.clone(), batch.tactile.clone(), batch.targets.clone()),
    };
    let z_policy = if z_noise > 0.0 && b >= 2 && batch.cond.is_none() {
        let spread = z.clone().detach().var(0).sqrt().mul_scalar(z_noise);
        let eps = Tensor::<2>::random(z.dims(), burn::tensor::Distribution::Normal(0.0, 1.0), &z.device());
        z.clone() + eps * spread
    } else {
        z.clone()
    };
    let pred = net.forward(batch.states.clone(), batch.tactile.clone(), z_policy, mask);
    let diff = pred.narrow(1, pad, l - pad) - batch.targets.clone().narrow(1, pad, l - pad);
    let bc = diff.powi_scalar(2).mean();
    let device = z.device();
    let prop = if b >= 2 && batch.cond.is_none() {
        let [_, n] = z.dims();
        let zi = z.clone().reshape([b, 1, n]);
        let zj = z.reshape([1, b, n]);
        let mut m = vec![0.0f32; b * b];
        for i in 0..b {
            for j in i + 1..b {
                m[i * b + j] = 1.0;
            }
        }
        let pairs = (b * (b - 1) / 2) as f64;
        match &batch.axis_distances {
            // One term per named axis on its own dimension, summed: each axis is held to its
            // own style as the one-style L_prop holds z to the trajectory distance.
            Some(d) => {
                let dz = (zi - zj).powi_scalar(2).add_scalar(1e-12).sqrt();
                let beta = net.log_beta.val().exp().reshape([1, 1, n]);
                let resid = dz - d.clone() * beta;
                let m = Tensor::<3>::from_data(TensorData::new(m, [b, b, 1]), &device);
                (resid.powi_scalar(2) * m).sum().div_scalar(pairs)
            }
            None => {
                let dz = (zi - zj).powi_scalar(2).sum_dim(2).reshape([b, b]).add_scalar(1e-12).sqrt();
                let beta = net.log_beta.val().exp().reshape([1, 1]);
                let resid = dz - batch.distances.clone() * beta;
                let m = Tensor::<2>::from_data(TensorData::new(m, [b, b]), &device);
                (resid.powi_scalar(2) * m).sum().div_scalar(pairs)
            }
        }
    } else {
        Tensor::zeros([1], &device)
    };
    let total = bc.clone() + prop.clone().mul_scalar(lambda);
    (total, bc, prop)
}

fn scalar(t: Tensor<1>) -> f64 {
    t.into_data().try_to_vec::<f32>().ok().and_then(|v| v.first().copied()).map(f64::from).unwrap_or(f64::NAN)
}

/// Initial weights come from the device's random generator, which every thread of the process
/// shares: seeding it and drawing the weights happen under this lock, so the weights depend on
/// the seed alone even when several models are built at once. (Dropout draws from the same
/// generator during training; concurrent trainings with dropout > 0 in one process are therefore
/// not reproducible, separate processes are.)
static INIT_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// A freshly initialised network for `seed`.
pub fn init_network(preset: &Preset, state_dim: usize, tactile_dim: usize, seed: u64, device: &Device) -> TacStyleNet {
    let _guard = INIT_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    device.seed(seed);
    TacStyleNet::new(&preset.model, state_dim, tactile_dim, device)
}

/// The training device: the default device (CPU `flex` unless a GPU feature is on), with autodiff.
pub fn training_device() -> Device {
    Device::default().autodiff()
}

/// Trains on `dataset` (read from `dataset_dir`) and writes the checkpoint into `out`.
pub fn train(
    dataset: &data::Dataset,
    dataset_dir: &Path,
    preset: &Preset,
    opts: &TrainOptions,
    out: &Path,
    mut on_epoch: impl FnMut(&EpochLog),
) -> Result<TrainSummary, ModelError> {
    preset.validate()?;
    if opts.stop_after == Some(0) {
        return Err(ModelError::Config("stop_after must be at least 1 epoch".into()));
    }
    let existing = prepare_output(out, opts.resume, opts.overwrite)?;
    // The preset's target: the demonstrator's commanded joint targets, where the dataset records
    // them and no other action was asked for (the checkpoint's `features` says which was learned).
    let commanded;
    let dataset =
        if preset.train.target == Target::Commanded && dataset.recorded_commands && dataset.keys.action.is_next_state()
        {
            let mut d = dataset.clone();
            d.learn_from(&data::ActionSource::Absolute(data::COMMAND.into()));
            commanded = d;
            &commanded
        } else {
            dataset
        };
    let started = Instant::now();
    let device = training_device();
    let lambda_paper = match opts.method {
        Method::Ours => preset.train.lambda_prop,
        Method::OursP | Method::Baseline => 0.0,
    };
    let mut preset = preset.clone();
    let text = match (opts.method, &opts.text) {
        (Method::Baseline, Some(t)) => {
            if t.embeddings.len() != dataset.episodes.len()
                || t.embeddings.iter().any(|e| e.len() != t.conditioning.dim || e.iter().any(|v| !v.is_finite()))
            {
                return Err(ModelError::Data(format!(
                    "baseline: need {} finite text embeddings of size {}",
                    dataset.episodes.len(),
                    t.conditioning.dim
                )));
            }
            // The style token's MLP takes the embedding instead of z.
            preset.model.style_dim = t.conditioning.dim;
            Some(t)
        }
        (Method::Baseline, None) => return Err(ModelError::Data("baseline: no text embeddings given".into())),
        (_, _) => None,
    };
    if preset.model.image_dim > 0 {
        return Err(ModelError::Data(format!(
            "the preset asks for {} image features per step, but the dataset has no image features",
            preset.model.image_dim
        )));
    }
    // A dataset over several styles gives z one dimension per named axis (all of the dataset's
    // axes unless the preset names some); the baselines keep their text conditioning.
    if opts.method != Method::Baseline {
        if preset.model.style_axes.is_empty() && dataset.meta.style_axes.len() >= 2 {
            preset.model.style_axes = dataset.meta.style_axes.iter().map(|a| a.name.clone()).collect();
        }
        if !preset.model.style_axes.is_empty() {
            preset.model.style_dim = preset.model.style_axes.len();
            // Recorded in the checkpoint: the pooling a latent over several styles trains with.
            preset.model.style_pool = Some(preset.model.pool());
        }
    } else {
        preset.model.style_axes.clear();
    }
    // The epochs this dataset gets (`min_steps`); the checkpoint records them.
    preset.train.epochs = preset.train.epochs_for(dataset.episodes.len());
    let preset = &preset;
    let norm = Normalization::fit(&dataset.episodes, STATE_FLOOR, TACTILE_FLOOR)?;
    // λ is given in the paper's units; our BC term is on actions divided by their std.
    let lambda = norm.internal_lambda(lambda_paper);
    let mut prep = Prepared::new(&dataset.episodes, &norm, &preset.model, preset.train.align_len)?;
    prep.cond = text.map(|t| t.embeddings.clone());
    if !preset.model.style_axes.is_empty() {
        prep = prep.with_axes(&dataset.episodes, &preset.model.style_axes)?;
    }
    let config = CheckpointConfig {
        format: "tacstyle-checkpoint-1".into(),
        method: opts.method,
        seed: opts.seed,
        preset: preset.clone(),
        lambda_prop: lambda_paper,
        lambda_prop_internal: lambda,
        bc_scale: norm.bc_scale(),
        task: dataset.meta.task,
        style_unit: dataset.meta.style_unit.clone(),
        state_dim: prep.state_dim,
        tactile_dim: prep.tactile_dim,
        state_names: dataset.names.state.clone(),
        tactile_names: dataset.names.tactile.clone(),
        features: dataset.keys.clone(),
        seq_len: prep.len,
        max_frames: prep.max_frames,
        rollout_steps: prep.max_frames + preset.model.end_pad - 1,
        fps: dataset.fps,
        dataset_fingerprint: fingerprint(dataset_dir)?,
        dataset_episodes: dataset.episodes.len(),
        text: text.map(|t| t.conditioning.clone()),
    };
    std::fs::create_dir_all(out).map_err(|e| ModelError::io(out, e))?;

    let mut net = init_network(preset, prep.state_dim, prep.tactile_dim, opts.seed, &device);
    let mut optim = AdamConfig::new().init();
    let mut start_epoch = 0;
    let mut resumed_from = None;
    if let Some(state) = existing {
        let old: CheckpointConfig = read_json(&out.join(CONFIG_FILE))?;
        if old != config {
            return Err(ModelError::Checkpoint(format!(
                "{}: cannot resume, the checkpoint was made with another configuration, seed or dataset ({} differ)",
                out.display(),
                differing_fields(&old, &config).join(", ")
            )));
        }
        if state.finished {
            return Ok(TrainSummary {
                resumed_from: Some(state.epochs_done),
                epochs_done: state.epochs_done,
                finished: true,
                seconds: 0.0,
                last: None,
            });
        }
        let (model_path, optimizer_path) = snapshot_files(out, &state)?;
        load_weights(&mut net, &model_path)?;
        // The optimizer state is keyed by parameter id, which safetensors does not keep: give the
        // parameters the ids they had when the state was saved.
        if state.param_ids.len() != param_ids(&net).len() {
            return Err(ModelError::Checkpoint(format!("{}: parameter ids do not match the model", out.display())));
        }
        net = net.map(&mut AssignIds { ids: state.param_ids.clone(), next: 0 });
        let bytes = std::fs::read(&optimizer_path).map_err(|e| ModelError::io(&optimizer_path, e))?;
        optim = optim
            .from_bytes(burn::tensor::Bytes::from_bytes_vec(bytes))
            .map_err(|e| ModelError::Checkpoint(format!("{}: {e:?}", optimizer_path.display())))?;
        start_epoch = state.epochs_done;
        resumed_from = Some(start_epoch);
    }
    write_json(&out.join(CONFIG_FILE), &config)?;
    write_json(&out.join(NORMALIZATION_FILE), &norm)?;

    let mask = block_causal_mask_k(prep.len, net.tokens_per_step(), &device);
    let epochs = preset.train.epochs;
    let mut last = None;
    let mut done = start_epoch;
    for epoch in start_epoch..epochs {
        let t0 = Instant::now();
        device.seed(mix(opts.seed, 1, epoch));
        let mut rng = rand::rngs::StdRng::seed_from_u64(mix(opts.seed, 2, epoch));
        let mut order: Vec<usize> = (0..prep.n).collect();
        order.shuffle(&mut rng);
        let (mut sum, mut sum_bc, mut sum_prop, mut batches) = (0.0, 0.0, 0.0, 0.0);
        for idx in order.chunks(preset.train.batch_size) {
            let batch = prep.batch(idx, &norm, preset, &mut rng, true, &device);
            let (loss, bc, prop) = losses(&net, &batch, &mask, preset.model.pad_len, lambda, preset.train.z_noise);
            let (l, b, p) = (scalar(loss.clone()), scalar(bc), scalar(prop));
            if !l.is_finite() {
                return Err(ModelError::Diverged { epoch, loss: l });
            }
            let grads = GradientsParams::from_grads(loss.backward(), &net);
            net = optim.step(preset.train.lr_at(epoch), net, grads);
            sum += l;
            sum_bc += b;
            sum_prop += p;
            batches += 1.0;
        }
        done = epoch + 1;
        let log = EpochLog {
            epoch: done,
            epochs,
            loss: sum / batches,
            bc: sum_bc / batches,
            prop: sum_prop / batches,
            beta: scalar(net.log_beta.val()).exp(),
            seconds: t0.elapsed().as_secs_f64(),
        };
        on_epoch(&log);
        last = Some(log);
        let stop = opts.stop_after.is_some_and(|s| done >= s);
        if done.is_multiple_of(preset.train.checkpoint_every) || done == epochs || stop {
            save_training(&net, &optim, out, done, epochs)?;
        }
        if stop && done < epochs {
            return Ok(TrainSummary {
                resumed_from,
                epochs_done: done,
                finished: false,
                seconds: started.elapsed().as_secs_f64(),
                last,
            });
        }
    }
    let eval_net = net.valid();
    let latents = compute_latents(&eval_net, &prep, &norm, preset)?;
    // The finished checkpoint: weights and latents first, then the state that says so (the commit),
    // then the resume snapshots are no longer needed.
    save_model(&net, &out.join(MODEL_FILE))?;
    write_json(&out.join(LATENTS_FILE), &latents)?;
    let state = TrainingState {
        epochs_done: done,
        epochs_total: epochs,
        finished: true,
        param_ids: param_ids(&net),
        snapshot: None,
    };
    write_json(&out.join(STATE_FILE), &state)?;
    remove_if_present(&out.join(RESUME_DIR))?;
    remove_if_present(&out.join(OPTIMIZER_FILE))?;
    Ok(TrainSummary { resumed_from, epochs_done: done, finished: true, seconds: started.elapsed().as_secs_f64(), last })
}

/// The `config.json` fields (`preset.train.lr`, …) in which two configurations differ.
fn differing_fields(a: &CheckpointConfig, b: &CheckpointConfig) -> Vec<String> {
    fn walk(prefix: &str, a: &serde_json::Value, b: &serde_json::Value, out: &mut Vec<String>) {
        match (a, b) {
            (serde_json::Value::Object(x), serde_json::Value::Object(y)) => {
                let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
                for k in keys {
                    let null = serde_json::Value::Null;
                    let p = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                    walk(&p, x.get(k).unwrap_or(&null), y.get(k).unwrap_or(&null), out);
                }
            }
            _ if a != b => out.push(prefix.to_string()),
            _ => {}
        }
    }
    let mut out = Vec::new();
    let (a, b) = (serde_json::to_value(a).unwrap_or_default(), serde_json::to_value(b).unwrap_or_default());
    walk("", &a, &b, &mut out);
    out
}

/// The files a checkpoint folder may hold; `--overwrite` removes them (the state first, so no
/// moment has a folder that claims to be finished with half of another run's files).
const CHECKPOINT_FILES: [&str; 7] =
    [STATE_FILE, LATENTS_FILE, SWEEP_FILE, MODEL_FILE, OPTIMIZER_FILE, CONFIG_FILE, NORMALIZATION_FILE];

fn remove_if_present(path: &Path) -> Result<(), ModelError> {
    let r = if path.is_dir() { std::fs::remove_dir_all(path) } else { std::fs::remove_file(path) };
    match r {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(ModelError::io(path, e)),
        _ => Ok(()),
    }
}

/// Checks the output folder before any work and readies it: a file in its place is an error; a
/// checkpoint already there is an error unless `resume` (continue it) or `overwrite` (remove it
/// first). Returns the state to resume from; `None` starts from scratch — also under `resume`
/// when the folder has no committed checkpoint yet (a run killed before its first one), whose
/// leftovers are removed.
pub fn prepare_output(out: &Path, resume: bool, overwrite: bool) -> Result<Option<TrainingState>, ModelError> {
    if out.exists() && !out.is_dir() {
        return Err(ModelError::Checkpoint(format!("{}: exists and is not a folder", out.display())));
    }
    let state_path = out.join(STATE_FILE);
    let has_any = CHECKPOINT_FILES.iter().any(|f| out.join(f).exists()) || out.join(RESUME_DIR).exists();
    if resume && state_path.is_file() {
        let state: TrainingState = read_json(&state_path)?;
        return Ok(Some(state));
    }
    if has_any && !resume && !overwrite {
        let what = match read_json::<TrainingState>(&state_path) {
            Ok(s) if s.finished => format!("a finished checkpoint ({} epochs)", s.epochs_done),
            Ok(s) => format!("an unfinished checkpoint (epoch {} of {})", s.epochs_done, s.epochs_total),
            Err(_) => "checkpoint files".to_string(),
        };
        return Err(ModelError::Checkpoint(format!(
            "{} already holds {what}: pass --resume to continue it or --overwrite to replace it",
            out.display()
        )));
    }
    for f in CHECKPOINT_FILES {
        remove_if_present(&out.join(f))?;
    }
    remove_if_present(&out.join(RESUME_DIR))?;
    Ok(None)
}

/// The weights and optimizer files `state` commits to, checked against their recorded hashes.
fn snapshot_files(out: &Path, state: &TrainingState) -> Result<(std::path::PathBuf, std::path::PathBuf), ModelError> {
    let Some(s) = &state.snapshot else {
        // Checkpoints of older versions kept them at the top.
        return Ok((out.join(MODEL_FILE), out.join(OPTIMIZER_FILE)));
    };
    let rel = Path::new(&s.dir);
    if rel.is_absolute() || !rel.components().all(|c| matches!(c, std::path::Component::Normal(_))) {
        return Err(ModelError::Checkpoint(format!(
            "{}: snapshot folder '{}' is outside the checkpoint",
            out.display(),
            s.dir
        )));
    }
    let dir = out.join(rel);
    let (m, o) = (dir.join(MODEL_FILE), dir.join(OPTIMIZER_FILE));
    for (path, want) in [(&m, &s.model_sha256), (&o, &s.optimizer_sha256)] {
        let got = data::sha256_file(path).map_err(|e| ModelError::Checkpoint(e.to_string()))?;
        if &got != want {
            return Err(ModelError::Checkpoint(format!(
                "{}: does not match the SHA-256 in {STATE_FILE} (damaged snapshot)",
                path.display()
            )));
        }
    }
    Ok((m, o))
}

fn save_model(net: &TacStyleNet, path: &Path) -> Result<(), ModelError> {
    base::remove_stale_temps(path);
    let tmp = base::tmp_path(path);
    let mut store = SafetensorsStore::from_file(&tmp);
    if let Err(e) = net.save_into(&mut store) {
        let _ = std::fs::remove_file(&tmp);
        return Err(ModelError::Checkpoint(format!("{}: {e:?}", path.display())));
    }
    if let Ok(f) = std::fs::File::open(&tmp) {
        let _ = f.sync_all();
    }
    std::fs::rename(&tmp, path).map_err(|e| ModelError::io(path, e))
}

/// A resumable checkpoint: the snapshot into a fresh `resume/epoch-N/`, then the state that
/// commits to it, then older snapshots removed.
fn save_training(
    net: &TacStyleNet,
    optim: &burn::optim::ModuleOptimizer,
    out: &Path,
    done: usize,
    total: usize,
) -> Result<(), ModelError> {
    let rel = format!("{RESUME_DIR}/epoch-{done:06}");
    let dir = out.join(&rel);
    remove_if_present(&dir)?;
    std::fs::create_dir_all(&dir).map_err(|e| ModelError::io(&dir, e))?;
    let model_path = dir.join(MODEL_FILE);
    save_model(net, &model_path)?;
    let bytes = optim.into_bytes().map_err(|e| ModelError::Checkpoint(format!("optimizer state: {e:?}")))?;
    let optimizer_path = dir.join(OPTIMIZER_FILE);
    write_atomic(&optimizer_path, &bytes)?;
    let hash = |p: &Path| data::sha256_file(p).map_err(|e| ModelError::Checkpoint(e.to_string()));
    let snapshot =
        Snapshot { dir: rel.clone(), model_sha256: hash(&model_path)?, optimizer_sha256: hash(&optimizer_path)? };
    let state = TrainingState {
        epochs_done: done,
        epochs_total: total,
        finished: false,
        param_ids: param_ids(net),
        snapshot: Some(snapshot),
    };
    write_json(&out.join(STATE_FILE), &state)?;
    let keep = format!("epoch-{done:06}");
    if let Ok(entries) = std::fs::read_dir(out.join(RESUME_DIR)) {
        for e in entries.flatten() {
            if e.file_name().to_string_lossy() != keep {
                remove_if_present(&e.path())?;
            }
        }
    }
    Ok(())
}

/// Parameter ids in visiting order.
fn param_ids(net: &TacStyleNet) -> Vec<u64> {
    struct Ids(Vec<u64>);
    impl burn::module::ModuleVisitor for Ids {
        fn visit_float<const D: usize>(&mut self, param: &burn::module::Param<Tensor<D>>) {
            self.0.push(param.id.val());
        }
    }
    let mut v = Ids(Vec::new());
    net.visit(&mut v);
    v.0
}

/// Gives parameters ids in visiting order.
struct AssignIds {
    ids: Vec<u64>,
    next: usize,
}

impl burn::module::ModuleMapper for AssignIds {
    fn map_float<const D: usize>(
        &mut self,
        mut param: burn::module::Param<Tensor<D>>,
    ) -> burn::module::Param<Tensor<D>> {
        if let Some(&id) = self.ids.get(self.next) {
            param.id = burn::module::ParamId::from(id);
        }
        self.next += 1;
        param
    }
}

/// The style encoder's z of the prepared demonstration `i`, without training noise (the values
/// as they come: the caller says what a non-finite one means).
pub(crate) fn encode_prepared(
    net: &TacStyleNet,
    prep: &Prepared,
    i: usize,
    norm: &Normalization,
    preset: &Preset,
    device: &Device,
) -> Result<Vec<f64>, ModelError> {
    // No noise is drawn: the generator only satisfies the signature.
    let mut rng = rand::rngs::StdRng::seed_from_u64(0);
    let b = prep.batch(&[i], norm, preset, &mut rng, false, device);
    let z = net.encode_style(b.states, b.tactile, b.targets);
    Ok(z.into_data()
        .try_to_vec::<f32>()
        .map_err(|e| ModelError::Checkpoint(format!("{e:?}")))?
        .into_iter()
        .map(f64::from)
        .collect())
}

/// z of every training demonstration with the encoder in eval mode (no dropout, no noise).
pub fn compute_latents(
    net: &TacStyleNet,
    prep: &Prepared,
    norm: &Normalization,
    preset: &Preset,
) -> Result<Latents, ModelError> {
    let device = Device::default();
    let mut demos = Vec::with_capacity(prep.n);
    for i in 0..prep.n {
        let z = encode_prepared(net, prep, i, norm, preset, &device)?;
        if z.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::Diverged { epoch: preset.train.epochs, loss: f64::NAN });
        }
        demos.push(DemoLatent {
            episode: i,
            style_value: prep.styles[i],
            style_label: prep.labels[i].clone(),
            z,
            axes: prep.axes.iter().map(|a| a.asked[i]).collect(),
        });
    }
    let dims = demos[0].z.len();
    let z_min_all: Vec<f64> = (0..dims).map(|k| demos.iter().map(|d| d.z[k]).fold(f64::INFINITY, f64::min)).collect();
    let z_max_all: Vec<f64> =
        (0..dims).map(|k| demos.iter().map(|d| d.z[k]).fold(f64::NEG_INFINITY, f64::max)).collect();
    let lo = demos.iter().min_by(|a, b| a.z[0].total_cmp(&b.z[0])).cloned();
    let hi = demos.iter().max_by(|a, b| a.z[0].total_cmp(&b.z[0])).cloned();
    let (Some(lo), Some(hi)) = (lo, hi) else { return Err(ModelError::Data("no demonstrations".into())) };
    let styles = style_means(&demos, |d| (d.style_value, d.style_label.clone()));
    let betas: Vec<f64> = net
        .log_beta
        .val()
        .into_data()
        .try_to_vec::<f32>()
        .map_err(|e| ModelError::Checkpoint(format!("{e:?}")))?
        .into_iter()
        .map(|b| f64::from(b).exp())
        .collect();
    let axes = prep
        .axes
        .iter()
        .enumerate()
        .map(|(a, axis)| {
            let by_z = |i: &usize, j: &usize| demos[*i].z[a].total_cmp(&demos[*j].z[a]);
            let lo = (0..demos.len()).min_by(by_z).unwrap_or(0);
            let hi = (0..demos.len()).max_by(by_z).unwrap_or(0);
            LatentAxis {
                name: axis.name.clone(),
                unit: axis.unit.clone(),
                dim: a,
                z_min: z_min_all[a],
                z_max: z_max_all[a],
                z_min_label: axis.labels[lo].clone(),
                z_max_label: axis.labels[hi].clone(),
                z_min_style: axis.asked[lo],
                z_max_style: axis.asked[hi],
                styles: style_means(&demos, |d| (axis.asked[d.episode], axis.labels[d.episode].clone())),
                beta: betas.get(a).copied().unwrap_or(f64::NAN),
                calibration: None,
            }
        })
        .collect();
    Ok(Latents {
        z_min: z_min_all[0],
        z_max: z_max_all[0],
        z_min_label: lo.style_label.clone(),
        z_max_label: hi.style_label.clone(),
        z_min_style: lo.style_value,
        z_max_style: hi.style_value,
        z_min_all,
        z_max_all,
        styles,
        demos,
        beta: scalar(net.log_beta.val()).exp(),
        calibration: None,
        axes,
    })
}

/// The mean z of the demonstrations of each distinct style value (as `key` gives it, with its
/// label), in increasing value.
fn style_means(demos: &[DemoLatent], key: impl Fn(&DemoLatent) -> (f64, String)) -> Vec<StyleLatent> {
    let mut groups: Vec<(f64, String, Vec<&DemoLatent>)> = Vec::new();
    for d in demos {
        let (v, label) = key(d);
        match groups.iter_mut().find(|g| g.0.total_cmp(&v).is_eq()) {
            Some(g) => g.2.push(d),
            None => groups.push((v, label, vec![d])),
        }
    }
    groups.sort_by(|a, b| a.0.total_cmp(&b.0));
    let dims = demos.first().map_or(0, |d| d.z.len());
    groups
        .into_iter()
        .map(|(v, label, ds)| StyleLatent {
            style_value: v,
            style_label: label,
            mean_z: (0..dims).map(|k| ds.iter().map(|d| d.z[k]).sum::<f64>() / ds.len() as f64).collect(),
        })
        .collect()
}
