//! The load test behind `tacstyle bench serve`: N clients, each its own session on its own
//! thread, stepping at the control rate (or flat out) with observations around the training
//! data's mean, a new episode every training horizon. Latency is measured at the client, from
//! send to reply.

use std::time::{Duration, Instant};

use serde::Serialize;

use crate::client::RemotePolicy;

#[derive(Clone, Debug)]
pub struct LoadOptions {
    pub url: String,
    pub token: Option<String>,
    pub clients: usize,
    /// Requests per second per client; 0 sends flat out; `None`: the server's control rate.
    pub rate_hz: Option<f64>,
    pub seconds: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct LoadReport {
    pub clients: usize,
    pub rate_hz: f64,
    pub seconds: f64,
    pub requests: u64,
    pub errors: u64,
    pub throughput_per_s: f64,
    pub p50_ms: f64,
    pub p99_ms: f64,
    pub max_ms: f64,
    /// Steps behind schedule by more than one period (a client that could not keep the rate).
    pub late: u64,
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// Runs the clients and gathers their latencies.
pub fn run(opts: &LoadOptions) -> Result<LoadReport, String> {
    if opts.clients == 0 || !(opts.seconds > 0.0 && opts.seconds.is_finite()) {
        return Err("at least one client for a positive number of seconds".into());
    }
    // Connect every client first, so that the measured period has them all.
    let mut policies = Vec::with_capacity(opts.clients);
    for _ in 0..opts.clients {
        policies.push(RemotePolicy::connect(&opts.url, opts.token.as_deref()).map_err(|e| e.to_string())?);
    }
    let control_rate = policies[0].metadata["control_rate_hz"].as_f64().unwrap_or(20.0);
    let rate_hz = opts.rate_hz.unwrap_or(control_rate);
    if !(rate_hz >= 0.0 && rate_hz.is_finite()) {
        return Err(format!("the rate must be 0 (flat out) or positive, got {rate_hz}"));
    }
    let start = Instant::now() + Duration::from_millis(100);
    let end = start + Duration::from_secs_f64(opts.seconds);
    let handles: Vec<_> = policies
        .into_iter()
        .enumerate()
        .map(|(i, mut p)| {
            let rate = rate_hz;
            std::thread::spawn(move || client_loop(&mut p, i, rate, start, end))
        })
        .collect();
    let mut latencies = Vec::new();
    let (mut errors, mut late) = (0u64, 0u64);
    for h in handles {
        match h.join() {
            Ok((l, e, lt)) => {
                latencies.extend(l);
                errors += e;
                late += lt;
            }
            Err(_) => errors += 1,
        }
    }
    latencies.sort_by(f64::total_cmp);
    let requests = latencies.len() as u64 + errors;
    Ok(LoadReport {
        clients: opts.clients,
        rate_hz,
        seconds: opts.seconds,
        requests,
        errors,
        throughput_per_s: latencies.len() as f64 / opts.seconds,
        p50_ms: quantile(&latencies, 0.5),
        p99_ms: quantile(&latencies, 0.99),
        max_ms: latencies.last().copied().unwrap_or(f64::NAN),
        late,
    })
}

/// One client: returns its latencies (ms), errors and late steps.
fn client_loop(p: &mut RemotePolicy, index: usize, rate: f64, start: Instant, end: Instant) -> (Vec<f64>, u64, u64) {
    let dims = |key: &str| -> usize {
        p.metadata["observation"]
            .as_object()
            .and_then(|o| o.iter().find(|(k, _)| k.ends_with(key)))
            .and_then(|(_, v)| v["shape"][0].as_u64())
            .unwrap_or(0) as usize
    };
    let (ds, dt) = (dims("state"), dims("tactile"));
    let horizon = (p.metadata["rollout_steps"].as_u64().unwrap_or(100) as usize).max(1);
    let z = p.metadata["z_start"].as_f64().unwrap_or(0.0);
    let period = if rate > 0.0 { Duration::from_secs_f64(1.0 / rate) } else { Duration::ZERO };
    // Offset the clients within a period, as independent robots are.
    let mut next = start + period.mul_f64(index as f64 / 7.0 % 1.0);
    let (mut latencies, mut errors, mut late) = (Vec::new(), 0u64, 0u64);
    let mut step = 0usize;
    while Instant::now() < end {
        if rate > 0.0 {
            let now = Instant::now();
            if next > now {
                std::thread::sleep(next - now);
            } else if now - next > period {
                late += 1;
                next = now;
            }
            next += period;
        }
        let t = step % horizon;
        // A smooth path through joint space around zero (the server normalises; the values only
        // need to be finite and of the right size).
        let state: Vec<f64> = (0..ds).map(|k| 0.1 * ((t as f64) * 0.05 + k as f64).sin()).collect();
        let tactile: Vec<f64> = (0..dt).map(|k| 0.05 * ((t as f64) * 0.1 + k as f64).cos()).collect();
        let extra = if t == 0 {
            vec![("reset", rmpv::Value::Boolean(true)), ("z", rmpv::Value::Array(vec![rmpv::Value::F64(z)]))]
        } else {
            Vec::new()
        };
        let t0 = Instant::now();
        match p.step(&state, &tactile, extra) {
            Ok(_) => latencies.push(t0.elapsed().as_secs_f64() * 1e3),
            Err(_) => errors += 1,
        }
        step += 1;
    }
    (latencies, errors, late)
}

/// Resident memory of a process in bytes (Linux `/proc`), when it can be read.
pub fn resident_bytes(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
