//! `tacstyle reproduce`: the paper's experiments as a plan of resumable jobs (demonstrations,
//! trainings, evaluations — each a `tacstyle` command whose output marks it done), and the
//! aggregation of their results into `results.json`, `report.md` and figures.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::experiment::EvalReport;
use crate::figures::{self, Bar, Curve, Point};
use crate::EvalError;
pub use crate::{mean_se, MeanSe};

/// An atomic write of one of the experiment's files, the error naming it.
fn write_file(path: &std::path::Path, bytes: &[u8]) -> Result<(), EvalError> {
    base::write_atomic(path, bytes).map_err(|e| EvalError::Io { path: path.to_path_buf(), source: e })
}

/// The methods compared on a task with `n_styles` demonstrated styles: Ours, Ours−P, and
/// Baseline (k) for k = 5, 3, 2 (those with k ≤ n_styles).
pub fn methods(n_styles: usize) -> Vec<Arm> {
    let mut m = vec![Arm::Ours, Arm::OursP];
    for k in [5, 3, 2] {
        if k <= n_styles {
            m.push(Arm::Baseline(k));
        }
    }
    m
}

/// An arm of the comparison: a training method (`model::Method`) with its settings — the
/// baselines' label count, the λ of the study — as `tacstyle train` is asked for it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Arm {
    Ours,
    OursP,
    Baseline(usize),
    /// Ours at another λ (the paper's units): the λ study.
    OursLambda(f64),
}

/// λ as written in keys and tables ("0.01", "10").
pub fn lambda_text(l: f64) -> String {
    format!("{l}")
}

impl Arm {
    pub fn key(self) -> String {
        match self {
            Self::Ours => "ours".into(),
            Self::OursP => "ours-p".into(),
            Self::Baseline(k) => format!("baseline-{k}"),
            Self::OursLambda(l) => format!("ours-lambda-{}", lambda_text(l)),
        }
    }
    pub fn display(self) -> String {
        match self {
            Self::Ours => "Ours".into(),
            Self::OursP => "Ours-P".into(),
            Self::Baseline(k) => format!("Baseline ({k})"),
            Self::OursLambda(l) => format!("Ours λ={}", lambda_text(l)),
        }
    }
    fn train_args(self) -> Vec<String> {
        match self {
            Self::Ours => vec!["--method".into(), "ours".into()],
            Self::OursP => vec!["--method".into(), "ours-p".into()],
            Self::Baseline(k) => vec!["--method".into(), "baseline".into(), "--labels".into(), k.to_string()],
            Self::OursLambda(l) => vec!["--method".into(), "ours".into(), "--lambda".into(), lambda_text(l)],
        }
    }
    /// Whether the method has a style latent (and so a sweep and a calibration).
    pub fn has_latent(self) -> bool {
        !matches!(self, Self::Baseline(_))
    }

    /// The evaluations of one trained model. Ours is evaluated as the paper uses it (linear in
    /// z) and on its calibrated axis; the baselines also as the "Relative Baseline".
    pub fn variants(self) -> Vec<Variant> {
        let v = |key: String, display: String, file: &'static str, args: &[&str], prompts: VariantPrompts| Variant {
            key,
            display,
            file,
            args: args.iter().map(|a| a.to_string()).collect(),
            relative_only: prompts == VariantPrompts::Relative,
            prompts,
        };
        use VariantPrompts::{Experiment, Labels, Relative};
        match self {
            Self::Ours | Self::OursLambda(_) => vec![
                v(self.key(), self.display(), "eval.json", &["--calibration", "none"], Experiment),
                v(
                    format!("{}-calibrated", self.key()),
                    format!("{} (calibrated)", self.display()),
                    "eval-calibrated.json",
                    &["--calibration", "auto"],
                    Experiment,
                ),
            ],
            Self::OursP => vec![v(self.key(), self.display(), "eval.json", &["--calibration", "none"], Experiment)],
            Self::Baseline(k) => vec![
                v(self.key(), self.display(), "eval.json", &[], Experiment),
                v(
                    format!("relative-{}", self.key()),
                    format!("Relative {}", self.display()),
                    "eval-relative-baseline.json",
                    &["--relative-baseline"],
                    Relative,
                ),
                v(
                    format!("{}-own-labels", self.key()),
                    format!("{}, its training labels as prompts", self.display()),
                    "eval-own-labels.json",
                    &[],
                    Labels(k),
                ),
            ],
        }
    }
}

/// One evaluation of a trained model: a row of the results (or, `relative_only`, only relative
/// curves: the Relative Baseline differs from its baseline only on relative prompts).
#[derive(Clone, Debug)]
pub struct Variant {
    pub key: String,
    pub display: String,
    /// File in the checkpoint folder.
    pub file: &'static str,
    /// Extra `tacstyle eval` arguments.
    pub args: Vec<String>,
    pub relative_only: bool,
    pub prompts: VariantPrompts,
}

/// Which prompt file a variant is evaluated on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VariantPrompts {
    /// The experiment's prompts (`prompts-<task>.jsonl`).
    Experiment,
    /// Its relative sequences only.
    Relative,
    /// The preference labels of the k labelled styles, each as an absolute prompt for its own
    /// style (`prompts-<task>-labels-<k>.jsonl`): a baseline's training labels, so that the
    /// encoder's weakness and the distance of new phrasings can be told apart.
    Labels(usize),
}

impl VariantPrompts {
    pub fn file(self, out: &Path, task: Task) -> PathBuf {
        match self {
            Self::Experiment => out.join(format!("prompts-{task}.jsonl")),
            Self::Relative => out.join(format!("prompts-{task}-relative.jsonl")),
            Self::Labels(k) => out.join(format!("prompts-{task}-labels-{k}.jsonl")),
        }
    }
}

/// What a job does.
#[derive(Clone, Debug)]
pub enum JobKind {
    Demos { dir: PathBuf },
    Train { out: PathBuf },
    Eval { out: PathBuf },
}

/// One step of the plan: a `tacstyle` command line, the jobs it waits for, and how to tell it
/// is already done.
#[derive(Clone, Debug)]
pub struct Job {
    pub name: String,
    pub kind: JobKind,
    pub args: Vec<String>,
    pub deps: Vec<usize>,
}

impl Job {
    /// Whether the job's output is complete (every output is written atomically).
    pub fn is_done(&self) -> bool {
        match &self.kind {
            JobKind::Demos { dir } => dir.join("meta/info.json").is_file(),
            JobKind::Train { out } => {
                out.join(model::LATENTS_FILE).is_file()
                    && model::read_json::<model::TrainingState>(&out.join(model::STATE_FILE)).is_ok_and(|s| s.finished)
            }
            JobKind::Eval { out } => out.is_file(),
        }
    }

    /// Which of several ready jobs starts first (lower first): demonstrations unblock the
    /// trainings, and the trainings are the long jobs, so the short evaluations are left to fill
    /// the cores at the end instead of one core waiting on a last training.
    pub fn priority(&self) -> u8 {
        match self.kind {
            JobKind::Demos { .. } => 0,
            JobKind::Train { .. } => 1,
            JobKind::Eval { .. } => 2,
        }
    }

    /// `tacstyle demos <task> [extra…] --seed S --out DIR --overwrite`.
    pub fn demos(name: String, task: &str, extra: &[String], seed: usize, dir: &Path) -> Self {
        let mut args = vec!["demos".to_string(), task.to_string()];
        args.extend(extra.iter().cloned());
        args.extend([
            "--seed".into(),
            seed.to_string(),
            "--out".into(),
            dir.display().to_string(),
            "--overwrite".into(),
        ]);
        Self { name, kind: JobKind::Demos { dir: dir.to_path_buf() }, args, deps: vec![] }
    }

    /// The training of arm `m` on `demos` into `ck` with `seed`, after job `demo_job`; `--quick`
    /// skips a z-model's calibration check rollouts (the calibration is measured either way);
    /// `sweep_rollouts` > 1 averages each sweep point over that many jittered starts.
    #[allow(clippy::too_many_arguments)]
    pub fn train(
        name: String,
        m: Arm,
        demos: &Path,
        ck: &Path,
        seed: usize,
        quick: bool,
        sweep_rollouts: usize,
        demo_job: usize,
    ) -> Self {
        let path = |p: &Path| p.display().to_string();
        let mut args = vec![
            "train".into(),
            "--data".into(),
            path(demos),
            "--out".into(),
            path(ck),
            "--seed".into(),
            seed.to_string(),
        ];
        args.extend(m.train_args());
        if quick && m.has_latent() {
            args.push("--no-sweep-check".into());
        }
        if sweep_rollouts > 1 && m.has_latent() {
            args.extend(["--sweep-rollouts".into(), sweep_rollouts.to_string()]);
        }
        Self { name, kind: JobKind::Train { out: ck.to_path_buf() }, args, deps: vec![demo_job] }
    }

    /// The command line to run now: an interrupted training continues with `--resume`.
    pub fn command(&self) -> Vec<String> {
        let mut args = self.args.clone();
        if let JobKind::Train { out } = &self.kind {
            // An interrupted training continues; one killed before its first checkpoint starts
            // again (`--resume` on a folder without a committed state starts from scratch).
            if out.exists() {
                args.push("--resume".into());
            }
        }
        args
    }
}

/// The job to start next: of those not done or started whose dependencies are done, the one of
/// lowest `Job::priority`, then the earliest in the plan.
pub fn next_ready(jobs: &[Job], done: &[bool], started: &[bool]) -> Option<usize> {
    (0..jobs.len())
        .filter(|&i| !done[i] && !started[i] && jobs[i].deps.iter().all(|&d| done[d]))
        .min_by_key(|&i| (jobs[i].priority(), i))
}

/// Settings of a reproduction.
#[derive(Clone, Debug, Serialize)]
pub struct ReproduceOptions {
    pub tasks: Vec<Task>,
    /// Seeds per task; `None`: the paper's (10 for wipe, 5 for fold), or 3 with `quick`.
    pub seeds: Option<usize>,
    pub quick: bool,
    pub rollouts: usize,
    /// Phrasings per absolute target (`None`: all in the corpus).
    pub phrasings: Option<usize>,
    pub out: PathBuf,
    /// The λ study: train Ours at each of these λ (paper units) instead of the paper's methods.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambdas: Option<Vec<f64>>,
    /// Rollouts per sweep point of each z-conditioned training (`train --sweep-rollouts`; 1: one
    /// from the start pose).
    #[serde(skip_serializing_if = "is_one")]
    pub sweep_rollouts: usize,
}

fn is_one(n: &usize) -> bool {
    *n == 1
}

impl ReproduceOptions {
    /// The trained methods of `task`.
    pub fn methods_for(&self, task: Task) -> Result<Vec<Arm>, EvalError> {
        Ok(match &self.lambdas {
            Some(ls) => ls.iter().map(|&l| Arm::OursLambda(l)).collect(),
            None => methods(task_styles(task)),
        })
    }

    /// The evaluations of a trained `m` this run makes: all of `Arm::variants`, except that
    /// `quick` leaves out the baselines' evaluations on their own training labels (a diagnostic
    /// of the full run).
    pub fn variants_of(&self, m: Arm) -> Vec<Variant> {
        m.variants().into_iter().filter(|v| !(self.quick && matches!(v.prompts, VariantPrompts::Labels(_)))).collect()
    }

    /// How many seeds `task` runs.
    pub fn seeds_for(&self, task: Task) -> usize {
        match (self.seeds, self.quick, task) {
            (Some(n), _, _) => n,
            (None, _, _) if self.lambdas.is_some() => 3,
            (None, true, _) => 3,
            (None, false, task) => crate::paper_seeds(task),
        }
    }
}

/// The prompt file of a task's experiment: absolute prompts (the first `phrasings` per target, in
/// corpus order) and the two canonical relative sequences (the corpus's first sequence from each
/// extreme: 5 steps from the min style, 3 from the max style, as the paper).
pub fn experiment_prompts(task: Task, phrasings: Option<usize>) -> Result<String, EvalError> {
    let text = reason::builtin_prompts(task.name())
        .ok_or_else(|| EvalError::Unsupported(format!("no prompts for task {task}")))?;
    let lines = reason::parse_prompts(text, task.name()).map_err(|e| EvalError::Invalid(e.to_string()))?;
    let mut per_target = std::collections::BTreeMap::<i64, usize>::new();
    let mut seen_start = Vec::new();
    let mut out = String::new();
    for line in lines {
        let keep = match &line {
            reason::PromptLine::Absolute(a) => {
                let n = per_target.entry((a.target * 1e4).round() as i64).or_default();
                *n += 1;
                phrasings.is_none_or(|p| *n <= p)
            }
            reason::PromptLine::Relative(r) => {
                if seen_start.contains(&r.start) {
                    false
                } else {
                    seen_start.push(r.start);
                    true
                }
            }
        };
        if keep {
            out.push_str(&serde_json::to_string(&line).map_err(|e| EvalError::Invalid(e.to_string()))?);
            out.push('\n');
        }
    }
    Ok(out)
}

/// Folder of one task and seed.
pub fn seed_dir(out: &Path, task: Task, seed: usize) -> PathBuf {
    out.join(task.name()).join(format!("seed-{seed}"))
}

/// The demonstrated styles of a task (for the method list).
pub fn task_styles(task: Task) -> usize {
    task_style_values(task).len()
}

use crate::task_style_values;
use base::Task;

/// Every job of a reproduction, in dependency order.
pub fn plan(opts: &ReproduceOptions) -> Result<Vec<Job>, EvalError> {
    let mut jobs: Vec<Job> = Vec::new();
    let path = |p: &Path| p.display().to_string();
    for &task in &opts.tasks {
        let methods = opts.methods_for(task)?;
        for seed in 0..opts.seeds_for(task) {
            let dir = seed_dir(&opts.out, task, seed);
            let demos = dir.join("demos");
            let demo_job = jobs.len();
            jobs.push(Job::demos(format!("{task} seed {seed}: demonstrations"), task.name(), &[], seed, &demos));
            for &m in &methods {
                let ck = dir.join(m.key());
                let train_job = jobs.len();
                let name = format!("{task} seed {seed}: train {}", m.key());
                jobs.push(Job::train(name, m, &demos, &ck, seed, opts.quick, opts.sweep_rollouts, demo_job));
                for v in opts.variants_of(m) {
                    let out = ck.join(v.file);
                    let prompts = v.prompts.file(&opts.out, task);
                    let mut args = vec![
                        "eval".into(),
                        "--checkpoint".into(),
                        path(&ck),
                        "--prompts".into(),
                        path(&prompts),
                        "--rollouts".into(),
                        opts.rollouts.to_string(),
                        "--seed".into(),
                        seed.to_string(),
                        "--out".into(),
                        path(&out),
                        "--format".into(),
                        "json".into(),
                    ];
                    args.extend(v.args.iter().cloned());
                    jobs.push(Job {
                        name: format!("{task} seed {seed}: eval {}", v.key),
                        kind: JobKind::Eval { out },
                        args,
                        deps: vec![train_job],
                    });
                }
            }
        }
    }
    Ok(jobs)
}

/// Writes the experiment prompt files into the output folder (atomically).
pub fn write_prompt_files(opts: &ReproduceOptions) -> Result<(), EvalError> {
    std::fs::create_dir_all(&opts.out).map_err(|e| EvalError::Io { path: opts.out.clone(), source: e })?;
    for &task in &opts.tasks {
        let text = experiment_prompts(task, opts.phrasings)?;
        let p = opts.out.join(format!("prompts-{task}.jsonl"));
        write_file(&p, text.as_bytes())?;
        let relative: String = text.lines().filter(|l| l.contains("\"start\"")).map(|l| format!("{l}\n")).collect();
        let p = opts.out.join(format!("prompts-{task}-relative.jsonl"));
        write_file(&p, relative.as_bytes())?;
        let styles = task_style_values(task);
        let labels = reason::Labels::builtin();
        for m in opts.methods_for(task)? {
            let Arm::Baseline(k) = m else { continue };
            let mut text = String::new();
            for s in crate::baseline::labelled_styles(&styles, k)? {
                for label in labels.for_style(task.name(), s, 1e-6) {
                    let line = serde_json::json!({"task": task, "prompt": label, "target": s});
                    text.push_str(&format!("{line}\n"));
                }
            }
            write_file(&VariantPrompts::Labels(k).file(&opts.out, task), text.as_bytes())?;
        }
    }
    Ok(())
}

fn read_report(p: &Path) -> Result<EvalReport, EvalError> {
    let text = std::fs::read_to_string(p).map_err(|e| EvalError::Io { path: p.to_path_buf(), source: e })?;
    serde_json::from_str(&text).map_err(|e| EvalError::Invalid(format!("{}: {e}", p.display())))
}

/// A relative sequence aggregated over seeds: mean ± SE of the achieved style per iteration.
#[derive(Clone, Debug, Serialize)]
pub struct RelativeCurve {
    pub method: String,
    pub prompt: String,
    pub start: String,
    pub direction: String,
    pub achieved: Vec<MeanSe>,
    /// Per seed, the achieved style at each iteration (`None`: not measured).
    pub per_seed: Vec<Vec<Option<f64>>>,
    /// Fraction of steps (over seeds) that moved the requested way.
    pub right_direction_fraction: f64,
    /// Seeds whose whole sequence moved the requested way at every step.
    pub monotone_seeds: usize,
    pub seeds: usize,
}

/// Error and signed bias at one target style.
#[derive(Clone, Debug, Serialize)]
pub struct TargetSummary {
    pub target: f64,
    /// |target − achieved|, per seed the mean over the target's phrasings, then mean ± SE.
    pub abs_error: MeanSe,
    /// achieved − target, likewise (positive: above the target).
    pub bias: MeanSe,
    /// Prompts (over seeds) whose rollouts measured no style (counted as the whole range in
    /// `abs_error`, left out of `bias`).
    pub unmeasured: usize,
}

/// One seed's z → style sweep (`sweep.json`).
#[derive(Clone, Debug, Serialize)]
pub struct SeedSweep {
    pub seed: usize,
    pub positions: Vec<f64>,
    pub styles: Vec<Option<f64>>,
    pub shape: crate::sweep::MapShape,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calibrated_styles: Option<Vec<Option<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calibrated_shape: Option<crate::sweep::MapShape>,
}

/// The sweeps of a method's checkpoints over seeds.
#[derive(Clone, Debug, Serialize)]
pub struct SweepSummary {
    pub seeds: usize,
    pub monotone_seeds: usize,
    pub r2: MeanSe,
    pub linearity_error_max: MeanSe,
    pub flat_fraction: MeanSe,
    pub calibrated_monotone_seeds: usize,
    /// Seeds whose calibrated grid was rolled out (none with `--quick`).
    pub calibrated_checked_seeds: usize,
    pub calibrated_linearity_error_max: MeanSe,
    pub per_seed: Vec<SeedSweep>,
}

#[derive(Clone, Debug, Serialize)]
pub struct MethodSummary {
    pub method: String,
    pub display: String,
    pub per_seed_mean_abs_error: Vec<f64>,
    pub mean_abs_error: MeanSe,
    pub mean_abs_error_fraction: MeanSe,
    pub relative_right_direction_fraction: MeanSe,
    /// Seeds on which every relative sequence moved the requested way at every step.
    pub relative_monotone_seeds: usize,
    pub per_target: Vec<TargetSummary>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sweep: Option<SweepSummary>,
}

/// A − B of the per-seed mean error fraction, paired by seed.
#[derive(Clone, Debug, Serialize)]
pub struct PairedDifference {
    pub a: String,
    pub b: String,
    pub difference_fraction: MeanSe,
}

#[derive(Clone, Debug, Serialize)]
pub struct TaskSummary {
    pub task: Task,
    pub style_unit: String,
    pub seeds: usize,
    pub methods: Vec<MethodSummary>,
    pub relative: Vec<RelativeCurve>,
    pub paired: Vec<PairedDifference>,
    pub figures: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Results {
    pub options: ReproduceOptions,
    pub tasks: Vec<TaskSummary>,
    pub seconds: f64,
}

fn relative_curves(method: &str, evals: &[EvalReport]) -> Vec<RelativeCurve> {
    let Some(first) = evals.first() else { return Vec::new() };
    first
        .relative
        .iter()
        .enumerate()
        .map(|(q, seq0)| {
            let per_seed: Vec<Vec<Option<f64>>> = evals
                .iter()
                .map(|e| match e.relative.get(q) {
                    Some(r) => std::iter::once(r.start_achieved.mean_style)
                        .chain(r.steps.iter().map(|s| s.achieved.mean_style))
                        .collect(),
                    None => Vec::new(),
                })
                .collect();
            let achieved = (0..=seq0.steps.len())
                .map(|k| {
                    let v: Vec<f64> =
                        per_seed.iter().map(|s| s.get(k).copied().flatten().unwrap_or(f64::NAN)).collect();
                    mean_se(&v)
                })
                .collect();
            let rights: Vec<bool> = evals
                .iter()
                .flat_map(|e| e.relative.get(q).map(|r| r.steps.clone()).unwrap_or_default())
                .map(|s| s.right_direction)
                .collect();
            let monotone_seeds = evals
                .iter()
                .filter(|e| e.relative.get(q).is_some_and(|r| r.steps.iter().all(|x| x.right_direction)))
                .count();
            RelativeCurve {
                method: method.to_string(),
                prompt: seq0.prompt.clone(),
                start: format!("{:?}", seq0.start).to_lowercase(),
                direction: format!("{:?}", seq0.direction).to_lowercase(),
                achieved,
                per_seed,
                right_direction_fraction: rights.iter().filter(|r| **r).count() as f64 / rights.len().max(1) as f64,
                monotone_seeds,
                seeds: evals.len(),
            }
        })
        .collect()
}

/// Error and bias per target, over seeds.
fn per_target(evals: &[EvalReport]) -> Vec<TargetSummary> {
    let mut targets: Vec<f64> = Vec::new();
    for e in evals {
        for a in &e.absolute {
            if !targets.iter().any(|t| (t - a.target).abs() < 1e-9) {
                targets.push(a.target);
            }
        }
    }
    targets.sort_by(f64::total_cmp);
    targets
        .iter()
        .map(|&t| {
            let mut errors = Vec::new();
            let mut biases = Vec::new();
            let mut unmeasured = 0;
            for e in evals {
                let here: Vec<&crate::experiment::AbsoluteResult> =
                    e.absolute.iter().filter(|a| (a.target - t).abs() < 1e-9).collect();
                if here.is_empty() {
                    continue;
                }
                errors.push(here.iter().map(|a| a.abs_error).sum::<f64>() / here.len() as f64);
                let measured: Vec<f64> = here.iter().filter_map(|a| a.achieved.mean_style.map(|s| s - t)).collect();
                unmeasured += here.len() - measured.len();
                if !measured.is_empty() {
                    biases.push(measured.iter().sum::<f64>() / measured.len() as f64);
                }
            }
            TargetSummary { target: t, abs_error: mean_se(&errors), bias: mean_se(&biases), unmeasured }
        })
        .collect()
}

fn sweep_summary(out: &Path, task: Task, m: Arm, seeds: usize) -> Result<Option<SweepSummary>, EvalError> {
    let mut per_seed = Vec::new();
    for s in 0..seeds {
        let Some(sw) = crate::sweep::load(&seed_dir(out, task, s).join(m.key()))? else { return Ok(None) };
        per_seed.push(SeedSweep {
            seed: s,
            positions: sw.points.iter().map(|p| p.position).collect(),
            styles: sw.points.iter().map(|p| p.achieved_style).collect(),
            shape: sw.shape,
            calibrated_styles: sw.calibrated_points.map(|c| c.iter().map(|p| p.achieved_style).collect()),
            calibrated_shape: sw.calibrated_shape,
        });
    }
    let nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
    let of = |f: &dyn Fn(&SeedSweep) -> f64| mean_se(&per_seed.iter().map(f).collect::<Vec<_>>());
    Ok(Some(SweepSummary {
        seeds,
        monotone_seeds: per_seed.iter().filter(|p| p.shape.monotone).count(),
        r2: of(&|p| nan(p.shape.r2)),
        linearity_error_max: of(&|p| nan(p.shape.linearity_error_max)),
        flat_fraction: of(&|p| nan(p.shape.flat_fraction)),
        calibrated_monotone_seeds: per_seed
            .iter()
            .filter(|p| p.calibrated_shape.as_ref().is_some_and(|c| c.monotone))
            .count(),
        calibrated_checked_seeds: per_seed.iter().filter(|p| p.calibrated_shape.is_some()).count(),
        calibrated_linearity_error_max: of(&|p| nan(p.calibrated_shape.as_ref().and_then(|c| c.linearity_error_max))),
        per_seed,
    }))
}

/// Reads every evaluation, writes `results.json`, `report.md` and the figures.
pub fn aggregate(
    opts: &ReproduceOptions,
    encoder: Option<&text::TextEncoder>,
    seconds: f64,
) -> Result<Results, EvalError> {
    let mut tasks = Vec::new();
    let fig_dir = opts.out.join("figures");
    std::fs::create_dir_all(&fig_dir).map_err(|e| EvalError::Io { path: fig_dir.clone(), source: e })?;
    for &task in &opts.tasks {
        let methods = opts.methods_for(task)?;
        let seeds = opts.seeds_for(task);
        let mut methods_out = Vec::new();
        let mut relative = Vec::new();
        let mut per_seed_fraction: Vec<(String, Vec<f64>)> = Vec::new();
        let mut unit = String::new();
        for &m in &methods {
            let sweep = if m.has_latent() { sweep_summary(&opts.out, task, m, seeds)? } else { None };
            for v in opts.variants_of(m) {
                let evals: Vec<EvalReport> = (0..seeds)
                    .map(|s| read_report(&seed_dir(&opts.out, task, s).join(m.key()).join(v.file)))
                    .collect::<Result<_, _>>()?;
                relative.extend(relative_curves(&v.display, &evals));
                if v.relative_only {
                    continue;
                }
                unit = evals.first().map(|e| e.style_unit.clone()).unwrap_or_default();
                let per_seed: Vec<f64> = evals.iter().map(|e| e.mean_abs_error.unwrap_or(f64::NAN)).collect();
                let frac: Vec<f64> = evals.iter().map(|e| e.mean_abs_error_fraction.unwrap_or(f64::NAN)).collect();
                let rel: Vec<f64> =
                    evals.iter().map(|e| e.relative_right_direction_fraction.unwrap_or(f64::NAN)).collect();
                let relative_monotone_seeds = evals
                    .iter()
                    .filter(|e| {
                        !e.relative.is_empty() && e.relative.iter().all(|r| r.steps.iter().all(|s| s.right_direction))
                    })
                    .count();
                per_seed_fraction.push((v.key.clone(), frac.clone()));
                methods_out.push(MethodSummary {
                    method: v.key.clone(),
                    display: v.display.clone(),
                    mean_abs_error: mean_se(&per_seed),
                    per_seed_mean_abs_error: per_seed,
                    mean_abs_error_fraction: mean_se(&frac),
                    relative_right_direction_fraction: mean_se(&rel),
                    relative_monotone_seeds,
                    per_target: per_target(&evals),
                    sweep: sweep.clone(),
                });
            }
        }
        let fraction = |k: &str| per_seed_fraction.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone());
        let mut paired = Vec::new();
        let mut pairs: Vec<(String, String)> =
            vec![("ours".into(), "ours-p".into()), ("ours-calibrated".into(), "ours".into())];
        for &m in &methods {
            if let Arm::OursLambda(_) = m {
                pairs.push((format!("{}-calibrated", m.key()), m.key()));
            }
        }
        for (a, b) in pairs {
            if let (Some(va), Some(vb)) = (fraction(&a), fraction(&b)) {
                let d: Vec<f64> = va.iter().zip(&vb).map(|(x, y)| x - y).collect();
                paired.push(PairedDifference { a, b, difference_fraction: mean_se(&d) });
            }
        }
        let mut figs = Vec::new();
        let bars: Vec<Bar> = methods_out
            .iter()
            .map(|m| Bar { label: m.display.clone(), mean: m.mean_abs_error.mean, se: m.mean_abs_error.se })
            .collect();
        figs.extend(figures::style_error(
            &fig_dir.join(format!("style_error_{task}")),
            &format!("{task}: style error (mean ± SE over {seeds} seeds)"),
            &format!("|target - achieved| ({unit})"),
            &bars,
        )?);
        for (start, label) in [("min", "from the min style"), ("max", "from the max style")] {
            let curves: Vec<Curve> = relative
                .iter()
                .filter(|c| {
                    c.start == start
                        && (c.method.starts_with("Ours")
                            || c.method.starts_with("Relative")
                            || c.method == "Baseline (3)")
                        && c.method != "Ours-P"
                })
                .map(|c| Curve {
                    label: c.method.clone(),
                    mean: c.achieved.iter().map(|a| a.mean).collect(),
                    se: c.achieved.iter().map(|a| a.se).collect(),
                })
                .collect();
            if curves.is_empty() {
                continue;
            }
            let prompt = relative.iter().find(|c| c.start == start).map(|c| c.prompt.clone()).unwrap_or_default();
            figs.extend(figures::relative(
                &fig_dir.join(format!("relative_{task}_{start}")),
                &format!("{task} {label}: \"{prompt}\""),
                &format!("achieved style ({unit})"),
                &curves,
            )?);
        }
        // The z → style map of every seed's checkpoint, linear grid and calibrated grid.
        for m in methods_out.iter().filter(|m| !m.method.ends_with("-calibrated")) {
            let Some(sw) = &m.sweep else { continue };
            for (what, calibrated) in [("sweep", false), ("sweep_calibrated", true)] {
                let lines: Vec<figures::Line> = sw
                    .per_seed
                    .iter()
                    .filter_map(|p| {
                        let styles = if calibrated { p.calibrated_styles.as_ref()? } else { &p.styles };
                        Some(figures::Line {
                            label: format!("seed {}", p.seed),
                            points: p.positions.iter().zip(styles).map(|(x, y)| (*x, y.unwrap_or(f64::NAN))).collect(),
                        })
                    })
                    .collect();
                if lines.is_empty() {
                    continue;
                }
                figs.extend(figures::lines(
                    &fig_dir.join(format!("{what}_{task}_{}", m.method)),
                    &format!(
                        "{task}, {}: achieved style along the {} axis",
                        m.display,
                        if calibrated { "calibrated" } else { "linear z" }
                    ),
                    if calibrated { "position on the calibrated axis" } else { "(z - z_min) / (z_max - z_min)" },
                    &format!("achieved style ({unit})"),
                    &lines,
                )?);
            }
        }
        if let Some(ls) = &opts.lambdas {
            figs.extend(lambda_figure(&fig_dir, task, ls, &methods_out, &unit)?);
        }
        // Learned latent of the training demonstrations against their true style (Ours, Ours−P).
        let mut pts = Vec::new();
        for m in methods.iter().copied().filter(|m| m.has_latent()) {
            for s in 0..seeds {
                let l: model::Latents =
                    model::read_json(&seed_dir(&opts.out, task, s).join(m.key()).join(model::LATENTS_FILE))?;
                let width = (l.z_max - l.z_min).max(f64::EPSILON);
                // Oriented so that the min style is at 0.
                let flip = l.z_min_style > l.z_max_style;
                for d in &l.demos {
                    let u = (d.z[0] - l.z_min) / width;
                    pts.push(Point { x: d.style_value, y: if flip { 1.0 - u } else { u }, group: m.display() });
                }
            }
        }
        figs.extend(figures::scatter(
            &fig_dir.join(format!("latent_{task}")),
            &format!("{task}: learned latent of the training demonstrations"),
            &format!("demonstrated style ({unit})"),
            "normalised z",
            &pts,
        )?);
        // PCA of the text embeddings the baselines condition on.
        if let Some(enc) = encoder {
            let prompts = reason::parse_prompts(&experiment_prompts(task, None)?, task.name())
                .map_err(|e| EvalError::Unsupported(e.to_string()))?;
            let mut texts = Vec::new();
            let mut groups = Vec::new();
            for p in &prompts {
                match p {
                    reason::PromptLine::Absolute(a) => {
                        texts.push(a.prompt.clone());
                        groups.push(format!("target {:.3}", a.target));
                    }
                    reason::PromptLine::Relative(r) => {
                        texts.push(r.prompt.clone());
                        let dir = match r.direction {
                            reason::Direction::Up => "up",
                            reason::Direction::Down => "down",
                        };
                        groups.push(format!("relative ({dir})"));
                    }
                }
            }
            let emb: Vec<Vec<f32>> = texts
                .iter()
                .map(|t| enc.embed(t))
                .collect::<Result<_, _>>()
                .map_err(|e| EvalError::Unsupported(e.to_string()))?;
            let pcs = figures::pca2(&emb);
            let pts: Vec<Point> = pcs.iter().zip(groups).map(|((a, b), g)| Point { x: *a, y: *b, group: g }).collect();
            figs.extend(figures::scatter(
                &fig_dir.join(format!("pca_{task}")),
                &format!("{task}: PCA of the baselines' prompt embeddings"),
                "PC 1",
                "PC 2",
                &pts,
            )?);
        }
        tasks.push(TaskSummary {
            task,
            style_unit: unit,
            seeds,
            methods: methods_out,
            relative,
            paired,
            figures: figs.iter().map(|p| p.strip_prefix(&opts.out).unwrap_or(p).display().to_string()).collect(),
        });
    }
    let results = Results { options: opts.clone(), tasks, seconds };
    let json = serde_json::to_string_pretty(&results).map_err(|e| EvalError::Invalid(e.to_string()))?;
    write_file(&opts.out.join("results.json"), json.as_bytes())?;
    write_file(&opts.out.join("report.md"), report(&results).as_bytes())?;
    Ok(results)
}

/// x position of λ on the study's log axis (λ = 0 one decade below the smallest positive λ).
fn lambda_x(l: f64, lambdas: &[f64]) -> f64 {
    let smallest = lambdas.iter().copied().filter(|&v| v > 0.0).fold(f64::INFINITY, f64::min);
    if l > 0.0 {
        l.log10()
    } else if smallest.is_finite() {
        smallest.log10() - 1.0
    } else {
        0.0
    }
}

fn lambda_figure(
    fig_dir: &Path,
    task: Task,
    lambdas: &[f64],
    methods: &[MethodSummary],
    unit: &str,
) -> Result<Vec<PathBuf>, EvalError> {
    let find = |k: String| methods.iter().find(|m| m.method == k);
    let line = |label: &str, f: &dyn Fn(f64) -> Option<f64>| figures::Line {
        label: label.to_string(),
        points: lambdas.iter().map(|&l| (lambda_x(l, lambdas), f(l).unwrap_or(f64::NAN))).collect(),
    };
    let key = |l: f64| Arm::OursLambda(l).key();
    let mut files = figures::lines(
        &fig_dir.join(format!("lambda_{task}")),
        &format!("{task}: error, linearity and monotone seeds against λ (λ = 0 one decade left)"),
        "log10 λ (paper units)",
        "fraction (of the style range; of the seeds)",
        &[
            line("linear z", &|l| find(key(l)).map(|m| m.mean_abs_error_fraction.mean)),
            line("calibrated", &|l| find(format!("{}-calibrated", key(l))).map(|m| m.mean_abs_error_fraction.mean)),
            line("sweep: largest distance from the line", &|l| {
                find(key(l)).and_then(|m| m.sweep.as_ref()).map(|s| s.linearity_error_max.mean)
            }),
            line("sweep: monotone seeds (fraction)", &|l| {
                find(key(l)).and_then(|m| m.sweep.as_ref()).map(|s| s.monotone_seeds as f64 / s.seeds.max(1) as f64)
            }),
        ],
    )?;
    let _ = unit;
    files.retain(|f| f.exists());
    Ok(files)
}

/// `report.md`: mean ± SE per method and task, per target, the sweeps, the relative experiment,
/// and the figures.
pub fn report(r: &Results) -> String {
    let mut s = String::new();
    s.push_str(if r.options.lambdas.is_some() { "# TacStyle λ study\n\n" } else { "# TacStyle reproduction\n\n" });
    s.push_str(&format!(
        "Tasks {}{}, {} rollouts per decision (every rollout starts from the same pose, and the policy and the \
         simulation are deterministic: one episode per decision, counted that many times), {} phrasings per target; \
         {:.0} s in all.\n\n",
        r.tasks.iter().map(|t| format!("{} ({} seeds)", t.task, t.seeds)).collect::<Vec<_>>().join(", "),
        if r.options.quick { " (--quick)" } else { "" },
        r.options.rollouts,
        r.options.phrasings.map_or("all".to_string(), |p| p.to_string()),
        r.seconds
    ));
    let pm = |m: &MeanSe, scale: f64, d: usize| {
        if m.mean.is_finite() {
            format!("{:.d$} ± {:.d$}", m.mean * scale, m.se * scale)
        } else {
            "-".to_string()
        }
    };
    let pct = |m: &MeanSe| if m.mean.is_finite() { format!("{} %", pm(m, 100.0, 1)) } else { "-".to_string() };
    for t in &r.tasks {
        s.push_str(&format!("## {}\n\nStyle error |target − achieved| over the absolute prompts ({}), mean ± standard error over seeds:\n\n", t.task, t.style_unit));
        s.push_str("| method | mean abs error | fraction of range | relative steps right | seeds monotone in every sequence |\n|---|---|---|---|---|\n");
        for m in &t.methods {
            // A variant without relative prompts (a baseline on its own training labels) has
            // no steps to count: a dash, not "NaN %" and "0/10".
            let (right, monotone) = if m.relative_right_direction_fraction.mean.is_finite() {
                (
                    format!("{:.0} %", 100.0 * m.relative_right_direction_fraction.mean),
                    format!("{}/{}", m.relative_monotone_seeds, m.per_seed_mean_abs_error.len()),
                )
            } else {
                ("-".to_string(), "-".to_string())
            };
            s.push_str(&format!(
                "| {} | {} | {} | {right} | {monotone} |\n",
                m.display,
                pm(&m.mean_abs_error, 1.0, 4),
                pct(&m.mean_abs_error_fraction),
            ));
        }
        if !t.paired.is_empty() {
            s.push_str(
                "\nPaired by seed (difference of the error fraction, mean ± SE; negative: the first is better):\n\n",
            );
            for p in &t.paired {
                s.push_str(&format!("- {} − {}: {}\n", p.a, p.b, pct(&p.difference_fraction)));
            }
        }
        s.push_str(&format!(
            "\nPer target ({}): error, and signed bias achieved − target, mean ± SE over seeds:\n\n",
            t.style_unit
        ));
        s.push_str(&format!(
            "| target | {} |\n|---|{}\n",
            t.methods.iter().map(|m| m.display.clone()).collect::<Vec<_>>().join(" | "),
            "---|".repeat(t.methods.len())
        ));
        let targets: Vec<f64> =
            t.methods.first().map(|m| m.per_target.iter().map(|x| x.target).collect()).unwrap_or_default();
        for target in targets {
            let cells: Vec<String> = t
                .methods
                .iter()
                .map(|m| match m.per_target.iter().find(|x| (x.target - target).abs() < 1e-9) {
                    Some(x) if x.bias.mean.is_finite() => {
                        format!("{} (bias {:+.4})", pm(&x.abs_error, 1.0, 4), x.bias.mean)
                    }
                    Some(x) => format!("{} (no style measured)", pm(&x.abs_error, 1.0, 4)),
                    None => "-".into(),
                })
                .collect();
            s.push_str(&format!("| {target:.4} | {} |\n", cells.join(" | ")));
        }
        let swept: Vec<&MethodSummary> =
            t.methods.iter().filter(|m| m.sweep.is_some() && !m.method.ends_with("-calibrated")).collect();
        if !swept.is_empty() {
            let per_point = match r.options.sweep_rollouts {
                1 => "one rollout per point".to_string(),
                n => format!("the mean of {n} rollouts from starts ± {} mm per point", 1000.0 * crate::START_NOISE),
            };
            s.push_str(&format!(
                "\nz → style sweeps (11 even z from z_min to z_max, and 11 even positions of the calibrated axis; {per_point}):\n\n",
            ));
            s.push_str("| method | monotone seeds | R² | largest distance from the line | flat part | calibrated: monotone seeds | calibrated: largest distance |\n|---|---|---|---|---|---|---|\n");
            for m in swept {
                let Some(w) = &m.sweep else { continue };
                let (checked, distance) = if w.calibrated_checked_seeds == 0 {
                    ("not rolled out".to_string(), "-".to_string())
                } else {
                    (
                        format!("{}/{}", w.calibrated_monotone_seeds, w.calibrated_checked_seeds),
                        format!("{} %", pm(&w.calibrated_linearity_error_max, 100.0, 0)),
                    )
                };
                s.push_str(&format!(
                    "| {} | {}/{} | {} | {} % | {} % | {checked} | {distance} |\n",
                    m.display,
                    w.monotone_seeds,
                    w.seeds,
                    pm(&w.r2, 1.0, 3),
                    pm(&w.linearity_error_max, 100.0, 0),
                    pm(&w.flat_fraction, 100.0, 0),
                ));
            }
            s.push_str("\nPer seed (achieved style at the 11 grid points):\n\n");
            for m in t.methods.iter().filter(|m| !m.method.ends_with("-calibrated")) {
                let Some(w) = &m.sweep else { continue };
                for p in &w.per_seed {
                    let v: Vec<String> = p.styles.iter().map(|x| x.map_or("-".into(), |x| format!("{x:.3}"))).collect();
                    s.push_str(&format!(
                        "- {} seed {}: {} (monotone {}, R² {})\n",
                        m.display,
                        p.seed,
                        v.join(" "),
                        if p.shape.monotone { "yes" } else { "NO" },
                        p.shape.r2.map_or("-".into(), |x| format!("{x:.3}"))
                    ));
                }
            }
        }
        s.push_str("\nRelative prompts (achieved style after each iteration, mean ± SE over seeds):\n\n");
        s.push_str("| method | from | prompt | achieved per iteration | steps right | monotone seeds |\n|---|---|---|---|---|---|\n");
        for c in &t.relative {
            let seq: Vec<String> = c
                .achieved
                .iter()
                .map(|a| if a.mean.is_finite() { format!("{:.4}±{:.4}", a.mean, a.se) } else { "-".into() })
                .collect();
            s.push_str(&format!(
                "| {} | {} | {} | {} | {:.0} % | {}/{} |\n",
                c.method,
                c.start,
                c.prompt,
                seq.join(" → "),
                100.0 * c.right_direction_fraction,
                c.monotone_seeds,
                c.seeds
            ));
        }
        s.push_str("\nFigures: ");
        s.push_str(&t.figures.iter().map(|f| format!("[{f}]({f})")).collect::<Vec<_>>().join(", "));
        s.push_str("\n\n");
        let find = |k: &str| t.methods.iter().find(|m| m.method == k);
        // The default method: Ours on its calibrated axis when that wins on this corpus.
        let default = match (find("ours"), find("ours-calibrated")) {
            (Some(o), Some(c)) if c.mean_abs_error.mean < o.mean_abs_error.mean => Some(c),
            (Some(o), _) => Some(o),
            _ => None,
        };
        if let (Some(o), Some(b2)) = (default, find("baseline-2")) {
            let ratio = b2.mean_abs_error.mean / o.mean_abs_error.mean;
            s.push_str(&format!(
                "Reading: the default method is {} ({:.1} % of the range); Baseline (2) {:.1} %, {ratio:.1}× its error — {}.\n\n",
                o.display,
                100.0 * o.mean_abs_error_fraction.mean,
                100.0 * b2.mean_abs_error_fraction.mean,
                if ratio > 1.0 { "Ours is more precise, as the paper reports" } else { "Ours is NOT more precise, unlike the paper" }
            ));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plan_has_every_job_once_in_dependency_order() {
        let out = std::env::temp_dir().join(format!("tacstyle-plan-{}", std::process::id()));
        let opts = ReproduceOptions {
            tasks: vec![Task::Wipe],
            seeds: Some(2),
            quick: true,
            rollouts: 1,
            phrasings: Some(4),
            out: out.clone(),
            lambdas: None,
            sweep_rollouts: 1,
        };
        let jobs = plan(&opts).unwrap();
        // Per seed: demonstrations, 5 trainings, 5 evaluations, Ours calibrated, 3
        // relative-baseline evaluations; the 3 own-label evaluations only without --quick.
        assert_eq!(jobs.len(), 2 * 15);
        assert!(!jobs.iter().any(|j| j.name.contains("own-labels")));
        let full = plan(&ReproduceOptions { quick: false, ..opts.clone() }).unwrap();
        assert_eq!(full.len(), 2 * 18);
        // Averaged sweeps: the z-conditioned trainings are asked for them, the baselines not.
        let sweep_args = |jobs: &[Job], key: &str| {
            let j = jobs.iter().find(|j| j.name.ends_with(&format!("train {key}"))).unwrap();
            j.args.windows(2).any(|w| w[0] == "--sweep-rollouts" && w[1] == "5")
        };
        let averaged = plan(&ReproduceOptions { sweep_rollouts: 5, ..opts.clone() }).unwrap();
        assert!(sweep_args(&averaged, "ours") && sweep_args(&averaged, "ours-p"));
        assert!(!sweep_args(&averaged, "baseline-2") && !sweep_args(&jobs, "ours"));
        assert_eq!(full.iter().filter(|j| j.name.contains("own-labels")).count(), 2 * 3);
        for (i, j) in jobs.iter().enumerate() {
            assert!(j.deps.iter().all(|&d| d < i), "{}", j.name);
            assert!(!j.is_done());
        }
        let names: std::collections::BTreeSet<&str> = jobs.iter().map(|j| j.name.as_str()).collect();
        assert_eq!(names.len(), jobs.len());
        // A training with a state file continues with --resume.
        let train = jobs.iter().find(|j| matches!(j.kind, JobKind::Train { .. })).unwrap();
        assert!(!train.command().contains(&"--resume".to_string()));
        let JobKind::Train { out: ck } = &train.kind else { unreachable!() };
        std::fs::create_dir_all(ck).unwrap();
        std::fs::write(ck.join(model::STATE_FILE), "{}").unwrap();
        assert!(train.command().contains(&"--resume".to_string()));
        assert!(!train.is_done(), "an unreadable or unfinished state is not done");
        std::fs::remove_dir_all(&out).unwrap();

        // Scheduling: the demonstrations of both seeds first, then every training before any
        // evaluation whatever the seed, each job only after its dependencies.
        let (mut done, mut started) = (vec![false; jobs.len()], vec![false; jobs.len()]);
        let mut order = Vec::new();
        while let Some(i) = next_ready(&jobs, &done, &started) {
            started[i] = true;
            // One job at a time, finishing at once: the order is the priorities'.
            done[i] = true;
            order.push(i);
        }
        assert_eq!(order.len(), jobs.len());
        let kinds: Vec<u8> = order.iter().map(|&i| jobs[i].priority()).collect();
        assert!(kinds.windows(2).all(|w| w[0] <= w[1]), "{kinds:?}");
        let mut busy = vec![false; jobs.len()];
        busy[0] = true; // seed 0's demonstrations running: seed 1's are next, not a training
        assert!(matches!(
            jobs[next_ready(&jobs, &vec![false; jobs.len()], &busy).unwrap()].kind,
            JobKind::Demos { .. }
        ));
    }

    #[test]
    fn experiment_prompts_take_the_first_phrasings_and_two_sequences() {
        let text = experiment_prompts(Task::Wipe, Some(4)).unwrap();
        let lines = reason::parse_prompts(&text, "x").unwrap();
        let abs = lines.iter().filter(|l| matches!(l, reason::PromptLine::Absolute(_))).count();
        let rel: Vec<_> =
            lines.iter().filter_map(|l| if let reason::PromptLine::Relative(r) = l { Some(r) } else { None }).collect();
        assert_eq!(abs, 28);
        assert_eq!(rel.len(), 2);
        assert_eq!((rel[0].steps, rel[1].steps), (5, 3));
        let all = reason::parse_prompts(&experiment_prompts(Task::Wipe, None).unwrap(), "x").unwrap();
        assert_eq!(all.len(), 56 + 2);
    }

    #[test]
    fn the_report_writes_a_dash_where_a_variant_has_no_relative_prompts() {
        let ms = |v: &[f64]| mean_se(v);
        let method = |key: &str, display: &str, rel: &[f64], monotone: usize| MethodSummary {
            method: key.into(),
            display: display.into(),
            per_seed_mean_abs_error: vec![0.01, 0.02],
            mean_abs_error: ms(&[0.01, 0.02]),
            mean_abs_error_fraction: ms(&[0.1, 0.2]),
            relative_right_direction_fraction: ms(rel),
            relative_monotone_seeds: monotone,
            per_target: vec![TargetSummary {
                target: 0.05,
                abs_error: ms(&[0.1, 0.1]),
                bias: ms(&[f64::NAN, f64::NAN]),
                unmeasured: 2,
            }],
            sweep: None,
        };
        let r = Results {
            options: ReproduceOptions {
                tasks: vec![Task::Wipe],
                seeds: Some(2),
                quick: false,
                rollouts: 1,
                phrasings: None,
                out: PathBuf::from("out"),
                lambdas: None,
                sweep_rollouts: 1,
            },
            tasks: vec![TaskSummary {
                task: Task::Wipe,
                style_unit: "m".into(),
                seeds: 2,
                methods: vec![
                    method("baseline-5", "Baseline (5)", &[0.5, 1.0], 1),
                    method("baseline-5-own-labels", "Baseline (5), own labels", &[f64::NAN, f64::NAN], 0),
                ],
                relative: vec![],
                paired: vec![],
                figures: vec![],
            }],
            seconds: 1.0,
        };
        let text = report(&r);
        assert!(!text.contains("NaN"), "{text}");
        assert!(text.contains("| Baseline (5) | 0.0150 ± 0.0050 | 15.0 ± 5.0 % | 75 % | 1/2 |"), "{text}");
        assert!(text.contains("| Baseline (5), own labels | 0.0150 ± 0.0050 | 15.0 ± 5.0 % | - | - |"), "{text}");
        assert!(text.contains("0.1000 ± 0.0000 (no style measured)"), "{text}");
    }

    #[test]
    fn mean_and_standard_error() {
        let m = mean_se(&[1.0, 2.0, 3.0, f64::NAN]);
        assert_eq!(m.n, 3);
        assert!((m.mean - 2.0).abs() < 1e-12);
        assert!((m.se - 1.0 / 3f64.sqrt()).abs() < 1e-12);
        assert!(mean_se(&[]).mean.is_nan());
    }
}
