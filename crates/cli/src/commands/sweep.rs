//! `tacstyle sweep`: the z → style map of a checkpoint and its label-free calibration.

use crate::ui::outln;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

#[derive(Args)]
pub struct SweepArgs {
    #[arg(long)]
    pub checkpoint: PathBuf,
    /// Points of the even z grid over [z_min, z_max].
    #[arg(long, default_value_t = 11)]
    pub points: usize,
    /// Environment seed of every rollout (of the first at each point, with `--rollouts`).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Rollouts per point, from starts jittered by `--start-noise`; the point's style is their
    /// mean (one episode of a closed loop in contact is one draw of the style a z gives).
    #[arg(long, default_value_t = 1)]
    pub rollouts: usize,
    /// With `--rollouts` above 1: uniform noise (± m) on the start position of each rollout.
    #[arg(long, default_value_t = eval::START_NOISE)]
    pub start_noise: f64,
    /// Skip the rollouts at the calibrated z of even positions (half the time).
    #[arg(long)]
    pub no_check: bool,
    /// Store the result in the checkpoint: `sweep.json`, and the calibration in `latents.json`.
    #[arg(long)]
    pub save: bool,
    /// One JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Sweep options for one-style or per-axis sweeps: `rollouts` per point, jittered by
/// `start_noise` (± m) when there are several (checked here, before any training or rollout).
pub fn sweep_options(
    points: usize,
    seed: u64,
    rollouts: usize,
    start_noise: f64,
    check: bool,
) -> Result<eval::sweep::SweepOptions> {
    if rollouts == 0 {
        anyhow::bail!("a sweep needs at least one rollout per point");
    }
    if !(start_noise.is_finite() && (0.0..=sim::MAX_START_NOISE).contains(&start_noise)) {
        anyhow::bail!("the start noise must be in [0, {}] m, got {start_noise}", sim::MAX_START_NOISE);
    }
    let start_noise = if rollouts > 1 { start_noise } else { 0.0 };
    Ok(eval::sweep::SweepOptions { points, seed, rollouts, start_noise, check_calibration: check, axis: None })
}

/// Sweeps a loaded checkpoint; `train` calls this too.
pub fn run_sweep(runner: &mut model::PolicyRunner, opts: &eval::sweep::SweepOptions) -> Result<eval::sweep::Sweep> {
    run_sweep_axis(runner, opts, None)
}

/// The sweep along one named axis of a latent over several styles (`None`: the first).
pub fn run_sweep_axis(
    runner: &mut model::PolicyRunner,
    opts: &eval::sweep::SweepOptions,
    axis: Option<usize>,
) -> Result<eval::sweep::Sweep> {
    // The environment's start noise is the one the options report.
    let mut env = eval::env_for(runner.meta.config.task, opts.start_noise)?;
    Ok(eval::sweep::sweep(runner, env.as_mut(), &eval::sweep::SweepOptions { axis, ..*opts })?)
}

/// Every axis's sweep of a latent over several named styles, each saved when `save`.
pub fn sweep_axes(
    runner: &mut model::PolicyRunner,
    dir: &std::path::Path,
    opts: &eval::sweep::SweepOptions,
    save: bool,
) -> Result<Vec<eval::sweep::Sweep>> {
    let n = runner.meta.latents.axes.len();
    let mut out = Vec::with_capacity(n);
    for a in 0..n {
        let s = run_sweep_axis(runner, opts, Some(a))?;
        if save {
            eval::sweep::save(dir, &s)?;
        }
        out.push(s);
    }
    Ok(out)
}

pub fn sweep(args: SweepArgs) -> Result<()> {
    super::set_threads(1)?;
    let opts = sweep_options(args.points, args.seed, args.rollouts, args.start_noise, !args.no_check)?;
    let mut runner = model::PolicyRunner::load(&args.checkpoint)?;
    if !runner.meta.latents.axes.is_empty() {
        // A latent over several named styles: one sweep per axis, the others at their middle.
        let all = sweep_axes(&mut runner, &args.checkpoint, &opts, args.save)?;
        if args.json {
            outln!("{}", serde_json::to_string_pretty(&all)?);
        } else {
            for s in &all {
                outln!("axis {}:", s.axis.as_deref().unwrap_or("-"));
                crate::ui::out_text(&eval::sweep::format_sweep(s))?;
            }
        }
        return Ok(());
    }
    let s = run_sweep(&mut runner, &opts)?;
    if args.save {
        eval::sweep::save(&args.checkpoint, &s)?;
    }
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&s)?);
    } else {
        crate::ui::out_text(&eval::sweep::format_sweep(&s))?;
        if args.save {
            outln!("saved to {}", args.checkpoint.join(model::SWEEP_FILE).display());
        }
    }
    Ok(())
}

/// `tacstyle inspect CKPT`: training, latent range, calibration and the stored sweep.
pub fn inspect_checkpoint(dir: &std::path::Path, json: bool) -> Result<()> {
    let meta = model::CheckpointMeta::load(dir)?;
    let sweep = eval::sweep::load(dir)?;
    let c = &meta.config;
    let l = &meta.latents;
    if json {
        let out = serde_json::json!({
            "checkpoint": dir.display().to_string(),
            "task": base::task_name(c.task),
            "method": c.method.name(),
            "seed": c.seed,
            "epochs": c.preset.train.epochs,
            "lambda_prop": c.lambda_prop,
            "lambda_prop_internal": c.lambda_prop_internal,
            "bc_scale": c.bc_scale,
            "dataset_episodes": c.dataset_episodes,
            "features": c.features,
            "z_min": l.z_min,
            "z_max": l.z_max,
            "z_min_label": l.z_min_label,
            "z_max_label": l.z_max_label,
            "beta": l.beta,
            "styles": l.styles,
            "calibration": l.calibration,
            "sweep": sweep,
            "axes": l.axes,
        });
        outln!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    outln!(
        "{}: {} on {} ({} episodes), seed {}, {} epochs, λ {} (paper units; {:.4} internal)",
        dir.display(),
        c.method.name(),
        match c.task {
            Some(_) => base::task_name(c.task).to_string(),
            None => "a dataset of no simulated task".to_string(),
        },
        c.dataset_episodes,
        c.seed,
        c.preset.train.epochs,
        c.lambda_prop,
        c.lambda_prop_internal
    );
    outln!(
        "reads {} [{}] and {}; learns {}",
        c.features.state,
        c.state_dim,
        match &c.features.tactile {
            Some(t) => format!("{t} [{}]", c.tactile_dim),
            None => "no tactile readings".to_string(),
        },
        c.features.action.describe()
    );
    if c.text.is_some() {
        outln!("text-conditioned baseline: no style latent");
        return Ok(());
    }
    outln!(
        "z range [{:.4}, {:.4}]: z_min ↔ {}, z_max ↔ {}; β {:.4}",
        l.z_min,
        l.z_max,
        l.z_min_label,
        l.z_max_label,
        l.beta
    );
    for s in &l.styles {
        outln!("  {:<18} style {:.4} mean z {:.4}", s.style_label, s.style_value, s.mean_z[0]);
    }
    for a in &l.axes {
        outln!(
            "{}; {}",
            describe_axis(a),
            a.calibration.as_ref().map_or("no calibration".to_string(), |c| format!("calibration: {}", c.method))
        );
    }
    match &l.calibration {
        Some(cal) => outln!("calibration: {}", cal.method),
        None => outln!("calibration: none (reasoners use the range linearly; `tacstyle sweep --save` adds one)"),
    }
    match &sweep {
        Some(s) => crate::ui::out_text(&eval::sweep::format_sweep(s))?,
        None => outln!("no sweep.json"),
    }
    Ok(())
}

/// One line on a named style axis of a latent over several styles.
pub fn describe_axis(a: &model::LatentAxis) -> String {
    format!(
        "axis {} (z[{}]) range [{:.4}, {:.4}]: z_min ↔ {}, z_max ↔ {}; β {:.4}",
        a.name, a.dim, a.z_min, a.z_max, a.z_min_label, a.z_max_label, a.beta
    )
}
