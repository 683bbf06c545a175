//! The Rust side of the protocol: a client that speaks to `tacstyle serve` (or any server with
//! the same protocol) the way `openpi-client` does, and runs simulated rollouts through it.

use std::net::TcpStream;

use rmpv::Value;
use tungstenite::client::IntoClientRequest;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::Message;

use crate::wire;

#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    #[error("connecting to {url}: {message}")]
    Connect { url: String, message: String },
    #[error("the server answered with an error: {0}")]
    Server(String),
    #[error("{0}")]
    Protocol(String),
}

/// One answer to an observation.
#[derive(Clone, Debug)]
pub struct Reply {
    pub actions: Vec<f64>,
    pub z: Vec<f64>,
    pub step: u64,
    /// The reasoner's decision when the request carried a prompt (as JSON).
    pub decision: Option<serde_json::Value>,
    /// The server's time for the request, in milliseconds.
    pub server_ms: f64,
}

/// A session on a policy server.
///
/// ```no_run
/// # fn main() -> Result<(), Box<dyn std::error::Error>> {
/// # let (state, tactile) = (vec![0.0; 7], vec![0.0; 3]);
/// let mut policy = serve::RemotePolicy::connect("ws://127.0.0.1:8000", None)?;
/// let first = policy.step(&state, &tactile, vec![("reset", true.into()), ("prompt", "wipe firmly".into())])?;
/// let next = policy.step(&state, &tactile, vec![])?; // next.actions: joint targets
/// let mut env = eval::env_for(sim::Task::Wipe, 0.0)?; // or a whole rollout through it:
/// let result = eval::rollout(&mut policy, env.as_mut(), &[0.1], 0, false)?;
/// # let _ = (first, next, result);
/// # Ok(())
/// # }
/// ```
pub struct RemotePolicy {
    ws: tungstenite::WebSocket<MaybeTlsStream<TcpStream>>,
    /// The metadata frame the server sent on connect.
    pub metadata: serde_json::Value,
    state_key: String,
    tactile_key: Option<String>,
    /// A reset (and the z to start with) for the next observation.
    pending: Option<Vec<f64>>,
    rollout_steps: usize,
    /// The session's z as of the last reply (at first, the server's starting z).
    pub last_z: Vec<f64>,
}

impl RemotePolicy {
    /// Connects to `url` (`ws://HOST:PORT`), with `token` as openpi's `Api-Key` when given.
    pub fn connect(url: &str, token: Option<&str>) -> Result<Self, ClientError> {
        let cerr = |m: String| ClientError::Connect { url: url.to_string(), message: m };
        let mut request = url.into_client_request().map_err(|e| cerr(e.to_string()))?;
        if let Some(t) = token {
            let value =
                format!("Api-Key {t}").parse().map_err(|_| cerr("the token is not a valid header value".into()))?;
            request.headers_mut().insert("Authorization", value);
        }
        let (mut ws, _) = tungstenite::connect(request).map_err(|e| cerr(e.to_string()))?;
        if let MaybeTlsStream::Plain(s) = ws.get_mut() {
            let _ = s.set_nodelay(true);
        }
        let first = read_binary(&mut ws)?;
        let metadata = wire::to_json(&wire::decode(&first).map_err(|e| ClientError::Protocol(e.0))?);
        let obs = metadata.get("observation").and_then(|o| o.as_object()).cloned().unwrap_or_default();
        let mut keys: Vec<String> = obs.keys().cloned().collect();
        keys.sort();
        let state_key = keys
            .iter()
            .find(|k| k.ends_with("state"))
            .cloned()
            .ok_or_else(|| ClientError::Protocol("the metadata names no state feature".into()))?;
        let tactile_key = keys.into_iter().find(|k| *k != state_key);
        let rollout_steps = metadata.get("rollout_steps").and_then(|v| v.as_u64()).unwrap_or(0) as usize;
        // One number for one style, one per axis for a latent over several named styles.
        let last_z = match metadata.get("z_start") {
            Some(serde_json::Value::Array(a)) => a.iter().filter_map(|z| z.as_f64()).collect(),
            Some(z) => z.as_f64().into_iter().collect(),
            None => Vec::new(),
        };
        Ok(Self { ws, metadata, state_key, tactile_key, pending: None, rollout_steps, last_z })
    }

    /// The session id the server gave this connection (for `POST /style`).
    pub fn session(&self) -> Option<&str> {
        self.metadata.get("session").and_then(|s| s.as_str())
    }

    /// Sends one frame and returns the decoded answer; a text frame is the server's error.
    pub fn infer(&mut self, frame: &Value) -> Result<Value, ClientError> {
        self.ws.send(Message::binary(wire::encode(frame))).map_err(|e| ClientError::Protocol(e.to_string()))?;
        let bytes = read_binary(&mut self.ws)?;
        wire::decode(&bytes).map_err(|e| ClientError::Protocol(e.0))
    }

    /// Sends a prompt (no observation): the server's reasoner decides the session's next z.
    pub fn prompt(&mut self, prompt: &str) -> Result<Reply, ClientError> {
        let v = self.infer(&wire::map(vec![("prompt", Value::String(prompt.into()))]))?;
        self.record(reply(&v))
    }

    /// Sets the session's z directly (no observation).
    pub fn set_z(&mut self, z: &[f64]) -> Result<Reply, ClientError> {
        let v = self.infer(&wire::map(vec![("z", Value::Array(z.iter().map(|&v| Value::F64(v)).collect()))]))?;
        self.record(reply(&v))
    }

    fn record(&mut self, r: Result<Reply, ClientError>) -> Result<Reply, ClientError> {
        if let Ok(r) = &r {
            if !r.z.is_empty() {
                self.last_z = r.z.clone();
            }
        }
        r
    }

    /// One observation (sent as float64, so the server sees exactly these values), with `extra`
    /// entries (a prompt, a z, a reset).
    pub fn step(&mut self, state: &[f64], tactile: &[f64], extra: Vec<(&str, Value)>) -> Result<Reply, ClientError> {
        let mut entries = vec![(self.state_key.as_str(), wire::ndarray_f64(state, &[state.len()]))];
        if let Some(k) = &self.tactile_key {
            entries.push((k.as_str(), wire::ndarray_f64(tactile, &[tactile.len()])));
        }
        entries.extend(extra);
        let frame = wire::map(entries);
        let v = self.infer(&frame)?;
        self.record(reply(&v))
    }
}

impl Drop for RemotePolicy {
    /// Ends the session with a closing handshake (the server logs a clean end).
    fn drop(&mut self) {
        let _ = self.ws.close(None);
        let _ = self.ws.flush();
    }
}

fn read_binary(ws: &mut tungstenite::WebSocket<MaybeTlsStream<TcpStream>>) -> Result<Vec<u8>, ClientError> {
    loop {
        match ws.read().map_err(|e| ClientError::Protocol(format!("reading from the server: {e}")))? {
            Message::Binary(b) => return Ok(b.to_vec()),
            Message::Text(t) => return Err(ClientError::Server(t.to_string())),
            Message::Close(c) => {
                return Err(ClientError::Protocol(format!(
                    "the server closed the connection{}",
                    c.map(|c| format!(": {}", c.reason)).unwrap_or_default()
                )))
            }
            _ => continue,
        }
    }
}

fn reply(v: &Value) -> Result<Reply, ClientError> {
    let m = wire::entries(v, "the reply").map_err(|e| ClientError::Protocol(e.0))?;
    let get = |k: &str| m.iter().find(|(key, _)| key == k).map(|(_, v)| *v);
    let actions = match get("actions") {
        Some(a) => wire::numbers(a, "actions").map_err(|e| ClientError::Protocol(e.0))?.0,
        None => Vec::new(),
    };
    let z = match get("z") {
        Some(z) => wire::numbers(z, "z").map_err(|e| ClientError::Protocol(e.0))?.0,
        None => Vec::new(),
    };
    Ok(Reply {
        actions,
        z,
        step: get("step").and_then(|s| s.as_u64()).unwrap_or(0),
        decision: get("decision").map(wire::to_json),
        server_ms: get("server_timing")
            .map(wire::to_json)
            .and_then(|t| t.get("infer_ms").and_then(|x| x.as_f64()))
            .unwrap_or(f64::NAN),
    })
}

impl eval::Controller for RemotePolicy {
    fn reset(&mut self, z: &[f64], _state: &[f64]) -> Result<(), eval::EvalError> {
        self.pending = Some(z.to_vec());
        Ok(())
    }

    fn act(&mut self, state: &[f64], tactile: &[f64]) -> Result<Vec<f64>, eval::EvalError> {
        let extra = match self.pending.take() {
            Some(z) => {
                vec![("reset", Value::Boolean(true)), ("z", Value::Array(z.into_iter().map(Value::F64).collect()))]
            }
            None => Vec::new(),
        };
        let r = self.step(state, tactile, extra).map_err(|e| eval::EvalError::Unsupported(e.to_string()))?;
        if r.actions.len() != state.len() {
            return Err(eval::EvalError::Invalid(format!(
                "the server sent {} action values for a state of {}",
                r.actions.len(),
                state.len()
            )));
        }
        Ok(r.actions)
    }

    fn rollout_steps(&self) -> usize {
        self.rollout_steps
    }
}
