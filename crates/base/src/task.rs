//! The tasks and their per-task tables. Adding a task means a variant here and its scene in
//! `sim`.

use serde::{Deserialize, Serialize};

/// A rollout sweeps once its grasp x has moved this far (m) from where it started.
pub const SWEEP_THRESHOLD: f64 = 0.01;

/// Frames at the end of an episode over which the fold's tactile summary is taken (0.5 s at 20 Hz).
pub const FOLD_TACTILE_WINDOW: usize = 10;

/// Which task a scene, dataset or model belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Task {
    Wipe,
    Fold,
}

impl Task {
    /// Every task, in the order commands list them.
    pub const ALL: [Task; 2] = [Task::Wipe, Task::Fold];

    pub fn name(self) -> &'static str {
        match self {
            Task::Wipe => "wipe",
            Task::Fold => "fold",
        }
    }

    /// The natural-language task string stored with datasets.
    pub fn description(self) -> &'static str {
        match self {
            Task::Wipe => "wipe the table with the cloth",
            Task::Fold => "fold the cloth together with the partner",
        }
    }

    /// The physical unit of this task's style value.
    /// What the style measures and its unit as a prompt would name them: wipe ("height", "m"),
    /// fold ("tightness", "": a value on its own 0–1 scale).
    pub fn style_quantity(self) -> (&'static str, &'static str) {
        match self {
            Task::Wipe => ("height", "m"),
            Task::Fold => ("tightness", ""),
        }
    }

    pub fn style_unit(self) -> &'static str {
        match self {
            Task::Wipe => "m (grasp height above the table)",
            Task::Fold => "tightness (0 loosest, 1 tightest)",
        }
    }

    /// The normal force (N) of one tactile reading: wipe, the pad's normal channel; fold, the
    /// mean over the 15 taxels.
    pub fn frame_normal(self, tactile: &[f64]) -> f64 {
        match self {
            Task::Wipe => tactile.first().copied().unwrap_or(0.0),
            Task::Fold if tactile.is_empty() => 0.0,
            Task::Fold => tactile.iter().sum::<f64>() / tactile.len() as f64,
        }
    }

    /// What [`Task::tactile_summary`] measures.
    pub fn tactile_summary_name(self) -> &'static str {
        match self {
            Task::Wipe => "mean pad normal force over the sweep (N)",
            Task::Fold => "mean taxel force over the last 0.5 s (N)",
        }
    }

    /// One number for the tactile side of an episode, where its style shows: wipe, the mean
    /// normal force over the sweep frames (all frames if it never swept); fold, the mean taxel
    /// force over the last [`FOLD_TACTILE_WINDOW`] frames. 0 for an empty episode.
    pub fn tactile_summary(self, tactile: &[Vec<f64>], grasp_pos: &[[f64; 3]]) -> f64 {
        let rows: Vec<usize> = match self {
            Task::Wipe => {
                let x0 = grasp_pos.first().map(|p| p[0]).unwrap_or(0.0);
                let sweep: Vec<usize> = (0..tactile.len().min(grasp_pos.len()))
                    .filter(|&i| grasp_pos[i][0] - x0 >= SWEEP_THRESHOLD)
                    .collect();
                if sweep.is_empty() {
                    (0..tactile.len()).collect()
                } else {
                    sweep
                }
            }
            Task::Fold => (tactile.len().saturating_sub(FOLD_TACTILE_WINDOW)..tactile.len()).collect(),
        };
        if rows.is_empty() {
            return 0.0;
        }
        rows.iter().map(|&i| self.frame_normal(&tactile[i])).sum::<f64>() / rows.len() as f64
    }
}

impl std::str::FromStr for Task {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Task::ALL.into_iter().find(|t| t.name() == s).ok_or_else(|| {
            let names: Vec<&str> = Task::ALL.iter().map(|t| t.name()).collect();
            format!("unknown task '{s}' (expected {})", names.join(" or "))
        })
    }
}

impl std::fmt::Display for Task {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The name written where a dataset or model belongs to no simulated task (frames recorded on a
/// robot whose task has no scene here).
pub const NO_TASK: &str = "unknown";

/// The name of an optional task: the task's own name, [`NO_TASK`] for none.
pub fn task_name(task: Option<Task>) -> &'static str {
    task.map(Task::name).unwrap_or(NO_TASK)
}

/// Serde for an `Option<Task>` written as one string, as `config.json` and `info.json` have always
/// held it: `wipe`, `fold`, or [`NO_TASK`]. Any other name is an error that names it.
pub mod optional_task {
    use super::Task;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(task: &Option<Task>, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(super::task_name(*task))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Task>, D::Error> {
        let name = String::deserialize(d)?;
        match name.as_str() {
            super::NO_TASK => Ok(None),
            other => other.parse().map(Some).map_err(serde::de::Error::custom),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize, Deserialize, PartialEq, Debug)]
    struct Holder {
        #[serde(with = "optional_task")]
        task: Option<Task>,
    }

    #[test]
    fn an_optional_task_is_written_as_its_name_and_read_back() {
        for task in [Some(Task::Wipe), Some(Task::Fold), None] {
            let json = serde_json::to_string(&Holder { task }).unwrap();
            assert_eq!(json, format!("{{\"task\":\"{}\"}}", task_name(task)));
            assert_eq!(serde_json::from_str::<Holder>(&json).unwrap(), Holder { task });
        }
        let err = serde_json::from_str::<Holder>(r#"{"task":"pour"}"#).unwrap_err().to_string();
        assert!(err.contains("unknown task 'pour' (expected wipe or fold)"), "{err}");
        assert_eq!(Task::Fold.to_string(), "fold");
    }
}
