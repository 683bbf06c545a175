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
    /// Per style axis of a dataset over several styles (height and speed); empty for one style.
    pub axes: Vec<base::StyleAxis>,
    pub state: Vec<Vec<f32>>,
    pub tactile: Vec<Vec<f32>>,
    pub grasp_pos: Vec<Vec<f32>>,
    /// Next-state deltas (the reference's action), zero at the last frame.
    pub action: Vec<Vec<f32>>,
    /// The joint targets sent to the robot at each frame.
    pub command: Vec<Vec<f32>>,
    /// The state each frame's recorded action commands, when the policy learns from recorded
    /// actions (a dataset recorded elsewhere, [`ActionSource::Delta`]/[`ActionSource::Absolute`]);
    /// `None`: the target is the next recorded state (the reference's). Not stored on disk.
    pub commanded: Option<Vec<Vec<f32>>>,
}

/// Which recorded features a dataset's policy reads and learns from.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FeatureKeys {
    pub state: String,
    /// `None`: the dataset is read without tactile readings (the policy has no tactile token).
    pub tactile: Option<String>,
    #[serde(default)]
    pub action: ActionSource,
}

impl Default for FeatureKeys {
    fn default() -> Self {
        Self { state: STATE.into(), tactile: Some(TACTILE.into()), action: ActionSource::NextState }
    }
}

impl FeatureKeys {
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// What the policy learns to predict at each frame, always as a step from the current state.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", content = "key", rename_all = "snake_case")]
pub enum ActionSource {
    /// The next recorded state (the reference's target; our own datasets).
    #[default]
    NextState,
    /// A recorded feature holding the step itself (state units, added to the current state).
    Delta(String),
    /// A recorded feature holding the commanded state itself (lerobot's usual `action`: the
    /// position sent to the robot).
    Absolute(String),
}

impl ActionSource {
    pub fn is_next_state(&self) -> bool {
        *self == Self::NextState
    }

    /// In words, for `inspect` and logs.
    pub fn describe(&self) -> String {
        match self {
            Self::NextState => "next-state deltas (from the recorded states)".into(),
            Self::Delta(k) => format!("'{k}' as a step added to the state"),
            Self::Absolute(k) => format!("'{k}' as the commanded state"),
        }
    }
}

/// The steps a policy learns and the states they command, from a recorded action per frame:
/// `delta` — the action is the step (the commanded state is the state plus it); otherwise the
/// action is the commanded state itself (the step is it minus the state). Returns (steps,
/// commanded states). The one rule for lerobot's files and our own.
pub(crate) fn recorded_targets(
    recorded: Vec<Vec<f32>>,
    state: &[Vec<f32>],
    delta: bool,
) -> (Vec<Vec<f32>>, Vec<Vec<f32>>) {
    let combine = |a: &Vec<f32>, s: &Vec<f32>, f: fn(f32, f32) -> f32| -> Vec<f32> {
        a.iter().zip(s).map(|(&a, &s)| f(a, s)).collect()
    };
    if delta {
        let commanded = recorded.iter().zip(state).map(|(a, s)| combine(a, s, |a, s| s + a)).collect();
        (recorded, commanded)
    } else {
        let steps = recorded.iter().zip(state).map(|(c, s)| combine(c, s, |c, s| c - s)).collect();
        (steps, recorded)
    }
}

impl Episode {
    pub fn len(&self) -> usize {
        self.state.len()
    }

    pub fn is_empty(&self) -> bool {
        self.state.is_empty()
    }

    /// The state frame `t`'s action aims at: the commanded state when the episode has one, else
    /// the next recorded state (the last frame repeats: "stop"). `t` past the end is the last
    /// frame at rest.
    pub fn target_state(&self, t: usize) -> &[f32] {
        let last = self.len().saturating_sub(1);
        match &self.commanded {
            Some(c) if t <= last => &c[t],
            Some(_) => &self.state[last],
            None => &self.state[(t + 1).min(last)],
        }
    }

    /// Converts a simulator recording (f64, physical units) into a stored episode.
    pub fn from_recording(index: usize, rec: &base::Recording) -> Self {
        let f = |rows: &[Vec<f64>]| rows.iter().map(|r| r.iter().map(|&v| v as f32).collect()).collect();
        let grasp: Vec<Vec<f64>> = rec.grasp_pos.iter().map(|p| p.to_vec()).collect();
        Self {
            index,
            task: rec.task.description().to_string(),
            style_value: rec.style_value,
            style_label: rec.style_label.clone(),
            style_measured: rec.style_measured,
            seed: rec.seed,
            axes: rec.axes.clone(),
            state: f(&rec.states),
            tactile: f(&rec.tactile),
            grasp_pos: f(&grasp),
            action: f(&rec.actions()),
            command: f(&rec.commands),
            commanded: None,
        }
    }

    /// The task's tactile summary of this episode ([`base::Task::tactile_summary`]), in newtons.
    pub fn tactile_summary(&self, task: base::Task) -> f64 {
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
