//! `eval` owns measured behaviour: closed-loop rollouts of a trained policy in the simulator,
//! the style each rollout achieved (the task's style measure, in physical units) and its tactile
//! summary; [`experiment`], the prompt-set evaluation behind `tacstyle eval`; and [`sweep`], the
//! z → style map of a checkpoint with the label-free calibration of its style axis.

pub mod baseline;
pub mod embedder;
pub mod experiment;
pub mod figures;
pub mod reproduce;
pub mod reproduce_space;
pub mod space;
pub mod sweep;

use serde::Serialize;
use sim::{Env, FoldEnv, FoldSceneConfig, Observation, SceneView, SimError, Task, WipeEnv, WipeSceneConfig};

/// Start-position noise (± m per axis) of the measurements that average several rollouts (the
/// two-style evaluation, `sweep --rollouts`). At the firm, slow corner of the grid
/// the closed loop is sensitive: z changes of 0.4 % of the range moved one rollout's height by
/// up to 29 % of its range (a stroke that dips or not), so one deterministic rollout per
/// decision measures a sample, not the behaviour; rollouts from starts a few millimetres apart,
/// averaged, measure the behaviour (README, "Two styles at once").
pub const START_NOISE: f64 = 0.003;

/// Mean and standard error of the mean.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MeanSe {
    pub mean: f64,
    pub se: f64,
    pub n: usize,
}

pub fn mean_se(v: &[f64]) -> MeanSe {
    let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len();
    if n == 0 {
        return MeanSe { mean: f64::NAN, se: f64::NAN, n };
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    let se = if n > 1 {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt() / (n as f64).sqrt()
    } else {
        0.0
    };
    MeanSe { mean, se, n }
}

#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Model(#[from] model::ModelError),
    /// What this evaluation cannot do (a task without a scene, a baseline asked for a sweep, …).
    #[error("{0}")]
    Unsupported(String),
    /// Malformed input: a prompt file, a report, a calibration, a JSON document.
    #[error("{0}")]
    Invalid(String),
    #[error("{path}: {source}")]
    Io { path: std::path::PathBuf, source: std::io::Error },
}

/// One frame of a rollout, in physical units.
#[derive(Clone, Debug, Serialize)]
pub struct Frame {
    pub t: usize,
    pub state: Vec<f64>,
    pub tactile: Vec<f64>,
    pub grasp_pos: [f64; 3],
    /// The joint targets applied at this frame (the policy's, after the safety filter).
    pub command: Vec<f64>,
}

/// What a rollout did.
#[derive(Clone, Debug, Serialize)]
pub struct RolloutResult {
    pub task: String,
    pub z: Vec<f64>,
    pub seed: u64,
    /// The task's style measure (wipe: mean grasp height above the table over the sweep, m;
    /// fold: tightness from the final grasp-point separation); `None` while undefined (a wiping
    /// rollout that never reached the sweep).
    pub achieved_style: Option<f64>,
    pub style_unit: String,
    /// The task's tactile summary (N), [`Task::tactile_summary`]: wipe, the mean pad normal force
    /// over the sweep (the whole rollout if there was none); fold, the mean taxel force over the
    /// last 0.5 s. (Stored as `mean_tactile_normal`, its name in earlier reports.)
    #[serde(rename = "mean_tactile_normal")]
    pub tactile_summary: f64,
    /// Mean of each tactile channel over the whole rollout (N).
    pub mean_tactile: Vec<f64>,
    /// Largest per-frame normal force ([`Task::frame_normal`]) of the rollout (N).
    pub max_tactile_normal: f64,
    pub steps: usize,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub frames: Vec<Frame>,
}

// This crate's task table (a new task is one more arm in each): the scene of a checkpoint's task,
// its default demonstrator's styles and the paper's seed count.

/// The scene of a task (a `Task`, or a checkpoint's `Option<Task>`), starting from the default
/// pose plus `start_noise`.
pub fn env_for(task: impl Into<Option<Task>>, start_noise: f64) -> Result<Box<dyn Env>, EvalError> {
    match scene_task(task.into())? {
        Task::Wipe => Ok(Box::new(WipeEnv::new(WipeSceneConfig { start_noise, ..Default::default() })?)),
        Task::Fold => Ok(Box::new(FoldEnv::new(FoldSceneConfig { start_noise, ..Default::default() })?)),
    }
}

/// The task of a checkpoint or dataset that has a simulated scene, or why there is none.
pub fn scene_task(task: Option<Task>) -> Result<Task, EvalError> {
    task.ok_or_else(|| {
        EvalError::Unsupported(format!(
            "the task is {}: there is no simulated scene for it (train with --task wipe or --task fold \
             to roll out in one)",
            base::NO_TASK
        ))
    })
}

/// The demonstrated style values of a task's default demonstrator.
pub fn task_style_values(task: Task) -> Vec<f64> {
    match task {
        Task::Wipe => sim::WipeDemoConfig::default().heights,
        Task::Fold => sim::FoldDemoConfig::default().levels,
    }
}

/// Seeds per task of the full reproduction, as the paper has them.
pub fn paper_seeds(task: Task) -> usize {
    match task {
        Task::Wipe => 10,
        Task::Fold => 5,
    }
}

/// Whatever turns observations into joint targets during a rollout: a [`model::PolicyRunner`] in
/// this process, or a policy served by another (`serve::RemotePolicy`).
pub trait Controller {
    /// Starts an episode with style `z` from the robot's current state.
    fn reset(&mut self, z: &[f64], state: &[f64]) -> Result<(), EvalError>;
    /// One control step: observation in, absolute joint targets out.
    fn act(&mut self, state: &[f64], tactile: &[f64]) -> Result<Vec<f64>, EvalError>;
    /// Policy steps an episode runs (the training horizon).
    fn rollout_steps(&self) -> usize;
}

impl Controller for model::PolicyRunner {
    fn reset(&mut self, z: &[f64], state: &[f64]) -> Result<(), EvalError> {
        Ok(model::PolicyRunner::reset(self, z, state)?)
    }

    fn act(&mut self, state: &[f64], tactile: &[f64]) -> Result<Vec<f64>, EvalError> {
        Ok(model::PolicyRunner::act(self, state, tactile)?)
    }

    fn rollout_steps(&self) -> usize {
        model::PolicyRunner::rollout_steps(self)
    }
}

/// Runs the policy with style `z` in `env` from `reset(seed)` for its training horizon.
pub fn rollout(
    runner: &mut dyn Controller,
    env: &mut dyn Env,
    z: &[f64],
    seed: u64,
    keep_frames: bool,
) -> Result<RolloutResult, EvalError> {
    run_rollout(runner, env, z, seed, keep_frames, None)
}

/// [`rollout`] that hands every frame to `watch` as soon as it is complete (its command applied),
/// for a display that follows the rollout as it runs; an error from `watch` ends the rollout.
pub fn rollout_watched(
    runner: &mut dyn Controller,
    env: &mut dyn Env,
    z: &[f64],
    seed: u64,
    keep_frames: bool,
    watch: &mut Watcher<'_>,
) -> Result<RolloutResult, EvalError> {
    run_rollout(runner, env, z, seed, keep_frames, Some(watch))
}

/// What follows a rollout frame by frame, given the frame and where the scene's bodies were at
/// the same moment ([`Env::view`]); an error ends the rollout.
pub type Watcher<'a> = dyn FnMut(&Frame, &SceneView) -> Result<(), EvalError> + 'a;

/// The rollout loop; frames are only built when someone keeps or watches them.
fn run_rollout(
    runner: &mut dyn Controller,
    env: &mut dyn Env,
    z: &[f64],
    seed: u64,
    keep_frames: bool,
    mut watch: Option<&mut Watcher<'_>>,
) -> Result<RolloutResult, EvalError> {
    let framed = keep_frames || watch.is_some();
    let mut obs: Observation = env.reset(seed)?;
    runner.reset(z, &obs.state)?;
    let mut positions = vec![obs.grasp_pos];
    let mut tactile = vec![obs.tactile.clone()];
    let mut frames = Vec::new();
    let steps = runner.rollout_steps();
    for t in 0..steps {
        let command = runner.act(&obs.state, &obs.tactile)?;
        let before = framed.then(|| (obs.state.clone(), obs.tactile.clone(), obs.grasp_pos));
        let view = watch.is_some().then(|| env.view());
        obs = env.step(&command)?;
        if let Some((state, tactile, grasp_pos)) = before {
            // What the robot was sent: the policy's targets after the safety filter.
            let frame = Frame { t, state, tactile, grasp_pos, command: env.last_command().to_vec() };
            if let (Some(w), Some(view)) = (watch.as_mut(), &view) {
                w(&frame, view)?;
            }
            if keep_frames {
                frames.push(frame);
            }
        }
        positions.push(obs.grasp_pos);
        tactile.push(obs.tactile.clone());
    }
    if framed {
        let last = Frame {
            t: steps,
            state: obs.state.clone(),
            tactile: obs.tactile.clone(),
            grasp_pos: obs.grasp_pos,
            command: env.last_command().to_vec(),
        };
        if let Some(w) = watch.as_mut() {
            w(&last, &env.view())?;
        }
        if keep_frames {
            frames.push(last);
        }
    }
    let task = env.task();
    let achieved_style = env.episode_style();
    let tactile_summary = task.tactile_summary(&tactile, &positions);
    let dims = tactile[0].len();
    let mean_tactile = (0..dims).map(|k| tactile.iter().map(|r| r[k]).sum::<f64>() / tactile.len() as f64).collect();
    let max_tactile_normal = tactile.iter().map(|r| task.frame_normal(r)).fold(f64::NEG_INFINITY, f64::max);
    Ok(RolloutResult {
        task: env.task().name().into(),
        z: z.to_vec(),
        seed,
        achieved_style,
        style_unit: env.task().style_unit().into(),
        tactile_summary,
        mean_tactile,
        max_tactile_normal,
        steps,
        frames,
    })
}
