//! `serve` owns the policy as a network service and its web console: openpi's websocket protocol (binary msgpack
//! frames, numpy arrays as `__ndarray__` maps, a metadata frame on connect, one reply per
//! request), one session per connection (its own cache, step count and style conversation), the
//! small HTTP side (`/healthz`, `/metadata`, `POST /style`), the Rust client that `rollout
//! --remote` and `chat --remote` use, and the load test behind `tacstyle bench serve`. No frame
//! can carry code: msgpack only, no pickle.

pub mod bench;
mod client;
mod console;
mod server;
mod session;
pub mod wire;

use std::path::Path;
use std::sync::Arc;

pub use client::{ClientError, RemotePolicy, Reply};
/// The msgpack value type requests and replies are made of.
pub use rmpv::Value;
pub use server::{ServeError, ServeOptions, Server};
pub use session::{Request, Session, Shared, Style, StyleTalk, MAX_PROMPT_CHARS};

/// Everything a server shares, built from a checkpoint: the weights at `precision`, the style
/// axis (with `labels` and the calibration choice, as `ask` builds it) or the named axes of a
/// latent over several styles, the reasoner, the safety
/// filter of the checkpoint's simulated task when it has one, and for a text-conditioned baseline
/// `text_encoder`, which embeds each prompt.
pub fn shared_from_checkpoint(
    checkpoint: &Path,
    precision: model::WeightPrecision,
    reasoner: Arc<dyn reason::Reasoner + Send + Sync>,
    labels: &reason::Labels,
    calibration: eval::experiment::CalibrationChoice,
    text_encoder: Option<Arc<dyn reason::Embedder>>,
) -> Result<Shared, String> {
    let policy = model::Policy::load(checkpoint, precision).map_err(|e| e.to_string())?;
    let meta = &policy.meta;
    // A text-conditioned baseline takes each prompt's embedding; a latent policy never needs one.
    let text = match (&meta.config.text, text_encoder) {
        (Some(_), Some(e)) => Some(e),
        (Some(t), None) => {
            return Err(format!(
                "{} is a text-conditioned baseline ({}): it needs the text encoder to embed prompts",
                checkpoint.display(),
                t.encoder
            ))
        }
        (None, _) => None,
    };
    // One style axis (with the preference labels), or the named axes of a latent over several.
    let style = if meta.latents.axes.is_empty() {
        Style::One(eval::experiment::style_context(meta, labels, calibration).map_err(|e| e.to_string())?)
    } else {
        Style::Space(eval::space::style_space(meta, calibration).map_err(|e| e.to_string())?)
    };
    let (limits, control_dt) = match eval::env_for(meta.config.task, 0.0) {
        Ok(env) => match Some(env.task()) == meta.config.task && env.limits().dim() == meta.config.state_dim {
            true => (Some((env.task(), env.limits().clone())), env.control_dt()),
            false => (None, 1.0 / meta.config.fps.max(1) as f64),
        },
        Err(_) => (None, 1.0 / meta.config.fps.max(1) as f64),
    };
    Ok(Shared { policy, reasoner, style, limits, control_dt, text })
}
