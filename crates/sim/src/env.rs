//! The interface every task (simulated or, later, a real robot) offers to demonstrators and policies.

use base::Task;

/// Errors of the simulation layer. Every message names what was wrong.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("MuJoCo rejected the {task} scene: {message}")]
    Model { task: &'static str, message: String },
    #[error("the scene has no {kind} named '{name}'")]
    MissingElement { kind: &'static str, name: String },
    #[error("command has {got} values, the {task} robot expects {expected}")]
    CommandDimension { task: &'static str, expected: usize, got: usize },
    #[error("command value {index} is not finite ({value})")]
    NonFiniteCommand { index: usize, value: f64 },
    #[error("observation field '{field}' value {index} is not finite ({value})")]
    NonFiniteObservation { field: &'static str, index: usize, value: f64 },
    #[error("the physics diverged at t = {time:.3} s ({detail})")]
    Diverged { time: f64, detail: String },
    #[error("inverse kinematics did not reach the target {target:?}: residual {residual:.2e}")]
    Unreachable { target: [f64; 3], residual: f64 },
    #[error("invalid configuration: {0}")]
    Config(String),
}

/// What the robot senses at one control step.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// Proprioception: arm joint positions (rad) followed by the gripper state.
    pub state: Vec<f64>,
    /// Tactile forces in newtons (task-specific layout, see [`Env::tactile_names`]).
    pub tactile: Vec<f64>,
    /// Optional image features; `None` when the task records no images.
    pub image: Option<Vec<f32>>,
    /// World position of the grasp frame (m), used by style measures.
    pub grasp_pos: [f64; 3],
    /// Simulated time since reset (s).
    pub time: f64,
}

impl Observation {
    /// Rejects NaN or infinite values, so nothing non-finite reaches a policy.
    pub fn validate(&self) -> Result<(), SimError> {
        let fields: [(&'static str, &[f64]); 3] =
            [("state", &self.state), ("tactile", &self.tactile), ("grasp_pos", &self.grasp_pos)];
        for (field, values) in fields {
            if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(SimError::NonFiniteObservation { field, index, value });
            }
        }
        if let Some(image) = &self.image {
            if let Some((index, &value)) = image.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(SimError::NonFiniteObservation { field: "image", index, value: value as f64 });
            }
        }
        Ok(())
    }
}

/// Joint position and velocity limits from the robot description.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// Maximum speed per command dimension (rad/s or m/s).
    pub velocity: Vec<f64>,
}

impl JointLimits {
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// Clamps a command into the position limits and into what the velocity limits allow within
    /// `dt` of the previous command. Rejects a wrong dimension or a non-finite value.
    pub fn filter(&self, task: Task, previous: &[f64], command: &[f64], dt: f64) -> Result<Vec<f64>, SimError> {
        if command.len() != self.dim() {
            return Err(SimError::CommandDimension { task: task.name(), expected: self.dim(), got: command.len() });
        }
        if let Some((index, &value)) = command.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(SimError::NonFiniteCommand { index, value });
        }
        Ok(command
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                let step = self.velocity[i] * dt;
                let rate_limited = c.clamp(previous[i] - step, previous[i] + step);
                rate_limited.clamp(self.lower[i], self.upper[i])
            })
            .collect())
    }
}

/// Where a scene's bodies are at one moment, for drawing it (world positions, m). Cheap to take:
/// copies of positions MuJoCo has already computed, nothing simulated.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneView {
    /// The arm as a chain from its base to the grasp frame: the origin of each link in order, then
    /// the grasp point.
    pub arm: Vec<[f64; 3]>,
    /// The cloth's vertices (indices as in [`Env::cloth_edges`]).
    pub cloth: Vec<[f64; 3]>,
    /// Hands other than the robot's that hold the cloth (folding: the partner's).
    pub partners: Vec<[f64; 3]>,
}

/// A task environment: reset with a seed, then step with absolute joint-target commands at the
/// control rate. Implemented by the simulated tasks and, later, by real robots.
pub trait Env {
    fn task(&self) -> Task;
    /// Control period in seconds (one `step`).
    fn control_dt(&self) -> f64;
    /// Names of the state dimensions.
    fn state_names(&self) -> Vec<String>;
    /// Names of the tactile dimensions.
    fn tactile_names(&self) -> Vec<String>;
    fn limits(&self) -> &JointLimits;
    /// Puts the task in its initial situation (seeded) and returns the first observation.
    fn reset(&mut self, seed: u64) -> Result<Observation, SimError>;
    /// Applies one command (absolute joint targets, passed through [`JointLimits::filter`]) for
    /// one control period and returns the next observation.
    fn step(&mut self, command: &[f64]) -> Result<Observation, SimError>;
    /// The command actually applied at the last step (after the safety filter).
    fn last_command(&self) -> &[f64];
    /// The task's style measure of the episode since the last reset, in its physical unit
    /// (wipe: mean grasp height above the table over the sweep); `None` while undefined.
    fn episode_style(&self) -> Option<f64>;
    /// The style measure of one named style axis (as a dataset over several styles names it,
    /// `base::StyleAxis::name`) over the episode since the last reset, in that axis's unit;
    /// `None` for an axis this task does not measure, or while undefined. Wipe measures
    /// `height` (as `episode_style`) and `speed` (m/s, `wipe_speed`).
    fn episode_axis_style(&self, axis: &str) -> Option<f64> {
        let _ = axis;
        None
    }
    /// Whether `reset(seed)` depends on the seed. When it does not (a simulated scene without
    /// start noise), a deterministic policy gives the same episode for every seed, and an
    /// evaluation need not repeat it.
    fn reset_depends_on_seed(&self) -> bool {
        true
    }
    /// Where the arm, the cloth and any partner are now (empty for an environment that cannot
    /// say, such as a real robot without tracking).
    fn view(&self) -> SceneView {
        SceneView::default()
    }
    /// The cloth's edges as pairs of indices into [`SceneView::cloth`]; fixed for a scene.
    fn cloth_edges(&self) -> Vec<[usize; 2]> {
        Vec::new()
    }
    /// The world axis (0: x, 1: y) a side view draws across, with height up: the one along which
    /// the task's motion shows (wiping: the sweep along x; folding: robot to partner along y).
    fn side_axis(&self) -> usize {
        0
    }
    /// Height of the table top (m), for a scene with a table.
    fn table_top(&self) -> Option<f64> {
        None
    }
    /// Rows × columns when the tactile readings are a grid of taxels (drawn as a heat map), `None`
    /// for separate channels.
    fn tactile_grid(&self) -> Option<[usize; 2]> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> JointLimits {
        JointLimits { lower: vec![-1.0, 0.0], upper: vec![1.0, 0.04], velocity: vec![2.0, 0.1] }
    }

    #[test]
    fn filter_clamps_position_and_rate() {
        let out = limits().filter(Task::Wipe, &[0.0, 0.02], &[5.0, -1.0], 0.05).unwrap();
        assert!((out[0] - 0.1).abs() < 1e-12, "rate limit 2 rad/s × 0.05 s");
        assert!((out[1] - 0.015).abs() < 1e-12);
        let out = limits().filter(Task::Wipe, &[0.95, 0.02], &[1.5, 0.02], 1.0).unwrap();
        assert_eq!(out[0], 1.0, "position limit");
    }

    #[test]
    fn filter_rejects_nan_and_dimension() {
        assert!(matches!(
            limits().filter(Task::Wipe, &[0.0, 0.0], &[f64::NAN, 0.0], 0.05),
            Err(SimError::NonFiniteCommand { index: 0, .. })
        ));
        assert!(matches!(
            limits().filter(Task::Wipe, &[0.0, 0.0], &[0.0], 0.05),
            Err(SimError::CommandDimension { expected: 2, got: 1, .. })
        ));
    }

    #[test]
    fn tactile_summary_takes_each_task_where_its_style_shows() {
        // Wipe: channel 0 over the frames that moved ≥ 1 cm along +x; all frames if none did.
        let tactile = vec![vec![9.0, 1.0, 1.0], vec![2.0, 0.0, 0.0], vec![4.0, 0.0, 0.0]];
        let swept = [[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.05, 0.0, 0.0]];
        assert_eq!(Task::Wipe.tactile_summary(&tactile, &swept), 3.0);
        assert_eq!(Task::Wipe.tactile_summary(&tactile, &[[0.0; 3]; 3]), 5.0);
        // Fold: the mean over all taxels of the last window of frames.
        let frames: Vec<Vec<f64>> = (0..20).map(|t| vec![t as f64; 15]).collect();
        let expected = (10..20).map(|t| t as f64).sum::<f64>() / 10.0;
        assert_eq!(Task::Fold.tactile_summary(&frames, &[[0.0; 3]; 20]), expected);
        assert_eq!(Task::Fold.tactile_summary(&frames[..3], &[[0.0; 3]; 3]), 1.0, "short episode: all frames");
        assert_eq!(Task::Fold.frame_normal(&[1.0, 2.0, 3.0]), 2.0);
        assert_eq!(Task::Wipe.tactile_summary(&[], &[]), 0.0);
    }

    #[test]
    fn observation_validation_names_the_field() {
        let obs = Observation {
            state: vec![0.0, 1.0],
            tactile: vec![0.0, f64::INFINITY],
            image: None,
            grasp_pos: [0.0; 3],
            time: 0.0,
        };
        let err = obs.validate().unwrap_err().to_string();
        assert!(err.contains("tactile") && err.contains("1"), "{err}");
    }
}
