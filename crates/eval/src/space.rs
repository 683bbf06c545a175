//! Evaluation of a latent over several named styles (`tacstyle eval` on such a checkpoint):
//! composite prompts ("wipe firmly but slowly") against a target on every axis, and sequences of
//! relative prompts that ask for a change on some axes and none on the others. Reported per
//! axis: the style error as a fraction of the axis's demonstrated range, the relative steps that
//! moved the way they were asked to, and independence — how far an axis moved when a step did not
//! ask it to.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use reason::{
    AxisChange, NamedAxis, Reasoner, SpaceConversation, SpaceDecision, SpacePromptLine, StyleContext, StyleSpace,
};

use crate::experiment::{CalibrationChoice, EvalOptions};
use crate::{rollout, EvalError};

/// The reasoner's view of a checkpoint whose latent has named axes: per axis its range, labels of
/// its two ends and (with `CalibrationChoice::Auto`) its calibration. The end labels say which
/// end shows the lower and which the higher value of the axis's style, with the dataset's label
/// of that demonstration ("low speed (speed 0.050 m/s)").
pub fn style_space(meta: &model::CheckpointMeta, calibration: CalibrationChoice) -> Result<StyleSpace, EvalError> {
    let l = &meta.latents;
    if l.axes.is_empty() {
        return Err(EvalError::Unsupported(format!(
            "{}: the latent has no named style axes (a one-style checkpoint)",
            meta.dir.display()
        )));
    }
    let task = reason::task_description(base::task_name(meta.config.task));
    let mut axes = Vec::with_capacity(l.axes.len());
    for a in &l.axes {
        let (lo, hi) = if a.z_min_style <= a.z_max_style { ("low", "high") } else { ("high", "low") };
        // "low"/"high" and the axis's name are words the built-in reasoner reads (a superlative
        // unknown to it would become a word of that end).
        let label = |which: &str, demo: &str| format!("{which} {} ({demo})", a.name.replace('_', " "));
        let cal = match (calibration, &a.calibration) {
            (CalibrationChoice::Auto, Some(c)) => {
                Some(reason::Calibration::new(c.z.clone(), c.position.clone()).map_err(|e| {
                    EvalError::Invalid(format!("{}: latents.json, axis {}: {e}", meta.dir.display(), a.name))
                })?)
            }
            _ => None,
        };
        let context =
            StyleContext::new(task.clone(), a.z_min, a.z_max, label(lo, &a.z_min_label), label(hi, &a.z_max_label))
                .map_err(|e| EvalError::Unsupported(format!("axis {}: {e}", a.name)))?
                .with_calibration(cal)
                .map_err(|e| EvalError::Invalid(format!("{}: axis {}: {e}", meta.dir.display(), a.name)))?;
        axes.push(NamedAxis { name: a.name.clone(), unit: a.unit.clone(), context });
    }
    StyleSpace::new(task, axes).map_err(|e| EvalError::Invalid(e.to_string()))
}

/// The demonstrated range of every axis, in the latent's order.
pub fn axis_ranges(latents: &model::Latents) -> Vec<[f64; 2]> {
    latents
        .axes
        .iter()
        .map(|a| {
            let v = a.styles.iter().map(|s| s.style_value);
            [v.clone().fold(f64::INFINITY, f64::min), v.fold(f64::NEG_INFINITY, f64::max)]
        })
        .collect()
}

/// The mean z of the training demonstrations nearest to `start` (a value per axis, each axis's
/// distance taken as a fraction of its range).
pub fn demonstrated_z(latents: &model::Latents, start: &[f64]) -> Result<Vec<f64>, EvalError> {
    let ranges = axis_ranges(latents);
    let dist = |d: &model::DemoLatent| -> f64 {
        d.axes.iter().zip(start).zip(&ranges).map(|((v, s), r)| ((v - s) / (r[1] - r[0]).max(1e-12)).powi(2)).sum()
    };
    let best = latents.demos.iter().map(dist).fold(f64::INFINITY, f64::min);
    let near: Vec<&model::DemoLatent> = latents.demos.iter().filter(|d| (dist(d) - best).abs() < 1e-9).collect();
    if near.is_empty() || near.iter().any(|d| d.axes.len() != start.len()) {
        return Err(EvalError::Invalid("latents.json has no demonstrations with a value on every axis".into()));
    }
    let dims = near[0].z.len();
    Ok((0..dims).map(|k| near.iter().map(|d| d.z[k]).sum::<f64>() / near.len() as f64).collect())
}

/// The closed-loop outcome of one z: each axis's style, per rollout and in the mean.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SpaceAchieved {
    /// [rollout][axis]; `None` where the rollout did not measure that axis.
    pub styles: Vec<Vec<Option<f64>>>,
    /// Per axis, the mean over the rollouts that measured it.
    pub mean: Vec<Option<f64>>,
}

fn measure(
    runner: &mut model::PolicyRunner,
    env: &mut dyn sim::Env,
    names: &[String],
    z: &[f64],
    opts: &EvalOptions,
    memo: &mut BTreeMap<Vec<u64>, SpaceAchieved>,
) -> Result<SpaceAchieved, EvalError> {
    let key: Vec<u64> = z.iter().map(|v| v.to_bits()).collect();
    if let Some(a) = memo.get(&key) {
        return Ok(a.clone());
    }
    // Without start noise every seed gives the same episode: roll out once, count it each time.
    let distinct = if env.reset_depends_on_seed() { opts.rollouts } else { opts.rollouts.min(1) };
    let mut runs = Vec::with_capacity(distinct);
    for k in 0..distinct {
        rollout(runner, env, z, sim::derive_seed(opts.seed, k as u64), false)?;
        runs.push(names.iter().map(|n| env.episode_axis_style(n)).collect::<Vec<_>>());
    }
    let styles: Vec<Vec<Option<f64>>> = (0..opts.rollouts).map(|k| runs[k.min(distinct - 1)].clone()).collect();
    let mean = (0..names.len())
        .map(|a| {
            let m: Vec<f64> = styles.iter().filter_map(|r| r[a]).collect();
            (!m.is_empty()).then(|| m.iter().sum::<f64>() / m.len() as f64)
        })
        .collect();
    let a = SpaceAchieved { styles, mean };
    memo.insert(key, a.clone());
    Ok(a)
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SpaceAbsoluteResult {
    pub prompt: String,
    /// Per axis, in the latent's order.
    pub target: Vec<f64>,
    pub decision: SpaceDecision,
    pub achieved: SpaceAchieved,
    /// Per axis |target − mean achieved| over the axis's range (1 where it was not measured).
    pub abs_error_fraction: Vec<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SpaceStepResult {
    pub prompt: String,
    pub expect: Vec<AxisChange>,
    pub decision: SpaceDecision,
    pub achieved: SpaceAchieved,
    /// Per axis, the achieved change from the previous step over the axis's range (signed;
    /// `None` where either end was not measured).
    pub moved_fraction: Vec<Option<f64>>,
    /// Per axis asked to go up or down: whether it did (`None` for an axis asked to stay).
    pub right_direction: Vec<Option<bool>>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SpaceSequenceResult {
    pub start: Vec<f64>,
    pub start_z: Vec<f64>,
    pub start_achieved: SpaceAchieved,
    pub steps: Vec<SpaceStepResult>,
}

/// Per axis over a whole evaluation.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AxisSummary {
    pub name: String,
    pub unit: String,
    /// Demonstrated range [min, max]; fractions are of its width.
    pub style_range: [f64; 2],
    pub z_range: [f64; 2],
    pub mean_abs_error_fraction: Option<f64>,
    /// Relative steps that asked this axis to move, and the fraction that moved that way.
    pub relative_steps: usize,
    pub relative_right_fraction: Option<f64>,
    /// Steps that asked this axis to stay, and how far it moved then (fraction of its range).
    pub unasked_steps: usize,
    pub unasked_move_mean: Option<f64>,
    pub unasked_move_max: Option<f64>,
    /// Of those steps, how many moved it by more than [`UNASKED_LIMIT`] of its range.
    #[serde(default)]
    pub unasked_over_limit: usize,
}

/// How far a step that does not ask an axis to move may move it (fraction of its range) before
/// it counts in `AxisSummary::unasked_over_limit`.
pub const UNASKED_LIMIT: f64 = 0.10;

/// `results.json` of `tacstyle eval` on a checkpoint whose latent has named axes.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SpaceEvalReport {
    pub task: base::Task,
    pub method: String,
    pub reasoner: String,
    pub checkpoint: String,
    pub rollouts: usize,
    pub seed: u64,
    pub start_noise: f64,
    pub axes: Vec<AxisSummary>,
    pub skipped: usize,
    pub absolute: Vec<SpaceAbsoluteResult>,
    pub sequences: Vec<SpaceSequenceResult>,
}

/// Per-axis values of `map` in the space's axis order (`None`: a line that does not give every
/// axis, or names one the space does not have).
fn per_axis<T: Copy>(space: &StyleSpace, map: &BTreeMap<String, T>) -> Option<Vec<T>> {
    if map.keys().any(|k| space.axis(k).is_none()) {
        return None;
    }
    space.axes.iter().map(|a| map.get(&a.name).copied()).collect()
}

/// Evaluates composite prompt lines (lines of another task, or whose axes are not the
/// checkpoint's, are counted and skipped), calling `progress(done, total)`.
pub fn evaluate_space(
    runner: &mut model::PolicyRunner,
    env: &mut dyn sim::Env,
    reasoner: &dyn Reasoner,
    space: &StyleSpace,
    lines: &[SpacePromptLine],
    opts: &EvalOptions,
    mut progress: impl FnMut(usize, usize),
) -> Result<SpaceEvalReport, EvalError> {
    if opts.rollouts == 0 {
        return Err(EvalError::Unsupported("at least one rollout per prompt is needed".into()));
    }
    let meta = runner.meta.clone();
    let task = crate::scene_task(meta.config.task)?;
    let l = &meta.latents;
    if l.axes.len() != space.axes.len() {
        return Err(EvalError::Invalid("the style space does not match the checkpoint's axes".into()));
    }
    let names: Vec<String> = space.axes.iter().map(|a| a.name.clone()).collect();
    let ranges = axis_ranges(l);
    let width: Vec<f64> = ranges.iter().map(|r| (r[1] - r[0]).abs().max(f64::EPSILON)).collect();
    let total: usize = lines
        .iter()
        .map(|line| match line {
            SpacePromptLine::Absolute(_) => 1,
            SpacePromptLine::Sequence(s) => s.steps.len() + 1,
        })
        .sum();
    let (mut done, mut skipped) = (0, 0);
    let mut memo = BTreeMap::new();
    let mut absolute = Vec::new();
    let mut sequences = Vec::new();
    for line in lines {
        if line.task() != task.name() {
            skipped += 1;
            continue;
        }
        match line {
            SpacePromptLine::Absolute(a) => {
                let Some(target) = per_axis(space, &a.target) else {
                    skipped += 1;
                    continue;
                };
                let mut conv = SpaceConversation::new(space.clone());
                let decision = conv.ask(reasoner, &a.prompt);
                let achieved = measure(runner, env, &names, &decision.z(), opts, &mut memo)?;
                let abs_error_fraction = (0..names.len())
                    .map(|k| achieved.mean[k].map_or(1.0, |s| (target[k] - s).abs() / width[k]))
                    .collect();
                absolute.push(SpaceAbsoluteResult {
                    prompt: a.prompt.clone(),
                    target,
                    decision,
                    achieved,
                    abs_error_fraction,
                });
                done += 1;
                progress(done, total);
            }
            SpacePromptLine::Sequence(s) => {
                let Some(start) = per_axis(space, &s.start) else {
                    skipped += 1;
                    continue;
                };
                let expects: Option<Vec<Vec<AxisChange>>> =
                    s.steps.iter().map(|st| per_axis(space, &st.expect)).collect();
                let Some(expects) = expects else {
                    skipped += 1;
                    continue;
                };
                let start_z = demonstrated_z(l, &start)?;
                let start_achieved = measure(runner, env, &names, &start_z, opts, &mut memo)?;
                done += 1;
                progress(done, total);
                let mut conv = SpaceConversation::new(space.clone());
                conv.set_z(&start_z);
                let mut last = start_achieved.mean.clone();
                let mut steps = Vec::new();
                for (st, expect) in s.steps.iter().zip(expects) {
                    let decision = conv.ask(reasoner, &st.prompt);
                    let achieved = measure(runner, env, &names, &decision.z(), opts, &mut memo)?;
                    let moved_fraction: Vec<Option<f64>> = (0..names.len())
                        .map(|k| match (last[k], achieved.mean[k]) {
                            (Some(a), Some(b)) => Some((b - a) / width[k]),
                            _ => None,
                        })
                        .collect();
                    let right_direction = expect
                        .iter()
                        .zip(&moved_fraction)
                        .map(|(e, m)| match e {
                            AxisChange::Up => Some(m.is_some_and(|m| m > 0.0)),
                            AxisChange::Down => Some(m.is_some_and(|m| m < 0.0)),
                            AxisChange::Same => None,
                        })
                        .collect();
                    last = achieved.mean.clone();
                    steps.push(SpaceStepResult {
                        prompt: st.prompt.clone(),
                        expect,
                        decision,
                        achieved,
                        moved_fraction,
                        right_direction,
                    });
                    done += 1;
                    progress(done, total);
                }
                sequences.push(SpaceSequenceResult { start, start_z, start_achieved, steps });
            }
        }
    }
    let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    let axes = (0..names.len())
        .map(|k| {
            let errors: Vec<f64> = absolute.iter().map(|a| a.abs_error_fraction[k]).collect();
            let steps: Vec<&SpaceStepResult> = sequences.iter().flat_map(|s| &s.steps).collect();
            let right: Vec<f64> =
                steps.iter().filter_map(|st| st.right_direction[k]).map(|r| if r { 1.0 } else { 0.0 }).collect();
            // An axis that was not measured after a step it was not asked to change counts as a
            // whole range's move.
            let unasked: Vec<f64> = steps
                .iter()
                .filter(|st| st.expect[k] == AxisChange::Same)
                .map(|st| st.moved_fraction[k].map_or(1.0, f64::abs))
                .collect();
            AxisSummary {
                name: names[k].clone(),
                unit: space.axes[k].unit.clone(),
                style_range: ranges[k],
                z_range: [l.axes[k].z_min, l.axes[k].z_max],
                mean_abs_error_fraction: mean(&errors),
                relative_steps: right.len(),
                relative_right_fraction: mean(&right),
                unasked_steps: unasked.len(),
                unasked_move_mean: mean(&unasked),
                unasked_move_max: unasked.iter().copied().reduce(f64::max),
                unasked_over_limit: unasked.iter().filter(|&&m| m > UNASKED_LIMIT).count(),
            }
        })
        .collect();
    Ok(SpaceEvalReport {
        task,
        method: meta.config.method.name().to_string(),
        reasoner: reasoner.name(),
        checkpoint: meta.dir.display().to_string(),
        rollouts: opts.rollouts,
        seed: opts.seed,
        start_noise: opts.start_noise,
        axes,
        skipped,
        absolute,
        sequences,
    })
}

/// A compact text table of a composite report.
pub fn format_space_report(r: &SpaceEvalReport) -> String {
    let mut out = format!(
        "{} ({}, {}), {} rollouts per decision, seed {}\n",
        r.checkpoint, r.method, r.reasoner, r.rollouts, r.seed
    );
    let fmt = |v: &[Option<f64>]| {
        v.iter().map(|s| s.map_or("-".to_string(), |s| format!("{s:.4}"))).collect::<Vec<_>>().join(", ")
    };
    let names: Vec<&str> = r.axes.iter().map(|a| a.name.as_str()).collect();
    out.push_str(&format!("targets and achieved as ({})\n", names.join(", ")));
    for a in &r.absolute {
        let t: Vec<Option<f64>> = a.target.iter().map(|&v| Some(v)).collect();
        let err: Vec<String> = a.abs_error_fraction.iter().map(|e| format!("{:.0}%", e * 100.0)).collect();
        out.push_str(&format!("({}) → ({})  error {}  {}\n", fmt(&t), fmt(&a.achieved.mean), err.join("/"), a.prompt));
    }
    for s in &r.sequences {
        out.push_str(&format!("from ({}):", fmt(&s.start_achieved.mean)));
        for st in &s.steps {
            let ok = st.right_direction.iter().flatten().all(|&b| b);
            out.push_str(&format!(" \"{}\" → ({}){}", st.prompt, fmt(&st.achieved.mean), if ok { "" } else { " ✗" }));
        }
        out.push('\n');
    }
    let pct = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{:.1} %", v * 100.0));
    for a in &r.axes {
        out.push_str(&format!(
            "{}: mean |error| {} of its range; {} of {} asked steps the right way; unasked steps moved it {} on average, {} at most\n",
            a.name,
            pct(a.mean_abs_error_fraction),
            pct(a.relative_right_fraction),
            a.relative_steps,
            pct(a.unasked_move_mean),
            pct(a.unasked_move_max),
        ));
    }
    out
}
