//! The web console (`tacstyle serve --ui`): a page embedded in the binary, and its websocket
//! (`/console`, JSON text frames). Each prompt is decided by the server's reasoner and rolled out
//! in the server's own simulator of the checkpoint's task; every frame is streamed to the page as
//! the rollout runs.

use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};

use tungstenite::Message;

use crate::session::Shared;

pub const INDEX_HTML: &str = include_str!("../console/index.html");
pub const CONSOLE_JS: &str = include_str!("../console/console.js");

/// A [`model::PolicySession`] over the server's shared policy, as a rollout's controller.
struct Local(model::PolicySession);

impl eval::Controller for Local {
    fn reset(&mut self, z: &[f64], state: &[f64]) -> Result<(), eval::EvalError> {
        Ok(self.0.reset(z, state)?)
    }

    fn act(&mut self, state: &[f64], tactile: &[f64]) -> Result<Vec<f64>, eval::EvalError> {
        Ok(self.0.act(state, tactile)?)
    }

    fn rollout_steps(&self) -> usize {
        self.0.policy().meta.config.rollout_steps
    }
}

fn send<S: Read + Write>(ws: &mut tungstenite::WebSocket<S>, v: &serde_json::Value) -> Result<(), String> {
    ws.send(Message::text(v.to_string())).map_err(|e| format!("sending to the page: {e}"))
}

fn error<S: Read + Write>(ws: &mut tungstenite::WebSocket<S>, message: &str) -> Result<(), String> {
    send(ws, &serde_json::json!({"type": "error", "message": message}))
}

/// Serves one console page until it closes; returns (prompts, errors, why it ended).
pub fn run<S: Read + Write>(
    ws: &mut tungstenite::WebSocket<S>,
    shared: &Shared,
    stop: &AtomicBool,
) -> (u64, u64, String) {
    let (mut prompts, mut errors) = (0u64, 0u64);
    let meta = &shared.policy.meta;
    let c = &meta.config;
    let mut env = match eval::env_for(c.task, 0.0) {
        Ok(env) => env,
        Err(e) => {
            let _ = error(ws, &format!("the console rolls the policy out in a simulated scene: {e}"));
            return (0, 1, "no scene for the task".into());
        }
    };
    let task = env.task();
    // One style: its range and end labels as numbers and words; several named styles: the same
    // per axis, in z's order, with each axis's demonstrated range.
    let range = |values: &mut dyn Iterator<Item = f64>| {
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        (lo.is_finite() && hi.is_finite()).then_some([lo, hi])
    };
    let (one, axes, axis_names) = match &shared.style {
        crate::Style::One(ctx) => (Some(ctx), serde_json::Value::Null, Vec::new()),
        crate::Style::Space(space) => {
            // The metadata's entry per axis, and the axis's demonstrated range.
            let ranges = eval::space::axis_ranges(&meta.latents);
            let axes: Vec<serde_json::Value> = space
                .axes
                .iter()
                .enumerate()
                .map(|(k, a)| {
                    let mut entry = crate::session::axis_entry(a);
                    let r = ranges.get(k).filter(|r| r.iter().all(|v| v.is_finite()));
                    entry["style_range"] = serde_json::json!(r);
                    entry
                })
                .collect();
            (None, axes.into(), space.axes.iter().map(|a| a.name.clone()).collect::<Vec<_>>())
        }
    };
    let hello = serde_json::json!({
        "type": "hello",
        "task": base::task_name(c.task),
        "checkpoint": meta.dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
        "style_unit": c.style_unit,
        "style_range": range(&mut meta.latents.styles.iter().map(|s| s.style_value)),
        "z_min": one.map(|x| x.z_min),
        "z_max": one.map(|x| x.z_max),
        "label_min": one.map(|x| x.label_min.clone()),
        "label_max": one.map(|x| x.label_max.clone()),
        "axes": axes,
        "tactile_names": env.tactile_names(),
        "fps": c.fps,
        "rollout_steps": c.rollout_steps,
        "table_top": env.table_top(),
        "tactile_grid": env.tactile_grid(),
        "side_axis": env.side_axis(),
        "cloth_edges": env.cloth_edges(),
        "reasoner": match &shared.text {
            Some(e) => format!("no reasoner, text encoder {}", e.name()),
            None => shared.reasoner.name(),
        },
        "conditioning": if shared.text.is_some() { "text" } else { "latent" },
    });
    if let Err(e) = send(ws, &hello) {
        return (0, 1, e);
    }
    let mut conversation = crate::StyleTalk::new(&shared.style);
    let mut controller = Local(model::PolicySession::new(shared.policy.clone()));
    let mut turn = 0u64;
    loop {
        if stop.load(Ordering::Relaxed) {
            let _ = ws.close(None);
            let _ = ws.flush();
            return (prompts, errors, "server shutdown".into());
        }
        let text = match ws.read() {
            Ok(Message::Text(t)) => t.to_string(),
            Ok(Message::Close(_)) => return (prompts, errors, "page closed".into()),
            Ok(_) => continue,
            Err(tungstenite::Error::Io(e))
                if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) =>
            {
                continue
            }
            Err(e) => return (prompts, errors, format!("connection: {e}")),
        };
        let request: serde_json::Value = match serde_json::from_str(&text) {
            Ok(v) => v,
            Err(e) => {
                errors += 1;
                let _ = error(ws, &format!("not JSON: {e}"));
                continue;
            }
        };
        if request.get("reset").and_then(|r| r.as_bool()) == Some(true) {
            conversation = crate::StyleTalk::new(&shared.style);
            turn = 0;
            if send(ws, &serde_json::json!({"type": "reset"})).is_err() {
                return (prompts, errors, "page gone".into());
            }
            continue;
        }
        let Some(prompt) = request.get("prompt").and_then(|p| p.as_str()).map(str::trim).filter(|p| !p.is_empty())
        else {
            errors += 1;
            let _ = error(ws, "send {\"prompt\": TEXT} or {\"reset\": true}");
            continue;
        };
        if prompt.chars().count() > crate::session::MAX_PROMPT_CHARS {
            errors += 1;
            let _ = error(ws, "the prompt is too long");
            continue;
        }
        prompts += 1;
        // The z before this prompt: a number for one style, one per axis for several.
        let z_before = match (&shared.text, &conversation) {
            (Some(_), _) => serde_json::Value::Null,
            (None, crate::StyleTalk::One(c)) => c.current_z().into(),
            (None, crate::StyleTalk::Space(s)) => s.current_z().into(),
        };
        let (style_input, d) = match crate::session::decide(shared, &mut conversation, prompt) {
            Ok(x) => x,
            Err(e) => {
                errors += 1;
                let _ = error(ws, &e);
                continue;
            }
        };
        // The conversation's turn per axis and the policy's z it left, as `chat` logs them, so a
        // downloaded session can be resumed with `chat --resume`.
        let contexts: Vec<&reason::StyleContext> = match (&shared.text, &conversation) {
            (Some(_), _) => Vec::new(),
            (None, crate::StyleTalk::One(c)) => vec![&c.context],
            (None, crate::StyleTalk::Space(s)) => s.space.axes.iter().map(|a| &a.context).collect(),
        };
        let turns: Vec<serde_json::Value> = contexts.iter().map(|c| c.logged_turn()).collect();
        let turns = if turns.is_empty() { serde_json::Value::Null } else { turns.into() };
        if send(ws, &serde_json::json!({"type": "decision", "turn": turn, "prompt": prompt, "z_before": z_before, "decision": d, "turns": turns})).is_err() {
            return (prompts, errors, "page gone".into());
        }
        let seed = turn;
        let mut watch = |f: &eval::Frame, view: &sim::SceneView| -> Result<(), eval::EvalError> {
            let m = serde_json::json!({
                "type": "frame",
                "turn": turn,
                "t": f.t,
                "grasp": f.grasp_pos,
                "tactile": f.tactile,
                "normal": task.frame_normal(&f.tactile),
                "arm": points(&view.arm),
                "cloth": points(&view.cloth),
                "partners": points(&view.partners),
            });
            send(ws, &m).map_err(eval::EvalError::Invalid)
        };
        let result = eval::rollout_watched(&mut controller, env.as_mut(), &style_input, seed, false, &mut watch);
        let sent = match result {
            Ok(r) => send(
                ws,
                &serde_json::json!({
                    "type": "done",
                    "turn": turn,
                    "seed": seed,
                    "achieved_style": r.achieved_style,
                    "achieved_axes": (!axis_names.is_empty())
                        .then(|| axis_names.iter().map(|n| env.episode_axis_style(n)).collect::<Vec<_>>()),
                    "tactile_summary": r.tactile_summary,
                    "steps": r.steps,
                }),
            ),
            Err(e) => {
                errors += 1;
                tracing::warn!(error = %e, "console rollout failed");
                error(ws, &format!("the rollout failed: {e}"))
            }
        };
        if sent.is_err() {
            return (prompts, errors, "page gone".into());
        }
        turn += 1;
    }
}

/// Positions for drawing, to 0.1 mm (a frame of the folding cloth stays under 2 kB).
fn points(p: &[[f64; 3]]) -> Vec<[f64; 3]> {
    p.iter().map(|v| v.map(|x| (x * 1e4).round() / 1e4)).collect()
}
