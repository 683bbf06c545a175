//! `tacstyle bench sim|text|train|reason|serve`: physics steps per second, text-embedding time,
//! train-step and control-step time, the built-in reasoner's start-up and decision time, and the
//! policy server under load.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Result};
use clap::Subcommand;

use crate::ui::outln;
use reason::{BuiltinReasoner, Reasoner, StyleContext};

pub(crate) fn bench_reason(reps: usize, json: bool) -> Result<()> {
    let reps = reps.max(1);
    // Start-up: parsing the lexicon and the WordNet table (median of `reps` constructions).
    let mut startup: Vec<f64> = (0..reps)
        .map(|_| {
            let t0 = Instant::now();
            let r = BuiltinReasoner::default();
            std::hint::black_box(&r);
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    startup.sort_by(f64::total_cmp);
    let startup_ms = startup[startup.len() / 2];
    let r = BuiltinReasoner::default();
    let labels = reason::Labels::builtin();
    let mut prompts = Vec::new();
    let mut contexts = Vec::new();
    for t in base::Task::ALL {
        let task = t.name();
        let Some(text) = reason::builtin_prompts(task) else { continue };
        // The ends of the axis: the task's extreme demonstrated styles.
        let styles = eval::task_style_values(t);
        let lo = styles.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = styles.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let label = |s: f64| labels.first_for_style(task, s, 1e-6).unwrap_or(task).to_string();
        let ctx = StyleContext::new(task, -1.0, 1.0, label(lo), label(hi))?.with_previous(Some(0.0));
        for line in reason::parse_prompts(text, task)? {
            let p = match line {
                reason::PromptLine::Absolute(a) => a.prompt,
                reason::PromptLine::Relative(r) => r.prompt,
            };
            prompts.push(p);
            contexts.push(ctx.clone());
        }
    }
    let t0 = Instant::now();
    for _ in 0..reps {
        for (p, c) in prompts.iter().zip(&contexts) {
            std::hint::black_box(r.decide(c, p));
        }
    }
    let decide_us = t0.elapsed().as_secs_f64() * 1e6 / (reps * prompts.len()) as f64;
    if json {
        outln!(
            "{}",
            serde_json::json!({"startup_ms": startup_ms, "decide_us": decide_us, "prompts": prompts.len(), "reps": reps})
        );
    } else {
        outln!("built-in reasoner: start-up {startup_ms:.2} ms (median of {reps}; lexicon + WordNet table)");
        outln!("  {decide_us:.1} µs per decision ({} corpus prompts × {reps}, no text fallback)", prompts.len());
    }
    Ok(())
}

#[derive(Subcommand)]
pub(crate) enum BenchWhat {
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
    /// Load on `tacstyle serve`: N clients (each a session, in this process) stepping at the
    /// control rate or flat out against a server on loopback (started here from --checkpoint, in
    /// a process of its own, unless --url names one); latency at the client, throughput, errors
    /// and the server's memory before and after.
    Serve {
        /// Start a server for this checkpoint on a free loopback port.
        #[arg(long, required_unless_present = "url")]
        checkpoint: Option<PathBuf>,
        /// Or load a running server (`ws://HOST:PORT`).
        #[arg(long, conflicts_with = "checkpoint")]
        url: Option<String>,
        /// Environment variable with the server's token.
        #[arg(long)]
        token_env: Option<String>,
        #[arg(long, default_value_t = 32)]
        clients: usize,
        /// Requests per second per client; 0 sends flat out (default: the server's control rate).
        #[arg(long)]
        rate: Option<f64>,
        #[arg(long, default_value_t = 60.0)]
        seconds: f64,
        #[arg(long)]
        json: bool,
    },
}

/// Starts `tacstyle serve` for `checkpoint` on a free loopback port; returns it and its URL.
fn start_server(checkpoint: &Path) -> Result<(std::process::Child, String)> {
    use std::io::BufRead;
    let exe = std::env::current_exe()?;
    let mut child = std::process::Command::new(exe)
        // No request-rate limit (flat out is a load test) and only warnings in the log.
        .args(["serve", "--log", "warn", "--port", "0", "--max-sessions", "4096", "--max-rate", "1e9", "--checkpoint"])
        .arg(checkpoint)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::inherit())
        .spawn()?;
    let Some(stdout) = child.stdout.take() else { bail!("no output from the server") };
    let mut line = String::new();
    std::io::BufReader::new(stdout).read_line(&mut line)?;
    let Some(url) = line.split_whitespace().find(|w| w.starts_with("ws://")) else {
        let _ = child.kill();
        bail!("the server did not start: {}", line.trim());
    };
    Ok((child, url.to_string()))
}

pub(crate) fn bench_serve(
    checkpoint: Option<&Path>,
    url: Option<&str>,
    token_env: Option<&str>,
    opts: (usize, Option<f64>, f64),
    json: bool,
) -> Result<()> {
    let (clients, rate, seconds) = opts;
    let token = super::serve::token_from_env(token_env)?;
    let (mut child, url) = match (checkpoint, url) {
        (_, Some(u)) => (None, u.to_string()),
        (Some(c), None) => {
            let (child, url) = start_server(c)?;
            (Some(child), url)
        }
        (None, None) => bail!("--checkpoint or --url is needed"),
    };
    let pid = child.as_ref().map(|c| c.id());
    let memory_before = pid.and_then(serve::bench::resident_bytes);
    let load = serve::bench::LoadOptions { url: url.clone(), token, clients, rate_hz: rate, seconds };
    let report = serve::bench::run(&load);
    let memory_after = pid.and_then(serve::bench::resident_bytes);
    if let Some(c) = child.as_mut() {
        let _ = c.kill();
        let _ = c.wait();
    }
    let report = report.map_err(anyhow::Error::msg)?;
    let mib = |b: Option<u64>| b.map(|b| b as f64 / (1024.0 * 1024.0));
    if json {
        let mut v = serde_json::to_value(&report)?;
        if let Some(o) = v.as_object_mut() {
            o.insert("url".into(), url.into());
            o.insert("server_rss_mib_before".into(), mib(memory_before).into());
            o.insert("server_rss_mib_after".into(), mib(memory_after).into());
            o.insert("checkpoint".into(), checkpoint.map(|c| c.display().to_string()).into());
        }
        outln!("{}", serde_json::to_string(&v)?);
        return Ok(());
    }
    let rate_text = if report.rate_hz > 0.0 { format!("{} Hz each", report.rate_hz) } else { "flat out".to_string() };
    outln!("{clients} clients, {rate_text}, {seconds} s against {url}");
    outln!(
        "  {} requests, {} errors, {:.0} replies/s; latency p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms; {} late steps",
        report.requests,
        report.errors,
        report.throughput_per_s,
        report.p50_ms,
        report.p99_ms,
        report.max_ms,
        report.late
    );
    if let (Some(a), Some(b)) = (mib(memory_before), mib(memory_after)) {
        outln!("  server memory {a:.1} MiB before, {b:.1} MiB after");
    }
    Ok(())
}

pub(crate) fn bench_sim(task: sim::Task, per_style: usize, json: bool) -> Result<()> {
    if per_style == 0 {
        bail!("--per-style must be at least 1");
    }
    // Per style: (style value, physics steps, seconds), from the scene's own counters. The
    // episode seeds are those of a dataset with seed 0.
    let mut rows: Vec<(f64, u64, f64)> = Vec::new();
    sim::time_default_demonstrations(task, per_style, 0, |style, steps, time| {
        rows.push((style, steps, time.as_secs_f64()))
    })?;
    let scene_name = sim::scene_summary(task);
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

pub(crate) fn bench_text(dir: Option<&Path>, reps: usize, json: bool) -> Result<()> {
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

pub(crate) fn bench_train(preset_name: &str, json: bool, reps: usize, control_only: bool) -> Result<()> {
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

/// Runs `bench WHAT`.
pub(crate) fn run(what: BenchWhat) -> Result<()> {
    match what {
        BenchWhat::Sim { task, per_style, json } => bench_sim(task, per_style, json),
        BenchWhat::Text { text_encoder, reps, json } => {
            super::set_threads(1)?;
            bench_text(text_encoder.as_deref(), reps, json)
        }
        BenchWhat::Reason { reps, json } => bench_reason(reps, json),
        BenchWhat::Serve { checkpoint, url, token_env, clients, rate, seconds, json } => {
            bench_serve(checkpoint.as_deref(), url.as_deref(), token_env.as_deref(), (clients, rate, seconds), json)
        }
        BenchWhat::Train { json, preset, reps, control_only } => {
            super::set_threads(1)?;
            bench_train(&preset, json, reps, control_only)
        }
    }
}
