//! One robot's conversation with the server: its policy session (key/value cache, step count,
//! joint targets), its style conversation (previous z for relative prompts) and the safety
//! filter's previous command. Requests are parsed here from decoded frames, and answered, with
//! no socket in sight (the tests drive sessions directly).

use std::sync::Arc;
use std::time::Instant;

use rmpv::Value;

use crate::wire::{self, WireError};

/// What every session of a server shares: the checkpoint's weights, the reasoner, the style
/// axis and the safety filter.
pub struct Shared {
    pub policy: Arc<model::Policy>,
    pub reasoner: Arc<dyn reason::Reasoner + Send + Sync>,
    /// The style axis (or the named axes of a latent over several styles) with no previous z;
    /// each session starts its conversation from it.
    pub style: Style,
    /// Joint position and velocity limits of the simulated task's robot; `None` for a task the
    /// server has no robot description of (commands are then only checked to be finite).
    pub limits: Option<(sim::Task, sim::JointLimits)>,
    /// Seconds per control step (the rate limit of the safety filter).
    pub control_dt: f64,
    /// For a text-conditioned baseline: the frozen text encoder that embeds each prompt (the
    /// embedding is the policy's style input; there is no latent for a reasoner to choose).
    pub text: Option<Arc<dyn reason::Embedder>>,
}

/// What a server's reasoner decides over: one style axis, or the named axes of a latent over
/// several styles (one decision per axis).
#[derive(Clone, Debug)]
pub enum Style {
    One(reason::StyleContext),
    Space(reason::StyleSpace),
}

/// A session's (or a console page's) conversation about the style, over [`Style`].
pub enum StyleTalk {
    One(reason::Conversation),
    Space(reason::SpaceConversation),
}

impl StyleTalk {
    pub fn new(style: &Style) -> Self {
        match style {
            Style::One(c) => Self::One(reason::Conversation::new(c.clone())),
            Style::Space(s) => Self::Space(reason::SpaceConversation::new(s.clone())),
        }
    }

    /// The policy's z now (one value per axis).
    pub fn current_z(&self) -> Vec<f64> {
        match self {
            Self::One(c) => vec![c.current_z()],
            Self::Space(s) => s.current_z(),
        }
    }

    /// Records a z set directly as the previous style (relative prompts start from it).
    pub fn set_z(&mut self, z: &[f64]) {
        match (self, z) {
            (Self::One(c), [v]) => c.set_z(*v),
            (Self::Space(s), z) => s.set_z(z),
            _ => {}
        }
    }
}

/// What a prompt becomes: the policy's style input and the decision as JSON.
pub fn decide(shared: &Shared, talk: &mut StyleTalk, prompt: &str) -> Result<(Vec<f64>, serde_json::Value), String> {
    match (&shared.text, talk) {
        (Some(encoder), _) => {
            let e = encoder.embed(prompt).map_err(|e| format!("embedding the prompt: {e}"))?;
            let decision = serde_json::json!({
                "kind": "text",
                "z": null,
                "explanation": format!("the policy is conditioned on the prompt's own embedding ({}, a text baseline)", encoder.name()),
            });
            Ok((e.into_iter().map(f64::from).collect(), decision))
        }
        (None, StyleTalk::One(c)) => {
            let d = c.ask(shared.reasoner.as_ref(), prompt);
            Ok((vec![d.z], serde_json::to_value(&d).map_err(|e| e.to_string())?))
        }
        (None, StyleTalk::Space(s)) => {
            let d = s.ask(shared.reasoner.as_ref(), prompt);
            Ok((d.z(), serde_json::to_value(&d).map_err(|e| e.to_string())?))
        }
    }
}

/// One named axis as the metadata and the console describe it: name, unit, z range, end labels,
/// whether it is calibrated.
pub(crate) fn axis_entry(a: &reason::NamedAxis) -> serde_json::Value {
    serde_json::json!({
        "name": a.name, "unit": a.unit, "z_min": a.context.z_min, "z_max": a.context.z_max,
        "label_min": a.context.label_min, "label_max": a.context.label_max,
        "calibrated": a.context.calibration.is_some(),
    })
}

impl Shared {
    pub fn state_key(&self) -> &str {
        &self.policy.meta.config.features.state
    }

    pub fn tactile_key(&self) -> Option<&str> {
        self.policy.meta.config.features.tactile.as_deref()
    }

    /// The metadata frame sent on connect (and served at `GET /metadata`).
    pub fn metadata(&self, session: Option<&str>) -> serde_json::Value {
        let meta = &self.policy.meta;
        let c = &meta.config;
        let l = &meta.latents;
        // One style: numbers, as before; several named styles: one entry per axis, in z's order,
        // and the axes themselves.
        let (z_min, z_max, label_min, label_max, z_start, axes) = match &self.style {
            Style::One(ctx) => (
                serde_json::json!(l.z_min),
                serde_json::json!(l.z_max),
                serde_json::json!(ctx.label_min),
                serde_json::json!(ctx.label_max),
                serde_json::json!(reason::Conversation::new(ctx.clone()).current_z()),
                serde_json::Value::Null,
            ),
            Style::Space(space) => {
                let each = |f: &dyn Fn(&reason::NamedAxis) -> serde_json::Value| -> serde_json::Value {
                    space.axes.iter().map(f).collect()
                };
                let axes = each(&axis_entry);
                (
                    each(&|a| a.context.z_min.into()),
                    each(&|a| a.context.z_max.into()),
                    each(&|a| a.context.label_min.clone().into()),
                    each(&|a| a.context.label_max.clone().into()),
                    serde_json::json!(reason::SpaceConversation::new(space.clone()).current_z()),
                    axes,
                )
            }
        };
        let mut observation = serde_json::Map::new();
        observation.insert(
            self.state_key().to_string(),
            serde_json::json!({"shape": [c.state_dim], "names": c.state_names, "unit": "as recorded (joint angles in rad, gripper opening in m)"}),
        );
        if let Some(k) = self.tactile_key() {
            observation.insert(
                k.to_string(),
                serde_json::json!({"shape": [c.tactile_dim], "names": c.tactile_names, "unit": "N"}),
            );
        }
        serde_json::json!({
            "server": "tacstyle",
            "version": env!("CARGO_PKG_VERSION"),
            "protocol": "openpi websocket: binary msgpack frames, numpy arrays as __ndarray__ maps",
            "session": session,
            "task": base::task_name(c.task),
            "method": c.method.name(),
            "style_unit": c.style_unit,
            "observation": observation,
            "action": {
                "key": "actions",
                "shape": [1, c.state_dim],
                "names": c.state_names,
                "meaning": "absolute joint targets for the next control step, after the safety filter",
            },
            "control_rate_hz": c.fps,
            "rollout_steps": c.rollout_steps,
            "z_dim": c.preset.model.style_dim,
            "z_min": z_min,
            "z_max": z_max,
            "z_min_label": label_min,
            "z_max_label": label_max,
            "z_start": z_start,
            "style_axes": axes,
            "conditioning": if self.text.is_some() { "text" } else { "latent" },
            "calibration": l.calibration,
            "safety_filter": match &self.limits {
                Some((task, _)) => format!("joint position and velocity limits of the {} robot", task.name()),
                None => "none known for this task: commands are only checked to be finite".to_string(),
            },
            "requests": {
                "observation": "the observation features above, as numpy arrays or lists (float32 or float64)",
                "prompt": "optional: a style request for the reasoner, applied before this step",
                "z": "optional: the style latent set directly",
                "reset": "optional: true starts a new episode at this observation (so does {\"__ctrl__\": \"episode_start\"})",
            },
        })
    }
}

/// What a request frame asks for.
#[derive(Debug, Default, PartialEq)]
pub struct Request {
    pub state: Option<Vec<f64>>,
    pub tactile: Option<Vec<f64>>,
    pub prompt: Option<String>,
    pub z: Option<Vec<f64>>,
    pub reset: bool,
    /// openpi's control frames: `episode_start`, `episode_end`.
    pub ctrl: Option<String>,
    /// Observation features this policy does not read (a camera image sent by a client written
    /// for another policy), named back in the reply's `ignored`.
    pub ignored: Vec<String>,
}

/// A key naming an observation this policy may not read: `observation.…`, `observation/…`, or
/// openpi's `image` / `images`. A required feature still has to be there, so a misspelt state
/// or tactile key is an error all the same ("… without …").
fn is_observation(key: &str) -> bool {
    key.starts_with("observation.") || key.starts_with("observation/") || matches!(key, "image" | "images")
}

/// Longest prompt accepted, in characters: the longest a reasoner reads.
pub const MAX_PROMPT_CHARS: usize = reason::MAX_PROMPT_CHARS;

/// The same feature name with `.` or `/` (openpi's examples write `observation/state`).
fn same_key(a: &str, b: &str) -> bool {
    a.len() == b.len()
        && a.bytes().zip(b.bytes()).all(|(x, y)| x == y || (x == b'.' && y == b'/') || (x == b'/' && y == b'.'))
}

/// A vector feature of the observation: 1-D of `dim`, or (1, dim).
fn vector(v: &Value, field: &str, dim: usize) -> Result<Vec<f64>, WireError> {
    let (vals, shape) = wire::numbers(v, field)?;
    let ok = match shape.as_slice() {
        [d] => *d == dim,
        [1, d] => *d == dim,
        _ => false,
    };
    if !ok {
        return Err(WireError(format!("{field} has shape {shape:?}, expected [{dim}] or [1, {dim}]")));
    }
    Ok(vals)
}

impl Request {
    /// Reads a decoded frame against the policy's feature names. An observation the policy does
    /// not read is ignored and named in the reply; any other unknown key is an error (a misspelt
    /// `prompt` must not silently drop a style request).
    pub fn parse(v: &Value, shared: &Shared) -> Result<Self, WireError> {
        let c = &shared.policy.meta.config;
        let entries = wire::entries(v, "a request")?;
        let mut r = Request::default();
        for (k, v) in entries {
            if same_key(&k, shared.state_key()) {
                r.state = Some(vector(v, &k, c.state_dim)?);
            } else if shared.tactile_key().is_some_and(|t| same_key(&k, t)) {
                r.tactile = Some(vector(v, &k, c.tactile_dim)?);
            } else {
                match k.as_str() {
                    "prompt" => match v {
                        Value::String(s) => {
                            let s = s.as_str().ok_or_else(|| WireError("prompt is not valid UTF-8".into()))?;
                            if s.chars().count() > MAX_PROMPT_CHARS {
                                return Err(WireError(format!("prompt longer than {MAX_PROMPT_CHARS} characters")));
                            }
                            r.prompt = Some(s.to_string());
                        }
                        other => return Err(WireError(format!("prompt must be a string, got {}", wire::kind(other)))),
                    },
                    "z" => {
                        let (z, _) = wire::numbers(v, "z")?;
                        if z.len() != c.preset.model.style_dim {
                            return Err(WireError(format!(
                                "z has {} values, the style latent {}",
                                z.len(),
                                c.preset.model.style_dim
                            )));
                        }
                        r.z = Some(z);
                    }
                    "reset" => match v {
                        Value::Boolean(b) => r.reset = *b,
                        other => {
                            return Err(WireError(format!("reset must be true or false, got {}", wire::kind(other))))
                        }
                    },
                    "__ctrl__" => match v.as_str() {
                        Some(s @ ("episode_start" | "episode_end")) => r.ctrl = Some(s.to_string()),
                        _ => return Err(WireError("__ctrl__ must be \"episode_start\" or \"episode_end\"".into())),
                    },
                    _ if is_observation(&k) => r.ignored.push(k),
                    _ => {
                        let mut known = vec![shared.state_key().to_string()];
                        known.extend(shared.tactile_key().map(String::from));
                        known.extend(["prompt", "z", "reset", "__ctrl__"].map(String::from));
                        return Err(WireError(format!("unknown key '{k}' (this policy reads {known:?})")));
                    }
                }
            }
        }
        if r.tactile.is_some() && r.state.is_none() {
            return Err(WireError(format!("{} without {}", shared.tactile_key().unwrap_or(""), shared.state_key())));
        }
        if r.state.is_some() && r.tactile.is_none() && c.tactile_dim > 0 {
            return Err(WireError(format!(
                "{} without {}: this policy reads touch",
                shared.state_key(),
                shared.tactile_key().unwrap_or("")
            )));
        }
        Ok(r)
    }
}

/// A robot's session.
pub struct Session {
    pub id: String,
    shared: Arc<Shared>,
    run: model::PolicySession,
    conversation: StyleTalk,
    z: Vec<f64>,
    /// The style changed since the episode's cache was built.
    restyle: bool,
    /// Whether the style input is known (a text-conditioned policy has none before a prompt).
    z_set: bool,
    /// The next observation starts a new episode.
    reset_next: bool,
    previous_command: Option<Vec<f64>>,
    /// The last prompt a request carried: the same text again is the standing instruction, not a
    /// new request (openpi clients send their prompt with every observation).
    last_prompt: Option<String>,
    pub requests: u64,
    pub errors: u64,
}

impl Session {
    pub fn new(id: String, shared: Arc<Shared>) -> Self {
        let conversation = StyleTalk::new(&shared.style);
        let dim = shared.policy.meta.config.preset.model.style_dim;
        let mut z = vec![0.0; dim];
        for (v, start) in z.iter_mut().zip(conversation.current_z()) {
            *v = start;
        }
        let z_set = shared.text.is_none();
        Self {
            id,
            run: model::PolicySession::new(shared.policy.clone()),
            shared,
            conversation,
            z_set,
            z,
            restyle: false,
            reset_next: true,
            previous_command: None,
            last_prompt: None,
            requests: 0,
            errors: 0,
        }
    }

    /// The style in use.
    pub fn z(&self) -> &[f64] {
        &self.z
    }

    /// Control steps of the current episode.
    pub fn steps(&self) -> usize {
        self.run.steps()
    }

    /// Asks the reasoner (a relative prompt starts from the session's z); the new z applies from
    /// the next step. Returns the decision as JSON.
    pub fn prompt(&mut self, prompt: &str) -> Result<serde_json::Value, String> {
        let axes = self.conversation.current_z().len();
        if self.shared.text.is_none() && self.z.len() != axes {
            return Err(format!(
                "prompts need one named style per dimension of z; this policy's z has {} and its reasoner {axes}",
                self.z.len()
            ));
        }
        let (z, decision) = decide(&self.shared, &mut self.conversation, prompt)?;
        self.z = z;
        self.z_set = true;
        self.restyle = true;
        Ok(decision)
    }

    /// Sets z directly; it applies from the next step.
    pub fn set_z(&mut self, z: Vec<f64>) -> Result<(), String> {
        // (The policy computes in f32: a z past its range would reach it as infinity.)
        if z.len() != self.z.len() || z.iter().any(|v| !(*v as f32).is_finite()) {
            return Err(format!("z must be {} finite value(s) below {:e} in size", self.z.len(), f32::MAX));
        }
        self.conversation.set_z(&z);
        self.z = z;
        self.z_set = true;
        self.restyle = true;
        Ok(())
    }

    /// Answers one request.
    pub fn handle(&mut self, req: Request) -> Result<Value, String> {
        let t0 = Instant::now();
        self.requests += 1;
        if req.ctrl.is_some() || req.reset {
            self.reset_next = true;
        }
        if let Some(z) = req.z {
            self.set_z(z)?;
        }
        let decision = match req.prompt {
            Some(p) if self.last_prompt.as_deref() != Some(p.as_str()) => {
                let d = self.prompt(&p)?;
                self.last_prompt = Some(p);
                Some(d)
            }
            _ => None,
        };
        let mut reply = vec![("session", Value::String(self.id.as_str().into()))];
        if self.shared.text.is_none() {
            reply.push(("z", Value::Array(self.z.iter().map(|&v| Value::F64(v)).collect())));
        }
        if let Some(d) = &decision {
            reply.push(("decision", wire::from_json(d)));
        }
        if !req.ignored.is_empty() {
            let mut keys = req.ignored.clone();
            keys.sort();
            reply.push(("ignored", Value::Array(keys.into_iter().map(|k| Value::String(k.into())).collect())));
        }
        let Some(state) = req.state else {
            if let Some(c) = req.ctrl {
                reply.push(("__ack__", Value::String(c.into())));
            }
            reply.push(("step", Value::from(self.run.steps() as u64)));
            return Ok(wire::map(reply));
        };
        if !self.z_set {
            return Err("a text-conditioned policy needs a prompt before its first step".into());
        }
        let tactile = req.tactile.unwrap_or_default();
        let started_episode = self.reset_next || !self.run.started();
        if started_episode {
            self.run.reset(&self.z, &state).map_err(|e| e.to_string())?;
            self.previous_command = Some(state.clone());
            self.reset_next = false;
            self.restyle = false;
        } else if self.restyle {
            self.run.restyle(&self.z).map_err(|e| e.to_string())?;
            self.restyle = false;
        }
        let t_policy = Instant::now();
        let command = self.run.act(&state, &tactile).map_err(|e| e.to_string())?;
        let policy_ms = t_policy.elapsed().as_secs_f64() * 1e3;
        let filtered = match (&self.shared.limits, &self.previous_command) {
            (Some((task, limits)), Some(prev)) => {
                limits.filter(*task, prev, &command, self.shared.control_dt).map_err(|e| e.to_string())?
            }
            _ => {
                if command.iter().any(|v| !v.is_finite()) {
                    return Err("the policy produced a non-finite command".into());
                }
                command.clone()
            }
        };
        let clipped = filtered != command;
        self.previous_command = Some(filtered.clone());
        reply.push(("actions", wire::ndarray_f64(&filtered, &[1, filtered.len()])));
        reply.push(("step", Value::from(self.run.steps() as u64)));
        reply.push(("episode_start", Value::Boolean(started_episode)));
        reply.push(("filtered", Value::Boolean(clipped)));
        reply.push(("policy_timing", wire::map(vec![("infer_ms", Value::F64(policy_ms))])));
        let total_ms = t0.elapsed().as_secs_f64() * 1e3;
        reply.push(("server_timing", wire::map(vec![("infer_ms", Value::F64(total_ms))])));
        Ok(wire::map(reply))
    }
}
