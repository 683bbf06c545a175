//! `tacstyle demo`, the tour: demonstrations → dataset → `ours` on the default preset →
//! closed-loop rollouts at and between the demonstrated styles → a scripted conversation with the
//! built-in reasoner, each prompt rolled out → figures.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;

use super::demos::{generate_wipe, print_summary, TaskText, WipeConfigFile};
use crate::ui::{outln, progress};

#[derive(Args)]
pub(crate) struct DemoArgs {
    /// Where the demo writes its dataset and checkpoint.
    #[arg(long, default_value = "out/demo")]
    pub out: PathBuf,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// The tour: demonstrations → dataset → `ours` on the default preset → closed-loop rollouts.
pub(crate) fn run(args: DemoArgs) -> Result<()> {
    super::set_threads(1)?;
    let t0 = Instant::now();
    let cfg = WipeConfigFile::default();
    outln!("TacStyle demo");
    outln!("1. scripted wiping demonstrations in MuJoCo, written as a LeRobot v3 dataset");
    let data_dir = args.out.join("demos");
    let ds = generate_wipe(&cfg, args.seed, &data_dir, true, TaskText::Task)?;
    print_summary(&ds, &data_dir)?;
    outln!("\n2. training the style encoder and policy (ours, default preset, one core)");
    let preset = model::Preset::load("default")?;
    let ckpt = args.out.join("ours");
    // The tour's own folder: a second tour replaces the first one's model.
    let opts = model::TrainOptions { overwrite: true, ..model::TrainOptions::new(model::Method::Ours, args.seed) };
    let bar = progress(preset.train.epochs_for(ds.episodes.len()), "training");
    let summary = model::train(&ds, &data_dir, &preset, &opts, &ckpt, |log| {
        bar.set_position(log.epoch as u64);
        bar.set_message(format!("loss {:.4} bc {:.4} prop {:.4}", log.loss, log.bc, log.prop));
    })?;
    bar.finish_and_clear();
    let mut runner = model::PolicyRunner::load(&ckpt)?;
    // The z → style map and the calibration of the axis the reasoner will use.
    let s = super::sweep::run_sweep(
        &mut runner,
        &eval::sweep::SweepOptions { points: 11, seed: args.seed, check_calibration: false, ..Default::default() },
    )?;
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
    let mut env = eval::env_for(runner.meta.config.task, 0.0)?;
    let mut rows: Vec<(f64, String)> =
        l.styles.iter().map(|s| (s.mean_z[0], format!("demonstrated {:.3} m", s.style_value))).collect();
    for w in l.styles.windows(2) {
        rows.push(((w[0].mean_z[0] + w[1].mean_z[0]) / 2.0, "between two styles".into()));
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (z, what) in rows {
        let r = eval::rollout(&mut runner, env.as_mut(), &[z], args.seed, false)?;
        let achieved = r.achieved_style.map(|v| format!("{v:.4}")).unwrap_or_else(|| "no sweep".into());
        outln!("{z:>9.4}  {what:<22} {achieved:>12} {:>16.3}", r.tactile_summary);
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
    let mut turns = Vec::new();
    for prompt in DEMO_CONVERSATION {
        let d = conv.ask(&reasoner, prompt);
        let r = eval::rollout(&mut runner, env.as_mut(), &[d.z], args.seed, false)?;
        let a = r.achieved_style.map(|v| format!("{v:.4}")).unwrap_or_else(|| "no sweep".into());
        outln!("{prompt:<36} {:>9.4} {:<9} {a:>12} {:>16.3}", d.z, d.kind.name(), r.tactile_summary);
        turns.push(eval::figures::Turn { prompt: prompt.to_string(), achieved: r.achieved_style });
    }
    let fig_dir = args.out.join("figures");
    std::fs::create_dir_all(&fig_dir).with_context(|| format!("creating {}", fig_dir.display()))?;
    let mut files = eval::figures::conversation(
        &fig_dir.join("conversation"),
        "demo conversation: achieved style after each prompt",
        "grasp height above the table (m)",
        &turns,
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
