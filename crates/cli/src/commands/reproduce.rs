//! `tacstyle reproduce`: runs the plan from `eval::reproduce` as child `tacstyle` processes, as
//! many at once as there are cores (each single-threaded, so results do not depend on how many
//! run together), skipping finished jobs, then aggregates.

use crate::ui::outln;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use clap::Args;
use eval::reproduce::{self, Job, ReproduceOptions};

#[derive(Args)]
pub struct ReproduceArgs {
    /// `wipe`, `fold` or `all`; `wipe2d` for wiping over height × sweep speed at once (Ours and
    /// Ours−P on the composite prompts, 3 seeds unless --seeds).
    #[arg(long, default_value = "wipe")]
    pub task: String,
    /// Seeds per task (default 10 for wipe and 5 for fold, as the paper; 3 with --quick).
    #[arg(long)]
    pub seeds: Option<usize>,
    /// 3 seeds, 1 rollout per decision, 4 phrasings per target.
    #[arg(long)]
    pub quick: bool,
    #[arg(long)]
    pub out: PathBuf,
    /// Jobs at once (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Rollouts per decision (default 3; 1 with --quick; for wipe2d 5, 3 with --quick, from
    /// starts a few millimetres apart).
    #[arg(long)]
    pub rollouts: Option<usize>,
    /// Text-encoder folder for the baselines (as for `train`).
    #[arg(long)]
    pub text_encoder: Option<PathBuf>,
    /// `lambda`: instead of the paper's methods, train Ours at each λ of `--lambdas` (3 seeds
    /// unless --seeds) and report error, sweep linearity and monotonicity against λ.
    #[arg(long, value_parser = ["lambda"])]
    pub study: Option<String>,
    /// The λ values (paper units) of `--study lambda`.
    #[arg(long, value_delimiter = ',', default_value = "0,0.01,0.1,1,10")]
    pub lambdas: Vec<f64>,
    /// Rollouts per point of each z-conditioned training's sweep (`train --sweep-rollouts`): the
    /// mean of that many from starts ± 3 mm instead of one from the start pose (one-style tasks).
    #[arg(long, default_value_t = 1)]
    pub sweep_rollouts: usize,
}

/// A job's child process that ended: the job's index, how it ended and its wall time (s).
type Finished = (usize, std::io::Result<std::process::ExitStatus>, f64);

pub fn reproduce(args: ReproduceArgs) -> Result<()> {
    let t0 = Instant::now();
    if args.task == eval::reproduce_space::NAME {
        return reproduce_space(&args, t0);
    }
    let tasks: Vec<sim::Task> = match args.task.as_str() {
        "all" => sim::Task::ALL.to_vec(),
        one => vec![one.parse::<sim::Task>().map_err(|e| anyhow::anyhow!("--task: {e}, or all"))?],
    };
    if args.seeds == Some(0) {
        bail!("--seeds must be at least 1");
    }
    let opts = ReproduceOptions {
        tasks,
        seeds: args.seeds,
        quick: args.quick,
        rollouts: args.rollouts.unwrap_or(if args.quick { 1 } else { 3 }).max(1),
        phrasings: args.quick.then_some(4),
        out: args.out.clone(),
        sweep_rollouts: args.sweep_rollouts,
        lambdas: match args.study.as_deref() {
            Some(_) => {
                if args.lambdas.is_empty() || args.lambdas.iter().any(|l| !(l.is_finite() && *l >= 0.0)) {
                    bail!("--lambdas must be finite non-negative numbers");
                }
                Some(args.lambdas.clone())
            }
            None => None,
        },
    };
    // The encoder is needed by the baselines; find it now rather than in the middle of the run.
    let encoder_dir = text::resolve_dir(args.text_encoder.as_deref())?;
    reproduce::write_prompt_files(&opts)?;
    let jobs = reproduce::plan(&opts)?;
    let width = args.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
    let timings = run_jobs(&jobs, &opts.out, width, Some(&encoder_dir))?;
    let timing_json: serde_json::Value =
        timings.iter().map(|(n, s)| (n.clone(), serde_json::json!(s))).collect::<serde_json::Map<_, _>>().into();
    let timings = opts.out.join("timings.json");
    base::write_atomic(&timings, serde_json::to_string_pretty(&timing_json)?.as_bytes())
        .with_context(|| format!("writing {}", timings.display()))?;
    let encoder = match text::TextEncoder::load(&encoder_dir) {
        Ok(e) => Some(e),
        Err(e) => {
            eprintln!("warning: no PCA figure ({e})");
            None
        }
    };
    let results = reproduce::aggregate(&opts, encoder.as_ref(), t0.elapsed().as_secs_f64())?;
    for t in &results.tasks {
        outln!("{} ({} seeds): mean |target − achieved| ({}), mean ± SE", t.task, t.seeds, t.style_unit);
        for m in &t.methods {
            outln!(
                "  {:<14} {:.4} ± {:.4}  ({:.1} % of the range)",
                m.display,
                m.mean_abs_error.mean,
                m.mean_abs_error.se,
                100.0 * m.mean_abs_error_fraction.mean
            );
        }
        for c in t.relative.iter().filter(|c| c.method == "Ours") {
            let seq: Vec<String> = c.achieved.iter().map(|a| format!("{:.4}", a.mean)).collect();
            outln!(
                "  Ours relative from {} \"{}\": {} ({}/{} seeds monotone)",
                c.start,
                c.prompt,
                seq.join(" → "),
                c.monotone_seeds,
                c.seeds
            );
        }
    }
    outln!(
        "done in {:.0} s: {}, {}, figures in {}",
        t0.elapsed().as_secs_f64(),
        opts.out.join("results.json").display(),
        opts.out.join("report.md").display(),
        opts.out.join("figures").display()
    );
    Ok(())
}

/// `--task wipe2d`: the two-style experiment.
fn reproduce_space(args: &ReproduceArgs, t0: Instant) -> Result<()> {
    use eval::reproduce_space as space;
    if args.study.is_some() {
        bail!("--study is for the one-style tasks (wipe, fold)");
    }
    if args.sweep_rollouts != 1 {
        bail!("--sweep-rollouts is for the one-style tasks (wipe, fold)");
    }
    if args.seeds == Some(0) {
        bail!("--seeds must be at least 1");
    }
    let opts = space::SpaceOptions {
        out: args.out.clone(),
        seeds: args.seeds.unwrap_or(3),
        quick: args.quick,
        rollouts: args.rollouts.unwrap_or(if args.quick { space::QUICK_ROLLOUTS } else { space::ROLLOUTS }).max(1),
        start_noise: space::START_NOISE,
    };
    space::write_files(&opts)?;
    let jobs = space::plan(&opts);
    let width = args.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
    run_jobs(&jobs, &opts.out, width, None)?;
    let results = space::aggregate(&opts, t0.elapsed().as_secs_f64())?;
    crate::ui::out_text(&space::summary_table(&results))?;
    let root = opts.out.join(space::NAME);
    outln!(
        "done in {:.0} s: {}, {}",
        t0.elapsed().as_secs_f64(),
        root.join("results.json").display(),
        root.join("report.md").display()
    );
    Ok(())
}

/// Runs `jobs` as child `tacstyle` processes, `width` at once, skipping those already done
/// (logs in `out/logs`); returns each finished job's wall time. The baselines' text encoder is
/// passed on in the environment.
fn run_jobs(
    jobs: &[Job],
    out: &std::path::Path,
    width: usize,
    encoder_dir: Option<&std::path::Path>,
) -> Result<Vec<(String, f64)>> {
    let logs = out.join("logs");
    std::fs::create_dir_all(&logs).with_context(|| format!("creating {}", logs.display()))?;
    let exe = std::env::current_exe().context("finding the tacstyle executable")?;

    let mut done: Vec<bool> = jobs.iter().map(Job::is_done).collect();
    let skipped = done.iter().filter(|d| **d).count();
    let bar = crate::ui::progress(jobs.len(), "reproduce");
    bar.set_position(skipped as u64);
    if skipped > 0 {
        eprintln!("{skipped} of {} jobs already done in {}", jobs.len(), out.display());
    }
    let mut started = vec![false; jobs.len()];
    // Each child is waited for on a thread of its own, which says when it ends: the next job
    // starts the moment a core is free (a 200-ms poll left a core idle 0.1 s per job).
    let (ended, endings) = std::sync::mpsc::channel::<Finished>();
    let mut running: Vec<usize> = Vec::new();
    let mut failure: Option<String> = None;
    let mut timings: Vec<(String, f64)> = Vec::new();
    bar.enable_steady_tick(Duration::from_secs(1));
    loop {
        // Start what is ready.
        while failure.is_none() && running.len() < width {
            let next = reproduce::next_ready(jobs, &done, &started);
            let Some(i) = next else { break };
            let log_path = logs.join(format!("{i:03}.log"));
            let log = std::fs::File::create(&log_path).with_context(|| format!("creating {}", log_path.display()))?;
            let err_log = log.try_clone()?;
            let mut command = Command::new(&exe);
            command.args(jobs[i].command());
            if let Some(dir) = encoder_dir {
                command.env(text::ENV_VAR, dir);
            }
            let mut child = command
                .stdin(Stdio::null())
                .stdout(Stdio::from(log))
                .stderr(Stdio::from(err_log))
                .spawn()
                .with_context(|| format!("starting {}", jobs[i].name))?;
            started[i] = true;
            running.push(i);
            let (ended, t) = (ended.clone(), Instant::now());
            std::thread::spawn(move || {
                let status = child.wait();
                // (The receiver outlives every job it started, unless an error ended the run.)
                let _ = ended.send((i, status, t.elapsed().as_secs_f64()));
            });
        }
        if running.is_empty() {
            break;
        }
        bar.set_message(running.iter().map(|&i| jobs[i].name.clone()).collect::<Vec<_>>().join("; "));
        let (i, status, seconds) = endings.recv().context("waiting for the running jobs")?;
        running.retain(|&r| r != i);
        let status = status.with_context(|| format!("waiting for {}", jobs[i].name))?;
        if status.success() && jobs[i].is_done() {
            done[i] = true;
            timings.push((jobs[i].name.clone(), seconds));
            bar.inc(1);
        } else if failure.is_none() {
            failure = Some(format!(
                "{} failed ({status}); its output is in {}",
                jobs[i].name,
                logs.join(format!("{i:03}.log")).display()
            ));
        }
    }
    bar.finish_and_clear();
    if let Some(f) = failure {
        bail!("{f}; run the same command again to continue where it stopped");
    }
    Ok(timings)
}
