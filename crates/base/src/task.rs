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
        match s {
            "wipe" => Ok(Task::Wipe),
            "fold" => Ok(Task::Fold),
            other => Err(format!("unknown task '{other}' (expected wipe or fold)")),
        }
    }
}
