//! `tacstyle`, the command-line front end: argument parsing, progress bars, logging and the wiring
//! between the crates. It holds no domain logic of its own.

mod bench;
mod language;
mod reproduce;
mod sweep;
mod ui;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use serde::{Deserialize, Serialize};
use sim::{
    FoldDemoConfig, FoldDemonstrator, FoldSceneConfig, WipeDemoConfig, WipeDemonstrator, WipeEnv, WipeSceneConfig,
};
use ui::{outln, progress};

#[derive(Parser)]
#[command(name = "tacstyle", version, about = "Tune how a tactile robot policy does its task, in plain language")]
struct Cli {
    /// Log level filter (also RUST_LOG), e.g. info, debug.
    #[arg(long, global = true, default_value = "warn")]
    log: String,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The tour: demonstrations, training, closed-loop rollouts at several styles, a scripted
    /// conversation with the built-in reasoner, figures.
    Demo(DemoArgs),
    /// Generate scripted demonstrations of a task as a LeRobot v3 dataset.
    Demos {
        #[command(subcommand)]
        task: DemosTask,
    },
    /// Print the episodes, styles, lengths and per-style tactile means of a dataset, or a
    /// checkpoint's training, latent range, calibration and z → style sweep.
    Inspect {
        /// Dataset or checkpoint folder.
        dir: PathBuf,
        /// One JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Train the style encoder and policy on a dataset.
    Train(TrainArgs),
    /// Run a trained policy in closed loop with style z and measure the style it achieves.
    Rollout(RolloutArgs),
    /// Roll out an even z grid: the z → style map (monotone? linear?) and the label-free
    /// calibration of the style axis.
    Sweep(sweep::SweepArgs),
    /// Ask a reasoner for the style z of one prompt.
    Ask(language::AskArgs),
    /// Interactive loop: prompt → decision → closed-loop rollout → one line; saved as JSON lines.
    Chat(language::ChatArgs),
    /// Evaluate a checkpoint on a prompt set: decide, roll out, measure the style error.
    Eval(language::EvalArgs),
    /// The paper's experiments: per seed, demonstrations, Ours, Ours−P and the baselines,
    /// evaluated on the prompt corpus; results.json, report.md and figures. Resumable.
    Reproduce(reproduce::ReproduceArgs),
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: BenchWhat,
    },
}

#[derive(Subcommand)]
enum DemosTask {
    /// The wiping task: five heights, six demonstrations each by default.
    Wipe(DemosArgs),
    /// The folding task: tightness 0.0, 0.5 and 1.0, five demonstrations each by default.
    Fold(DemosArgs),
}

#[derive(Args)]
struct DemosArgs {
    /// Output dataset folder.
    #[arg(long)]
    out: PathBuf,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Demonstrations per style (default from the config: wipe 6, fold 5).
    #[arg(long)]
    per_style: Option<usize>,
    /// TOML file with [scene] and [demo] tables overriding the defaults.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Replace an existing dataset folder.
    #[arg(long)]
    overwrite: bool,
}

#[derive(Args)]
struct TrainArgs {
    /// Dataset folder (LeRobot v3, from `tacstyle demos`).
    #[arg(long)]
    data: PathBuf,
    /// Checkpoint folder to write.
    #[arg(long)]
    out: PathBuf,
    /// `ours` (λ from the preset), `ours-p` (λ = 0) or `baseline` (style token from a frozen text
    /// embedding of each trajectory's preference label).
    #[arg(long, default_value = "ours")]
    method: model::Method,
    /// `baseline`: how many styles carry preference labels (2: the extremes, 3: + the middle, 5: all).
    #[arg(long)]
    labels: Option<usize>,
    /// `baseline`: preference labels (JSON lines {task, style, label}); default: prompts/labels.jsonl.
    #[arg(long)]
    label_file: Option<PathBuf>,
    /// `baseline`: Hugging Face text-encoder folder (default: $TACSTYLE_TEXT_ENCODER or
    /// .deps/text-encoder/all-MiniLM-L6-v2 from scripts/fetch_text_encoder.sh).
    #[arg(long)]
    text_encoder: Option<PathBuf>,
    /// `default`, `reference`, or a TOML file with [model] and [train].
    #[arg(long, default_value = "default")]
    preset: String,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Override the preset's number of epochs.
    #[arg(long)]
    epochs: Option<usize>,
    /// Override the preset's λ of the proportionality loss (the paper's units; `ours` only).
    #[arg(long)]
    lambda: Option<f64>,
    /// After training a z-conditioned model, roll out this many even z points (and as many at
    /// the calibrated z) and store `sweep.json` and the calibration; 0 skips it.
    #[arg(long, default_value_t = 11)]
    sweep_points: usize,
    /// Skip the sweep's second half, the rollouts at the calibrated z of even positions (a check
    /// of the calibration, not needed to use it).
    #[arg(long)]
    no_sweep_check: bool,
    /// Continue an interrupted run in --out (a folder with no checkpoint yet starts from scratch).
    #[arg(long)]
    resume: bool,
    /// Replace a checkpoint already in --out (without it, that is an error).
    #[arg(long, conflicts_with = "resume")]
    overwrite: bool,
    /// Stop after this many epochs (checkpointed, resumable).
    #[arg(long)]
    stop_after: Option<usize>,
    /// Write one JSON line per epoch to this file.
    #[arg(long)]
    log_json: Option<PathBuf>,
    /// CPU threads (default 1).
    #[arg(long, default_value_t = 1)]
    threads: usize,
}

#[derive(Args)]
struct RolloutArgs {
    #[arg(long)]
    checkpoint: PathBuf,
    /// Style latent (comma-separated for a multi-dimensional latent).
    #[arg(long, allow_hyphen_values = true)]
    z: String,
    /// Environment seed (it matters with --start-noise).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Perturb the start position uniformly by up to this many metres per axis, from --seed.
    #[arg(long, default_value_t = 0.0)]
    start_noise: f64,
    /// Write the trajectory (every frame) as JSON.
    #[arg(long)]
    out: Option<PathBuf>,
    /// One JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// How the policy kernel stores its per-step weights: `f32`, `f16` (half the bytes per
    /// control step, weights rounded to 11 significant bits) or `i8` (a quarter, 8-bit integers
    /// with one scale per output column).
    #[arg(long, default_value = "f32")]
    kernel_weights: model::WeightPrecision,
}

#[derive(Args)]
struct DemoArgs {
    /// Where the demo writes its dataset and checkpoint.
    #[arg(long, default_value = "out/demo")]
    out: PathBuf,
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(Subcommand)]
enum BenchWhat {
    /// Physics steps per second of the whole wiping scene (arm + cloth + table) while wiping.
    Sim {
        /// `wipe` or `fold`.
        #[arg(long, default_value = "wipe")]
        task: sim::Task,
        /// Demonstrations per style to time.
        #[arg(long, default_value_t = 2)]
        per_style: usize,
        #[arg(long)]
        json: bool,
    },
    /// Time per sentence embedding of the frozen text encoder (the baselines), one thread.
    Text {
        /// Text-encoder folder (default as for `train --method baseline`).
        #[arg(long)]
        text_encoder: Option<PathBuf>,
        #[arg(long, default_value_t = 5)]
        reps: usize,
        #[arg(long)]
        json: bool,
    },
    /// Start-up and per-prompt decision time of the built-in reasoner.
    Reason {
        #[arg(long, default_value_t = 20)]
        reps: usize,
        #[arg(long)]
        json: bool,
    },
    /// Train-step time of the `reference` preset (T = 89, 200; batch 5) and control-step latency
    /// with the cache and with full recompute, on one thread.
    Train {
        #[arg(long)]
        json: bool,
        /// `reference` (the anchor), `default`, or a preset TOML file.
        #[arg(long, default_value = "reference")]
        preset: String,
        /// Timed repetitions per measurement.
        #[arg(long, default_value_t = 3)]
        reps: usize,
        /// Only the control step (no training steps), timed over `10 × reps` rollouts.
        #[arg(long)]
        control_only: bool,
    },
}

/// `[scene]` and `[demo]` of a wiping config file.
#[derive(Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct WipeConfigFile {
    scene: WipeSceneConfig,
    demo: WipeDemoConfig,
}

/// `[scene]` and `[demo]` of a folding config file.
#[derive(Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct FoldConfigFile {
    scene: FoldSceneConfig,
    demo: FoldDemoConfig,
}

fn load_config<T: Default + serde::de::DeserializeOwned>(path: Option<&Path>) -> Result<T> {
    let Some(path) = path else {
        return Ok(T::default());
    };
    let text = std::fs::read_to_string(path).with_context(|| format!("reading config {}", path.display()))?;
    toml::from_str(&text).with_context(|| format!("parsing config {}", path.display()))
}

fn generate_wipe(cfg: &WipeConfigFile, seed: u64, out: &Path, overwrite: bool) -> Result<data::Dataset> {
    let demonstrator = WipeDemonstrator::new(cfg.demo.clone());
    let total = cfg.demo.heights.len() * cfg.demo.per_style;
    write_demos(total, seed, out, overwrite, |p| demonstrator.generate(&cfg.scene, seed, p))
}

fn generate_fold(cfg: &FoldConfigFile, seed: u64, out: &Path, overwrite: bool) -> Result<data::Dataset> {
    let demonstrator = FoldDemonstrator::new(cfg.demo.clone());
    let total = cfg.demo.levels.len() * cfg.demo.per_style;
    write_demos(total, seed, out, overwrite, |p| demonstrator.generate(&cfg.scene, seed, p))
}

/// Runs a demonstrator (with a progress bar over `total` episodes) and writes the dataset.
fn write_demos(
    total: usize,
    seed: u64,
    out: &Path,
    overwrite: bool,
    generate: impl FnOnce(&mut dyn FnMut(usize, usize)) -> Result<Vec<sim::Recording>, sim::SimError>,
) -> Result<data::Dataset> {
    data::Dataset::check_output(out, overwrite)?;
    let bar = progress(total, "demonstrations");
    let t0 = Instant::now();
    let recordings = generate(&mut |done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    tracing::info!(episodes = recordings.len(), seconds = t0.elapsed().as_secs_f64(), "generated");
    let dataset = data::dataset_from_recordings(&recordings, seed)?;
    dataset.write(out, overwrite).with_context(|| format!("writing dataset {}", out.display()))?;
    Ok(dataset)
}

/// Per-style summary rows: style value, label, episodes, mean length, mean measured style, the
/// task's tactile summary (`sim::Task::tactile_summary`) and the mean normal force over whole
/// episodes.
#[derive(Serialize)]
struct StyleSummary {
    style_value: f64,
    label: String,
    episodes: usize,
    mean_length: f64,
    mean_measured_style: f64,
    tactile_summary: f64,
    mean_tactile_normal_episode: f64,
}

/// The dataset's task (datasets store its name).
fn dataset_task(ds: &data::Dataset) -> Result<sim::Task> {
    ds.meta.task.parse::<sim::Task>().map_err(|e| anyhow::anyhow!("dataset task: {e}"))
}

fn episode_normal(task: sim::Task, e: &data::Episode) -> f64 {
    if e.tactile.is_empty() {
        return 0.0;
    }
    let rows = e.tactile.iter().map(|r| task.frame_normal(&r.iter().map(|&v| v as f64).collect::<Vec<_>>()));
    rows.sum::<f64>() / e.tactile.len() as f64
}

fn summarize(ds: &data::Dataset, task: sim::Task) -> Vec<StyleSummary> {
    let mut styles: Vec<f64> = Vec::new();
    for e in &ds.episodes {
        if !styles.iter().any(|s| s.total_cmp(&e.style_value).is_eq()) {
            styles.push(e.style_value);
        }
    }
    styles.sort_by(f64::total_cmp);
    styles
        .iter()
        .map(|&s| {
            // total_cmp: every style value (even a NaN one) finds its own episodes.
            let eps: Vec<&data::Episode> = ds.episodes.iter().filter(|e| e.style_value.total_cmp(&s).is_eq()).collect();
            let n = eps.len() as f64;
            StyleSummary {
                style_value: s,
                label: eps.first().map(|e| e.style_label.clone()).unwrap_or_default(),
                episodes: eps.len(),
                mean_length: eps.iter().map(|e| e.len() as f64).sum::<f64>() / n,
                mean_measured_style: eps.iter().map(|e| e.style_measured).sum::<f64>() / n,
                tactile_summary: eps.iter().map(|e| e.tactile_summary(task)).sum::<f64>() / n,
                mean_tactile_normal_episode: eps.iter().map(|e| episode_normal(task, e)).sum::<f64>() / n,
            }
        })
        .collect()
}

fn print_summary(ds: &data::Dataset, dir: &Path) -> Result<()> {
    let task = dataset_task(ds)?;
    outln!(
        "{}: task {}, {} episodes, {} frames at {} Hz, style unit {}",
        dir.display(),
        ds.meta.task,
        ds.episodes.len(),
        ds.total_frames(),
        ds.fps,
        ds.meta.style_unit
    );
    outln!("tactile summary: {}", task.tactile_summary_name());
    outln!(
        "{:>8}  {:<18} {:>4} {:>7} {:>10} {:>14} {:>14}",
        "style",
        "label",
        "eps",
        "length",
        "measured",
        "tactile N",
        "normal all N"
    );
    for s in summarize(ds, task) {
        outln!(
            "{:>8.3}  {:<18} {:>4} {:>7.1} {:>10.4} {:>14.3} {:>14.3}",
            s.style_value,
            s.label,
            s.episodes,
            s.mean_length,
            s.mean_measured_style,
            s.tactile_summary,
            s.mean_tactile_normal_episode
        );
    }
    Ok(())
}

fn inspect(dir: &Path, json: bool) -> Result<()> {
    if dir.join(model::checkpoint::CONFIG_FILE).is_file() && dir.join(model::checkpoint::LATENTS_FILE).is_file() {
        return sweep::inspect_checkpoint(dir, json);
    }
    let ds = data::Dataset::read(dir)?;
    let task = dataset_task(&ds)?;
    if json {
        let episodes: Vec<serde_json::Value> = ds
            .episodes
            .iter()
            .map(|e| {
                serde_json::json!({
                    "episode_index": e.index,
                    "style_value": e.style_value,
                    "style_label": e.style_label,
                    "style_measured": e.style_measured,
                    "length": e.len(),
                    "tactile_summary": e.tactile_summary(task),
                })
            })
            .collect();
        let out = serde_json::json!({
            "task": ds.meta.task,
            "fps": ds.fps,
            "total_episodes": ds.episodes.len(),
            "total_frames": ds.total_frames(),
            "tactile_summary": task.tactile_summary_name(),
            "styles": summarize(&ds, task),
            "episodes": episodes,
        });
        outln!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    print_summary(&ds, dir)?;
    outln!();
    outln!("{:>4} {:>8} {:>7} {:>10} {:>14}", "ep", "style", "length", "measured", "tactile N");
    for e in &ds.episodes {
        outln!(
            "{:>4} {:>8.3} {:>7} {:>10.4} {:>14.3}",
            e.index,
            e.style_value,
            e.len(),
            e.style_measured,
            e.tactile_summary(task)
        );
    }
    Ok(())
}

fn bench_sim(task: sim::Task, per_style: usize, json: bool) -> Result<()> {
    if per_style == 0 {
        bail!("--per-style must be at least 1");
    }
    // Per style: (style value, physics steps, seconds), from the scene's own counters. The
    // episode seeds are those of a dataset with seed 0.
    let mut rows: Vec<(f64, u64, f64)> = Vec::new();
    let mut timed = |style: f64, before: (u64, std::time::Duration), after: (u64, std::time::Duration)| {
        rows.push((style, after.0 - before.0, (after.1 - before.1).as_secs_f64()));
    };
    let mut ignore = |_: usize, _: usize| {};
    let scene_name = match task {
        sim::Task::Wipe => {
            let demo = WipeDemoConfig { per_style, ..Default::default() };
            let demonstrator = WipeDemonstrator::new(demo.clone());
            let mut env = WipeEnv::new(WipeSceneConfig::default())?;
            sim::demo::each_style(&demo.heights, per_style, 0, &mut ignore, |h, seed| {
                let before = env.physics_counters();
                let r = demonstrator.demonstrate(&mut env, h, seed)?;
                timed(h, before, env.physics_counters());
                Ok(r)
            })?;
            "wipe (arm + gripper + 5x5 flexcomp cloth + table)"
        }
        sim::Task::Fold => {
            let demo = FoldDemoConfig { per_style, ..Default::default() };
            let demonstrator = FoldDemonstrator::new(demo.clone());
            let mut env = sim::FoldEnv::new(FoldSceneConfig::default())?;
            sim::demo::each_style(&demo.levels, per_style, 0, &mut ignore, |t, seed| {
                let before = env.physics_counters();
                let r = demonstrator.demonstrate(&mut env, t, seed)?;
                timed(t, before, env.physics_counters());
                Ok(r)
            })?;
            "fold (arm + gripper + clamp on 15 taxels + 7x5 flexcomp cloth + partner)"
        }
    };
    // One row per style: the sums over its demonstrations.
    let mut per: Vec<(f64, u64, f64)> = Vec::new();
    for (style, steps, secs) in rows {
        match per.last_mut() {
            Some(last) if last.0 == style => {
                last.1 += steps;
                last.2 += secs;
            }
            _ => per.push((style, steps, secs)),
        }
    }
    let rows = per;
    let total_steps: u64 = rows.iter().map(|r| r.1).sum();
    let total_secs: f64 = rows.iter().map(|r| r.2).sum();
    let rate = total_steps as f64 / total_secs;
    if json {
        let per_style: Vec<serde_json::Value> = rows
            .iter()
            .map(|(v, s, t)| serde_json::json!({"style": v, "steps": s, "steps_per_s": *s as f64 / t}))
            .collect();
        outln!(
            "{}",
            serde_json::json!({
                "task": task.name(),
                "scene": scene_name,
                "steps": total_steps,
                "seconds": total_secs,
                "steps_per_s": rate,
                "per_style": per_style,
            })
        );
    } else {
        outln!("{scene_name} physics, one thread (tactile readout included):");
        for (v, s, t) in &rows {
            outln!("  style {v:.3}: {:>8.0} steps/s ({s} steps)", *s as f64 / t);
        }
        outln!("  all: {rate:.0} steps/s over {total_steps} steps in {total_secs:.2} s");
    }
    Ok(())
}

/// Keeps freed memory in the process instead of returning it to the system after every tensor.
/// A training step allocates and frees a few megabyte-sized attention tensors per layer; with
/// glibc's defaults each one is a fresh `mmap` (page faults, zeroing, kernel locks), about a
/// tenth of a training's time on this machine. Tensors up to 64 MiB now come from the heap, and
/// the heap is trimmed only beyond 512 MiB of free memory.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn tune_allocator() {
    // SAFETY: mallopt only sets allocator parameters; called before any other thread exists.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 64 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 512 << 20);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn tune_allocator() {}

fn main() {
    tune_allocator();
    let cli = Cli::parse();
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .or_else(|_| tracing_subscriber::EnvFilter::try_new(&cli.log))
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).init();
    if let Err(e) = run(cli.command) {
        if e.downcast_ref::<ui::StdoutClosed>().is_some() {
            // The reader of our output went away (`| head`): nothing left to say, not a failure.
            std::process::exit(0);
        }
        let _ = writeln!(std::io::stderr(), "error: {e:#}");
        std::process::exit(1);
    }
}

fn run(command: Command) -> Result<()> {
    match command {
        Command::Demo(args) => demo_cmd(args),
        Command::Demos { task: DemosTask::Wipe(args) } => {
            let mut cfg: WipeConfigFile = load_config(args.config.as_deref())?;
            if let Some(k) = args.per_style {
                cfg.demo.per_style = k;
            }
            let ds = generate_wipe(&cfg, args.seed, &args.out, args.overwrite)?;
            print_summary(&ds, &args.out)
        }
        Command::Demos { task: DemosTask::Fold(args) } => {
            let mut cfg: FoldConfigFile = load_config(args.config.as_deref())?;
            if let Some(k) = args.per_style {
                cfg.demo.per_style = k;
            }
            let ds = generate_fold(&cfg, args.seed, &args.out, args.overwrite)?;
            print_summary(&ds, &args.out)
        }
        Command::Inspect { dir, json } => inspect(&dir, json),
        Command::Bench { what: BenchWhat::Sim { task, per_style, json } } => bench_sim(task, per_style, json),
        Command::Bench { what: BenchWhat::Text { text_encoder, reps, json } } => {
            set_threads(1)?;
            bench_text(text_encoder.as_deref(), reps, json)
        }
        Command::Bench { what: BenchWhat::Reason { reps, json } } => bench::bench_reason(reps, json),
        Command::Bench { what: BenchWhat::Train { json, preset, reps, control_only } } => {
            set_threads(1)?;
            bench_train(&preset, json, reps, control_only)
        }
        Command::Train(args) => train_cmd(args),
        Command::Rollout(args) => rollout_cmd(args),
        Command::Sweep(args) => sweep::sweep(args),
        Command::Ask(args) => language::ask(args),
        Command::Chat(args) => language::chat(args),
        Command::Eval(args) => language::eval_cmd(args),
        Command::Reproduce(args) => reproduce::reproduce(args),
    }
}

/// The tour: demonstrations → dataset → `ours` on the default preset → closed-loop rollouts.
fn demo_cmd(args: DemoArgs) -> Result<()> {
    set_threads(1)?;
    let t0 = Instant::now();
    let cfg = WipeConfigFile::default();
    outln!("TacStyle demo");
    outln!("1. scripted wiping demonstrations in MuJoCo, written as a LeRobot v3 dataset");
    let data_dir = args.out.join("demos");
    let ds = generate_wipe(&cfg, args.seed, &data_dir, true)?;
    print_summary(&ds, &data_dir)?;
    outln!("\n2. training the style encoder and policy (ours, default preset, one core)");
    let preset = model::Preset::load("default")?;
    let ckpt = args.out.join("ours");
    // The tour's own folder: a second tour replaces the first one's model.
    let opts = model::TrainOptions { overwrite: true, ..model::TrainOptions::new(model::Method::Ours, args.seed) };
    let bar = progress(preset.train.epochs, "training");
    let summary = model::train(&ds, &data_dir, &preset, &opts, &ckpt, |log| {
        bar.set_position(log.epoch as u64);
        bar.set_message(format!("loss {:.4} bc {:.4} prop {:.4}", log.loss, log.bc, log.prop));
    })?;
    bar.finish_and_clear();
    let mut runner = model::PolicyRunner::load(&ckpt)?;
    // The z → style map and the calibration of the axis the reasoner will use.
    let s = sweep::run_sweep(&mut runner, 11, args.seed, false)?;
    eval::sweep::save(&ckpt, &s)?;
    let mut runner = model::PolicyRunner::load(&ckpt)?;
    let l = runner.meta.latents.clone();
    outln!(
        "   {} epochs in {:.1} s; z range [{:.3}, {:.3}] (z_min ↔ {}, z_max ↔ {})",
        summary.epochs_done,
        summary.seconds,
        l.z_min,
        l.z_max,
        l.z_min_label,
        l.z_max_label
    );
    outln!("\n3. closed-loop rollouts: the demonstrated styles' z, and z values between them");
    outln!("{:>9}  {:<22} {:>12} {:>16}", "z", "asked for", "achieved m", "normal force N");
    let mut env = eval::env_for(&runner.meta.config.task, 0.0)?;
    let mut rows: Vec<(f64, String)> =
        l.styles.iter().map(|s| (s.mean_z[0], format!("demonstrated {:.3} m", s.style_value))).collect();
    for w in l.styles.windows(2) {
        rows.push(((w[0].mean_z[0] + w[1].mean_z[0]) / 2.0, "between two styles".into()));
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (z, what) in rows {
        let r = eval::rollout(&mut runner, env.as_mut(), &[z], args.seed, false)?;
        let achieved = r.achieved_style.map(|v| format!("{v:.4}")).unwrap_or_else(|| "no sweep".into());
        outln!("{z:>9.4}  {what:<22} {achieved:>12} {:>16.3}", r.mean_tactile_normal);
    }
    outln!("\n4. a conversation with the built-in reasoner (it sees only the range and the two end labels)");
    let ctx = eval::experiment::style_context(
        &runner.meta,
        &reason::Labels::builtin(),
        eval::experiment::CalibrationChoice::Auto,
    )?;
    outln!("   z_min = \"{}\", z_max = \"{}\"", ctx.label_min, ctx.label_max);
    let mut conv = reason::Conversation::new(ctx);
    let reasoner = reason::BuiltinReasoner::default();
    outln!("{:<36} {:>9} {:<9} {:>12} {:>16}", "prompt", "z", "kind", "achieved m", "normal force N");
    let mut achieved = Vec::new();
    for prompt in DEMO_CONVERSATION {
        let d = conv.ask(&reasoner, prompt);
        let r = eval::rollout(&mut runner, env.as_mut(), &[d.z], args.seed, false)?;
        let a = r.achieved_style.map(|v| format!("{v:.4}")).unwrap_or_else(|| "no sweep".into());
        outln!("{prompt:<36} {:>9.4} {:<9} {a:>12} {:>16.3}", d.z, d.kind.name(), r.mean_tactile_normal);
        achieved.push(r.achieved_style.unwrap_or(f64::NAN));
    }
    let fig_dir = args.out.join("figures");
    std::fs::create_dir_all(&fig_dir).with_context(|| format!("creating {}", fig_dir.display()))?;
    let curve =
        eval::figures::Curve { label: "achieved grasp height".into(), se: vec![0.0; achieved.len()], mean: achieved };
    let mut files = eval::figures::relative(
        &fig_dir.join("conversation"),
        "demo conversation: achieved style after each prompt",
        "grasp height above the table (m)",
        &[curve],
    )?;
    let points: Vec<eval::figures::Point> = l
        .demos
        .iter()
        .map(|d| eval::figures::Point { x: d.style_value, y: d.z[0], group: "training demonstrations".into() })
        .collect();
    files.extend(eval::figures::scatter(
        &fig_dir.join("latent"),
        "learned latent z of each demonstration",
        "demonstrated wiping height (m)",
        "z",
        &points,
    )?);
    outln!(
        "\ndone in {:.1} s; dataset {}, checkpoint {}, figures {}",
        t0.elapsed().as_secs_f64(),
        data_dir.display(),
        ckpt.display(),
        files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", ")
    );
    outln!("next: tacstyle chat --checkpoint {}", ckpt.display());
    Ok(())
}

/// The demo's scripted conversation: absolute and relative prompts.
const DEMO_CONVERSATION: [&str; 6] = [
    "wipe firmly",
    "a bit more gently than before",
    "even more gently",
    "wipe as lightly as you can",
    "a little firmer than that",
    "now use moderate pressure",
];

pub(crate) fn set_threads(n: usize) -> Result<()> {
    if n == 0 {
        bail!("--threads must be at least 1");
    }
    // More threads than cores only adds switching (10⁵ threads took 49 s for a 1-s job).
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let n = if n > cores {
        tracing::warn!("--threads {n}: this machine has {cores} cores, using {cores}");
        cores
    } else {
        n
    };
    // A second call (tests in one process) keeps the first pool; that is fine.
    let _ = rayon::ThreadPoolBuilder::new().num_threads(n).build_global();
    Ok(())
}

fn train_cmd(args: TrainArgs) -> Result<()> {
    set_threads(args.threads)?;
    if args.stop_after == Some(0) {
        bail!("--stop-after must be at least 1 epoch");
    }
    // The output is checked before any work (and again, atomically with the training, by it).
    if args.out.exists() && !args.out.is_dir() {
        bail!("--out {}: exists and is not a folder", args.out.display());
    }
    if !args.resume && !args.overwrite {
        model::train::prepare_output(&args.out, false, false)?;
    }
    if args.resume && !args.out.join(model::checkpoint::STATE_FILE).is_file() {
        outln!("{}: no checkpoint to resume yet, training from the start", args.out.display());
    }
    if let Some(p) = &args.log_json {
        if p.is_dir() {
            bail!("--log-json {}: is a folder", p.display());
        }
    }
    let mut preset = model::Preset::load(&args.preset)?;
    if let Some(e) = args.epochs {
        preset.train.epochs = e;
    }
    if let Some(l) = args.lambda {
        if args.method != model::Method::Ours {
            bail!("--lambda is for --method ours (ours-p and the baselines use λ = 0)");
        }
        preset.train.lambda_prop = l;
        preset.validate()?;
    }
    if args.sweep_points == 1 || args.sweep_points == 2 {
        bail!("--sweep-points must be 0 (no sweep) or at least 3");
    }
    let ds = data::Dataset::read(&args.data)?;
    let text = match (args.method, args.labels) {
        (model::Method::Baseline, Some(k)) => {
            let labels = match &args.label_file {
                Some(p) => reason::Labels::read(p)?,
                None => reason::Labels::builtin(),
            };
            let encoder = text::TextEncoder::load(&text::resolve_dir(args.text_encoder.as_deref())?)?;
            Some(eval::baseline::text_training(&ds, &labels, k, &encoder)?)
        }
        (model::Method::Baseline, None) => bail!("--method baseline needs --labels 5|3|2"),
        (_, Some(_)) => bail!("--labels is only for --method baseline"),
        (_, None) => None,
    };
    let opts = model::TrainOptions {
        method: args.method,
        seed: args.seed,
        resume: args.resume,
        stop_after: args.stop_after,
        overwrite: args.overwrite,
        text,
    };
    let bar = progress(preset.train.epochs, "training");
    let mut log_file = match &args.log_json {
        Some(p) => Some(std::io::BufWriter::new(
            std::fs::File::create(p).with_context(|| format!("creating {}", p.display()))?,
        )),
        None => None,
    };
    let mut log_error = None;
    let summary = model::train(&ds, &args.data, &preset, &opts, &args.out, |log| {
        bar.set_position(log.epoch as u64);
        bar.set_message(format!("loss {:.4} bc {:.4} prop {:.4} β {:.3}", log.loss, log.bc, log.prop, log.beta));
        if let Some(f) = log_file.as_mut() {
            use std::io::Write;
            let line = serde_json::to_string(log).unwrap_or_default();
            if let Err(e) = writeln!(f, "{line}").and_then(|_| f.flush()) {
                log_error = Some(e);
            }
        }
    })?;
    bar.finish_and_clear();
    if let Some(e) = log_error {
        bail!("writing the JSON log: {e}");
    }
    if !summary.finished {
        outln!("stopped after {} epochs; continue with --resume", summary.epochs_done);
        return Ok(());
    }
    let meta = model::CheckpointMeta::load(&args.out)?;
    if let Some(t) = &meta.config.text {
        outln!(
            "trained baseline ({} labelled styles, {}) for {} epochs in {:.1} s → {}",
            t.labels,
            t.encoder,
            summary.epochs_done,
            summary.seconds,
            args.out.display()
        );
        for s in &t.labelled {
            outln!("  style {:.3}: {}", s.style_value, s.labels.join(" | "));
        }
        return Ok(());
    }
    let l = &meta.latents;
    outln!(
        "trained {} ({}) for {} epochs in {:.1} s → {}",
        meta.config.method.name(),
        args.preset,
        summary.epochs_done,
        summary.seconds,
        args.out.display()
    );
    if let Some(last) = &summary.last {
        outln!("final loss {:.5} (bc {:.5}, prop {:.5}, β {:.3})", last.loss, last.bc, last.prop, last.beta);
    }
    outln!(
        "λ {} (paper units; {:.4} in ours, BC scale {:.3e})",
        meta.config.lambda_prop,
        meta.config.lambda_prop_internal,
        meta.config.bc_scale
    );
    outln!("z range [{:.4}, {:.4}]: z_min ↔ {}, z_max ↔ {}", l.z_min, l.z_max, l.z_min_label, l.z_max_label);
    for s in &l.styles {
        outln!("  {:<18} mean z {:.4}", s.style_label, s.mean_z[0]);
    }
    if args.sweep_points > 0 {
        let mut runner = model::PolicyRunner::load(&args.out)?;
        let s = sweep::run_sweep(&mut runner, args.sweep_points, 0, !args.no_sweep_check)?;
        eval::sweep::save(&args.out, &s)?;
        outln!("sweep ({} points, stored in sweep.json; calibration in latents.json):", args.sweep_points);
        crate::ui::out_text(&eval::sweep::format_sweep(&s))?;
    }
    Ok(())
}

fn parse_z(text: &str) -> Result<Vec<f64>> {
    let z: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>().with_context(|| format!("--z: '{v}' is not a number")))
        .collect::<Result<_>>()?;
    if let Some(v) = z.iter().find(|v| !v.is_finite()) {
        bail!("--z: {v} is not finite");
    }
    Ok(z)
}

fn rollout_cmd(args: RolloutArgs) -> Result<()> {
    set_threads(1)?;
    let z = parse_z(&args.z)?;
    let mut runner = model::PolicyRunner::load_with(&args.checkpoint, args.kernel_weights)?;
    let mut env = eval::env_for(&runner.meta.config.task, args.start_noise)?;
    let result = eval::rollout(&mut runner, env.as_mut(), &z, args.seed, args.out.is_some())?;
    if let Some(path) = &args.out {
        let text = serde_json::to_string_pretty(&result)?;
        model::checkpoint::write_atomic(path, text.as_bytes())?;
    }
    let (lo, hi) = (runner.meta.latents.z_min, runner.meta.latents.z_max);
    let in_range = z[0] >= lo && z[0] <= hi;
    if args.json {
        let mut v = serde_json::to_value(&result)?;
        if let Some(o) = v.as_object_mut() {
            o.remove("frames");
            o.insert("z_min".into(), lo.into());
            o.insert("z_max".into(), hi.into());
            o.insert("z_in_range".into(), in_range.into());
            o.insert("kernel_weights".into(), args.kernel_weights.to_string().into());
        }
        outln!("{}", serde_json::to_string(&v)?);
        return Ok(());
    }
    if !in_range {
        eprintln!("warning: z = {} is outside the trained range [{lo:.4}, {hi:.4}]", z[0]);
    }
    match result.achieved_style {
        Some(s) => outln!("achieved style {s:.4} {} with z = {:?} ({} steps)", result.style_unit, z, result.steps),
        None => outln!("no style measured: the rollout never reached the sweep ({} steps)", result.steps),
    }
    let task: sim::Task = runner.meta.config.task.parse().map_err(|e: String| anyhow::anyhow!(e))?;
    outln!(
        "tactile: {} {:.3} N, max {:.3} N, means per channel {:?} N",
        task.tactile_summary_name().trim_end_matches(" (N)"),
        result.mean_tactile_normal,
        result.max_tactile_normal,
        result.mean_tactile.iter().map(|v| (v * 1000.0).round() / 1000.0).collect::<Vec<_>>()
    );
    if let Some(p) = &args.out {
        outln!("trajectory written to {}", p.display());
    }
    Ok(())
}

fn bench_text(dir: Option<&Path>, reps: usize, json: bool) -> Result<()> {
    let reps = reps.max(1);
    let t0 = Instant::now();
    let encoder = text::TextEncoder::load(&text::resolve_dir(dir)?)?;
    let load_s = t0.elapsed().as_secs_f64();
    let labels = reason::Labels::builtin();
    let texts: Vec<&str> = labels.lines.iter().map(|l| l.label.as_str()).collect();
    encoder.embed(texts[0])?; // warm-up
    let t0 = Instant::now();
    for _ in 0..reps {
        for t in &texts {
            encoder.embed(t)?;
        }
    }
    let n = reps * texts.len();
    let ms = t0.elapsed().as_secs_f64() * 1000.0 / n as f64;
    let mean_tokens = texts.iter().map(|t| encoder.token_ids(t).map(|ids| ids.len()).unwrap_or(0)).sum::<usize>()
        as f64
        / texts.len() as f64;
    if json {
        outln!(
            "{}",
            serde_json::json!({"encoder": encoder.name(), "load_s": load_s, "sentences": texts.len(), "reps": reps,
                "mean_tokens": mean_tokens, "ms_per_embedding": ms, "threads": 1})
        );
    } else {
        outln!("{}: loaded in {load_s:.2} s", encoder.name());
        outln!("  {ms:.2} ms per embedding ({n} embeddings of the shipped labels, {mean_tokens:.1} tokens each, one thread)");
    }
    Ok(())
}

fn bench_train(preset_name: &str, json: bool, reps: usize, control_only: bool) -> Result<()> {
    let reps = reps.max(1);
    let preset = model::Preset::load(preset_name)?;
    let b = model::bench::Bench::new(&preset, 7, 3, 0)?;
    let mut train_ms = serde_json::Map::new();
    for t in [89usize, 200].into_iter().filter(|_| !control_only) {
        let ms = b.train_step_ms(t, preset.train.batch_size, reps)?;
        train_ms.insert(t.to_string(), ms.into());
    }
    let c = b.control_step_ms(110, reps)?;
    let (cached, full) = (c.cached, c.full);
    if json {
        outln!(
            "{}",
            serde_json::json!({
                "preset": preset_name,
                "threads": 1,
                "batch": preset.train.batch_size,
                "train_step_ms": train_ms,
                "control_step_ms": {
                    "cached": cached,
                    "cached_f16_weights": c.cached_f16,
                    "cached_i8_weights": c.cached_i8,
                    "full_110": full,
                    "weight_stream_floor": c.stream,
                },
                "control_step_weight_bytes": c.weight_bytes,
                "control_step_weight_bytes_f16": c.weight_bytes_f16,
                "control_step_weight_bytes_i8": c.weight_bytes_i8,
            })
        );
    } else {
        let m = &preset.model;
        outln!(
            "{preset_name} preset (d_model {}, {} layers, {} heads, FF {}, GRU {}), one thread:",
            m.d_model,
            m.n_layers,
            m.n_heads,
            m.d_ff,
            m.gru_hidden
        );
        for (t, ms) in &train_ms {
            outln!(
                "  train step, batch {} at T = {t}: {:.1} ms",
                preset.train.batch_size,
                ms.as_f64().unwrap_or(f64::NAN)
            );
        }
        outln!("  control step at 110 steps of history: cached {cached:.3} ms, full recompute {full:.1} ms");
        outln!(
            "  cached with half-precision weights ({:.1} MB): {:.3} ms",
            c.weight_bytes_f16 as f64 / 1e6,
            c.cached_f16
        );
        outln!("  cached with 8-bit weights ({:.1} MB): {:.3} ms", c.weight_bytes_i8 as f64 / 1e6, c.cached_i8);
        outln!(
            "  reading the step's {:.1} MB of weights once: {:.3} ms (the floor of a batch-1 step)",
            c.weight_bytes as f64 / 1e6,
            c.stream
        );
    }
    Ok(())
}
