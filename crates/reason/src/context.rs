//! What a reasoner is told (`StyleContext`), what it answers (`Decision`), and the
//! `Conversation` that validates every answer and carries the previous z forward.

use serde::{Deserialize, Serialize};

use crate::{Calibration, ReasonError};

/// How a decision relates to the previous style.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DecisionKind {
    /// A style named outright ("wipe firmly").
    Absolute,
    /// A step from the previous z ("a bit more gently than before").
    Relative,
    /// Keep the previous z (asked for, not understood, or a failed reasoner).
    Unchanged,
}

impl DecisionKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Absolute => "absolute",
            Self::Relative => "relative",
            Self::Unchanged => "unchanged",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "absolute" => Some(Self::Absolute),
            "relative" => Some(Self::Relative),
            "unchanged" => Some(Self::Unchanged),
            _ => None,
        }
    }
}

/// A reasoner's answer: always finite and inside the context's range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    pub z: f64,
    pub kind: DecisionKind,
    pub explanation: String,
    /// Set when the reasoner failed and this is the safe fallback (the previous z).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Where the decision sits on the style axis (0 at z_min, 1 at z_max), as the reasoner chose
    /// it; with a calibration, `z` is the calibrated z at this position. Filled in by
    /// [`Conversation::ask`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<f64>,
    /// Which rule of the reasoner decided (the built-in reasoner names one for every decision).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rule: Option<String>,
}

/// Longest prompt the built-in reasoner reads, in characters; a longer one keeps the style and
/// says why (the server refuses one on the wire, for any reasoner). Keeps the time a prompt can
/// take bounded.
pub const MAX_PROMPT_CHARS: usize = 2000;

/// The decision for a prompt longer than [`MAX_PROMPT_CHARS`]: keep the style, saying why.
pub fn too_long(ctx: &StyleContext, prompt: &str) -> Option<Decision> {
    let n = prompt.chars().count();
    (n > MAX_PROMPT_CHARS).then(|| Decision {
        z: ctx.current(),
        kind: DecisionKind::Unchanged,
        explanation: format!(
            "the prompt is {n} characters long, more than the {MAX_PROMPT_CHARS} read; kept the current style"
        ),
        error: None,
        position: None,
        rule: Some("prompt too long".into()),
    })
}

/// One exchange of a conversation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Turn {
    pub prompt: String,
    pub z_before: f64,
    pub z: f64,
    pub kind: DecisionKind,
    /// The rule that decided it (as [`Decision::rule`]), so that a later turn can tell a step
    /// from a correction of one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rule: Option<String>,
}

/// Everything a reasoner may know: the task, the latent range, the labels of its two ends only,
/// the previous z and the conversation so far.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StyleContext {
    /// One sentence on the task ("wipe the table with a cloth held in the gripper").
    pub task: String,
    pub z_min: f64,
    pub z_max: f64,
    /// Label of the demonstrated style at `z_min` / `z_max`.
    pub label_min: String,
    pub label_max: String,
    pub z_prev: Option<f64>,
    #[serde(default)]
    pub history: Vec<Turn>,
    /// The monotone map from the axis to the policy's z. Reasoners work on the axis: `z_prev`,
    /// the history and their answers are axis values, which equal z when this is `None`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<Calibration>,
    /// The policy's z that `z_prev` was read from, kept exactly: on a calibrated axis a z past
    /// the calibration's ends (a start set by hand, or by an evaluation) reads as the axis's end,
    /// and a turn that leaves the axis where it was must leave the policy's z where it was too,
    /// not move it to that end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z_prev_policy: Option<f64>,
    /// The measured style of the two ends, where the style is a physical quantity ("height",
    /// 0.15 m at z_min, 0.05 m at z_max): a prompt that names a value of it ("wipe at 8 cm",
    /// "tightness 0.3", "2 cm lower") is placed between them linearly.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Box<EndValues>>,
}

/// The style value the demonstrations at each end of a context's range show, in a unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EndValues {
    /// What the value measures, as a prompt names it ("height", "tightness").
    pub name: String,
    /// Its unit as written after a number ("m", "m/s", "N"), or "" for a value on its own scale.
    pub unit: String,
    pub at_min: f64,
    pub at_max: f64,
}

impl StyleContext {
    /// A context with no previous z; the range is sorted and must be finite and non-empty.
    pub fn new(
        task: impl Into<String>,
        z_min: f64,
        z_max: f64,
        label_min: impl Into<String>,
        label_max: impl Into<String>,
    ) -> Result<Self, ReasonError> {
        if !z_min.is_finite() || !z_max.is_finite() {
            return Err(ReasonError::Context(format!("latent range must be finite, got [{z_min}, {z_max}]")));
        }
        let (lo, hi, label_lo, label_hi) = if z_min <= z_max {
            (z_min, z_max, label_min.into(), label_max.into())
        } else {
            (z_max, z_min, label_max.into(), label_min.into())
        };
        if hi - lo <= f64::EPSILON * hi.abs().max(1.0) {
            return Err(ReasonError::Context(format!("latent range is empty: [{lo}, {hi}]")));
        }
        Ok(Self {
            task: task.into(),
            z_min: lo,
            z_max: hi,
            label_min: label_lo,
            label_max: label_hi,
            z_prev: None,
            history: Vec::new(),
            calibration: None,
            z_prev_policy: None,
            values: None,
        })
    }

    /// The style values of the two ends (`at_min` at z_min); ignored unless both are finite and
    /// differ, and the name is not empty.
    pub fn with_values(mut self, values: Option<EndValues>) -> Self {
        self.values = values
            .filter(|v| v.at_min.is_finite() && v.at_max.is_finite() && v.at_min != v.at_max && !v.name.is_empty())
            .map(Box::new);
        self
    }

    /// Reason on a calibrated axis: `calibration` must lie within this context's range (within
    /// 1e-9 of the width); its ends are where the axis's two ends take the policy (a calibration
    /// may end short of the range, at the extreme styles' typical z). Call before `with_previous`.
    pub fn with_calibration(mut self, calibration: Option<Calibration>) -> Result<Self, ReasonError> {
        if let Some(c) = &calibration {
            let tol = 1e-9 * self.range();
            if c.z_min() < self.z_min - tol || c.z_max() > self.z_max + tol {
                return Err(ReasonError::Context(format!(
                    "the calibration spans [{}, {}], outside the latent range [{}, {}]",
                    c.z_min(),
                    c.z_max(),
                    self.z_min,
                    self.z_max
                )));
            }
        }
        self.calibration = calibration;
        Ok(self)
    }

    /// Starts from the policy's z `z_prev` (mapped onto the axis when calibrated).
    pub fn with_previous(mut self, z_prev: Option<f64>) -> Self {
        match z_prev.filter(|z| z.is_finite()) {
            Some(z) => self.set_previous_policy(z),
            None => {
                self.z_prev = None;
                self.z_prev_policy = None;
            }
        }
        self
    }

    /// Makes the policy's z `z` (clamped into the range) the previous one; a non-finite z is
    /// ignored.
    pub fn set_previous_policy(&mut self, z: f64) {
        if z.is_finite() {
            let z = self.clamp(z);
            self.z_prev = Some(self.to_axis(z));
            self.z_prev_policy = Some(z);
        }
    }

    /// The policy's z of the previous value: the one it was read from when that still reads as
    /// the previous value, else the previous value mapped to the policy.
    fn previous_policy(&self) -> f64 {
        let current = self.current();
        match self.z_prev_policy {
            Some(p) if self.z_prev.is_some() && self.to_axis(p).to_bits() == current.to_bits() => p,
            _ => self.to_policy(current),
        }
    }

    /// The axis value of the policy's z.
    pub fn to_axis(&self, z: f64) -> f64 {
        match &self.calibration {
            Some(c) => self.z_min + c.position_of(z) * self.range(),
            None => z,
        }
    }

    /// The policy's z at an axis value.
    pub fn to_policy(&self, axis: f64) -> f64 {
        match &self.calibration {
            Some(c) => c.z_at((axis - self.z_min) / self.range()),
            None => axis,
        }
    }

    /// The policy's z an axis value stands for, as an explanation shows it, so that it reads as
    /// the z a turn runs with: the policy's z now for the current value, else the value mapped
    /// to the policy (clamped into the range). Without a calibration, the value itself.
    pub fn shown_z(&self, axis: f64) -> f64 {
        if axis.to_bits() == self.current().to_bits() {
            self.previous_policy()
        } else {
            self.to_policy(self.clamp(axis))
        }
    }

    /// Position along the axis (0 at z_min, 1 at z_max) of an axis value.
    pub fn position(&self, axis: f64) -> f64 {
        (axis - self.z_min) / self.range()
    }

    pub fn range(&self) -> f64 {
        self.z_max - self.z_min
    }

    pub fn midpoint(&self) -> f64 {
        0.5 * (self.z_min + self.z_max)
    }

    pub fn clamp(&self, z: f64) -> f64 {
        z.clamp(self.z_min, self.z_max)
    }

    /// The policy's z now: the previous one, or the middle of the axis mapped to the policy.
    pub fn current_policy(&self) -> f64 {
        self.previous_policy()
    }

    /// The previous z, or the midpoint when there is none.
    pub fn current(&self) -> f64 {
        self.z_prev.unwrap_or_else(|| self.midpoint())
    }

    /// The safe answer when something went wrong: keep the previous z.
    pub fn fallback(&self, error: impl Into<String>) -> Decision {
        let error = error.into();
        Decision {
            z: self.current(),
            kind: DecisionKind::Unchanged,
            explanation: format!("kept the previous style because the reasoner failed: {error}"),
            error: Some(error),
            position: None,
            rule: None,
        }
    }

    /// Records a validated decision as this context's latest turn and previous value, and
    /// returns it with the policy's z (the calibrated one when there is a calibration) and the
    /// position on the axis.
    pub fn record(&mut self, prompt: &str, mut decision: Decision) -> Decision {
        let z_before = self.current();
        // A turn that leaves the axis value as it was leaves the policy's z exactly as it was.
        let policy = if decision.z.to_bits() == z_before.to_bits() {
            self.previous_policy()
        } else {
            self.to_policy(decision.z)
        };
        self.history.push(Turn {
            prompt: prompt.to_string(),
            z_before,
            z: decision.z,
            kind: decision.kind,
            rule: decision.rule.clone(),
        });
        self.z_prev = Some(decision.z);
        self.z_prev_policy = Some(policy);
        decision.position = Some(self.position(decision.z));
        decision.z = policy;
        decision
    }

    /// The last turn as a session log keeps it (`chat --session`, the console's download):
    /// `{"turn": Turn, "policy_z": z}`, what [`Self::restore_logged`] reads back.
    pub fn logged_turn(&self) -> serde_json::Value {
        serde_json::json!({"turn": self.history.last(), "policy_z": self.current_policy()})
    }

    /// Puts back a turn written by [`Self::logged_turn`].
    pub fn restore_logged(&mut self, logged: &serde_json::Value) -> Result<(), String> {
        let turn: Turn =
            serde_json::from_value(logged["turn"].clone()).map_err(|e| format!("a turn that cannot be read ({e})"))?;
        let policy = logged["policy_z"].as_f64().ok_or("no policy_z")?;
        self.restore(turn, policy)
    }

    /// Puts back a turn of an earlier conversation (read from a session log) with the policy's z
    /// it left, as [`Self::record`] left them; every value must lie in the range.
    pub fn restore(&mut self, turn: Turn, policy: f64) -> Result<(), String> {
        if turn.prompt.chars().count() > MAX_PROMPT_CHARS {
            return Err(format!("a prompt longer than {MAX_PROMPT_CHARS} characters"));
        }
        let inside = |v: f64| v.is_finite() && v >= self.z_min && v <= self.z_max;
        if !(inside(turn.z) && inside(turn.z_before) && inside(policy)) {
            return Err(format!(
                "a turn outside the range [{:.4}, {:.4}]: z {} (before it {}), the policy's z {policy}",
                self.z_min, self.z_max, turn.z, turn.z_before
            ));
        }
        self.z_prev = Some(turn.z);
        self.z_prev_policy = Some(policy);
        self.history.push(turn);
        Ok(())
    }

    /// Validates a raw answer: non-finite → fallback, otherwise clamped into range.
    pub fn validate(&self, mut decision: Decision) -> Decision {
        if !decision.z.is_finite() {
            return self.fallback(format!("the reasoner answered a non-finite z ({})", decision.z));
        }
        let clamped = self.clamp(decision.z);
        if clamped != decision.z {
            decision.explanation.push_str(&format!(" (z {:.4} clamped to {:.4})", decision.z, clamped));
            decision.z = clamped;
        }
        decision
    }
}

/// Anything that turns a prompt into a style decision.
pub trait Reasoner {
    /// Short name for logs and reports ("builtin", "openai:gpt-4o-mini").
    fn name(&self) -> String;
    /// Decides a new z. Implementations never fail: on trouble they return
    /// `ctx.fallback(...)`; `Conversation` validates whatever comes back anyway.
    fn decide(&self, ctx: &StyleContext, prompt: &str) -> Decision;
    /// Decides one value per axis of a latent over several named styles, changing only the
    /// axes the prompt names. `SpaceConversation` asks it for spaces of two or more axes (a space
    /// of one axis gets that axis's `decide`); a reasoner that reads only one style keeps every
    /// axis.
    fn decide_space(&self, space: &crate::StyleSpace, prompt: &str) -> crate::SpaceDecision {
        let _ = prompt;
        space.fallback(format!("the {} reasoner reads one style axis only", self.name()))
    }
}

/// A running conversation: every decision is validated and becomes the next previous z. The
/// context (and so its history) is kept on the style axis; the decisions `ask` returns carry the
/// policy's z.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Conversation {
    pub context: StyleContext,
}

impl Conversation {
    pub fn new(context: StyleContext) -> Self {
        Self { context }
    }

    /// Asks `reasoner`, validates and clamps its answer, and records the turn. The returned
    /// decision's `z` is the policy's z (the calibrated one when the context has a calibration)
    /// and `position` where the reasoner put it on the axis.
    pub fn ask(&mut self, reasoner: &dyn Reasoner, prompt: &str) -> Decision {
        let decision = self.context.validate(reasoner.decide(&self.context, prompt));
        self.context.record(prompt, decision)
    }

    /// Records a z the user set directly (not through a prompt) as the previous one, so that the
    /// next relative prompt starts from it. Clamped into the range; a non-finite z is ignored.
    pub fn set_z(&mut self, z: f64) {
        self.context.set_previous_policy(z);
    }

    /// The policy's z now (the previous decision's, or the middle of the axis).
    pub fn current_z(&self) -> f64 {
        self.context.current_policy()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_logged_turn_restores_the_same_conversation_and_bad_ones_are_refused() {
        let calibration = Calibration::new(vec![-1.0, -0.2, 1.0], vec![0.0, 0.5, 1.0]).unwrap();
        let ctx = StyleContext::new("wipe", -1.0, 1.0, "light", "firm").unwrap().with_calibration(Some(calibration));
        let mut ctx = ctx.unwrap();
        let (mut a, mut logged) = (ctx.clone(), Vec::new());
        for (z, kind) in [(0.4, DecisionKind::Absolute), (0.1, DecisionKind::Relative), (0.1, DecisionKind::Unchanged)]
        {
            let d =
                Decision { z, kind, explanation: String::new(), error: None, position: None, rule: Some("r".into()) };
            a.record("p", d);
            logged.push(a.logged_turn());
        }
        for l in &logged {
            ctx.restore_logged(l).unwrap();
        }
        assert_eq!((&ctx.history, ctx.current(), ctx.current_policy()), (&a.history, a.current(), a.current_policy()));
        // A value off the range, a prompt too long to read, or something else entirely.
        let mut off = logged[0].clone();
        off["turn"]["z"] = serde_json::json!(3.0);
        let mut long = logged[0].clone();
        long["turn"]["prompt"] = serde_json::json!("a".repeat(MAX_PROMPT_CHARS + 1));
        for (bad, says) in
            [(off, "outside the range"), (long, "longer than"), (serde_json::json!({"turn": 1}), "cannot be read")]
        {
            let err = ctx.restore_logged(&bad).unwrap_err();
            assert!(err.contains(says), "{err}");
        }
        assert_eq!(ctx.history.len(), 3, "a refused turn is not kept");
    }

    #[test]
    fn a_calibration_must_lie_within_the_range_and_its_ends_are_where_the_axis_ends() {
        let ctx = || StyleContext::new("wipe", -1.0, 1.0, "light", "firm").unwrap();
        // Past either end of the latent range (a damaged or foreign latents.json): refused.
        for (z0, z1) in [(-1.5, 1.0), (-1.0, 1.2)] {
            let c = Calibration::new(vec![z0, 0.0, z1], vec![0.0, 0.5, 1.0]).unwrap();
            let err = ctx().with_calibration(Some(c)).unwrap_err().to_string();
            assert!(err.contains("outside the latent range"), "{err}");
        }
        // Ending short of the range (the extreme styles' mean z): the axis's ends map there, and a
        // previous z beyond them sits at the end of the axis.
        let c = Calibration::new(vec![-0.8, 0.2, 0.6], vec![0.0, 0.5, 1.0]).unwrap();
        let ctx = ctx().with_calibration(Some(c)).unwrap();
        assert_eq!(ctx.to_policy(ctx.z_min), -0.8);
        assert_eq!(ctx.to_policy(ctx.z_max), 0.6);
        assert!((ctx.to_policy(0.0) - 0.2).abs() < 1e-12, "the middle of the axis is the middle knot");
        assert_eq!(ctx.to_axis(-1.0), ctx.z_min);
        assert_eq!(ctx.with_previous(Some(0.9)).z_prev, Some(1.0));
    }

    /// A previous z past the calibration's end reads as the axis's end; a turn that keeps the
    /// axis keeps that z exactly, and a step moves from the end.
    #[test]
    fn a_kept_axis_keeps_the_policy_z_even_past_the_calibrations_end() {
        let c = Calibration::new(vec![-0.8, 0.2, 0.6], vec![0.0, 0.5, 1.0]).unwrap();
        let ctx = StyleContext::new("wipe", -1.0, 1.0, "light", "firm").unwrap().with_calibration(Some(c)).unwrap();
        let keep = |ctx: &StyleContext| Decision {
            z: ctx.current(),
            kind: DecisionKind::Unchanged,
            explanation: "kept".into(),
            error: None,
            position: None,
            rule: None,
        };
        let mut conv = Conversation::new(ctx.with_previous(Some(0.9)));
        assert_eq!(conv.current_z(), 0.9);
        for _ in 0..2 {
            let d = keep(&conv.context);
            assert_eq!(conv.context.record("same", d).z, 0.9, "kept exactly, twice");
        }
        let step = Decision { z: conv.context.current() - 0.2, ..keep(&conv.context) };
        let d = conv.context.record("a bit lighter", step);
        assert!((d.z - conv.context.to_policy(0.8)).abs() < 1e-12 && d.z < 0.6, "a step from the axis's end: {}", d.z);
        // Set by hand, the same.
        conv.set_z(-0.95);
        assert_eq!(conv.current_z(), -0.95);
        let d = keep(&conv.context);
        assert_eq!(conv.context.record("same", d).z, -0.95);
        // A previous value changed behind the context's back is not answered with a stale z.
        conv.context.z_prev = Some(0.0);
        assert!((conv.current_z() - 0.2).abs() < 1e-12);
    }
}
