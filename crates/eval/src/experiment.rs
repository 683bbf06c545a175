//! Prompt-set evaluation (`tacstyle eval`): decide a style for every prompt, roll the policy out
//! several times, and measure |target − achieved| in the task's physical unit; relative prompt
//! sequences record the achieved style after each step and whether it moved the requested way.

use serde::{Deserialize, Serialize};

use reason::{Conversation, Decision, Labels, PromptLine, Reasoner, StyleContext};
use reason::{Direction, Start};

use crate::{rollout, EvalError, RolloutResult};

/// How a prompt becomes a policy condition.
pub enum Conditioner<'a> {
    /// Ours / Ours−P: a reasoner picks z in the learned range.
    Latent { reasoner: &'a dyn Reasoner, context: StyleContext },
    /// Baselines: the frozen text embedding of the prompt itself. With `describe`, the
    /// "Relative Baseline": relative prompts get "…, given that the previous style was <label>"
    /// appended, <label> being the preference label of the demonstrated style nearest to the
    /// style the previous rollout achieved.
    Text { encoder: &'a text::TextEncoder, describe: Option<&'a Labels> },
}

impl Conditioner<'_> {
    pub fn name(&self) -> String {
        match self {
            Self::Latent { reasoner, .. } => reasoner.name(),
            Self::Text { encoder, describe: None } => format!("text: {}", encoder.name()),
            Self::Text { encoder, describe: Some(_) } => format!("text + previous style: {}", encoder.name()),
        }
    }
}

/// What a condition was made from.
struct Condition {
    /// The policy's style input: the reasoner's z, or a baseline's text embedding.
    style_input: Vec<f64>,
    decision: Option<Decision>,
    text: Option<String>,
}

/// The state of one prompt sequence.
enum Dialogue {
    Latent(Conversation),
    Text { previous: Option<f64> },
}

fn embed(encoder: &text::TextEncoder, text: &str) -> Result<Vec<f64>, EvalError> {
    let e = encoder.embed(text).map_err(|e| EvalError::Unsupported(e.to_string()))?;
    Ok(e.into_iter().map(f64::from).collect())
}

impl Conditioner<'_> {
    fn start(&self, z_prev: Option<f64>) -> Dialogue {
        match self {
            Self::Latent { context, .. } => Dialogue::Latent(Conversation::new(context.clone().with_previous(z_prev))),
            Self::Text { .. } => Dialogue::Text { previous: None },
        }
    }

    fn condition(
        &self,
        dialogue: &mut Dialogue,
        prompt: &str,
        task: &str,
        relative: bool,
    ) -> Result<Condition, EvalError> {
        match (self, dialogue) {
            (Self::Latent { reasoner, .. }, Dialogue::Latent(conv)) => {
                let d = conv.ask(*reasoner, prompt);
                Ok(Condition { style_input: vec![d.z], decision: Some(d), text: None })
            }
            (Self::Text { encoder, describe }, Dialogue::Text { previous }) => {
                let text = match (describe, previous, relative) {
                    (Some(labels), Some(prev), true) => match nearest_label(labels, task, *prev) {
                        Some(label) => format!("{prompt}, given that the previous style was {label}"),
                        None => prompt.to_string(),
                    },
                    _ => prompt.to_string(),
                };
                Ok(Condition { style_input: embed(encoder, &text)?, decision: None, text: Some(text) })
            }
            _ => Err(EvalError::Unsupported("conditioner and dialogue do not match".into())),
        }
    }
}

/// The item whose style value (`value`) is nearest to `style`.
fn nearest<'a, T>(items: impl IntoIterator<Item = &'a T>, style: f64, value: impl Fn(&T) -> f64) -> Option<&'a T> {
    items.into_iter().min_by(|a, b| (value(a) - style).abs().total_cmp(&(value(b) - style).abs()))
}

/// The label of the labelled style nearest to `style`.
fn nearest_label<'l>(labels: &'l Labels, task: &str, style: f64) -> Option<&'l str> {
    nearest(labels.lines.iter().filter(|l| l.task == task), style, |l| l.style).map(|l| l.label.as_str())
}

/// Settings of one evaluation.
#[derive(Clone, Debug, Serialize)]
pub struct EvalOptions {
    /// Rollouts per decision (environment seeds `derive_seed(seed, k)`, the same for every prompt
    /// and method).
    pub rollouts: usize,
    pub seed: u64,
    /// Half-width (m) of the uniform perturbation of the start position per axis, drawn from
    /// each rollout's seed (0: every rollout starts from the same pose). The environment passed to
    /// `evaluate` must have been built with it (`env_for(task, start_noise)`); it is reported.
    pub start_noise: f64,
}

impl Default for EvalOptions {
    fn default() -> Self {
        Self { rollouts: 3, seed: 0, start_noise: 0.0 }
    }
}

/// The closed-loop outcome of one decision.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Achieved {
    /// Per rollout; `None` where the rollout never reached the sweep.
    pub styles: Vec<Option<f64>>,
    /// Mean over the rollouts that measured a style (`None` if none did).
    pub mean_style: Option<f64>,
    /// Mean of the rollouts' tactile summaries (N). (Stored as `mean_tactile_normal`.)
    #[serde(rename = "mean_tactile_normal")]
    pub tactile_summary: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AbsoluteResult {
    pub prompt: String,
    pub target: f64,
    /// The reasoner's decision (ours / ours-p).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decision: Option<Decision>,
    /// The text that was embedded (baselines).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub text: Option<String>,
    pub achieved: Achieved,
    /// |target − mean achieved|; the whole style range when no rollout measured a style.
    pub abs_error: f64,
    pub abs_error_fraction: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RelativeStep {
    pub step: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decision: Option<Decision>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub text: Option<String>,
    pub achieved: Achieved,
    /// Whether the mean achieved style moved in the requested direction from the previous step.
    pub right_direction: bool,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RelativeResult {
    pub prompt: String,
    pub start: Start,
    pub direction: Direction,
    /// The demonstrated style the sequence starts from, its mean z (ours) or the label it starts
    /// from (baselines), and what that achieves.
    pub start_style: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_z: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_text: Option<String>,
    pub start_achieved: Achieved,
    pub steps: Vec<RelativeStep>,
}

/// `results.json` of `tacstyle eval`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EvalReport {
    pub task: base::Task,
    pub style_unit: String,
    pub method: String,
    pub conditioner: String,
    pub checkpoint: String,
    pub rollouts: usize,
    pub seed: u64,
    /// See `EvalOptions::start_noise`.
    pub start_noise: f64,
    /// How the policy kernel stored its per-step weights: `f32` or `f16`.
    pub kernel_weights: String,
    /// Demonstrated style range [min, max] (physical unit); fractions are of its width.
    pub style_range: [f64; 2],
    pub z_range: [f64; 2],
    /// How reasoners placed styles on the axis: `none` (linear in z) or the calibration's method.
    #[serde(default)]
    pub calibration: String,
    /// The shape of the checkpoint's z → style map (`sweep.json`), when it has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<crate::sweep::MapShape>,
    pub prompts_absolute: usize,
    pub prompts_relative: usize,
    pub skipped_other_task: usize,
    pub mean_abs_error: Option<f64>,
    pub mean_abs_error_fraction: Option<f64>,
    /// Over every step of every relative sequence.
    pub relative_right_direction_fraction: Option<f64>,
    pub absolute: Vec<AbsoluteResult>,
    pub relative: Vec<RelativeResult>,
}

/// Whether reasoners work on the checkpoint's calibrated style axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CalibrationChoice {
    /// The checkpoint's calibration (`latents.json`) when it has one, else the linear range.
    #[default]
    Auto,
    /// The paper's linear use of [z_min, z_max].
    None,
}

/// The calibration a context will use, as `reason` takes it.
pub fn calibration_of(
    meta: &model::CheckpointMeta,
    choice: CalibrationChoice,
) -> Result<Option<reason::Calibration>, EvalError> {
    match (choice, &meta.latents.calibration) {
        (CalibrationChoice::Auto, Some(c)) => reason::Calibration::new(c.z.clone(), c.position.clone())
            .map(Some)
            .map_err(|e| EvalError::Invalid(format!("{}: latents.json: {e}", meta.dir.display()))),
        _ => Ok(None),
    }
}

/// The reasoner's view of a checkpoint: its range, the preference labels of its two ends, and
/// (with `CalibrationChoice::Auto`) the calibration of its style axis.
/// Whether the checkpoint's style values are in the unit its simulated task measures (ours, or a
/// side file of values); `false` for categories such as task sentences (`--style-from task`).
pub fn physical_styles(meta: &model::CheckpointMeta) -> bool {
    meta.config.task.is_some_and(|t| t.style_unit() == meta.config.style_unit)
}

pub fn style_context(
    meta: &model::CheckpointMeta,
    labels: &Labels,
    calibration: CalibrationChoice,
) -> Result<StyleContext, EvalError> {
    let l = &meta.latents;
    let task = base::task_name(meta.config.task);
    let styles: Vec<f64> = l.styles.iter().map(|s| s.style_value).collect();
    let spacing = styles.windows(2).map(|w| (w[1] - w[0]).abs()).fold(f64::INFINITY, f64::min);
    let tolerance = if spacing.is_finite() { 0.25 * spacing } else { 1e-6 };
    let physical = physical_styles(meta);
    let label = |style: f64, fallback: &str| {
        // Category styles (task sentences) are their own labels.
        let shipped = if physical { labels.first_for_style(task, style, tolerance) } else { None };
        shipped.map(str::to_string).unwrap_or_else(|| fallback.to_string())
    };
    let ctx = StyleContext::new(
        reason::task_description(task),
        l.z_min,
        l.z_max,
        label(l.z_min_style, &l.z_min_label),
        label(l.z_max_style, &l.z_max_label),
    )
    .map_err(|e| EvalError::Unsupported(e.to_string()))?
    .with_calibration(calibration_of(meta, calibration)?)
    .map_err(|e| EvalError::Invalid(format!("{}: {e}", meta.dir.display())))?;
    // Styles measured in the task's unit: a prompt may name a value of it ("wipe at 8 cm").
    let values = match meta.config.task {
        Some(t) if physical => {
            let (name, unit) = t.style_quantity();
            Some(reason::EndValues {
                name: name.into(),
                unit: unit.into(),
                at_min: l.z_min_style,
                at_max: l.z_max_style,
            })
        }
        _ => None,
    };
    Ok(ctx.with_values(values))
}

/// Rollouts already made in this evaluation, by condition (rollouts are deterministic, so a
/// condition seen before — two prompts that map to the same z — is not rolled out again).
type Memo = std::collections::HashMap<Vec<u64>, Achieved>;

fn measure(
    runner: &mut model::PolicyRunner,
    env: &mut dyn sim::Env,
    z: &[f64],
    opts: &EvalOptions,
    memo: &mut Memo,
) -> Result<Achieved, EvalError> {
    let key: Vec<u64> = z.iter().map(|v| v.to_bits()).collect();
    if let Some(a) = memo.get(&key) {
        return Ok(a.clone());
    }
    let a = measure_uncached(runner, env, z, opts)?;
    memo.insert(key, a.clone());
    Ok(a)
}

fn measure_uncached(
    runner: &mut model::PolicyRunner,
    env: &mut dyn sim::Env,
    z: &[f64],
    opts: &EvalOptions,
) -> Result<Achieved, EvalError> {
    let mut styles = Vec::with_capacity(opts.rollouts);
    let mut tactile = 0.0;
    // Without start noise every seed gives the same episode (the policy is deterministic): roll
    // out once and count it `rollouts` times, which is exactly what repeating it would give.
    let distinct = if env.reset_depends_on_seed() { opts.rollouts } else { opts.rollouts.min(1) };
    let runs: Vec<RolloutResult> = (0..distinct)
        .map(|k| rollout(runner, env, z, sim::derive_seed(opts.seed, k as u64), false))
        .collect::<Result<_, _>>()?;
    for k in 0..opts.rollouts {
        let r = &runs[k.min(distinct - 1)];
        styles.push(r.achieved_style);
        tactile += r.tactile_summary;
    }
    let measured: Vec<f64> = styles.iter().flatten().copied().collect();
    let mean_style = (!measured.is_empty()).then(|| measured.iter().sum::<f64>() / measured.len() as f64);
    Ok(Achieved { styles, mean_style, tactile_summary: tactile / opts.rollouts.max(1) as f64 })
}

/// Evaluates `lines` (lines of other tasks are counted and skipped), calling `progress(done, total)`.
pub fn evaluate(
    runner: &mut model::PolicyRunner,
    env: &mut dyn sim::Env,
    conditioner: &Conditioner<'_>,
    lines: &[PromptLine],
    opts: &EvalOptions,
    mut progress: impl FnMut(usize, usize),
) -> Result<EvalReport, EvalError> {
    if opts.rollouts == 0 {
        return Err(EvalError::Unsupported("at least one rollout per prompt is needed".into()));
    }
    let meta = runner.meta.clone();
    let task = crate::scene_task(meta.config.task)?;
    let l = &meta.latents;
    let physical = physical_styles(&meta);
    // The demonstrated styles' range (not the styles at the ends of z: a baseline's z is unused);
    // styles that are categories (task sentences) have none: then the task's own demonstrated range.
    let (smin, smax) = if physical {
        (
            l.styles.iter().map(|s| s.style_value).fold(f64::INFINITY, f64::min),
            l.styles.iter().map(|s| s.style_value).fold(f64::NEG_INFINITY, f64::max),
        )
    } else {
        let v = crate::task_style_values(task);
        (v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
    };
    if !(smin.is_finite() && smax.is_finite()) || l.styles.is_empty() {
        return Err(EvalError::Unsupported("the checkpoint lists no demonstrated styles".into()));
    }
    let width = (smax - smin).abs().max(f64::EPSILON);
    let mine: Vec<&PromptLine> = lines.iter().filter(|p| p.task() == task.name()).collect();
    let skipped = lines.len() - mine.len();
    let total: usize = mine.iter().map(|p| if let PromptLine::Relative(r) = p { r.steps + 1 } else { 1 }).sum();
    let mut done = 0;
    let mut absolute = Vec::new();
    let mut relative = Vec::new();
    let mut memo = Memo::new();
    for line in mine {
        match line {
            PromptLine::Absolute(a) => {
                let mut dialogue = conditioner.start(None);
                let c = conditioner.condition(&mut dialogue, &a.prompt, task.name(), false)?;
                let achieved = measure(runner, env, &c.style_input, opts, &mut memo)?;
                let abs_error = achieved.mean_style.map_or(width, |s| (a.target - s).abs());
                absolute.push(AbsoluteResult {
                    prompt: a.prompt.clone(),
                    target: a.target,
                    decision: c.decision,
                    text: c.text,
                    achieved,
                    abs_error,
                    abs_error_fraction: abs_error / width,
                });
                done += 1;
                progress(done, total);
            }
            PromptLine::Relative(r) => {
                let start_style = match r.start {
                    Start::Min => smin,
                    Start::Max => smax,
                };
                let (start_z, start_text, start_condition) = match conditioner {
                    Conditioner::Latent { .. } if !physical => {
                        // Category styles say nothing of which end is which: the end of the axis
                        // whose rollout achieves the lower (higher) style is the start.
                        let lo = measure(runner, env, &[l.z_min], opts, &mut memo)?.mean_style;
                        let hi = measure(runner, env, &[l.z_max], opts, &mut memo)?.mean_style;
                        let min_at_low_end = match (lo, hi) {
                            (Some(a), Some(b)) => a <= b,
                            _ => true,
                        };
                        let z = if (r.start == Start::Min) == min_at_low_end { l.z_min } else { l.z_max };
                        (Some(z), None, vec![z])
                    }
                    Conditioner::Latent { .. } => {
                        // `l.styles` is not empty (checked above, for the style range).
                        let z = nearest(&l.styles, start_style, |s| s.style_value).map_or(l.z_min, |s| s.mean_z[0]);
                        (Some(z), None, vec![z])
                    }
                    Conditioner::Text { encoder, .. } => {
                        let label = meta
                            .config
                            .text
                            .as_ref()
                            .and_then(|t| nearest(&t.labelled, start_style, |s| s.style_value))
                            .and_then(|s| s.labels.first().cloned())
                            .ok_or_else(|| EvalError::Unsupported("the baseline checkpoint has no labels".into()))?;
                        let z = embed(encoder, &label)?;
                        (None, Some(label), z)
                    }
                };
                let start_achieved = measure(runner, env, &start_condition, opts, &mut memo)?;
                done += 1;
                progress(done, total);
                let mut dialogue = conditioner.start(start_z);
                if let Dialogue::Text { previous } = &mut dialogue {
                    *previous = start_achieved.mean_style;
                }
                let mut last = start_achieved.mean_style;
                let mut steps = Vec::new();
                for step in 1..=r.steps {
                    let c = conditioner.condition(&mut dialogue, &r.prompt, task.name(), true)?;
                    let achieved = measure(runner, env, &c.style_input, opts, &mut memo)?;
                    let right_direction = match (last, achieved.mean_style) {
                        (Some(a), Some(b)) => match r.direction {
                            Direction::Up => b > a,
                            Direction::Down => b < a,
                        },
                        _ => false,
                    };
                    last = achieved.mean_style;
                    if let Dialogue::Text { previous } = &mut dialogue {
                        *previous = achieved.mean_style;
                    }
                    steps.push(RelativeStep { step, decision: c.decision, text: c.text, achieved, right_direction });
                    done += 1;
                    progress(done, total);
                }
                relative.push(RelativeResult {
                    prompt: r.prompt.clone(),
                    start: r.start,
                    direction: r.direction,
                    start_style,
                    start_z,
                    start_text,
                    start_achieved,
                    steps,
                });
            }
        }
    }
    let mean = |v: Vec<f64>| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    let mean_abs_error = mean(absolute.iter().map(|a| a.abs_error).collect());
    let all_steps: Vec<f64> =
        relative.iter().flat_map(|r| r.steps.iter().map(|s| if s.right_direction { 1.0 } else { 0.0 })).collect();
    Ok(EvalReport {
        task,
        // What the rollouts were measured in (the task's unit, also for category styles).
        style_unit: task.style_unit().to_string(),
        method: meta.config.method.name().to_string(),
        conditioner: conditioner.name(),
        checkpoint: meta.dir.display().to_string(),
        rollouts: opts.rollouts,
        seed: opts.seed,
        start_noise: opts.start_noise,
        kernel_weights: runner.weight_precision().to_string(),
        style_range: [smin, smax],
        z_range: [l.z_min, l.z_max],
        calibration: match conditioner {
            Conditioner::Latent { context, .. } => match (&context.calibration, &l.calibration) {
                (Some(_), Some(c)) => c.method.clone(),
                _ => "none".into(),
            },
            Conditioner::Text { .. } => "none".into(),
        },
        // A damaged sweep.json does not stop an evaluation; it is then left out.
        sweep: crate::sweep::load(&meta.dir).ok().flatten().map(|s| s.shape),
        prompts_absolute: absolute.len(),
        prompts_relative: relative.len(),
        skipped_other_task: skipped,
        mean_abs_error,
        mean_abs_error_fraction: mean_abs_error.map(|e| e / width),
        relative_right_direction_fraction: mean(all_steps),
        absolute,
        relative,
    })
}

/// A compact text table of a report.
pub fn format_table(report: &EvalReport) -> String {
    let mut out = String::new();
    let unit = &report.style_unit;
    out.push_str(&format!(
        "{} ({}, {}), {} rollouts per decision, seed {}\n",
        report.checkpoint, report.method, report.conditioner, report.rollouts, report.seed
    ));
    if !report.absolute.is_empty() {
        out.push_str(&format!("{:>8} {:>9} {:>9} {:>8}  {:<10} prompt\n", "target", "z", "achieved", "|err|", "kind"));
        for a in &report.absolute {
            let achieved = a.achieved.mean_style.map_or("-".to_string(), |s| format!("{s:.4}"));
            let (z, kind) = match &a.decision {
                Some(d) => (format!("{:.4}", d.z), d.kind.name()),
                None => ("text".to_string(), "embedded"),
            };
            out.push_str(&format!(
                "{:>8.4} {:>9} {:>9} {:>8.4}  {:<10} {}\n",
                a.target, z, achieved, a.abs_error, kind, a.prompt
            ));
        }
    }
    for r in &report.relative {
        let seq: Vec<String> = std::iter::once(&r.start_achieved)
            .chain(r.steps.iter().map(|s| &s.achieved))
            .map(|a| a.mean_style.map_or("-".into(), |s| format!("{s:.4}")))
            .collect();
        let ok = r.steps.iter().filter(|s| s.right_direction).count();
        out.push_str(&format!(
            "relative from {:?} ({:?}) \"{}\": {} [{}/{} right]\n",
            r.start,
            r.direction,
            r.prompt,
            seq.join(" → "),
            ok,
            r.steps.len()
        ));
    }
    if let Some(shape) = &report.sweep {
        out.push_str(&format!("z → style sweep of the checkpoint: {}\n", crate::sweep::describe_shape(shape)));
    }
    out.push_str(&format!(
        "axis: {}\n",
        if report.calibration == "none" { "linear in z" } else { &report.calibration }
    ));
    let pct = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.1} %", v * 100.0));
    out.push_str(&format!(
        "mean |error| {} {unit} ({} of the style range); relative steps in the right direction: {}; skipped (other task): {}\n",
        report.mean_abs_error.map_or("-".to_string(), |v| format!("{v:.4}")),
        pct(report.mean_abs_error_fraction),
        pct(report.relative_right_direction_fraction),
        report.skipped_other_task
    ));
    out
}
