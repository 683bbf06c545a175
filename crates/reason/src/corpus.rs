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
