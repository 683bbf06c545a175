//! `tacstyle train`: the style encoder and policy on a dataset, then the checkpoint's sweep.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use crate::ui::{outln, progress};

#[derive(Args)]
pub(crate) struct TrainArgs {
    /// Dataset folder (LeRobot v3, from `tacstyle demos`).
    #[arg(long)]
    pub data: PathBuf,
    /// Checkpoint folder to write.
    #[arg(long)]
    pub out: PathBuf,
    /// `ours` (λ from the preset), `ours-p` (λ = 0) or `baseline` (style token from a frozen text
    /// embedding of each trajectory's preference label).
    #[arg(long, default_value = "ours")]
    pub method: model::Method,
    /// `baseline`: how many styles carry preference labels (2: the extremes, 3: + the middle, 5: all).
    #[arg(long)]
    pub labels: Option<usize>,
    /// `baseline`: preference labels (JSON lines {task, style, label}); default: the shipped crates/reason/prompts/labels.jsonl.
    #[arg(long)]
    pub label_file: Option<PathBuf>,
    /// `baseline`: Hugging Face text-encoder folder (default: $TACSTYLE_TEXT_ENCODER or
    /// .deps/text-encoder/all-MiniLM-L6-v2 from scripts/fetch_text_encoder.sh).
    #[arg(long)]
    pub text_encoder: Option<PathBuf>,
    /// `default`, `reference`, or a TOML file with [model] and [train].
    #[arg(long, default_value = "default")]
    pub preset: String,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Override the preset's number of epochs.
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Override the preset's λ of the proportionality loss (the paper's units; `ours` only).
    #[arg(long)]
    pub lambda: Option<f64>,
    /// Override the preset's target where no `--action-key` is given: `commanded` (the joint
    /// targets the demonstrator sent, where the dataset records them; the `default` preset's) or
    /// `next-state` (the next recorded state, the reference's).
    #[arg(long, value_enum)]
    pub target: Option<TargetArg>,
    /// After training a z-conditioned model, roll out this many even z points (and as many at
    /// the calibrated z) and store `sweep.json` and the calibration; 0 skips it.
    #[arg(long, default_value_t = 11)]
    pub sweep_points: usize,
    /// Skip the sweep's second half, the rollouts at the calibrated z of even positions (a check
    /// of the calibration, not needed to use it).
    #[arg(long)]
    pub no_sweep_check: bool,
    /// Rollouts per sweep point, from starts jittered by `--sweep-start-noise`: each point's
    /// style, and the trajectory the calibration reads, is their mean.
    #[arg(long, default_value_t = 1)]
    pub sweep_rollouts: usize,
    /// With `--sweep-rollouts` above 1: uniform noise (± m) on each rollout's start position.
    #[arg(long, default_value_t = eval::START_NOISE)]
    pub sweep_start_noise: f64,
    /// Continue an interrupted run in --out (a folder with no checkpoint yet starts from scratch).
    #[arg(long)]
    pub resume: bool,
    /// Replace a checkpoint already in --out (without it, that is an error).
    #[arg(long, conflicts_with = "resume")]
    pub overwrite: bool,
    /// Stop after this many epochs (checkpointed, resumable).
    #[arg(long)]
    pub stop_after: Option<usize>,
    /// Write one JSON line per epoch to this file.
    #[arg(long)]
    pub log_json: Option<PathBuf>,
    /// CPU threads (default 1).
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    #[command(flatten)]
    pub source: DatasetArgs,
}

/// How to read a dataset recorded elsewhere (lerobot's own writer, its edit tools): which
/// features, where each episode's style comes from, and which simulated task the frames belong to.
/// Datasets in our layout need none of it.
#[derive(clap::Args, Clone, Debug)]
pub struct DatasetArgs {
    /// The state feature.
    #[arg(long, default_value = data::STATE)]
    pub state_key: String,
    /// The tactile feature; `none` trains a policy without tactile tokens (it ignores the
    /// readings it is given when it runs).
    #[arg(long, default_value = data::TACTILE)]
    pub tactile_key: String,
    /// Learn from this recorded action feature (a vector of the state's size) instead of the
    /// steps between recorded states.
    #[arg(long)]
    pub action_key: Option<String>,
    /// What `--action-key` holds: `absolute` (the commanded state, lerobot's usual `action`) or
    /// `delta` (the step added to the state). The policy predicts the step either way.
    #[arg(long, value_enum, default_value = "absolute", requires = "action_key")]
    pub action_kind: ActionKind,
    /// Each episode's style: `columns` (our `style_value`/`style_label` episode columns) or `task`
    /// (each episode's task sentence is its style label; the latent orders the styles).
    #[arg(long, value_enum, default_value = "columns")]
    pub style_from: StyleFrom,
    /// Styles from a side file: CSV with a header naming `episode_index` and `style_value`
    /// and/or `style_label`, or JSON lines with those keys.
    #[arg(long, conflicts_with_all = ["style_column"])]
    pub style_file: Option<PathBuf>,
    /// Styles from a numeric column of the episodes files.
    #[arg(long)]
    pub style_column: Option<String>,
    /// The simulated task the frames belong to (`wipe`, `fold`), for the sweep, rollouts and
    /// evaluation; our datasets name it themselves.
    #[arg(long)]
    pub task: Option<sim::Task>,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TargetArg {
    Commanded,
    NextState,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionKind {
    Absolute,
    Delta,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum StyleFrom {
    Columns,
    Task,
}

impl DatasetArgs {
    /// Reads `dir` as these flags say.
    pub fn open(&self, dir: &std::path::Path) -> Result<data::Dataset> {
        let style = match (&self.style_file, &self.style_column, self.style_from) {
            (Some(f), _, _) => data::StyleSource::File(f.clone()),
            (None, Some(c), _) => data::StyleSource::Column(c.clone()),
            (None, None, StyleFrom::Task) => data::StyleSource::Task,
            (None, None, StyleFrom::Columns) => data::StyleSource::Columns,
        };
        let opts = data::ForeignOptions {
            state_key: self.state_key.clone(),
            tactile_key: (self.tactile_key != "none").then(|| self.tactile_key.clone()),
            style,
            action: match (&self.action_key, self.action_kind) {
                (None, _) => data::ActionSource::NextState,
                (Some(k), ActionKind::Absolute) => data::ActionSource::Absolute(k.clone()),
                (Some(k), ActionKind::Delta) => data::ActionSource::Delta(k.clone()),
            },
            task: self.task,
        };
        Ok(data::open(dir, &opts)?)
    }
}

pub(crate) fn run(args: TrainArgs) -> Result<()> {
    super::set_threads(args.threads)?;
    if args.stop_after == Some(0) {
        bail!("--stop-after must be at least 1 epoch");
    }
    // The output is checked before any work (and again, atomically with the training, by it).
    if args.out.exists() && !args.out.is_dir() {
        bail!("--out {}: exists and is not a folder", args.out.display());
    }
    if !args.resume && !args.overwrite {
        model::prepare_output(&args.out, false, false)?;
    }
    if args.resume && !args.out.join(model::STATE_FILE).is_file() {
        outln!("{}: no checkpoint to resume yet, training from the start", args.out.display());
    }
    if let Some(p) = &args.log_json {
        super::check_output_file(p, "--log-json")?;
    }
    let mut preset = model::Preset::load(&args.preset)?;
    if let Some(e) = args.epochs {
        preset.train.set_epochs(e);
    }
    if let Some(t) = args.target {
        preset.train.target = match t {
            TargetArg::Commanded => model::Target::Commanded,
            TargetArg::NextState => model::Target::NextState,
        };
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
    let sweep_opts = super::sweep::sweep_options(
        args.sweep_points,
        0,
        args.sweep_rollouts,
        args.sweep_start_noise,
        !args.no_sweep_check,
    )?;
    let ds = args.source.open(&args.data)?;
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
    let bar = progress(preset.train.epochs_for(ds.episodes.len()), "training");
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
    for a in &l.axes {
        outln!("{}", super::sweep::describe_axis(a));
    }
    if args.sweep_points > 0 && meta.config.task.is_none() {
        outln!("no sweep: the dataset names no simulated task (pass --task wipe|fold to roll out in one)");
    } else if args.sweep_points > 0 && !l.axes.is_empty() {
        let mut runner = model::PolicyRunner::load(&args.out)?;
        let all = super::sweep::sweep_axes(&mut runner, &args.out, &sweep_opts, true)?;
        for s in &all {
            let name = s.axis.as_deref().unwrap_or("-");
            outln!(
                "sweep of {name} ({} points, others at their middle; stored in {}, calibration in latents.json):",
                args.sweep_points,
                eval::sweep::axis_sweep_file(name)
            );
            crate::ui::out_text(&eval::sweep::format_sweep(s))?;
        }
    } else if args.sweep_points > 0 {
        let mut runner = model::PolicyRunner::load(&args.out)?;
        let s = super::sweep::run_sweep(&mut runner, &sweep_opts)?;
        eval::sweep::save(&args.out, &s)?;
        outln!("sweep ({} points, stored in sweep.json; calibration in latents.json):", args.sweep_points);
        crate::ui::out_text(&eval::sweep::format_sweep(&s))?;
    }
    Ok(())
}
