//! `tacstyle bench reason`: the built-in reasoner's start-up and per-prompt decision time.

use crate::ui::outln;
use std::time::Instant;

use anyhow::Result;
use reason::{BuiltinReasoner, Reasoner, StyleContext};

pub fn bench_reason(reps: usize, json: bool) -> Result<()> {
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
    for (task, text, lo, hi) in [
        ("wipe", reason::corpus::BUILTIN_WIPE_PROMPTS, 0.15, 0.05),
        ("fold", reason::corpus::BUILTIN_FOLD_PROMPTS, 0.0, 1.0),
    ] {
        let label = |s: f64| labels.first_for_style(task, s, 1e-6).unwrap_or(task).to_string();
        let ctx = StyleContext::new(task, -1.0, 1.0, label(lo), label(hi))?.with_previous(Some(0.0));
        for line in reason::corpus::parse_prompts(text, task)? {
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
