//! `tacstyle rollout`: one closed-loop rollout of a checkpoint at a given z.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use clap::Args;

use crate::ui::outln;

#[derive(Args)]
pub(crate) struct RolloutArgs {
    #[arg(long, required_unless_present = "remote", conflicts_with = "remote")]
    pub checkpoint: Option<PathBuf>,
    #[command(flatten)]
    pub remote: super::serve::RemoteArgs,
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

/// One named axis of the latent, as the checkpoint or the server's metadata gives it.
struct Axis {
    name: String,
    unit: String,
    z_min: f64,
    z_max: f64,
}

pub(crate) fn parse_z(text: &str) -> Result<Vec<f64>> {
    let z: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>().with_context(|| format!("--z: '{v}' is not a number")))
        .collect::<Result<_>>()?;
    if let Some(v) = z.iter().find(|v| !v.is_finite()) {
        bail!("--z: {v} is not finite");
    }
    // The policy computes in f32: a z past its range would reach it as infinity.
    if let Some(v) = z.iter().find(|v| !(**v as f32).is_finite()) {
        bail!("--z: {v} is too large for the policy (|z| must be below {:e})", f32::MAX);
    }
    Ok(z)
}

pub(crate) fn run(args: RolloutArgs) -> Result<()> {
    if let Some(p) = &args.out {
        super::check_output_file(p, "--out")?;
    }
    super::set_threads(1)?;
    let z = parse_z(&args.z)?;
    // The policy: a local checkpoint, or a server's (the scene runs here either way).
    let (mut local, mut remote) = (None, args.remote.connect()?);
    let (task, lo, hi, axes) = match &remote {
        Some(r) => {
            let m = &r.metadata;
            let task: Option<sim::Task> = m["task"].as_str().and_then(|t| t.parse().ok());
            let axes = m["style_axes"]
                .as_array()
                .map(|a| {
                    a.iter()
                        .map(|a| Axis {
                            name: a["name"].as_str().unwrap_or_default().to_string(),
                            unit: a["unit"].as_str().unwrap_or_default().to_string(),
                            z_min: a["z_min"].as_f64().unwrap_or(f64::NAN),
                            z_max: a["z_max"].as_f64().unwrap_or(f64::NAN),
                        })
                        .collect()
                })
                .unwrap_or_default();
            (task, m["z_min"].as_f64().unwrap_or(f64::NAN), m["z_max"].as_f64().unwrap_or(f64::NAN), axes)
        }
        None => {
            let Some(ck) = &args.checkpoint else { bail!("--checkpoint or --remote is needed") };
            let runner = model::PolicyRunner::load_with(ck, args.kernel_weights)?;
            let l = &runner.meta.latents;
            let axes = l
                .axes
                .iter()
                .map(|a| Axis { name: a.name.clone(), unit: a.unit.clone(), z_min: a.z_min, z_max: a.z_max })
                .collect();
            let l = (runner.meta.config.task, l.z_min, l.z_max, axes);
            local = Some(runner);
            l
        }
    };
    // A latent over several named styles: one value per axis, each axis's range and style.
    let axes: Vec<Axis> = axes;
    if !axes.is_empty() && z.len() != axes.len() {
        let names: Vec<&str> = axes.iter().map(|a| a.name.as_str()).collect();
        bail!(
            "--z has {} value(s); this checkpoint's latent has {} axes ({}): give one value per axis, comma-separated",
            z.len(),
            axes.len(),
            names.join(", ")
        );
    }
    let controller: &mut dyn eval::Controller = match (&mut local, &mut remote) {
        (Some(r), _) => r,
        (None, Some(r)) => r,
        (None, None) => bail!("--checkpoint or --remote is needed"),
    };
    let mut env = eval::env_for(task, args.start_noise)?;
    // A local checkpoint also says which style its own encoder reads in the rollout.
    let record = args.out.is_some() || args.checkpoint.is_some() && args.remote.remote.is_none();
    let result = eval::rollout(controller, env.as_mut(), &z, args.seed, record)?;
    let encoded = match &local {
        Some(r) => {
            let states: Vec<Vec<f64>> = result.frames.iter().map(|f| f.state.clone()).collect();
            let tactile: Vec<Vec<f64>> = result.frames.iter().map(|f| f.tactile.clone()).collect();
            let commands: Vec<Vec<f64>> = result.frames.iter().map(|f| f.command.clone()).collect();
            // Extra information: a trajectory the encoder cannot read does not fail the rollout.
            match r.encode_trajectory(&states, &tactile, Some(&commands)) {
                Ok(z) => Some(z),
                Err(e) => {
                    eprintln!("warning: the style encoder could not read this rollout back: {e}");
                    None
                }
            }
        }
        None => None,
    };
    if let Some(path) = &args.out {
        let text = serde_json::to_string_pretty(&result)?;
        base::write_atomic(path, text.as_bytes()).with_context(|| format!("writing {}", path.display()))?;
    }
    let in_range = if axes.is_empty() {
        z[0] >= lo && z[0] <= hi
    } else {
        axes.iter().zip(&z).all(|(a, &v)| v >= a.z_min && v <= a.z_max)
    };
    let achieved_axes: Vec<serde_json::Value> = axes
        .iter()
        .zip(&z)
        .map(|(a, &v)| {
            serde_json::json!({
                "name": a.name, "unit": a.unit, "z": v, "z_min": a.z_min, "z_max": a.z_max,
                "z_in_range": v >= a.z_min && v <= a.z_max,
                "achieved_style": env.episode_axis_style(&a.name),
            })
        })
        .collect();
    if args.json {
        let mut v = serde_json::to_value(&result)?;
        if let Some(o) = v.as_object_mut() {
            o.remove("frames");
            o.insert("z_min".into(), lo.into());
            o.insert("z_max".into(), hi.into());
            o.insert("z_in_range".into(), in_range.into());
            o.insert("kernel_weights".into(), args.kernel_weights.to_string().into());
            if !achieved_axes.is_empty() {
                o.insert("axes".into(), achieved_axes.into());
            }
            if let Some(e) = &encoded {
                o.insert("z_encoded".into(), serde_json::to_value(e)?);
            }
            if let Some(url) = &args.remote.remote {
                o.insert("remote".into(), url.clone().into());
            }
        }
        outln!("{}", serde_json::to_string(&v)?);
        return Ok(());
    }
    if !in_range {
        if axes.is_empty() {
            eprintln!("warning: z = {} is outside the trained range [{lo:.4}, {hi:.4}]", z[0]);
        }
        for (a, &v) in axes.iter().zip(&z) {
            if v < a.z_min || v > a.z_max {
                eprintln!(
                    "warning: z = {v} on the {} axis is outside its trained range [{:.4}, {:.4}]",
                    a.name, a.z_min, a.z_max
                );
            }
        }
    }
    for (a, &v) in axes.iter().zip(&z) {
        match env.episode_axis_style(&a.name) {
            Some(s) => outln!("{}: {s:.4} {} with z = {v}", a.name, a.unit),
            None => outln!("{}: not measured in this rollout (z = {v})", a.name),
        }
    }
    match result.achieved_style {
        Some(s) => outln!("achieved style {s:.4} {} with z = {:?} ({} steps)", result.style_unit, z, result.steps),
        None => outln!("no style measured: the rollout never reached the sweep ({} steps)", result.steps),
    }
    let task = eval::scene_task(task)?;
    outln!(
        "tactile: {} {:.3} N, max {:.3} N, means per channel {:?} N",
        task.tactile_summary_name().trim_end_matches(" (N)"),
        result.tactile_summary,
        result.max_tactile_normal,
        result.mean_tactile.iter().map(|v| (v * 1000.0).round() / 1000.0).collect::<Vec<_>>()
    );
    if let Some(p) = &args.out {
        outln!("trajectory written to {}", p.display());
    }
    Ok(())
}
