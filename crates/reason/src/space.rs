//! Latents over several named styles ("wipe firmly but slowly"): a [`StyleSpace`] is one
//! [`StyleContext`] per named axis (range, end labels, previous value, history, calibration);
//! a reasoner answers a [`SpaceDecision`], one [`Decision`] per axis, and a
//! [`SpaceConversation`] validates each the way [`crate::Conversation`] validates one.

use serde::{Deserialize, Serialize};

use crate::{Decision, DecisionKind, ReasonError, StyleContext};

/// One named axis of a latent over several styles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NamedAxis {
    /// The style's name in the dataset (`height`, `speed`) and its unit.
    pub name: String,
    pub unit: String,
    /// This axis's range, end labels, previous value and history.
    pub context: StyleContext,
}

/// Everything a reasoner may know about a latent over several named styles: the task and, per
/// axis in z's order, what a one-style reasoner knows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StyleSpace {
    pub task: String,
    pub axes: Vec<NamedAxis>,
}

impl StyleSpace {
    /// A space of at least one axis, names distinct.
    pub fn new(task: impl Into<String>, axes: Vec<NamedAxis>) -> Result<Self, ReasonError> {
        if axes.is_empty() {
            return Err(ReasonError::Context("a style space needs at least one axis".into()));
        }
        for (i, a) in axes.iter().enumerate() {
            if a.name.trim().is_empty() || axes[..i].iter().any(|b| b.name == a.name) {
                return Err(ReasonError::Context(format!(
                    "style axis names must be distinct and non-empty: {:?}",
                    a.name
                )));
            }
        }
        Ok(Self { task: task.into(), axes })
    }

    /// The index of the axis called `name`.
    pub fn axis(&self, name: &str) -> Option<usize> {
        self.axes.iter().position(|a| a.name == name)
    }

    /// The safe answer when something went wrong: every axis keeps its previous value.
    pub fn fallback(&self, error: impl Into<String>) -> SpaceDecision {
        let error = error.into();
        SpaceDecision {
            axes: self.axes.iter().map(|a| a.context.fallback(error.clone())).collect(),
            explanation: format!("kept the previous style on every axis because the reasoner failed: {error}"),
        }
    }

    /// The decision for an axis a prompt does not name: keep it.
    pub fn keep(&self, axis: usize) -> Decision {
        let a = &self.axes[axis];
        Decision {
            z: a.context.current(),
            kind: DecisionKind::Unchanged,
            explanation: format!("the prompt does not name the {}; kept it", a.name),
            error: None,
            position: None,
            rule: Some("axis not named".into()),
        }
    }
}

/// A reasoner's answer for a latent over several styles: one decision per axis, in the space's
/// order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpaceDecision {
    pub axes: Vec<Decision>,
    pub explanation: String,
}

impl SpaceDecision {
    /// The policy's z, one value per axis.
    pub fn z(&self) -> Vec<f64> {
        self.axes.iter().map(|d| d.z).collect()
    }

    /// The first error of any axis (the reasoner failed and fell back there).
    pub fn error(&self) -> Option<&str> {
        self.axes.iter().find_map(|d| d.error.as_deref())
    }
}

/// A running conversation over a latent with several named axes: every answer is validated per
/// axis (wrong number of values → the fallback; non-finite → that axis's fallback; out of range
/// → clamped) and becomes each axis's previous value.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SpaceConversation {
    pub space: StyleSpace,
}

impl SpaceConversation {
    pub fn new(space: StyleSpace) -> Self {
        Self { space }
    }

    /// Asks `reasoner`, validates its answer and records the turn on every axis. The returned
    /// decisions carry the policy's z (calibrated where an axis has a calibration) and the
    /// position the reasoner chose on each axis.
    pub fn ask(&mut self, reasoner: &dyn crate::Reasoner, prompt: &str) -> SpaceDecision {
        // One axis is the one-style decision, whatever the reasoner.
        let raw = match self.space.axes.as_slice() {
            [one] => {
                let d = reasoner.decide(&one.context, prompt);
                SpaceDecision { explanation: d.explanation.clone(), axes: vec![d] }
            }
            _ => reasoner.decide_space(&self.space, prompt),
        };
        let raw = if raw.axes.len() == self.space.axes.len() {
            raw
        } else {
            self.space.fallback(format!(
                "the reasoner answered {} values for {} style axes",
                raw.axes.len(),
                self.space.axes.len()
            ))
        };
        let axes = raw
            .axes
            .into_iter()
            .zip(&mut self.space.axes)
            .map(|(d, a)| {
                let d = a.context.validate(d);
                a.context.record(prompt, d)
            })
            .collect();
        SpaceDecision { axes, explanation: raw.explanation }
    }

    /// Records a z the user set directly as every axis's previous value (ignored unless it has
    /// one finite value per axis).
    pub fn set_z(&mut self, z: &[f64]) {
        if z.len() == self.space.axes.len() && z.iter().all(|v| v.is_finite()) {
            for (a, &v) in self.space.axes.iter_mut().zip(z) {
                a.context.set_previous_policy(v);
            }
        }
    }

    /// The policy's z now, one value per axis.
    pub fn current_z(&self) -> Vec<f64> {
        self.space.axes.iter().map(|a| a.context.current_policy()).collect()
    }
}
