//! `tacstyle reproduce --task wipe2d`: wiping over two styles at once, height × sweep speed
//! (`configs/wipe-height-speed.toml`), as a plan of the same resumable jobs as the paper's
//! experiments — demonstrations per seed, Ours (per-axis proportionality) and Ours−P (λ = 0)
//! trainings with a sweep per axis, the composite evaluation — and its aggregation: per axis the
//! style error, the relative steps that went the asked way and how far an axis moved when a step
//! did not ask it to (mean ± SE over seeds), every seed's sweep per axis, and a figure of the
//! achieved (height, speed) against the targets.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::figures::{self, Bar, Displacement};
use crate::reproduce::{mean_se, Arm, Job, JobKind, MeanSe};
use crate::space::SpaceEvalReport;
use crate::EvalError;

/// The experiment's name on the command line.
pub const NAME: &str = "wipe2d";
/// The demonstrations' configuration (the shipped `configs/wipe-height-speed.toml`).
pub const DEMO_CONFIG: &str = include_str!("../../../configs/wipe-height-speed.toml");
/// The results file of a checkpoint's composite evaluation.
pub const EVAL_FILE: &str = "eval-composite.json";

/// Settings of the two-style reproduction.
#[derive(Clone, Debug, Serialize)]
pub struct SpaceOptions {
    pub out: PathBuf,
    pub seeds: usize,
    pub quick: bool,
    pub rollouts: usize,
    /// Start-position noise of the evaluation's rollouts (± m per axis, `eval --start-noise`).
    pub start_noise: f64,
}

pub use crate::START_NOISE;
/// Rollouts per decision of `reproduce --task wipe2d` (with `--quick`: `QUICK_ROLLOUTS`).
pub const ROLLOUTS: usize = 5;
pub const QUICK_ROLLOUTS: usize = 3;

impl SpaceOptions {
    /// The methods compared: Ours (λ of the preset, one proportionality term per axis) and
    /// Ours−P (no proportionality: nothing ties a dimension of z to a named style).
    pub fn methods(&self) -> Vec<Arm> {
        vec![Arm::Ours, Arm::OursP]
    }

    fn root(&self) -> PathBuf {
        self.out.join(NAME)
    }

    pub fn seed_dir(&self, seed: usize) -> PathBuf {
        self.root().join(format!("seed-{seed}"))
    }

    pub fn config_file(&self) -> PathBuf {
        self.root().join("demo-config.toml")
    }
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), EvalError> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| EvalError::Io { path: parent.to_path_buf(), source: e })?;
    }
    base::write_atomic(path, bytes).map_err(|e| EvalError::Io { path: path.to_path_buf(), source: e })
}

/// Writes the demonstrations' configuration into the output folder.
pub fn write_files(opts: &SpaceOptions) -> Result<(), EvalError> {
    write_file(&opts.config_file(), DEMO_CONFIG.as_bytes())
}

/// Every job, in dependency order.
pub fn plan(opts: &SpaceOptions) -> Vec<Job> {
    let path = |p: &Path| p.display().to_string();
    let mut jobs = Vec::new();
    for seed in 0..opts.seeds {
        let dir = opts.seed_dir(seed);
        let demos = dir.join("demos");
        let demo_job = jobs.len();
        let config = ["--config".to_string(), path(&opts.config_file())];
        jobs.push(Job::demos(format!("{NAME} seed {seed}: demonstrations"), "wipe", &config, seed, &demos));
        for m in opts.methods() {
            let ck = dir.join(m.key());
            let train_job = jobs.len();
            jobs.push(Job::train(
                format!("{NAME} seed {seed}: train {}", m.key()),
                m,
                &demos,
                &ck,
                seed,
                opts.quick,
                1,
                demo_job,
            ));
            let out = ck.join(EVAL_FILE);
            jobs.push(Job {
                name: format!("{NAME} seed {seed}: eval {}", m.key()),
                kind: JobKind::Eval { out: out.clone() },
                args: vec![
                    "eval".into(),
                    "--checkpoint".into(),
                    path(&ck),
                    "--rollouts".into(),
                    opts.rollouts.to_string(),
                    "--start-noise".into(),
                    opts.start_noise.to_string(),
                    "--seed".into(),
                    seed.to_string(),
                    "--out".into(),
                    path(&out),
                    "--format".into(),
                    "json".into(),
                ],
                deps: vec![train_job],
            });
        }
    }
    jobs
}

/// One axis of one method over the seeds.
#[derive(Clone, Debug, Serialize)]
pub struct AxisOverSeeds {
    pub name: String,
    pub unit: String,
    /// Mean |target − achieved| as a fraction of the axis's demonstrated range (each seed's mean).
    pub error: MeanSe,
    /// Fraction of the relative steps that asked this axis to move and moved it that way.
    pub relative_right: MeanSe,
    /// How far a step that did not ask this axis to move moved it (fraction of its range): each
    /// seed's mean, and the largest over every step of every seed.
    pub unasked_move: MeanSe,
    pub unasked_move_max: f64,
    /// Steps of every seed that did not ask this axis to move, and how many of them moved it by
    /// more than `space::UNASKED_LIMIT` of its range.
    pub unasked_steps: usize,
    pub unasked_over_limit: usize,
    /// Seeds whose sweep along this axis (others at their middle) is monotone.
    pub sweep_monotone_seeds: usize,
    /// How far the other axes' styles moved along this axis's sweep (largest, fraction of their
    /// ranges), per seed.
    pub sweep_other_axes_move: Vec<f64>,
}

/// Per target of the composite corpus: the mean achieved value per axis over the seeds.
#[derive(Clone, Debug, Serialize)]
pub struct TargetOverSeeds {
    pub prompt: String,
    pub target: Vec<f64>,
    pub achieved: Vec<MeanSe>,
    pub error: Vec<MeanSe>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SpaceMethodSummary {
    pub key: String,
    pub display: String,
    pub axes: Vec<AxisOverSeeds>,
    pub targets: Vec<TargetOverSeeds>,
}

/// `results.json` of the two-style reproduction.
#[derive(Clone, Debug, Serialize)]
pub struct SpaceResults {
    pub experiment: String,
    /// What the checkpoints learned to predict (each method's, as their `config.json` says;
    /// several entries when seeds differ).
    pub learned_actions: Vec<String>,
    pub seeds: usize,
    pub rollouts: usize,
    pub start_noise: f64,
    pub quick: bool,
    pub seconds: f64,
    pub methods: Vec<SpaceMethodSummary>,
}

fn read_report(p: &Path) -> Result<SpaceEvalReport, EvalError> {
    let text = std::fs::read_to_string(p).map_err(|e| EvalError::Io { path: p.to_path_buf(), source: e })?;
    serde_json::from_str(&text).map_err(|e| EvalError::Invalid(format!("{}: {e}", p.display())))
}

/// The largest move of any other axis along a sweep, as a fraction of that axis's range.
fn other_axes_move(sweep: &crate::sweep::Sweep, ranges: &[[f64; 2]], swept: usize) -> f64 {
    let mut worst: f64 = 0.0;
    for (k, r) in ranges.iter().enumerate().filter(|(k, _)| *k != swept) {
        let v: Vec<f64> = sweep.points.iter().filter_map(|p| p.axis_styles.get(k).copied().flatten()).collect();
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if hi >= lo {
            worst = worst.max((hi - lo) / (r[1] - r[0]).abs().max(f64::EPSILON));
        }
    }
    worst
}

/// Reads every seed's evaluations and sweeps, and writes `results.json`, `report.md` and the
/// figures into the experiment's folder.
pub fn aggregate(opts: &SpaceOptions, seconds: f64) -> Result<SpaceResults, EvalError> {
    let figs = opts.root().join("figures");
    std::fs::create_dir_all(&figs).map_err(|e| EvalError::Io { path: figs.clone(), source: e })?;
    let mut methods = Vec::new();
    let mut error_bars = Vec::new();
    let mut learned_actions: Vec<String> = Vec::new();
    for m in opts.methods() {
        let mut reports = Vec::with_capacity(opts.seeds);
        let mut sweeps = Vec::with_capacity(opts.seeds);
        for seed in 0..opts.seeds {
            let ck = opts.seed_dir(seed).join(m.key());
            let config: model::CheckpointConfig = model::read_json(&ck.join(model::CONFIG_FILE))?;
            let action = config.features.action.describe();
            if !learned_actions.contains(&action) {
                learned_actions.push(action);
            }
            let r = read_report(&ck.join(EVAL_FILE))?;
            let per_axis: Vec<Option<crate::sweep::Sweep>> =
                r.axes.iter().map(|a| crate::sweep::load_axis(&ck, &a.name).ok().flatten()).collect();
            sweeps.push(per_axis);
            reports.push(r);
        }
        let Some(first) = reports.first() else { continue };
        let ranges: Vec<[f64; 2]> = first.axes.iter().map(|a| a.style_range).collect();
        let axes: Vec<AxisOverSeeds> = first
            .axes
            .iter()
            .enumerate()
            .map(|(k, a)| {
                let of = |f: &dyn Fn(&crate::space::AxisSummary) -> Option<f64>| -> Vec<f64> {
                    reports.iter().filter_map(|r| r.axes.get(k).and_then(f)).collect()
                };
                let along: Vec<&crate::sweep::Sweep> =
                    sweeps.iter().filter_map(|s| s.get(k).and_then(Option::as_ref)).collect();
                AxisOverSeeds {
                    name: a.name.clone(),
                    unit: a.unit.clone(),
                    error: mean_se(&of(&|x| x.mean_abs_error_fraction)),
                    relative_right: mean_se(&of(&|x| x.relative_right_fraction)),
                    unasked_move: mean_se(&of(&|x| x.unasked_move_mean)),
                    unasked_move_max: of(&|x| x.unasked_move_max).into_iter().fold(0.0, f64::max),
                    unasked_steps: reports.iter().filter_map(|r| r.axes.get(k)).map(|x| x.unasked_steps).sum(),
                    unasked_over_limit: reports
                        .iter()
                        .filter_map(|r| r.axes.get(k))
                        .map(|x| x.unasked_over_limit)
                        .sum(),
                    sweep_monotone_seeds: along.iter().filter(|s| s.shape.monotone).count(),
                    sweep_other_axes_move: along.iter().map(|s| other_axes_move(s, &ranges, k)).collect(),
                }
            })
            .collect();
        let targets: Vec<TargetOverSeeds> = first
            .absolute
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let dims = a.target.len();
                let got = |k: usize| -> Vec<f64> {
                    reports.iter().filter_map(|r| r.absolute.get(i).and_then(|x| x.achieved.mean[k])).collect()
                };
                let err = |k: usize| -> Vec<f64> {
                    reports.iter().filter_map(|r| r.absolute.get(i).map(|x| x.abs_error_fraction[k])).collect()
                };
                TargetOverSeeds {
                    prompt: a.prompt.clone(),
                    target: a.target.clone(),
                    achieved: (0..dims).map(|k| mean_se(&got(k))).collect(),
                    error: (0..dims).map(|k| mean_se(&err(k))).collect(),
                }
            })
            .collect();
        for a in &axes {
            error_bars.push(Bar {
                label: format!("{} {}", m.display(), a.name),
                mean: 100.0 * a.error.mean,
                se: 100.0 * a.error.se,
            });
        }
        if first.axes.len() == 2 {
            let items: Vec<Displacement> = reports
                .iter()
                .enumerate()
                .flat_map(|(seed, r)| {
                    r.absolute.iter().map(move |a| Displacement {
                        target: (a.target[0], a.target[1]),
                        achieved: (a.achieved.mean[0].unwrap_or(f64::NAN), a.achieved.mean[1].unwrap_or(f64::NAN)),
                        group: format!("seed {seed}"),
                    })
                })
                .collect();
            let (x, y) = (&first.axes[0], &first.axes[1]);
            figures::displacements(
                &figs.join(format!("achieved_{}", m.key())),
                &format!("{}: achieved against target, composite prompts", m.display()),
                &format!("{} ({})", x.name, x.unit),
                &format!("{} ({})", y.name, y.unit),
                &items,
            )?;
        }
        methods.push(SpaceMethodSummary { key: m.key(), display: m.display(), axes, targets });
    }
    figures::style_error(
        &figs.join("style_error"),
        "Per-axis style error, composite prompts",
        "% of the axis's range",
        &error_bars,
    )?;
    let results = SpaceResults {
        experiment: NAME.into(),
        learned_actions,
        seeds: opts.seeds,
        rollouts: opts.rollouts,
        start_noise: opts.start_noise,
        quick: opts.quick,
        seconds,
        methods,
    };
    let json = serde_json::to_string_pretty(&results).map_err(|e| EvalError::Invalid(e.to_string()))?;
    write_file(&opts.root().join("results.json"), json.as_bytes())?;
    write_file(&opts.root().join("report.md"), report(&results).as_bytes())?;
    Ok(results)
}

/// The per-axis table of the results (Markdown), as `report.md` opens with and `reproduce`
/// prints.
pub fn summary_table(r: &SpaceResults) -> String {
    let mut out = String::from(
        "| method | axis | error | asked steps right | unasked move (mean) | unasked move (max) | unasked moves over 10 % | sweep monotone | other axis along the sweep |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    for m in &r.methods {
        for a in &m.axes {
            let other: Vec<String> = a.sweep_other_axes_move.iter().map(|v| format!("{:.0} %", 100.0 * v)).collect();
            out.push_str(&format!(
                "| {} | {} | {} | {} | {} | {:.1} % | {}/{} | {}/{} | {} |\n",
                m.display,
                a.name,
                pct(&a.error),
                pct(&a.relative_right),
                pct(&a.unasked_move),
                100.0 * a.unasked_move_max,
                a.unasked_over_limit,
                a.unasked_steps,
                a.sweep_monotone_seeds,
                r.seeds,
                other.join(", ")
            ));
        }
    }
    out
}

fn pct(m: &MeanSe) -> String {
    if m.mean.is_finite() {
        format!("{:.1} ± {:.1} %", 100.0 * m.mean, 100.0 * m.se)
    } else {
        "-".into()
    }
}

/// `report.md`.
pub fn report(r: &SpaceResults) -> String {
    let mut out = format!(
        "# Wiping over height × sweep speed\n\n{} seeds, {} rollout(s) per decision from starts ± {} mm apart (averaged){}, {:.0} s; \
         the policies learned {}.\n\n\
         Per axis, mean ± SE over seeds (each seed's mean over the composite corpus): the style error as a share of the \
         axis's demonstrated range; the relative steps that asked the axis to move and moved it that way; how far a step \
         that did not ask the axis to move moved it; the seeds whose sweep along the axis (the other at its middle) is \
         monotone, and the other axis's largest move along that sweep.\n\n",
        r.seeds,
        r.rollouts,
        1000.0 * r.start_noise,
        if r.quick { ", quick" } else { "" },
        r.seconds,
        r.learned_actions.join(" / ")
    );
    out.push_str(&summary_table(r));
    for m in &r.methods {
        out.push_str(&format!(
            "\n## {}: per prompt (mean over seeds)\n\n| prompt | target | achieved | error |\n|---|---|---|---|\n",
            m.display
        ));
        for t in &m.targets {
            let v = |x: &[f64]| x.iter().map(|v| format!("{v:.3}")).collect::<Vec<_>>().join(", ");
            let got: Vec<f64> = t.achieved.iter().map(|a| a.mean).collect();
            let err: Vec<String> = t.error.iter().map(|e| format!("{:.0} %", 100.0 * e.mean)).collect();
            out.push_str(&format!("| {} | {} | {} | {} |\n", t.prompt, v(&t.target), v(&got), err.join(" / ")));
        }
    }
    out.push_str("\nFigures: `figures/style_error.*`, `figures/achieved_<method>.*` (targets as crosses, each seed's achieved style joined to its target).\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_evaluations_average_rollouts_from_nearby_starts() {
        let opts = SpaceOptions {
            out: PathBuf::from("/nowhere"),
            seeds: 2,
            quick: false,
            rollouts: ROLLOUTS,
            start_noise: START_NOISE,
        };
        let jobs = plan(&opts);
        let evals: Vec<&Job> = jobs.iter().filter(|j| matches!(j.kind, JobKind::Eval { .. })).collect();
        assert_eq!(evals.len(), 4, "Ours and Ours-P per seed");
        for j in evals {
            let value = |flag: &str| j.args.iter().position(|a| a == flag).and_then(|k| j.args.get(k + 1)).cloned();
            assert_eq!(value("--rollouts").as_deref(), Some("5"), "{:?}", j.args);
            assert_eq!(value("--start-noise").and_then(|v| v.parse::<f64>().ok()), Some(START_NOISE), "{:?}", j.args);
        }
    }
}
