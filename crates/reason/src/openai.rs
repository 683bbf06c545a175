//! A reasoner behind any OpenAI-compatible chat-completions endpoint (OpenAI, Ollama, vLLM, the
//! llama.cpp server), asked for a JSON-schema answer {z, kind, explanation}.
//!
//! Every failure — timeout, refused connection, HTTP 4xx/5xx, malformed or truncated JSON, a
//! missing field, a non-finite or far out-of-range z, a refusal — yields the context's safe
//! decision (keep the previous z) with the reason in `Decision::error`. Timeouts, refused
//! connections, 429 and 5xx are retried a bounded number of times with exponential backoff.
//! The API key is sent only in the `Authorization` header and is scrubbed from every message.

use std::time::Duration;

use serde_json::{json, Value};

use crate::context::{Decision, DecisionKind, Reasoner, StyleContext};
use crate::{SpaceDecision, StyleSpace};

/// How far outside the range (as a fraction of it) an answer may be and still be clamped
/// rather than rejected (rounding in the model's output).
pub const OUT_OF_RANGE_TOLERANCE: f64 = 0.05;

/// Settings of the client.
#[derive(Clone)]
pub struct OpenAiConfig {
    /// Base URL up to the API version, e.g. `https://api.openai.com/v1`.
    pub base_url: String,
    pub model: String,
    /// Bearer token; `None` sends no `Authorization` header (local servers).
    pub api_key: Option<String>,
    /// Limit on one whole request (connect, send, wait, read).
    pub timeout: Duration,
    /// Retries after the first attempt, for transient failures only.
    pub max_retries: u32,
    /// Wait before the first retry; doubled for each further one.
    pub backoff: Duration,
    pub temperature: Option<f64>,
}

impl std::fmt::Debug for OpenAiConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OpenAiConfig")
            .field("base_url", &self.base_url)
            .field("model", &self.model)
            .field("api_key", &self.api_key.as_ref().map(|_| "<set>"))
            .field("timeout", &self.timeout)
            .field("max_retries", &self.max_retries)
            .field("backoff", &self.backoff)
            .field("temperature", &self.temperature)
            .finish()
    }
}

impl OpenAiConfig {
    pub fn new(base_url: impl Into<String>, model: impl Into<String>) -> Self {
        Self {
            base_url: base_url.into(),
            model: model.into(),
            api_key: None,
            timeout: Duration::from_secs(30),
            max_retries: 2,
            backoff: Duration::from_millis(500),
            temperature: Some(0.0),
        }
    }

    pub fn endpoint(&self) -> String {
        format!("{}/chat/completions", self.base_url.trim_end_matches('/'))
    }
}

/// The chat-completions reasoner.
pub struct OpenAiReasoner {
    config: OpenAiConfig,
    agent: ureq::Agent,
    /// Set once the server refused a JSON-schema `response_format` (a 400 naming it): from
    /// then on the requests ask for a JSON object (`{"type": "json_object"}`), whose answer is
    /// checked the same way.
    json_object_only: std::sync::atomic::AtomicBool,
}

/// Why one attempt failed, and whether another attempt may help.
#[derive(Debug)]
enum Failure {
    /// Another attempt may help; the server may have said when (`Retry-After`).
    Transient(String, Option<Duration>),
    Fatal(String),
}

/// Largest answer body read (a chat completion is a few kB).
pub const MAX_ANSWER_BYTES: u64 = 4 << 20;

/// Longest `Retry-After` we honour; a longer one ends the retries.
pub const MAX_RETRY_AFTER: Duration = Duration::from_secs(30);

/// A `Retry-After` header in seconds (the HTTP-date form is not honoured: we wait our own backoff).
fn retry_after(value: Option<&str>) -> Option<Duration> {
    let secs: f64 = value?.trim().parse().ok()?;
    (secs.is_finite() && secs >= 0.0).then(|| Duration::from_secs_f64(secs.min(3600.0)))
}

impl OpenAiReasoner {
    pub fn new(config: OpenAiConfig) -> Self {
        // The crypto provider is named here: ureq would otherwise look for a process-wide one
        // and panic at the first HTTPS request when there is none. `ring` rather than rustls's
        // default aws-lc-rs, whose C build is minutes of a two-core machine's clean build; the
        // price is no post-quantum key exchange (rustls deprecates ring's provider for that
        // reason): TLS 1.3 and 1.2 with X25519 and the P-curves, certificates checked against
        // the webpki roots as before.
        #[allow(deprecated)]
        let provider = rustls::crypto::ring::default_provider();
        let tls = ureq::tls::TlsConfig::builder()
            .provider(ureq::tls::TlsProvider::Rustls)
            .unversioned_rustls_crypto_provider(std::sync::Arc::new(provider))
            .build();
        let agent: ureq::Agent = ureq::Agent::config_builder()
            .tls_config(tls)
            .timeout_global(Some(config.timeout))
            .http_status_as_error(false)
            .user_agent(concat!("tacstyle/", env!("CARGO_PKG_VERSION")))
            .build()
            .into();
        Self { config, agent, json_object_only: std::sync::atomic::AtomicBool::new(false) }
    }

    pub fn config(&self) -> &OpenAiConfig {
        &self.config
    }

    /// Removes the API key from any text that could reach a log or an error.
    fn redact(&self, text: &str) -> String {
        match &self.config.api_key {
            Some(key) if !key.is_empty() => text.replace(key.as_str(), "[redacted]"),
            _ => text.to_string(),
        }
    }

    /// The system prompt: range, both end labels, the previous z and the step-size guidance.
    pub fn system_prompt(ctx: &StyleContext) -> String {
        let range = ctx.range();
        let current = match ctx.z_prev {
            Some(z) => format!("The current z is {z:.4}."),
            None => format!(
                "No style has been chosen yet; treat the midpoint {:.4} as the current z for relative requests.",
                ctx.midpoint()
            ),
        };
        format!(
            "You set the style of a robot policy. Task: {task}.\n\
             The style is one number z in [{lo:.4}, {hi:.4}], and the behaviour changes linearly along it.\n\
             z = {lo:.4} is the demonstrated style \"{label_lo}\".\n\
             z = {hi:.4} is the demonstrated style \"{label_hi}\".\n\
             {values}{current}\n\
             Answer every user message with a JSON object {{\"z\": number, \"kind\": \"absolute\" | \"relative\" | \"unchanged\", \"explanation\": string}}.\n\
             - kind \"absolute\" when the user names a style: place z from the meaning of the two ends and the requested intensity; \
             a request for one end's behaviour goes near that end; \"moderate\", \"medium\", \"normal\" or \"balanced\" goes near the midpoint {mid:.4}.\n\
             - kind \"relative\" when the user asks for a change from the current style: move from the current z toward the matching end, \
             by 10-20% of the range ({small_lo:.4} to {small_hi:.4} in z) for small requests such as \"a bit\" or \"slightly\", \
             and by 30-40% ({large_lo:.4} to {large_hi:.4}) for strong ones such as \"much\" or \"a lot\".\n\
             - kind \"unchanged\" when the user wants to keep the style or the message is not about the style: answer the current z.\n\
             - z must lie inside the range. explanation: one short sentence.",
            task = ctx.task,
            lo = ctx.z_min,
            hi = ctx.z_max,
            label_lo = ctx.label_min,
            label_hi = ctx.label_max,
            values = match &ctx.values {
                Some(v) => format!(
                    "The {name} measured at z = {lo:.4} is {a}{unit}, at z = {hi:.4} {b}{unit}; a requested {name} goes between them linearly.\n",
                    name = v.name,
                    a = v.at_min,
                    b = v.at_max,
                    unit = if v.unit.is_empty() { String::new() } else { format!(" {}", v.unit) },
                    lo = ctx.z_min,
                    hi = ctx.z_max,
                ),
                None => String::new(),
            },
            mid = ctx.midpoint(),
            small_lo = 0.1 * range,
            small_hi = 0.2 * range,
            large_lo = 0.3 * range,
            large_hi = 0.4 * range,
        )
    }

    /// The request body for a prompt in a context (history included as earlier turns).
    pub fn request_body(&self, ctx: &StyleContext, prompt: &str) -> Value {
        let mut messages = vec![json!({"role": "system", "content": Self::system_prompt(ctx)})];
        for turn in &ctx.history {
            messages.push(json!({"role": "user", "content": format!("Current z: {:.4}\nUser instruction: {}", turn.z_before, turn.prompt)}));
            messages.push(json!({"role": "assistant", "content": json!({"z": turn.z, "kind": turn.kind.name(), "explanation": ""}).to_string()}));
        }
        messages.push(json!({"role": "user", "content": format!("Current z: {:.4}\nUser instruction: {}", ctx.current(), prompt)}));
        let schema = json!({
            "type": "object",
            "properties": {
                "z": {"type": "number"},
                "kind": {"type": "string", "enum": ["absolute", "relative", "unchanged"]},
                "explanation": {"type": "string"}
            },
            "required": ["z", "kind", "explanation"],
            "additionalProperties": false
        });
        self.body(messages, "style_decision", schema)
    }

    /// A chat-completions body asking for a strict JSON-schema answer.
    fn body(&self, messages: Vec<Value>, name: &str, schema: Value) -> Value {
        let mut body = json!({
            "model": self.config.model,
            "messages": messages,
            "response_format": {"type": "json_schema", "json_schema": {"name": name, "strict": true, "schema": schema}}
        });
        if self.json_object_only.load(std::sync::atomic::Ordering::Relaxed) {
            body["response_format"] = json!({"type": "json_object"});
        }
        if let Some(t) = self.config.temperature {
            body["temperature"] = json!(t);
        }
        body
    }

    /// The system prompt for a latent over several named styles: per axis its range, both end
    /// labels and current value, and the rule that an axis the user does not mention keeps it.
    pub fn space_system_prompt(space: &StyleSpace) -> String {
        let mut axes = String::new();
        for a in &space.axes {
            let c = &a.context;
            axes.push_str(&format!(
                "- \"{name}\" ({unit}): z in [{lo:.4}, {hi:.4}]; z = {lo:.4} is \"{label_lo}\", z = {hi:.4} is \"{label_hi}\"; {current}.\n",
                name = a.name,
                unit = a.unit,
                lo = c.z_min,
                hi = c.z_max,
                label_lo = c.label_min,
                label_hi = c.label_max,
                current = match c.z_prev {
                    Some(z) => format!("the current z is {z:.4}"),
                    None => format!("no value chosen yet, the midpoint {:.4} counts as current", c.midpoint()),
                },
            ));
        }
        format!(
            "You set the style of a robot policy. Task: {task}.\n\
             The style has {n} independent axes, each one number z that changes the behaviour linearly along it:\n\
             {axes}\
             Answer every user message with a JSON object {{\"axes\": {{<axis name>: {{\"z\": number, \"kind\": \"absolute\" | \"relative\" | \"unchanged\"}}, ...}}, \"explanation\": string}} with every axis.\n\
             - Change only the axes the user's message is about; every other axis is \"unchanged\" with its current z.\n\
             - kind \"absolute\" when the user names a style on that axis: place z from the meaning of its two ends; \
             \"moderate\", \"medium\", \"normal\" goes near the axis's midpoint.\n\
             - kind \"relative\" when the user asks for a change on that axis from its current style: move toward the matching end \
             by 10-20% of that axis's range for small requests such as \"a bit\", by 30-40% for strong ones such as \"much\".\n\
             - Every z must lie inside its axis's range. explanation: one short sentence.",
            task = space.task,
            n = space.axes.len(),
        )
    }

    /// The request body for a prompt over a latent with several named styles.
    pub fn space_request_body(&self, space: &StyleSpace, prompt: &str) -> Value {
        let current = |pick: &dyn Fn(&StyleContext) -> f64| -> String {
            space.axes.iter().map(|a| format!("{} {:.4}", a.name, pick(&a.context))).collect::<Vec<_>>().join(", ")
        };
        let mut messages = vec![json!({"role": "system", "content": Self::space_system_prompt(space)})];
        let turns = space.axes.iter().map(|a| a.context.history.len()).min().unwrap_or(0);
        for t in 0..turns {
            let before = current(&|c: &StyleContext| c.history[c.history.len() - turns + t].z_before);
            let prompt = &space.axes[0].context.history[space.axes[0].context.history.len() - turns + t].prompt;
            messages
                .push(json!({"role": "user", "content": format!("Current z: {before}\nUser instruction: {prompt}")}));
            let mut axes = serde_json::Map::new();
            for a in &space.axes {
                let turn = &a.context.history[a.context.history.len() - turns + t];
                axes.insert(a.name.clone(), json!({"z": turn.z, "kind": turn.kind.name()}));
            }
            messages
                .push(json!({"role": "assistant", "content": json!({"axes": axes, "explanation": ""}).to_string()}));
        }
        let now = current(&|c: &StyleContext| c.current());
        messages.push(json!({"role": "user", "content": format!("Current z: {now}\nUser instruction: {prompt}")}));
        let mut properties = serde_json::Map::new();
        for a in &space.axes {
            properties.insert(
                a.name.clone(),
                json!({
                    "type": "object",
                    "properties": {
                        "z": {"type": "number"},
                        "kind": {"type": "string", "enum": ["absolute", "relative", "unchanged"]}
                    },
                    "required": ["z", "kind"],
                    "additionalProperties": false
                }),
            );
        }
        let names: Vec<&str> = space.axes.iter().map(|a| a.name.as_str()).collect();
        let schema = json!({
            "type": "object",
            "properties": {
                "axes": {"type": "object", "properties": properties, "required": names, "additionalProperties": false},
                "explanation": {"type": "string"}
            },
            "required": ["axes", "explanation"],
            "additionalProperties": false
        });
        self.body(messages, "style_decision_per_axis", schema)
    }

    fn attempt(&self, body: &str) -> Result<String, Failure> {
        let mut request = self.agent.post(self.config.endpoint()).header("Content-Type", "application/json");
        if let Some(key) = &self.config.api_key {
            request = request.header("Authorization", format!("Bearer {key}"));
        }
        let mut response = match request.send(body) {
            Ok(r) => r,
            Err(ureq::Error::Timeout(_)) => {
                return Err(Failure::Transient(
                    format!("no answer within {:.1} s", self.config.timeout.as_secs_f64()),
                    None,
                ))
            }
            Err(e @ (ureq::Error::Io(_) | ureq::Error::ConnectionFailed | ureq::Error::HostNotFound)) => {
                return Err(Failure::Transient(format!("connection failed: {e}"), None))
            }
            Err(e) => return Err(Failure::Fatal(format!("request failed: {e}"))),
        };
        let status = response.status().as_u16();
        let wait = retry_after(response.headers().get("retry-after").and_then(|v| v.to_str().ok()));
        let text = match response.body_mut().with_config().limit(MAX_ANSWER_BYTES).read_to_string() {
            // The key is taken out of everything the server sent before any of it is cut,
            // parsed, logged or shown.
            Ok(t) => self.redact(&t),
            Err(ureq::Error::Timeout(_)) => {
                return Err(Failure::Transient(
                    format!("answer not complete within {:.1} s", self.config.timeout.as_secs_f64()),
                    None,
                ))
            }
            // The same request would get the same oversized answer: not retried.
            Err(ureq::Error::BodyExceedsLimit(n)) => {
                return Err(Failure::Fatal(format!("the answer is larger than {n} bytes")))
            }
            Err(e) => return Err(Failure::Transient(format!("reading the answer failed: {e}"), None)),
        };
        if status == 429 || status >= 500 {
            return Err(Failure::Transient(format!("HTTP {status}: {}", snippet(&text)), wait));
        }
        if status != 200 {
            return Err(Failure::Fatal(format!("HTTP {status}: {}", snippet(&text))));
        }
        Ok(text)
    }

    /// [`Self::call`] with a request body; a server that refuses the JSON-schema
    /// `response_format` (HTTP 400 or 422 naming it: servers that only know JSON mode) is asked
    /// once more with `{"type": "json_object"}`, and so is every later request.
    fn call_body(&self, mut body: Value) -> Result<String, String> {
        use std::sync::atomic::Ordering;
        match self.call(&body.to_string()) {
            Err(msg) if !self.json_object_only.load(Ordering::Relaxed) && refuses_schema(&msg) => {
                self.json_object_only.store(true, Ordering::Relaxed);
                tracing::warn!(
                    "the reasoner's server refused a JSON-schema response_format ({}); asking for a JSON object from now on",
                    self.redact(&msg)
                );
                body["response_format"] = json!({"type": "json_object"});
                self.call(&body.to_string())
                    .map_err(|e| format!("{e} (asked for a JSON object after the server refused a JSON schema)"))
            }
            other => other,
        }
    }

    /// Calls the endpoint with bounded retries; returns the response text of a 200.
    fn call(&self, body: &str) -> Result<String, String> {
        let mut wait = self.config.backoff;
        let mut attempt = 0;
        loop {
            match self.attempt(body) {
                Ok(text) => return Ok(text),
                Err(Failure::Fatal(msg)) => return Err(msg),
                Err(Failure::Transient(msg, _)) if attempt >= self.config.max_retries => {
                    return Err(if attempt == 0 { msg } else { format!("{msg} (after {} attempts)", attempt + 1) });
                }
                Err(Failure::Transient(msg, Some(asked))) if asked > MAX_RETRY_AFTER => {
                    return Err(format!("{msg} (the server asks to wait {:.0} s: not retrying)", asked.as_secs_f64()));
                }
                Err(Failure::Transient(msg, asked)) => {
                    // The server's Retry-After when it gave one (never less than our backoff).
                    let pause = asked.map_or(wait, |a| a.max(wait));
                    tracing::warn!(
                        "reasoner attempt {} failed: {}; retrying in {:?}",
                        attempt + 1,
                        self.redact(&msg),
                        pause
                    );
                    std::thread::sleep(pause);
                    wait = wait.saturating_mul(2);
                    attempt += 1;
                }
            }
        }
    }
}

/// Whether a failed call's message is a server's refusal of the JSON-schema `response_format`.
fn refuses_schema(msg: &str) -> bool {
    let m = msg.to_ascii_lowercase();
    (m.starts_with("http 400") || m.starts_with("http 422"))
        && (m.contains("response_format") || m.contains("json_schema") || m.contains("response format"))
}

fn snippet(text: &str) -> String {
    let t: String = text.chars().take(200).collect();
    let t = t.replace(['\n', '\r'], " ");
    if text.chars().count() > 200 {
        format!("{t}…")
    } else {
        t
    }
}

/// Parses a chat-completions response into a raw decision (z not yet clamped).
pub fn parse_response(text: &str, ctx: &StyleContext) -> Result<Decision, String> {
    let obj = answer_object(text)?;
    let explanation = explanation_of(&obj)?;
    decision_of(&obj, ctx, explanation)
}

/// The JSON object a chat-completions response's message holds (refusals and cut-off answers
/// are errors).
fn answer_object(text: &str) -> Result<serde_json::Map<String, Value>, String> {
    let value: Value = serde_json::from_str(text).map_err(|e| format!("the response is not JSON ({e})"))?;
    let choice =
        value.get("choices").and_then(|c| c.get(0)).ok_or_else(|| "the response has no choices".to_string())?;
    let message = choice.get("message").ok_or_else(|| "the response has no message".to_string())?;
    if let Some(refusal) = message.get("refusal").and_then(Value::as_str).filter(|r| !r.trim().is_empty()) {
        return Err(format!("the model refused: {}", snippet(refusal)));
    }
    if choice.get("finish_reason").and_then(Value::as_str) == Some("length") {
        return Err("the answer was cut off (finish_reason = length)".into());
    }
    let content =
        message.get("content").and_then(Value::as_str).ok_or_else(|| "the message has no text content".to_string())?;
    let body = strip_fences(without_thinking(content));
    // A model that wrote words around its object ("Here it is: {…}") still gave the object; it is
    // checked like any other.
    let answer: Value = serde_json::from_str(body)
        .or_else(|e| first_object(body).and_then(|o| serde_json::from_str(o).ok()).ok_or(e))
        .map_err(|e| format!("the answer is not a JSON object ({e}): {}", snippet(content)))?;
    match answer {
        Value::Object(obj) => Ok(obj),
        _ => Err(format!("the answer is not a JSON object: {}", snippet(content))),
    }
}

fn explanation_of(obj: &serde_json::Map<String, Value>) -> Result<String, String> {
    match obj.get("explanation") {
        Some(Value::String(s)) => Ok(s.clone()),
        Some(_) => Err("`explanation` is not a string".into()),
        None => Err("the answer has no field `explanation`".into()),
    }
}

/// One axis's {z, kind} in an answer, checked against that axis's range.
fn decision_of(
    obj: &serde_json::Map<String, Value>,
    ctx: &StyleContext,
    explanation: String,
) -> Result<Decision, String> {
    let z = match obj.get("z") {
        Some(Value::Number(n)) => n.as_f64().ok_or_else(|| "z is not a number".to_string())?,
        Some(other) => return Err(format!("z is not a number: {}", snippet(&other.to_string()))),
        None => return Err("the answer has no field `z`".into()),
    };
    let kind = match obj.get("kind") {
        Some(Value::String(s)) => DecisionKind::parse(s).ok_or_else(|| format!("unknown kind `{}`", snippet(s)))?,
        Some(_) => return Err("`kind` is not a string".into()),
        None => return Err("the answer has no field `kind`".into()),
    };
    if !z.is_finite() {
        return Err(format!("z is not finite ({z})"));
    }
    let slack = OUT_OF_RANGE_TOLERANCE * ctx.range();
    if z < ctx.z_min - slack || z > ctx.z_max + slack {
        return Err(format!("z = {z} is outside the range [{:.4}, {:.4}]", ctx.z_min, ctx.z_max));
    }
    let z = if kind == DecisionKind::Unchanged { ctx.current() } else { z };
    Ok(Decision { z, kind, explanation, error: None, position: None, rule: None })
}

/// Parses a chat-completions response for a latent over several named styles: an object
/// {"axes": {name: {z, kind}}, "explanation"} with every axis of the space, each checked
/// against its own range (z not yet clamped).
pub fn parse_space_response(text: &str, space: &StyleSpace) -> Result<SpaceDecision, String> {
    let obj = answer_object(text)?;
    let explanation = explanation_of(&obj)?;
    let axes = match obj.get("axes") {
        Some(Value::Object(a)) => a,
        Some(_) => return Err("`axes` is not an object".into()),
        None => return Err("the answer has no field `axes`".into()),
    };
    if let Some(extra) = axes.keys().find(|k| space.axis(k).is_none()) {
        return Err(format!("the answer names a style axis `{}` the policy does not have", snippet(extra)));
    }
    let mut out = Vec::with_capacity(space.axes.len());
    for a in &space.axes {
        let value = match axes.get(&a.name) {
            Some(Value::Object(v)) => v,
            Some(_) => return Err(format!("the answer for `{}` is not an object", a.name)),
            None => return Err(format!("the answer has no value for the style axis `{}`", a.name)),
        };
        out.push(decision_of(value, &a.context, explanation.clone()).map_err(|e| format!("{}: {e}", a.name))?);
    }
    Ok(SpaceDecision { axes: out, explanation })
}

/// Accepts an answer wrapped in a Markdown code fence, as some local servers send.
/// The answer after a reasoning model's "<think>…</think>" block (local servers often return it
/// in the content); the whole content when there is none.
fn without_thinking(content: &str) -> &str {
    let t = content.trim_start();
    match t.strip_prefix("<think>").and_then(|rest| rest.find("</think>").map(|k| &rest[k + "</think>".len()..])) {
        Some(after) => after,
        None => content,
    }
}

/// The first balanced `{…}` of a text (braces inside JSON strings ignored), or None.
fn first_object(text: &str) -> Option<&str> {
    let start = text.find('{')?;
    let (mut depth, mut in_string, mut escaped) = (0usize, false, false);
    for (k, c) in text[start..].char_indices() {
        match c {
            _ if escaped => escaped = false,
            '\\' if in_string => escaped = true,
            '"' => in_string = !in_string,
            '{' if !in_string => depth += 1,
            '}' if !in_string => {
                depth -= 1;
                if depth == 0 {
                    return Some(&text[start..start + k + 1]);
                }
            }
            _ => {}
        }
    }
    None
}

fn strip_fences(content: &str) -> &str {
    let t = content.trim();
    let Some(rest) = t.strip_prefix("```") else { return t };
    let rest = rest.strip_prefix("json").unwrap_or(rest);
    rest.strip_suffix("```").unwrap_or(rest).trim()
}

impl Reasoner for OpenAiReasoner {
    fn name(&self) -> String {
        format!("openai:{}", self.config.model)
    }

    fn decide(&self, ctx: &StyleContext, prompt: &str) -> Decision {
        let outcome = self.call_body(self.request_body(ctx, prompt)).and_then(|text| parse_response(&text, ctx));
        match outcome {
            Ok(mut decision) => {
                decision.explanation = self.redact(&decision.explanation);
                ctx.validate(decision)
            }
            Err(msg) => {
                let msg = self.redact(&msg);
                tracing::warn!("reasoner {} failed: {msg}; keeping the previous z", self.name());
                ctx.fallback(msg)
            }
        }
    }

    fn decide_space(&self, space: &StyleSpace, prompt: &str) -> SpaceDecision {
        match self.call_body(self.space_request_body(space, prompt)).and_then(|text| parse_space_response(&text, space))
        {
            Ok(mut decision) => {
                decision.explanation = self.redact(&decision.explanation);
                for (d, a) in decision.axes.iter_mut().zip(&space.axes) {
                    d.explanation = decision.explanation.clone();
                    *d = a.context.validate(d.clone());
                }
                decision
            }
            Err(msg) => {
                let msg = self.redact(&msg);
                tracing::warn!("reasoner {} failed: {msg}; keeping the previous style on every axis", self.name());
                space.fallback(msg)
            }
        }
    }
}
