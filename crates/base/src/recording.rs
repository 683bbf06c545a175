//! One recorded demonstration or rollout, as the simulator produces it and a dataset stores it.

use crate::Task;

/// One recorded demonstration or rollout, in physical units.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    pub task: Task,
    /// The style this episode was asked to show (wipe: base height in m, without noise).
    pub style_value: f64,
    /// Human-readable label of that style.
    pub style_label: String,
    /// The style the episode actually showed, by the task's style measure.
    pub style_measured: f64,
    /// Seed that produced this episode.
    pub seed: u64,
    pub fps: f64,
    pub state_names: Vec<String>,
    pub tactile_names: Vec<String>,
    /// Per frame: state, tactile, grasp position, and the command sent at that frame.
    pub states: Vec<Vec<f64>>,
    pub tactile: Vec<Vec<f64>>,
    pub grasp_pos: Vec<[f64; 3]>,
    pub commands: Vec<Vec<f64>>,
}

impl Recording {
    pub fn len(&self) -> usize {
        self.states.len()
    }

    pub fn is_empty(&self) -> bool {
        self.states.is_empty()
    }

    /// The reference's action: the next-state delta (zero at the last frame, "stop").
    pub fn actions(&self) -> Vec<Vec<f64>> {
        (0..self.len())
            .map(|t| {
                if t + 1 < self.len() {
                    self.states[t + 1].iter().zip(&self.states[t]).map(|(a, b)| a - b).collect()
                } else {
                    vec![0.0; self.states[t].len()]
                }
            })
            .collect()
    }

    /// Mean of one tactile channel over all frames.
    pub fn mean_tactile(&self, channel: usize) -> f64 {
        if self.tactile.is_empty() {
            return 0.0;
        }
        self.tactile.iter().map(|t| t[channel]).sum::<f64>() / self.tactile.len() as f64
    }
}
