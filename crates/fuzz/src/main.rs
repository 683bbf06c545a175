//! `tacstyle-fuzz`: runs every fuzz target for a number of inputs and prints what it tried and
//! found (the figures in RELIABILITY.md).
//!
//! Usage: `tacstyle-fuzz [--iterations N] [--seconds S] [--seed K] [--only NAME] [--crashes DIR]`;
//! `tacstyle-fuzz --replay FILE --only NAME` runs one saved input.

use std::time::Duration;

fn main() {
    let mut iterations = 1_000_000u64;
    let mut seconds = 3600.0f64;
    let mut seed = 1u64;
    let mut only: Option<String> = None;
    let mut crashes = std::path::PathBuf::from("fuzz-crashes");
    let mut replay: Option<std::path::PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = || args.next().unwrap_or_default();
        match a.as_str() {
            "--iterations" => iterations = value().parse().unwrap_or(iterations),
            "--seconds" => seconds = value().parse().unwrap_or(seconds),
            "--seed" => seed = value().parse().unwrap_or(seed),
            "--only" => only = Some(value()),
            "--crashes" => crashes = value().into(),
            "--replay" => replay = Some(value().into()),
            other => {
                eprintln!("unknown argument {other}; usage: tacstyle-fuzz [--iterations N] [--seconds S] [--seed K] [--only NAME] [--crashes DIR] [--replay FILE --only NAME]");
                std::process::exit(2);
            }
        }
    }
    let corpus = match fuzz::Corpus::build() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: building the seed inputs: {e}");
            std::process::exit(1);
        }
    };
    if let Some(file) = replay {
        // One saved input through --only's target, with the panic (if any) and its backtrace shown.
        let input = std::fs::read(&file).unwrap_or_default();
        for t in fuzz::targets(&corpus).iter().filter(|t| only.as_deref() == Some(t.name)) {
            (t.run)(&input);
            println!("{}: {} read without a panic", t.name, file.display());
        }
        return;
    }
    let budget = Duration::from_secs_f64(seconds.clamp(0.0, 1e7));
    let mut failed = false;
    println!("| target | inputs | seconds | inputs/s | panics |\n|---|---|---|---|---|");
    for t in fuzz::targets(&corpus) {
        if only.as_deref().is_some_and(|o| o != t.name) {
            continue;
        }
        let r = fuzz::run(&t, iterations, budget, seed, &crashes);
        println!(
            "| {} | {} | {:.1} | {:.0} | {} |",
            r.target,
            r.inputs,
            r.seconds,
            r.inputs as f64 / r.seconds.max(1e-9),
            r.panics.len()
        );
        for p in &r.panics {
            eprintln!("  panic: input saved to {}", p.display());
            failed = true;
        }
    }
    if failed {
        std::process::exit(1);
    }
}
