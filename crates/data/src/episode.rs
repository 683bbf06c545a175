use serde::{Deserialize, Serialize};

/// Names of the per-frame vector features, in the order they are stored.
pub const STATE: &str = "observation.state";
pub const TACTILE: &str = "observation.tactile";
pub const GRASP_POS: &str = "observation.grasp_pos";
pub const ACTION: &str = "action";
pub const COMMAND: &str = "command.joint_targets";

/// One episode of a dataset, values as stored (float32), one row per frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Episode {
    pub index: usize,
    pub task: String,
    /// The style the episode was asked to show, in the task's physical unit.
    pub style_value: f64,
    pub style_label: String,
    /// The style it showed, by the task's style measure.
    pub style_measured: f64,
    pub seed: u64,
    pub state: Vec<Vec<f32>>,
    pub tactile: Vec<Vec<f32>>,
    pub grasp_pos: Vec<Vec<f32>>,
    /// Next-state deltas (the reference's action), zero at the last frame.
    pub action: Vec<Vec<f32>>,
    /// The joint targets sent to the robot at each frame.
    pub command: Vec<Vec<f32>>,
}

impl Episode {
    pub fn len(&self) -> usize {
        self.state.len()
    }

    pub fn is_empty(&self) -> bool {
        self.state.is_empty()
    }

    /// Converts a simulator recording (f64, physical units) into a stored episode.
    pub fn from_recording(index: usize, rec: &sim::Recording) -> Self {
        let f = |rows: &[Vec<f64>]| rows.iter().map(|r| r.iter().map(|&v| v as f32).collect()).collect();
        let grasp: Vec<Vec<f64>> = rec.grasp_pos.iter().map(|p| p.to_vec()).collect();
        Self {
            index,
            task: rec.task.description().to_string(),
            style_value: rec.style_value,
            style_label: rec.style_label.clone(),
            style_measured: rec.style_measured,
            seed: rec.seed,
            state: f(&rec.states),
            tactile: f(&rec.tactile),
            grasp_pos: f(&grasp),
            action: f(&rec.actions()),
            command: f(&rec.commands),
        }
    }

    /// The task's tactile summary of this episode ([`sim::Task::tactile_summary`]), in newtons.
    pub fn tactile_summary(&self, task: sim::Task) -> f64 {
        let tactile: Vec<Vec<f64>> = self.tactile.iter().map(|r| r.iter().map(|&v| v as f64).collect()).collect();
        let grasp: Vec<[f64; 3]> =
            self.grasp_pos.iter().map(|p| [0, 1, 2].map(|i| p.get(i).copied().unwrap_or(f32::NAN) as f64)).collect();
        task.tactile_summary(&tactile, &grasp)
    }

    /// Mean of tactile channel `channel` over the given frames (all frames when empty).
    pub fn mean_tactile(&self, channel: usize, frames: &[usize]) -> f64 {
        let rows: Vec<usize> = if frames.is_empty() { (0..self.len()).collect() } else { frames.to_vec() };
        if rows.is_empty() {
            return 0.0;
        }
        rows.iter().map(|&t| self.tactile[t][channel] as f64).sum::<f64>() / rows.len() as f64
    }
}

/// Names and dimensions of a dataset's vector features.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeatureNames {
    pub state: Vec<String>,
    pub tactile: Vec<String>,
}
