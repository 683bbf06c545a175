//! `tacstyle rollout`: one closed-loop rollout of a checkpoint at a given z.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use crate::ui::outln;

#[derive(Args)]
pub(crate) struct RolloutArgs {
    #[arg(long)]
    pub checkpoint: PathBuf,
    /// Style latent (comma-separated for a multi-dimensional latent).
    #[arg(long, allow_hyphen_values = true)]
    pub z: String,
    /// Environment seed (it matters with --start-noise).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Perturb the start position uniformly by up to this many metres per axis, from --seed.
    #[arg(long, default_value_t = 0.0)]
    pub start_noise: f64,
    /// Write the trajectory (every frame) as JSON.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// One JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// How the policy kernel stores its per-step weights: `f32`, `f16` (half the bytes per
    /// control step, weights rounded to 11 significant bits) or `i8` (a quarter, 8-bit integers
    /// with one scale per output column).
    #[arg(long, default_value = "f32")]
    pub kernel_weights: model::WeightPrecision,
}

pub(crate) fn parse_z(text: &str) -> Result<Vec<f64>> {
    let z: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>().with_context(|| format!("--z: '{v}' is not a number")))
        .collect::<Result<_>>()?;
    if let Some(v) = z.iter().find(|v| !v.is_finite()) {
        bail!("--z: {v} is not finite");
    }
    Ok(z)
}

pub(crate) fn run(args: RolloutArgs) -> Result<()> {
    if let Some(p) = &args.out {
        super::check_output_file(p, "--out")?;
    }
    super::set_threads(1)?;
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
