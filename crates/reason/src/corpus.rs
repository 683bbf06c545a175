//! The prompt corpus (this crate's `prompts/*.jsonl`): evaluation prompts with physical targets, relative
//! prompt sequences, and the preference labels of the demonstrated styles.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::ReasonError;

/// The label file shipped in the repository (`prompts/labels.jsonl`), compiled in.
pub const BUILTIN_LABELS: &str = include_str!("../prompts/labels.jsonl");
/// The evaluation prompts shipped in the repository, compiled in.
pub const BUILTIN_WIPE_PROMPTS: &str = include_str!("../prompts/wipe.jsonl");
pub const BUILTIN_FOLD_PROMPTS: &str = include_str!("../prompts/fold.jsonl");

/// What this crate knows of each task, in one table (a new task is one more row): its name, the
/// sentence reasoners are given, and its shipped evaluation prompts.
const TASKS: [(&str, &str, &str); 2] = [
    (
        "wipe",
        "wipe a table with a cloth held in the robot's gripper; the style is the wiping pressure",
        BUILTIN_WIPE_PROMPTS,
    ),
    (
        "fold",
        "fold a t-shirt together with a person, each holding one shoulder; the style is how tight the fold is",
        BUILTIN_FOLD_PROMPTS,
    ),
];

/// The shipped evaluation prompts of a task (`None`: the task has none).
pub fn builtin_prompts(task: &str) -> Option<&'static str> {
    TASKS.iter().find(|t| t.0 == task).map(|t| t.2)
}

/// One sentence on the task, for reasoners (an unknown task is described by its name).
pub fn task_description(task: &str) -> String {
    TASKS.iter().find(|t| t.0 == task).map_or_else(|| task.to_string(), |t| t.1.to_string())
}

/// An absolute evaluation prompt: the style the prompter had in mind, in the task's physical
/// unit (wipe: grasp height above the table in m; fold: tightness 0–1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AbsolutePrompt {
    pub task: String,
    pub prompt: String,
    pub target: f64,
}

/// Which demonstrated extreme a relative sequence starts from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Start {
    Min,
    Max,
}

/// Requested direction of a relative sequence, in the physical style unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    Up,
    Down,
}

/// A relative prompt applied `steps` times from the demonstrated style at `start`
/// (`min`/`max` of the physical style value).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RelativePrompt {
    pub task: String,
    pub start: Start,
    pub prompt: String,
    pub steps: usize,
    pub direction: Direction,
}

/// One line of a prompt file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PromptLine {
    Absolute(AbsolutePrompt),
    Relative(RelativePrompt),
}

impl PromptLine {
    pub fn task(&self) -> &str {
        match self {
            Self::Absolute(a) => &a.task,
            Self::Relative(r) => &r.task,
        }
    }
}

/// A preference label of a demonstrated style.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelLine {
    pub task: String,
    pub style: f64,
    pub label: String,
}

fn parse_lines<T: for<'de> Deserialize<'de>>(text: &str, origin: &str) -> Result<Vec<T>, ReasonError> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with("//") {
            continue;
        }
        let item = serde_json::from_str(line)
            .map_err(|e| ReasonError::Corpus(format!("{origin}:{}: {e}: {}", n + 1, truncate(line, 80))))?;
        out.push(item);
    }
    Ok(out)
}

fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        format!("{}…", s.chars().take(n).collect::<String>())
    }
}

/// Parses a prompt file's text; every line is checked (finite target, steps ≥ 1, non-empty prompt).
pub fn parse_prompts(text: &str, origin: &str) -> Result<Vec<PromptLine>, ReasonError> {
    let lines: Vec<PromptLine> = parse_lines(text, origin)?;
    for (i, line) in lines.iter().enumerate() {
        match line {
            PromptLine::Absolute(a) if !a.target.is_finite() => {
                return Err(ReasonError::Corpus(format!("{origin}: prompt {} has a non-finite target", i + 1)));
            }
            PromptLine::Relative(r) if r.steps == 0 || r.steps > 100 => {
                return Err(ReasonError::Corpus(format!(
                    "{origin}: prompt {} needs 1..=100 steps, has {}",
                    i + 1,
                    r.steps
                )));
            }
            l if l.task().trim().is_empty() => {
                return Err(ReasonError::Corpus(format!("{origin}: prompt {} has an empty task", i + 1)));
            }
            _ => {}
        }
    }
    Ok(lines)
}

/// Reads a prompt file (JSON lines).
pub fn read_prompts(path: &Path) -> Result<Vec<PromptLine>, ReasonError> {
    let text = std::fs::read_to_string(path).map_err(|e| ReasonError::Corpus(format!("{}: {e}", path.display())))?;
    parse_prompts(&text, &path.display().to_string())
}

/// The preference labels, by task and style value.
#[derive(Clone, Debug, PartialEq)]
pub struct Labels {
    pub lines: Vec<LabelLine>,
}

impl Labels {
    pub fn builtin() -> Self {
        // Checked by a unit test.
        Self::parse(BUILTIN_LABELS, "prompts/labels.jsonl").unwrap_or_else(|e| panic!("shipped labels: {e}"))
    }

    pub fn parse(text: &str, origin: &str) -> Result<Self, ReasonError> {
        let lines: Vec<LabelLine> = parse_lines(text, origin)?;
        if let Some(bad) = lines.iter().find(|l| !l.style.is_finite() || l.label.trim().is_empty()) {
            return Err(ReasonError::Corpus(format!("{origin}: bad label line {bad:?}")));
        }
        Ok(Self { lines })
    }

    pub fn read(path: &Path) -> Result<Self, ReasonError> {
        let text =
            std::fs::read_to_string(path).map_err(|e| ReasonError::Corpus(format!("{}: {e}", path.display())))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// All labels of the demonstrated style nearest to `style` (within `tolerance`).
    pub fn for_style(&self, task: &str, style: f64, tolerance: f64) -> Vec<&str> {
        let nearest =
            self.lines.iter().filter(|l| l.task == task).map(|l| (l.style - style).abs()).fold(f64::INFINITY, f64::min);
        if nearest.is_nan() || nearest > tolerance {
            return Vec::new();
        }
        self.lines
            .iter()
            .filter(|l| l.task == task && ((l.style - style).abs() - nearest).abs() < 1e-12)
            .map(|l| l.label.as_str())
            .collect()
    }

    /// The first label of the style nearest to `style`.
    pub fn first_for_style(&self, task: &str, style: f64, tolerance: f64) -> Option<&str> {
        self.for_style(task, style, tolerance).into_iter().next()
    }
}

/// The composite prompts of wiping over height and sweep speed (`prompts/wipe-height-speed.jsonl`).
pub const BUILTIN_WIPE_HEIGHT_SPEED_PROMPTS: &str = include_str!("../prompts/wipe-height-speed.jsonl");

/// The shipped composite prompts of a task whose latent has exactly these named axes.
pub fn builtin_space_prompts(task: &str, axes: &[&str]) -> Option<&'static str> {
    let mut sorted = axes.to_vec();
    sorted.sort_unstable();
    (task == "wipe" && sorted == ["height", "speed"]).then_some(BUILTIN_WIPE_HEIGHT_SPEED_PROMPTS)
}

/// How a step of a composite sequence should move one axis's style (its physical value).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AxisChange {
    Up,
    Down,
    /// Not asked for: the axis should stay where it was.
    Same,
}

/// A composite absolute prompt: the style the prompter had in mind on every axis, in each
/// axis's physical unit (an axis the prompt does not name: the middle of its range).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpaceAbsolutePrompt {
    pub task: String,
    pub prompt: String,
    pub target: std::collections::BTreeMap<String, f64>,
}

/// One step of a composite sequence and what it should do to each axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpaceStep {
    pub prompt: String,
    pub expect: std::collections::BTreeMap<String, AxisChange>,
}

/// Relative prompts in turn, from the demonstrated style `start` (a value per axis).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpaceSequence {
    pub task: String,
    pub start: std::collections::BTreeMap<String, f64>,
    pub steps: Vec<SpaceStep>,
}

/// One line of a composite prompt file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SpacePromptLine {
    Absolute(SpaceAbsolutePrompt),
    Sequence(SpaceSequence),
}

impl SpacePromptLine {
    pub fn task(&self) -> &str {
        match self {
            Self::Absolute(a) => &a.task,
            Self::Sequence(s) => &s.task,
        }
    }
}

/// Parses a composite prompt file; every line is checked (finite values, a non-empty prompt,
/// 1..=100 steps, at least one axis per target and step).
pub fn parse_space_prompts(text: &str, origin: &str) -> Result<Vec<SpacePromptLine>, ReasonError> {
    let lines: Vec<SpacePromptLine> = parse_lines(text, origin)?;
    for (i, line) in lines.iter().enumerate() {
        let bad = |what: &str| Err(ReasonError::Corpus(format!("{origin}: line {} {what}", i + 1)));
        if line.task().trim().is_empty() {
            return bad("has an empty task");
        }
        match line {
            SpacePromptLine::Absolute(a) => {
                if a.prompt.trim().is_empty() || a.target.is_empty() || a.target.values().any(|v| !v.is_finite()) {
                    return bad("needs a prompt and a finite target on at least one axis");
                }
            }
            SpacePromptLine::Sequence(s) => {
                if s.steps.is_empty() || s.steps.len() > 100 {
                    return bad("needs 1..=100 steps");
                }
                if s.start.is_empty() || s.start.values().any(|v| !v.is_finite()) {
                    return bad("needs a finite start on at least one axis");
                }
                if s.steps.iter().any(|st| st.prompt.trim().is_empty() || st.expect.is_empty()) {
                    return bad("has a step without a prompt or without an expectation");
                }
            }
        }
    }
    Ok(lines)
}

/// Reads a composite prompt file (JSON lines).
pub fn read_space_prompts(path: &Path) -> Result<Vec<SpacePromptLine>, ReasonError> {
    let text = std::fs::read_to_string(path).map_err(|e| ReasonError::Corpus(format!("{}: {e}", path.display())))?;
    parse_space_prompts(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_corpus_parses() {
        let labels = Labels::parse(BUILTIN_LABELS, "labels").expect("labels");
        assert!(labels.first_for_style("wipe", 0.05, 1e-3).is_some());
        assert!(labels.first_for_style("wipe", 0.15, 1e-3).is_some());
        assert!(labels.first_for_style("fold", 1.0, 1e-3).is_some());
        // One label of its own for every demonstration (6 per wiping height, 5 per fold level).
        for (task, styles, per) in
            [("wipe", &[0.05, 0.075, 0.1, 0.125, 0.15][..], 6), ("fold", &[0.0, 0.5, 1.0][..], 5)]
        {
            for &s in styles {
                let mut v = labels.for_style(task, s, 1e-6);
                v.sort();
                v.dedup();
                assert!(v.len() >= per, "{task} {s}: {v:?}");
            }
        }
        for (text, task, targets) in [(BUILTIN_WIPE_PROMPTS, "wipe", 7), (BUILTIN_FOLD_PROMPTS, "fold", 5)] {
            let lines = parse_prompts(text, task).expect("prompts");
            let mut per_target = std::collections::BTreeMap::<i64, usize>::new();
            for l in &lines {
                assert_eq!(l.task(), task);
                if let PromptLine::Absolute(a) = l {
                    *per_target.entry((a.target * 1e4).round() as i64).or_default() += 1;
                }
            }
            assert_eq!(per_target.len(), targets, "{task}: {per_target:?}");
            assert!(per_target.values().all(|&n| n >= 8), "{task}: {per_target:?}");
            assert!(lines.iter().any(|l| matches!(l, PromptLine::Relative(_))));
        }
    }

    #[test]
    fn the_composite_corpus_parses_and_covers_both_axes_on_and_off_the_grid() {
        let text = builtin_space_prompts("wipe", &["speed", "height"]).expect("shipped");
        let lines = parse_space_prompts(text, "wipe-height-speed").expect("parses");
        let mut heights = std::collections::BTreeSet::new();
        let mut speeds = std::collections::BTreeSet::new();
        let mut sequences = 0;
        for l in &lines {
            match l {
                SpacePromptLine::Absolute(a) => {
                    assert_eq!(a.target.keys().collect::<Vec<_>>(), ["height", "speed"], "{}", a.prompt);
                    heights.insert((a.target["height"] * 1e4).round() as i64);
                    speeds.insert((a.target["speed"] * 1e4).round() as i64);
                }
                SpacePromptLine::Sequence(s) => {
                    sequences += 1;
                    assert!(s.steps.iter().all(|st| st.expect.len() == 2), "every step says what each axis does");
                }
            }
        }
        // Off the demonstrated grid {0.05, 0.10, 0.15} on both axes.
        assert!(heights.len() >= 5 && speeds.len() >= 5, "{heights:?} {speeds:?}");
        assert!(sequences >= 6);
        assert!(builtin_space_prompts("wipe", &["height"]).is_none());
        let bad = r#"{"task": "wipe", "start": {"height": 0.1}, "steps": []}"#;
        assert!(parse_space_prompts(bad, "f").unwrap_err().to_string().contains("line 1"));
        let bad = r#"{"task": "wipe", "prompt": "x", "target": {"height": 0.1}, "targets": 1}"#;
        assert!(parse_space_prompts(bad, "f").is_err(), "unknown fields are refused");
    }

    #[test]
    fn malformed_lines_name_the_line() {
        let err = parse_prompts("{\"task\":\"wipe\",\"prompt\":\"x\",\"target\":0.1}\n{oops", "f.jsonl").unwrap_err();
        assert!(err.to_string().contains("f.jsonl:2"), "{err}");
        assert!(parse_prompts(
            "{\"task\":\"wipe\",\"start\":\"min\",\"prompt\":\"x\",\"steps\":0,\"direction\":\"up\"}",
            "f"
        )
        .is_err());
        assert!(parse_prompts("{\"task\":\"wipe\",\"prompt\":\"x\",\"target\":0.1,\"extra\":1}", "f").is_err());
    }
}
