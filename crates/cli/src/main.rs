//! `tacstyle`, the command-line front end: argument parsing, progress bars, logging and the wiring
//! between the crates. It holds no domain logic of its own.

mod commands;
mod ui;

use std::io::Write;
use std::path::PathBuf;

use anyhow::Result;
use clap::{Parser, Subcommand};

use commands::{bench, demos, inspect, language, reproduce, rollout, serve, sweep, tour, train};

#[derive(Parser)]
#[command(name = "tacstyle", version, about = "Tune how a tactile robot policy does its task, in plain language")]
struct Cli {
    /// Log level filter (also RUST_LOG), e.g. info, debug; default `warn` (`info` for `serve`:
    /// one line per connection and per refused request).
    #[arg(long, global = true)]
    log: Option<String>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The tour: demonstrations, training, closed-loop rollouts at several styles, a scripted
    /// conversation with the built-in reasoner, figures (also `tacstyle tour`).
    #[command(visible_alias = "tour")]
    Demo(tour::DemoArgs),
    /// Generate scripted demonstrations of a task as a LeRobot v3 dataset.
    Demos {
        #[command(subcommand)]
        task: demos::DemosTask,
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
    Train(train::TrainArgs),
    /// Run a trained policy in closed loop with style z and measure the style it achieves.
    Rollout(rollout::RolloutArgs),
    /// Roll out an even z grid: the z → style map (monotone? linear?) and the label-free
    /// calibration of the style axis.
    Sweep(sweep::SweepArgs),
    /// Ask a reasoner for the style z of one prompt.
    Ask(language::AskArgs),
    /// Interactive loop: prompt → decision → closed-loop rollout → one line; saved as JSON lines.
    Chat(language::ChatArgs),
    /// Evaluate a checkpoint on a prompt set: decide, roll out, measure the style error.
    Eval(language::EvalArgs),
    /// Serve the policy and the language loop over openpi's websocket protocol (a robot process
    /// connects with `openpi-client`), with /healthz, /metadata and POST /style.
    Serve(serve::ServeArgs),
    /// The paper's experiments: per seed, demonstrations, Ours, Ours−P and the baselines,
    /// evaluated on the prompt corpus; results.json, report.md and figures. Resumable.
    Reproduce(reproduce::ReproduceArgs),
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: bench::BenchWhat,
    },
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
        .or_else(|_| {
            let default = if matches!(cli.command, Command::Serve(_)) { "info" } else { "warn" };
            tracing_subscriber::EnvFilter::try_new(cli.log.as_deref().unwrap_or(default))
        })
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    let ansi = std::io::IsTerminal::is_terminal(&std::io::stderr());
    tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).with_ansi(ansi).init();
    if let Err(e) = run(cli.command) {
        if e.downcast_ref::<ui::StdoutClosed>().is_some() {
            // The reader of our output went away (`| head`): nothing left to say, not a failure.
            std::process::exit(0);
        }
        let _ = writeln!(std::io::stderr(), "error: {}", ui::error_chain(&e));
        std::process::exit(1);
    }
}

fn run(command: Command) -> Result<()> {
    match command {
        Command::Demo(args) => tour::run(args),
        Command::Demos { task } => demos::run(task),
        Command::Inspect { dir, json } => inspect::run(&dir, json),
        Command::Bench { what } => bench::run(what),
        Command::Train(args) => train::run(args),
        Command::Rollout(args) => rollout::run(args),
        Command::Sweep(args) => sweep::sweep(args),
        Command::Ask(args) => language::ask(args),
        Command::Chat(args) => language::chat(args),
        Command::Eval(args) => language::eval_cmd(args),
        Command::Serve(args) => serve::run(args),
        Command::Reproduce(args) => reproduce::reproduce(args),
    }
}
