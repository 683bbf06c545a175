//! `tacstyle serve`: the policy and the language loop over openpi's websocket protocol, and the
//! `--remote` side of `rollout` and `chat`.

use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use anyhow::{bail, Context, Result};
use clap::Args;

use super::language::ReasonerArgs;

#[derive(Args)]
pub(crate) struct ServeArgs {
    #[arg(long)]
    pub checkpoint: PathBuf,
    /// Address to listen on; anything but loopback needs --token-env.
    #[arg(long, default_value = "127.0.0.1")]
    pub host: String,
    /// Port (0: any free port, printed at start).
    #[arg(long, default_value_t = 8000)]
    pub port: u16,
    /// Environment variable holding the token every client must send (openpi's
    /// `Authorization: Api-Key TOKEN`; `WebsocketClientPolicy(..., api_key=TOKEN)`).
    #[arg(long)]
    pub token_env: Option<String>,
    /// Most sessions at once.
    #[arg(long, default_value_t = 64)]
    pub max_sessions: usize,
    /// Most requests per second per session.
    #[arg(long, default_value_t = 1000.0)]
    pub max_rate: f64,
    /// Largest websocket message in bytes.
    #[arg(long, default_value_t = 1 << 20)]
    pub max_frame_bytes: usize,
    /// Also serve the web console at `/`: prompts, decisions, rollouts streamed from the
    /// server's simulator of the checkpoint's task.
    #[arg(long)]
    pub ui: bool,
    /// How the policy kernel stores its per-step weights (`f32`, `f16`, `i8`).
    #[arg(long, default_value = "f32")]
    pub kernel_weights: model::WeightPrecision,
    #[command(flatten)]
    pub reasoner: ReasonerArgs,
}

/// The token named by `--token-env`, which must be set and non-empty.
pub(crate) fn token_from_env(name: Option<&str>) -> Result<Option<String>> {
    match name {
        None => Ok(None),
        Some(n) => match std::env::var(n) {
            Ok(t) if !t.trim().is_empty() => Ok(Some(t.trim().to_string())),
            _ => bail!("--token-env {n}: the variable is not set or empty"),
        },
    }
}

pub(crate) fn run(args: ServeArgs) -> Result<()> {
    super::set_threads(1)?;
    let token = token_from_env(args.token_env.as_deref())?;
    let labels = args.reasoner.labels()?;
    let reasoner: Arc<dyn reason::Reasoner + Send + Sync> = Arc::from(args.reasoner.build()?);
    let shared = serve::shared_from_checkpoint(
        &args.checkpoint,
        args.kernel_weights,
        reasoner.clone(),
        &labels,
        args.reasoner.calibration.choice(),
        // Loaded only if the checkpoint is a text-conditioned baseline and a prompt comes.
        Some(Arc::new(eval::embedder::LazyTextEncoder::new(args.reasoner.text_encoder.clone()))),
    )
    .map_err(anyhow::Error::msg)?;
    let opts = serve::ServeOptions {
        host: args.host.clone(),
        port: args.port,
        token,
        max_sessions: args.max_sessions,
        max_rate_hz: args.max_rate,
        max_frame_bytes: args.max_frame_bytes,
        ui: args.ui,
    };
    let server = serve::Server::bind(Arc::new(shared), opts)?;
    let addr = server.local_addr()?;
    let stop = server.stopper();
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(signal, stop.clone()).context("installing the signal handlers")?;
    }
    // The first line is for programs that start the server (`bench serve`, tests): the address.
    let mut out = std::io::stdout();
    let _ = writeln!(out, "listening on ws://{addr} ({}, reasoner {})", args.checkpoint.display(), reasoner.name());
    if args.ui {
        let _ = writeln!(out, "console: http://{addr}/");
    }
    let _ = out.flush();
    tracing::info!(%addr, "serving");
    server.run();
    if stop.load(Ordering::Relaxed) {
        eprintln!("stopped");
    }
    Ok(())
}

/// `--remote` for `rollout` and `chat`.
#[derive(Args, Clone, Debug)]
pub(crate) struct RemoteArgs {
    /// Take every action from a policy server (`ws://HOST:PORT`) instead of a local checkpoint;
    /// the scene runs here.
    #[arg(long)]
    pub remote: Option<String>,
    /// Environment variable holding the server's token.
    #[arg(long, requires = "remote")]
    pub remote_token_env: Option<String>,
}

impl RemoteArgs {
    pub fn connect(&self) -> Result<Option<serve::RemotePolicy>> {
        let Some(url) = &self.remote else { return Ok(None) };
        let token = token_from_env(self.remote_token_env.as_deref())?;
        Ok(Some(serve::RemotePolicy::connect(url, token.as_deref())?))
    }
}
