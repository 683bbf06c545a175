//! One recorded demonstration or rollout, as the simulator produces it and a dataset stores it.

use serde::{Deserialize, Serialize};

use crate::Task;

/// One named style dimension of an episode whose demonstrations vary more than one style at once
/// (wipe: the height and the speed of the sweep). An episode of one style has none: its style is
/// `style_value` alone. Where an episode has axes, the first is the one `style_value` holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StyleAxis {
    /// Short name (`height`, `speed`): a dataset stores it in the episodes' columns
    /// `style_<name>_value`, `style_<name>_label` and `style_<name>_measured`.
    pub name: String,
    /// Physical unit of `value` and `measured`.
    pub unit: String,
    /// What the episode was asked to show on this axis (without the demonstrator's noise).
    pub value: f64,
    /// Human-readable label of that value ("speed 0.100 m/s").
    pub label: String,
    /// What it showed, by the axis's style measure (NaN where it could not be measured).
    pub measured: f64,
}

impl StyleAxis {
    /// Whether `name` can be a column name's part: a lowercase ASCII letter first, then
    /// lowercase letters, digits or `_`.
    pub fn valid_name(name: &str) -> bool {
        let mut chars = name.chars();
        chars.next().is_some_and(|c| c.is_ascii_lowercase())
            && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
    }
}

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
    /// The style axes of a demonstration over several styles; empty for one style.
    pub axes: Vec<StyleAxis>,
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
