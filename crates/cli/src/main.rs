//! `tacstyle`, the command-line front end: argument parsing, progress bars, logging and the wiring
//! between the crates. It holds no domain logic of its own.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use sim::{WipeDemoConfig, WipeDemonstrator, WipeEnv, WipeSceneConfig};

#[derive(Parser)]
#[command(
    name = "tacstyle",
    version,
    about = "Tune how a tactile robot policy does its task, in plain language"
)]
struct Cli {
    /// Log level filter (also RUST_LOG), e.g. info, debug.
    #[arg(long, global = true, default_value = "warn")]
    log: String,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate styled demonstrations and print their summary (the current main job).
    Demo(DemoArgs),
    /// Generate scripted demonstrations of a task as a LeRobot v3 dataset.
    Demos {
        #[command(subcommand)]
        task: DemosTask,
    },
    /// Print the episodes, styles, lengths and per-style tactile means of a dataset.
    Inspect {
        /// Dataset folder.
        dir: PathBuf,
        /// One JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: BenchWhat,
    },
}

#[derive(Subcommand)]
enum DemosTask {
    /// The wiping task: five heights, six demonstrations each by default.
    Wipe(WipeDemosArgs),
}

#[derive(Args)]
struct WipeDemosArgs {
    /// Output dataset folder.
    #[arg(long)]
    out: PathBuf,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Demonstrations per style (default from the config: 6).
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
struct DemoArgs {
    /// Where the demo writes its dataset.
    #[arg(long, default_value = "out/demo")]
    out: PathBuf,
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(Subcommand)]
enum BenchWhat {
    /// Physics steps per second of the whole wiping scene (arm + cloth + table) while wiping.
    Sim {
        /// Demonstrations per height to time.
        #[arg(long, default_value_t = 2)]
        per_style: usize,
        #[arg(long)]
        json: bool,
    },
}

/// `[scene]` and `[demo]` of a wiping config file.
#[derive(Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct WipeConfigFile {
    scene: WipeSceneConfig,
    demo: WipeDemoConfig,
}

fn load_wipe_config(path: Option<&Path>) -> Result<WipeConfigFile> {
    let Some(path) = path else {
        return Ok(WipeConfigFile::default());
    };
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading config {}", path.display()))?;
    toml::from_str(&text).with_context(|| format!("parsing config {}", path.display()))
}

fn progress(total: usize, what: &str) -> ProgressBar {
    let bar = ProgressBar::new(total as u64);
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {msg} ({elapsed})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(what.to_string());
    bar
}

fn generate_wipe(
    cfg: &WipeConfigFile,
    seed: u64,
    out: &Path,
    overwrite: bool,
) -> Result<data::Dataset> {
    let demonstrator = WipeDemonstrator::new(cfg.demo.clone());
    let total = cfg.demo.heights.len() * cfg.demo.per_style;
    let bar = progress(total, "demonstrations");
    let t0 = Instant::now();
    let recordings =
        demonstrator.generate(&cfg.scene, seed, |done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    tracing::info!(
        episodes = recordings.len(),
        seconds = t0.elapsed().as_secs_f64(),
        "generated"
    );
    let dataset = data::dataset_from_recordings(&recordings, seed)?;
    dataset
        .write(out, overwrite)
        .with_context(|| format!("writing dataset {}", out.display()))?;
    Ok(dataset)
}

/// Per-style summary rows: style value, label, episodes, mean length, mean measured style, mean
/// tactile normal force over the sweep.
#[derive(Serialize)]
struct StyleSummary {
    style_value: f64,
    label: String,
    episodes: usize,
    mean_length: f64,
    mean_measured_style: f64,
    mean_tactile_normal_sweep: f64,
    mean_tactile_normal_episode: f64,
}

fn summarize(ds: &data::Dataset) -> Vec<StyleSummary> {
    let mut styles: Vec<f64> = Vec::new();
    for e in &ds.episodes {
        if !styles.contains(&e.style_value) {
            styles.push(e.style_value);
        }
    }
    styles.sort_by(f64::total_cmp);
    styles
        .iter()
        .map(|&s| {
            let eps: Vec<&data::Episode> =
                ds.episodes.iter().filter(|e| e.style_value == s).collect();
            let n = eps.len() as f64;
            let sweep = |e: &data::Episode| e.mean_tactile(0, &e.sweep_frames(0.01));
            StyleSummary {
                style_value: s,
                label: eps[0].style_label.clone(),
                episodes: eps.len(),
                mean_length: eps.iter().map(|e| e.len() as f64).sum::<f64>() / n,
                mean_measured_style: eps.iter().map(|e| e.style_measured).sum::<f64>() / n,
                mean_tactile_normal_sweep: eps.iter().map(|e| sweep(e)).sum::<f64>() / n,
                mean_tactile_normal_episode: eps
                    .iter()
                    .map(|e| e.mean_tactile(0, &[]))
                    .sum::<f64>()
                    / n,
            }
        })
        .collect()
}

fn print_summary(ds: &data::Dataset, dir: &Path) {
    println!(
        "{}: task {}, {} episodes, {} frames at {} Hz, style unit {}",
        dir.display(),
        ds.meta.task,
        ds.episodes.len(),
        ds.total_frames(),
        ds.fps,
        ds.meta.style_unit
    );
    println!(
        "{:>8}  {:<18} {:>4} {:>7} {:>10} {:>14} {:>14}",
        "style", "label", "eps", "length", "measured", "normal sweep N", "normal all N"
    );
    for s in summarize(ds) {
        println!(
            "{:>8.3}  {:<18} {:>4} {:>7.1} {:>10.4} {:>14.3} {:>14.3}",
            s.style_value,
            s.label,
            s.episodes,
            s.mean_length,
            s.mean_measured_style,
            s.mean_tactile_normal_sweep,
            s.mean_tactile_normal_episode
        );
    }
}

fn inspect(dir: &Path, json: bool) -> Result<()> {
    let ds = data::Dataset::read(dir)?;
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
                    "mean_tactile_normal_sweep": e.mean_tactile(0, &e.sweep_frames(0.01)),
                })
            })
            .collect();
        let out = serde_json::json!({
            "task": ds.meta.task,
            "fps": ds.fps,
            "total_episodes": ds.episodes.len(),
            "total_frames": ds.total_frames(),
            "styles": summarize(&ds),
            "episodes": episodes,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    print_summary(&ds, dir);
    println!();
    println!(
        "{:>4} {:>8} {:>7} {:>10} {:>14}",
        "ep", "style", "length", "measured", "normal sweep N"
    );
    for e in &ds.episodes {
        println!(
            "{:>4} {:>8.3} {:>7} {:>10.4} {:>14.3}",
            e.index,
            e.style_value,
            e.len(),
            e.style_measured,
            e.mean_tactile(0, &e.sweep_frames(0.01))
        );
    }
    Ok(())
}

fn bench_sim(per_style: usize, json: bool) -> Result<()> {
    if per_style == 0 {
        bail!("--per-style must be at least 1");
    }
    let scene = WipeSceneConfig::default();
    let demo = WipeDemoConfig {
        per_style,
        ..Default::default()
    };
    let demonstrator = WipeDemonstrator::new(demo.clone());
    let mut env = WipeEnv::new(scene.clone())?;
    let mut rows = Vec::new();
    let (s0, t0) = env.physics_counters();
    for (i, &h) in demo.heights.iter().enumerate() {
        let (a_steps, a_time) = env.physics_counters();
        for k in 0..per_style {
            demonstrator.demonstrate(
                &mut env,
                h,
                sim::derive_seed(0, (i * per_style + k) as u64),
            )?;
        }
        let (b_steps, b_time) = env.physics_counters();
        let steps = b_steps - a_steps;
        let secs = (b_time - a_time).as_secs_f64();
        rows.push((h, steps, secs));
    }
    let (s1, t1) = env.physics_counters();
    let total_steps = s1 - s0;
    let total_secs = (t1 - t0).as_secs_f64();
    let rate = total_steps as f64 / total_secs;
    if json {
        let per_height: Vec<serde_json::Value> = rows
            .iter()
            .map(|(h, s, t)| serde_json::json!({"height": h, "steps": s, "steps_per_s": *s as f64 / t}))
            .collect();
        println!(
            "{}",
            serde_json::json!({
                "scene": "wipe (arm + gripper + 5x5 flexcomp cloth + table)",
                "cloth_count": scene.cloth_count,
                "timestep": scene.timestep,
                "steps": total_steps,
                "seconds": total_secs,
                "steps_per_s": rate,
                "per_height": per_height,
            })
        );
    } else {
        println!(
            "wiping scene physics ({}x{} cloth, dt {} s), one thread:",
            scene.cloth_count, scene.cloth_count, scene.timestep
        );
        for (h, s, t) in &rows {
            println!(
                "  height {h:.3} m: {:>8.0} steps/s ({s} steps)",
                *s as f64 / t
            );
        }
        println!("  all: {rate:.0} steps/s over {total_steps} steps in {total_secs:.2} s");
    }
    Ok(())
}

fn main() {
    let cli = Cli::parse();
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .or_else(|_| tracing_subscriber::EnvFilter::try_new(&cli.log))
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .init();
    if let Err(e) = run(cli.command) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn run(command: Command) -> Result<()> {
    match command {
        Command::Demo(args) => {
            let t0 = Instant::now();
            let cfg = WipeConfigFile::default();
            println!("TacStyle demo: scripted wiping demonstrations in MuJoCo, written as a LeRobot v3 dataset.");
            let ds = generate_wipe(&cfg, args.seed, &args.out, true)?;
            print_summary(&ds, &args.out);
            println!(
                "done in {:.1} s; inspect again with: tacstyle inspect {}",
                t0.elapsed().as_secs_f64(),
                args.out.display()
            );
            Ok(())
        }
        Command::Demos {
            task: DemosTask::Wipe(args),
        } => {
            let mut cfg = load_wipe_config(args.config.as_deref())?;
            if let Some(k) = args.per_style {
                cfg.demo.per_style = k;
            }
            let ds = generate_wipe(&cfg, args.seed, &args.out, args.overwrite)?;
            print_summary(&ds, &args.out);
            Ok(())
        }
        Command::Inspect { dir, json } => inspect(&dir, json),
        Command::Bench {
            what: BenchWhat::Sim { per_style, json },
        } => bench_sim(per_style, json),
    }
}
