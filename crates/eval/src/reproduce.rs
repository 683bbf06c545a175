//! `tacstyle reproduce`: the paper's experiments as a plan of resumable jobs (demonstrations,
//! trainings, evaluations — each a `tacstyle` command whose output marks it done), and the
//! aggregation of their results into `results.json`, `report.md` and figures.

use std::path::{Path, PathBuf};

use serde::Serialize;
use serde_json::Value;

use crate::figures::{self, Bar, Curve, Point};
use crate::EvalError;

/// The methods compared on a task with `n_styles` demonstrated styles: Ours, Ours−P, and
/// Baseline (k) for k = 5, 3, 2 (those with k ≤ n_styles).
pub fn methods(n_styles: usize) -> Vec<Method> {
    let mut m = vec![Method::Ours, Method::OursP];
    for k in [5, 3, 2] {
        if k <= n_styles {
            m.push(Method::Baseline(k));
        }
    }
    m
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    Ours,
    OursP,
    Baseline(usize),
}

impl Method {
    pub fn key(self) -> String {
        match self {
            Self::Ours => "ours".into(),
            Self::OursP => "ours-p".into(),
            Self::Baseline(k) => format!("baseline-{k}"),
        }
    }
    pub fn display(self) -> String {
        match self {
            Self::Ours => "Ours".into(),
            Self::OursP => "Ours-P".into(),
            Self::Baseline(k) => format!("Baseline ({k})"),
        }
    }
    fn train_args(self) -> Vec<String> {
        match self {
            Self::Ours => vec!["--method".into(), "ours".into()],
            Self::OursP => vec!["--method".into(), "ours-p".into()],
            Self::Baseline(k) => vec!["--method".into(), "baseline".into(), "--labels".into(), k.to_string()],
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
                out.join(model::checkpoint::LATENTS_FILE).is_file()
                    && model::checkpoint::read_json::<model::checkpoint::TrainingState>(
                        &out.join(model::checkpoint::STATE_FILE),
                    )
                    .is_ok_and(|s| s.finished)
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

    /// The command line to run now: an interrupted training continues with `--resume`.
    pub fn command(&self) -> Vec<String> {
        let mut args = self.args.clone();
        if let JobKind::Train { out } = &self.kind {
            if out.join(model::checkpoint::STATE_FILE).is_file() {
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
    pub tasks: Vec<String>,
    /// Seeds per task; `None`: the paper's (10 for wipe, 5 for fold), or 3 with `quick`.
    pub seeds: Option<usize>,
    pub quick: bool,
    pub rollouts: usize,
    /// Phrasings per absolute target (`None`: all in the corpus).
    pub phrasings: Option<usize>,
    pub out: PathBuf,
}

impl ReproduceOptions {
    /// How many seeds `task` runs.
    pub fn seeds_for(&self, task: &str) -> usize {
        match (self.seeds, self.quick, task) {
            (Some(n), _, _) => n,
            (None, true, _) => 3,
            (None, false, "fold") => 5,
            (None, false, _) => 10,
        }
    }
}

/// The prompt file of a task's experiment: absolute prompts (the first `phrasings` per target, in
/// corpus order) and the two canonical relative sequences (the corpus's first sequence from each
/// extreme: 5 steps from the min style, 3 from the max style, as the paper).
pub fn experiment_prompts(task: &str, phrasings: Option<usize>) -> Result<String, EvalError> {
    let text = match task {
        "wipe" => reason::corpus::BUILTIN_WIPE_PROMPTS,
        "fold" => reason::corpus::BUILTIN_FOLD_PROMPTS,
        other => return Err(EvalError::Unsupported(format!("no prompts for task {other}"))),
    };
    let lines = reason::corpus::parse_prompts(text, task).map_err(|e| EvalError::Unsupported(e.to_string()))?;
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
            out.push_str(&serde_json::to_string(&line).map_err(|e| EvalError::Unsupported(e.to_string()))?);
            out.push('\n');
        }
    }
    Ok(out)
}

/// Folder of one task and seed.
pub fn seed_dir(out: &Path, task: &str, seed: usize) -> PathBuf {
    out.join(task).join(format!("seed-{seed}"))
}

/// The demonstrated styles of a task (for the method list).
pub fn task_styles(task: &str) -> Result<usize, EvalError> {
    match task {
        "wipe" => Ok(sim::WipeDemoConfig::default().heights.len()),
        "fold" => Ok(sim::FoldDemoConfig::default().levels.len()),
        other => Err(EvalError::Unsupported(format!("unknown task {other}"))),
    }
}

/// Every job of a reproduction, in dependency order.
pub fn plan(opts: &ReproduceOptions) -> Result<Vec<Job>, EvalError> {
    let mut jobs: Vec<Job> = Vec::new();
    let path = |p: &Path| p.display().to_string();
    for task in &opts.tasks {
        let prompts = opts.out.join(format!("prompts-{task}.jsonl"));
        let n_styles = task_styles(task)?;
        for seed in 0..opts.seeds_for(task) {
            let dir = seed_dir(&opts.out, task, seed);
            let demos = dir.join("demos");
            let demo_job = jobs.len();
            jobs.push(Job {
                name: format!("{task} seed {seed}: demonstrations"),
                kind: JobKind::Demos { dir: demos.clone() },
                args: vec![
                    "demos".into(),
                    task.clone(),
                    "--seed".into(),
                    seed.to_string(),
                    "--out".into(),
                    path(&demos),
                    "--overwrite".into(),
                ],
                deps: vec![],
            });
            for m in methods(n_styles) {
                let ck = dir.join(m.key());
                let train_job = jobs.len();
                let mut args = vec![
                    "train".into(),
                    "--data".into(),
                    path(&demos),
                    "--out".into(),
                    path(&ck),
                    "--seed".into(),
                    seed.to_string(),
                ];
                args.extend(m.train_args());
                jobs.push(Job {
                    name: format!("{task} seed {seed}: train {}", m.key()),
                    kind: JobKind::Train { out: ck.clone() },
                    args,
                    deps: vec![demo_job],
                });
                let mut variants = vec![(ck.join("eval.json"), false)];
                if matches!(m, Method::Baseline(_)) {
                    variants.push((ck.join("eval-relative-baseline.json"), true));
                }
                for (out, rel) in variants {
                    // The Relative Baseline differs only on relative prompts.
                    let prompts =
                        if rel { opts.out.join(format!("prompts-{task}-relative.jsonl")) } else { prompts.clone() };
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
                    if rel {
                        args.push("--relative-baseline".into());
                    }
                    jobs.push(Job {
                        name: format!(
                            "{task} seed {seed}: eval {}{}",
                            m.key(),
                            if rel { " (relative baseline)" } else { "" }
                        ),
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
    for task in &opts.tasks {
        let text = experiment_prompts(task, opts.phrasings)?;
        let p = opts.out.join(format!("prompts-{task}.jsonl"));
        model::checkpoint::write_atomic(&p, text.as_bytes())?;
        let relative: String = text.lines().filter(|l| l.contains("\"start\"")).map(|l| format!("{l}\n")).collect();
        let p = opts.out.join(format!("prompts-{task}-relative.jsonl"));
        model::checkpoint::write_atomic(&p, relative.as_bytes())?;
    }
    Ok(())
}

/// Mean and standard error of the mean.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MeanSe {
    pub mean: f64,
    pub se: f64,
    pub n: usize,
}

pub fn mean_se(v: &[f64]) -> MeanSe {
    let v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len();
    if n == 0 {
        return MeanSe { mean: f64::NAN, se: f64::NAN, n };
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    let se = if n > 1 {
        (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt() / (n as f64).sqrt()
    } else {
        0.0
    };
    MeanSe { mean, se, n }
}

fn read_value(p: &Path) -> Result<Value, EvalError> {
    let text = std::fs::read_to_string(p).map_err(|e| EvalError::Io { path: p.to_path_buf(), source: e })?;
    serde_json::from_str(&text).map_err(|e| EvalError::Unsupported(format!("{}: {e}", p.display())))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// A relative sequence aggregated over seeds: mean ± SE of the achieved style per iteration.
#[derive(Clone, Debug, Serialize)]
pub struct RelativeCurve {
    pub method: String,
    pub prompt: String,
    pub start: String,
    pub direction: String,
    pub achieved: Vec<MeanSe>,
    /// Fraction of steps (over seeds) that moved the requested way.
    pub right_direction_fraction: f64,
    /// Seeds whose whole sequence moved the requested way at every step.
    pub monotone_seeds: usize,
    pub seeds: usize,
}

#[derive(Clone, Debug, Serialize)]
pub struct MethodSummary {
    pub method: String,
    pub display: String,
    pub per_seed_mean_abs_error: Vec<f64>,
    pub mean_abs_error: MeanSe,
    pub mean_abs_error_fraction: MeanSe,
    pub relative_right_direction_fraction: MeanSe,
}

#[derive(Clone, Debug, Serialize)]
pub struct TaskSummary {
    pub task: String,
    pub style_unit: String,
    pub seeds: usize,
    pub methods: Vec<MethodSummary>,
    pub relative: Vec<RelativeCurve>,
    pub figures: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Results {
    pub options: ReproduceOptions,
    pub tasks: Vec<TaskSummary>,
    pub seconds: f64,
}

fn relative_curves(method: &str, evals: &[Value]) -> Vec<RelativeCurve> {
    let Some(first) = evals.first() else { return Vec::new() };
    let n_seq = first["relative"].as_array().map_or(0, Vec::len);
    (0..n_seq)
        .map(|q| {
            let seq0 = &first["relative"][q];
            let steps = seq0["steps"].as_array().map_or(0, Vec::len);
            let achieved = (0..=steps)
                .map(|k| {
                    let v: Vec<f64> = evals
                        .iter()
                        .map(|e| {
                            let r = &e["relative"][q];
                            if k == 0 {
                                f(&r["start_achieved"]["mean_style"])
                            } else {
                                f(&r["steps"][k - 1]["achieved"]["mean_style"])
                            }
                        })
                        .collect();
                    mean_se(&v)
                })
                .collect();
            let rights: Vec<bool> = evals
                .iter()
                .flat_map(|e| e["relative"][q]["steps"].as_array().cloned().unwrap_or_default())
                .map(|s| s["right_direction"].as_bool().unwrap_or(false))
                .collect();
            let monotone_seeds = evals
                .iter()
                .filter(|e| {
                    e["relative"][q]["steps"]
                        .as_array()
                        .is_some_and(|s| s.iter().all(|x| x["right_direction"].as_bool() == Some(true)))
                })
                .count();
            RelativeCurve {
                method: method.to_string(),
                prompt: seq0["prompt"].as_str().unwrap_or_default().to_string(),
                start: seq0["start"].as_str().unwrap_or_default().to_string(),
                direction: seq0["direction"].as_str().unwrap_or_default().to_string(),
                achieved,
                right_direction_fraction: rights.iter().filter(|r| **r).count() as f64 / rights.len().max(1) as f64,
                monotone_seeds,
                seeds: evals.len(),
            }
        })
        .collect()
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
    for task in &opts.tasks {
        let n_styles = task_styles(task)?;
        let seeds = opts.seeds_for(task);
        let mut methods_out = Vec::new();
        let mut relative = Vec::new();
        let mut unit = String::new();
        for m in methods(n_styles) {
            let evals: Vec<Value> = (0..seeds)
                .map(|s| read_value(&seed_dir(&opts.out, task, s).join(m.key()).join("eval.json")))
                .collect::<Result<_, _>>()?;
            unit = evals.first().and_then(|e| e["style_unit"].as_str()).unwrap_or_default().to_string();
            let per_seed: Vec<f64> = evals.iter().map(|e| f(&e["mean_abs_error"])).collect();
            let frac: Vec<f64> = evals.iter().map(|e| f(&e["mean_abs_error_fraction"])).collect();
            let rel: Vec<f64> = evals.iter().map(|e| f(&e["relative_right_direction_fraction"])).collect();
            methods_out.push(MethodSummary {
                method: m.key(),
                display: m.display(),
                mean_abs_error: mean_se(&per_seed),
                per_seed_mean_abs_error: per_seed,
                mean_abs_error_fraction: mean_se(&frac),
                relative_right_direction_fraction: mean_se(&rel),
            });
            relative.extend(relative_curves(&m.display(), &evals));
            if matches!(m, Method::Baseline(_)) {
                let evals: Vec<Value> = (0..seeds)
                    .map(|s| {
                        read_value(&seed_dir(&opts.out, task, s).join(m.key()).join("eval-relative-baseline.json"))
                    })
                    .collect::<Result<_, _>>()?;
                relative.extend(relative_curves(&format!("Relative {}", m.display()), &evals));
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
                        && (c.method == "Ours" || c.method.starts_with("Relative") || c.method == "Baseline (3)")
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
        // Learned latent of the training demonstrations against their true style (Ours, Ours−P).
        let mut pts = Vec::new();
        for m in [Method::Ours, Method::OursP] {
            for s in 0..seeds {
                let l: model::Latents = model::checkpoint::read_json(
                    &seed_dir(&opts.out, task, s).join(m.key()).join(model::checkpoint::LATENTS_FILE),
                )?;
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
            let prompts = reason::corpus::parse_prompts(&experiment_prompts(task, None)?, task)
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
                            reason::corpus::Direction::Up => "up",
                            reason::corpus::Direction::Down => "down",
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
            task: task.clone(),
            style_unit: unit,
            seeds,
            methods: methods_out,
            relative,
            figures: figs.iter().map(|p| p.strip_prefix(&opts.out).unwrap_or(p).display().to_string()).collect(),
        });
    }
    let results = Results { options: opts.clone(), tasks, seconds };
    let json = serde_json::to_string_pretty(&results).map_err(|e| EvalError::Unsupported(e.to_string()))?;
    model::checkpoint::write_atomic(&opts.out.join("results.json"), json.as_bytes())?;
    model::checkpoint::write_atomic(&opts.out.join("report.md"), report(&results).as_bytes())?;
    Ok(results)
}

/// `report.md`: mean ± SE per method and task, the relative experiment, and the figures.
pub fn report(r: &Results) -> String {
    let mut s = String::new();
    s.push_str("# TacStyle reproduction\n\n");
    s.push_str(&format!(
        "Tasks {}{}, {} rollouts per decision, {} phrasings per target; {:.0} s in all.\n\n",
        r.tasks.iter().map(|t| format!("{} ({} seeds)", t.task, t.seeds)).collect::<Vec<_>>().join(", "),
        if r.options.quick { " (--quick)" } else { "" },
        r.options.rollouts,
        r.options.phrasings.map_or("all".to_string(), |p| p.to_string()),
        r.seconds
    ));
    for t in &r.tasks {
        s.push_str(&format!("## {}\n\nStyle error |target − achieved| over the absolute prompts ({}), mean ± standard error over seeds:\n\n", t.task, t.style_unit));
        s.push_str("| method | mean abs error | fraction of range | relative steps right |\n|---|---|---|---|\n");
        for m in &t.methods {
            s.push_str(&format!(
                "| {} | {:.4} ± {:.4} | {:.1} % ± {:.1} | {:.0} % |\n",
                m.display,
                m.mean_abs_error.mean,
                m.mean_abs_error.se,
                100.0 * m.mean_abs_error_fraction.mean,
                100.0 * m.mean_abs_error_fraction.se,
                100.0 * m.relative_right_direction_fraction.mean
            ));
        }
        s.push_str("\nRelative prompts (achieved style after each iteration, mean ± SE over seeds):\n\n");
        s.push_str("| method | from | prompt | achieved per iteration | steps right | monotone seeds |\n|---|---|---|---|---|---|\n");
        for c in &t.relative {
            let seq: Vec<String> = c.achieved.iter().map(|a| format!("{:.4}±{:.4}", a.mean, a.se)).collect();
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
        if let (Some(o), Some(b2)) = (find("ours"), find("baseline-2")) {
            s.push_str(&format!(
                "Reading: Ours {:.4} vs Baseline (2) {:.4} {} — Ours is {} here.\n\n",
                o.mean_abs_error.mean,
                b2.mean_abs_error.mean,
                t.style_unit,
                if o.mean_abs_error.mean < b2.mean_abs_error.mean {
                    "more precise, as the paper reports"
                } else {
                    "NOT more precise, unlike the paper"
                }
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
            tasks: vec!["wipe".into()],
            seeds: Some(2),
            quick: true,
            rollouts: 1,
            phrasings: Some(4),
            out: out.clone(),
        };
        let jobs = plan(&opts).unwrap();
        // Per seed: demonstrations, 5 trainings, 5 evaluations, 3 relative-baseline evaluations.
        assert_eq!(jobs.len(), 2 * 14);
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
        std::fs::write(ck.join(model::checkpoint::STATE_FILE), "{}").unwrap();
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
        let text = experiment_prompts("wipe", Some(4)).unwrap();
        let lines = reason::corpus::parse_prompts(&text, "x").unwrap();
        let abs = lines.iter().filter(|l| matches!(l, reason::PromptLine::Absolute(_))).count();
        let rel: Vec<_> =
            lines.iter().filter_map(|l| if let reason::PromptLine::Relative(r) = l { Some(r) } else { None }).collect();
        assert_eq!(abs, 28);
        assert_eq!(rel.len(), 2);
        assert_eq!((rel[0].steps, rel[1].steps), (5, 3));
        let all = reason::corpus::parse_prompts(&experiment_prompts("wipe", None).unwrap(), "x").unwrap();
        assert_eq!(all.len(), 56 + 2);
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
