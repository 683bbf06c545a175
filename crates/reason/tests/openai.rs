//! The OpenAI-compatible client against a real HTTP server on 127.0.0.1 that speaks the
//! chat-completions protocol with scripted answers, good and bad.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

use reason::{Conversation, DecisionKind, OpenAiConfig, OpenAiReasoner, Reasoner, StyleContext};
use serde_json::{json, Value};

const KEY: &str = "sk-test-0123456789abcdef-SECRET";

#[derive(Clone)]
struct Reply {
    status: u16,
    body: String,
    delay: Duration,
    /// Extra header lines, each ending in "\r\n".
    headers: String,
}

fn reply(status: u16, body: impl Into<String>) -> Reply {
    Reply { status, body: body.into(), delay: Duration::ZERO, headers: String::new() }
}

/// A chat-completions body whose message content is `content`.
fn completion(content: &str) -> String {
    json!({
        "id": "chatcmpl-1", "object": "chat.completion", "model": "scripted",
        "choices": [{"index": 0, "finish_reason": "stop", "message": {"role": "assistant", "content": content}}]
    })
    .to_string()
}

#[derive(Clone, Debug)]
struct Recorded {
    head: String,
    body: Value,
}

struct Server {
    base_url: String,
    requests: Arc<Mutex<Vec<Recorded>>>,
}

impl Server {
    /// Serves the replies in order (the last one repeats).
    fn start(replies: Vec<Reply>) -> Self {
        let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
        let addr = listener.local_addr().expect("addr");
        let requests = Arc::new(Mutex::new(Vec::new()));
        let log = Arc::clone(&requests);
        thread::spawn(move || {
            let mut n = 0usize;
            for stream in listener.incoming() {
                let Ok(stream) = stream else { continue };
                let r = replies[n.min(replies.len() - 1)].clone();
                n += 1;
                let log = Arc::clone(&log);
                thread::spawn(move || handle(stream, r, log));
            }
        });
        Self { base_url: format!("http://{addr}/v1"), requests }
    }

    fn requests(&self) -> Vec<Recorded> {
        self.requests.lock().expect("lock").clone()
    }
}

fn handle(stream: TcpStream, r: Reply, log: Arc<Mutex<Vec<Recorded>>>) {
    let mut reader = BufReader::new(stream.try_clone().expect("clone"));
    let mut head = String::new();
    let mut length = 0usize;
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line).unwrap_or(0) == 0 {
            return;
        }
        if line == "\r\n" {
            break;
        }
        if let Some(v) = line.to_ascii_lowercase().strip_prefix("content-length:") {
            length = v.trim().parse().unwrap_or(0);
        }
        head.push_str(&line);
    }
    let mut body = vec![0u8; length];
    if reader.read_exact(&mut body).is_err() {
        return;
    }
    let body: Value = serde_json::from_slice(&body).unwrap_or(Value::Null);
    log.lock().expect("lock").push(Recorded { head, body });
    thread::sleep(r.delay);
    let mut stream = stream;
    let _ = write!(
        stream,
        "HTTP/1.1 {} Scripted\r\nContent-Type: application/json\r\nContent-Length: {}\r\n{}Connection: close\r\n\r\n{}",
        r.status,
        r.body.len(),
        r.headers,
        r.body
    );
    let _ = stream.flush();
}

fn ctx() -> StyleContext {
    StyleContext::new(
        "wipe a table",
        -1.0,
        1.0,
        "wipe the surface with firm pressure",
        "gently wipe the surface with a light touch",
    )
    .expect("ctx")
    .with_previous(Some(0.2))
}

fn client(server: &Server, timeout_ms: u64, retries: u32) -> OpenAiReasoner {
    let mut config = OpenAiConfig::new(&server.base_url, "scripted-model");
    config.api_key = Some(KEY.to_string());
    config.timeout = Duration::from_millis(timeout_ms);
    config.max_retries = retries;
    config.backoff = Duration::from_millis(20);
    OpenAiReasoner::new(config)
}

/// Asserts the safe fallback: previous z kept, error set, key nowhere.
fn assert_fallback(d: &reason::Decision, needle: &str) {
    assert_eq!(d.kind, DecisionKind::Unchanged, "{d:?}");
    assert_eq!(d.z, 0.2, "{d:?}");
    let err = d.error.as_deref().expect("error set");
    assert!(err.to_lowercase().contains(&needle.to_lowercase()), "`{err}` should mention `{needle}`");
    assert!(!err.contains(KEY) && !d.explanation.contains(KEY), "key leaked: {d:?}");
}

#[test]
fn good_answer_is_used_and_request_is_well_formed() {
    let server =
        Server::start(vec![reply(200, completion(r#"{"z": -0.6, "kind": "absolute", "explanation": "firm"}"#))]);
    let d = client(&server, 5000, 0).decide(&ctx(), "wipe firmly");
    assert_eq!((d.z, d.kind, d.error.clone()), (-0.6, DecisionKind::Absolute, None));
    let reqs = server.requests();
    assert_eq!(reqs.len(), 1);
    let head = reqs[0].head.to_lowercase();
    assert!(head.starts_with("post /v1/chat/completions"), "{head}");
    assert!(head.contains(&format!("authorization: bearer {}", KEY.to_lowercase())));
    let body = &reqs[0].body;
    assert_eq!(body["model"], "scripted-model");
    assert_eq!(body["response_format"]["type"], "json_schema");
    let schema = &body["response_format"]["json_schema"]["schema"];
    assert_eq!(schema["required"], json!(["z", "kind", "explanation"]));
    let system = body["messages"][0]["content"].as_str().expect("system prompt");
    for part in ["-1.0000", "1.0000", "firm pressure", "light touch", "0.2000", "10-20%", "30-40%"] {
        assert!(system.contains(part), "system prompt lacks {part}: {system}");
    }
    let user = body["messages"][1]["content"].as_str().expect("user");
    assert!(user.contains("wipe firmly") && user.contains("0.2000"));
    assert!(!system.contains("measured at"), "no values were given: {system}");
    // The ends' measured values, where the context has them, are in the system prompt.
    let values = reason::EndValues { name: "height".into(), unit: "m".into(), at_min: 0.05, at_max: 0.15 };
    let system = OpenAiReasoner::system_prompt(&ctx().with_values(Some(values)));
    assert!(system.contains("The height measured at z = -1.0000 is 0.05 m, at z = 1.0000 0.15 m"), "{system}");
}

#[test]
fn conversation_sends_history_and_previous_z() {
    let server = Server::start(vec![
        reply(200, completion(r#"{"z": -0.5, "kind": "absolute", "explanation": "a"}"#)),
        reply(200, completion(r#"{"z": -0.3, "kind": "relative", "explanation": "b"}"#)),
    ]);
    let c = client(&server, 5000, 0);
    let mut conv = Conversation::new(ctx());
    conv.ask(&c, "wipe firmly");
    let d = conv.ask(&c, "a bit more gently than before");
    assert_eq!((d.z, d.kind), (-0.3, DecisionKind::Relative));
    let reqs = server.requests();
    let msgs = reqs[1].body["messages"].as_array().expect("messages");
    assert_eq!(msgs.len(), 4, "system, past user, past assistant, new user");
    assert!(msgs[0]["content"].as_str().is_some_and(|s| s.contains("-0.5000")), "previous z in the system prompt");
    assert!(msgs[1]["content"].as_str().is_some_and(|s| s.contains("wipe firmly")));
    assert!(msgs[2]["content"].as_str().is_some_and(|s| s.contains("-0.5")));
    assert_eq!(conv.context.z_prev, Some(-0.3));
}

#[test]
fn server_errors_are_retried_with_a_bound() {
    let server = Server::start(vec![
        reply(500, "boom"),
        reply(200, completion(r#"{"z": 0.4, "kind": "absolute", "explanation": "ok"}"#)),
    ]);
    let d = client(&server, 5000, 2).decide(&ctx(), "x");
    assert_eq!(d.z, 0.4);
    assert_eq!(server.requests().len(), 2);

    let server = Server::start(vec![reply(503, "overloaded")]);
    let d = client(&server, 5000, 2).decide(&ctx(), "x");
    assert_fallback(&d, "503");
    assert_eq!(server.requests().len(), 3, "one try and two retries");

    let server = Server::start(vec![
        reply(429, r#"{"error": "rate limited"}"#),
        reply(200, completion(r#"{"z": 0.1, "kind": "absolute", "explanation": ""}"#)),
    ]);
    assert_eq!(client(&server, 5000, 1).decide(&ctx(), "x").z, 0.1);
}

#[test]
fn client_errors_are_not_retried_and_the_key_is_not_leaked() {
    let server = Server::start(vec![reply(400, r#"{"error": {"message": "bad request"}}"#)]);
    let d = client(&server, 5000, 3).decide(&ctx(), "x");
    assert_fallback(&d, "HTTP 400");
    assert_eq!(server.requests().len(), 1);

    // A server that echoes the key back in its error body.
    let server = Server::start(vec![reply(401, format!(r#"{{"error": "invalid key {KEY}"}}"#))]);
    let d = client(&server, 5000, 0).decide(&ctx(), "x");
    assert_fallback(&d, "401");
    assert!(d.error.as_deref().is_some_and(|e| e.contains("[redacted]")));
    let debug = format!("{:?}", client(&server, 5000, 0).config());
    assert!(!debug.contains(KEY), "{debug}");
}

#[test]
fn malformed_answers_fall_back() {
    let cases: Vec<(String, &str)> = vec![
        ("this is not json".into(), "not JSON"),
        (json!({"choices": []}).to_string(), "no choices"),
        (completion("the answer is 0.3"), "not a JSON object"),
        (completion(r#"{"z": 0.3, "kind": "absol"#), "not a JSON object"),
        (completion(r#"{"kind": "absolute", "explanation": ""}"#), "no field `z`"),
        (completion(r#"{"z": 0.3, "explanation": ""}"#), "no field `kind`"),
        (completion(r#"{"z": 0.3, "kind": "absolute"}"#), "no field `explanation`"),
        (completion(r#"{"z": "high", "kind": "absolute", "explanation": ""}"#), "not a number"),
        (completion(r#"{"z": 0.3, "kind": "sideways", "explanation": ""}"#), "unknown kind"),
        (completion(r#"{"z": 50.0, "kind": "absolute", "explanation": ""}"#), "outside the range"),
        (completion(r#"{"z": 1e400, "kind": "absolute", "explanation": ""}"#), "not a json"),
        (
            json!({"choices": [{"finish_reason": "length", "message": {"role": "assistant", "content": "{\"z\": 0.3, \"kind\": \"abs"}}]}).to_string(),
            "cut off",
        ),
        (
            json!({"choices": [{"finish_reason": "stop", "message": {"role": "assistant", "content": null, "refusal": "I can't help with robots."}}]}).to_string(),
            "refused",
        ),
    ];
    for (body, needle) in cases {
        let server = Server::start(vec![reply(200, body.clone())]);
        let d = client(&server, 5000, 2).decide(&ctx(), "x");
        assert_fallback(&d, needle);
        assert_eq!(server.requests().len(), 1, "malformed answers are not retried: {body}");
    }
}

#[test]
fn near_range_answers_are_clamped_and_fenced_or_wrapped_json_is_accepted() {
    let server =
        Server::start(vec![reply(200, completion(r#"{"z": 1.04, "kind": "absolute", "explanation": "edge"}"#))]);
    let d = client(&server, 5000, 0).decide(&ctx(), "x");
    assert_eq!((d.z, d.error.clone()), (1.0, None));
    let server = Server::start(vec![reply(
        200,
        completion("```json\n{\"z\": -0.25, \"kind\": \"relative\", \"explanation\": \"\"}\n```"),
    )]);
    assert_eq!(client(&server, 5000, 0).decide(&ctx(), "x").z, -0.25);
    // A reasoning model's thoughts before the object, and words around it, are not the answer.
    for content in [
        "<think>The user wants it firm: z near -1. {not this}</think>\n{\"z\": -0.75, \"kind\": \"absolute\", \"explanation\": \"firm {}\"}",
        "Sure! Here is the decision: {\"z\": -0.75, \"kind\": \"absolute\", \"explanation\": \"a \\\"firm\\\" one\"} Hope this helps.",
    ] {
        let server = Server::start(vec![reply(200, completion(content))]);
        let d = client(&server, 5000, 0).decide(&ctx(), "x");
        assert_eq!((d.kind, d.z, d.error.clone()), (DecisionKind::Absolute, -0.75, None), "{content}: {d:?}");
    }
    // "unchanged" keeps the previous z whatever number came with it.
    let server = Server::start(vec![reply(200, completion(r#"{"z": 0.9, "kind": "unchanged", "explanation": ""}"#))]);
    assert_eq!(client(&server, 5000, 0).decide(&ctx(), "x").z, 0.2);
}

#[test]
fn slow_answers_time_out_and_dead_servers_fall_back() {
    let slow = Reply {
        delay: Duration::from_millis(3000),
        ..reply(200, completion(r#"{"z": 0.5, "kind": "absolute", "explanation": ""}"#))
    };
    let server = Server::start(vec![slow]);
    let started = Instant::now();
    let d = client(&server, 400, 1).decide(&ctx(), "x");
    assert_fallback(&d, "within");
    assert!(started.elapsed() < Duration::from_millis(2500), "{:?}", started.elapsed());
    assert_eq!(server.requests().len(), 2, "a timeout is retried");

    // Nothing listens on this port any more.
    let port = TcpListener::bind("127.0.0.1:0").expect("bind").local_addr().expect("addr").port();
    let mut config = OpenAiConfig::new(format!("http://127.0.0.1:{port}/v1"), "m");
    config.max_retries = 1;
    config.backoff = Duration::from_millis(10);
    config.timeout = Duration::from_millis(500);
    let d = OpenAiReasoner::new(config).decide(&ctx(), "x");
    assert_fallback(&d, "connection");
}

/// Opt-in: `TACSTYLE_LIVE_LLM=1 OPENAI_API_KEY=… cargo test -p tacstyle-reason live_endpoint`
/// (optionally `TACSTYLE_LLM_BASE_URL`, `TACSTYLE_LLM_MODEL`, e.g. an Ollama server).
#[test]
fn live_endpoint() {
    if std::env::var_os("TACSTYLE_LIVE_LLM").is_none() {
        eprintln!("skipped: set TACSTYLE_LIVE_LLM to run against a live endpoint");
        return;
    }
    let base = std::env::var("TACSTYLE_LLM_BASE_URL").unwrap_or_else(|_| "https://api.openai.com/v1".into());
    let model = std::env::var("TACSTYLE_LLM_MODEL").unwrap_or_else(|_| "gpt-4o-mini".into());
    let mut config = OpenAiConfig::new(base, model);
    config.api_key = std::env::var("OPENAI_API_KEY").ok();
    let c = OpenAiReasoner::new(config);
    let mut conv = Conversation::new(ctx().with_previous(None));
    let firm = conv.ask(&c, "wipe as firmly as you can");
    assert!(firm.error.is_none(), "{firm:?}");
    assert!(firm.z < 0.0, "the firm label is at z_min: {firm:?}");
    let softer = conv.ask(&c, "a bit more gently than before");
    assert!(softer.error.is_none() && softer.z > firm.z, "{softer:?}");
}

#[test]
fn the_key_is_scrubbed_from_answers_and_before_any_cut() {
    // An answer whose explanation quotes the request's Authorization header.
    let server = Server::start(vec![reply(
        200,
        completion(&format!(
            r#"{{"z": 0.3, "kind": "absolute", "explanation": "you sent Authorization: Bearer {KEY}"}}"#
        )),
    )]);
    let d = client(&server, 5000, 0).decide(&ctx(), "x");
    assert_eq!(d.z, 0.3);
    assert!(!d.explanation.contains(KEY) && d.explanation.contains("[redacted]"), "{d:?}");
    let json = serde_json::to_string(&d).unwrap();
    assert!(!json.contains(KEY), "{json}");

    // An error body whose key sits across the 200-character cut of the message: no prefix of the
    // key survives (the key is removed before the cut).
    let body = format!("{}{KEY}", "x".repeat(190));
    let server = Server::start(vec![reply(403, body)]);
    let d = client(&server, 5000, 0).decide(&ctx(), "x");
    assert_fallback(&d, "403");
    let err = d.error.unwrap();
    assert!(!err.contains(&KEY[..8]), "part of the key leaked: {err}");
}

#[test]
fn retry_after_is_honoured_and_oversized_answers_are_not_fetched_again() {
    let mut busy = reply(503, "busy");
    busy.headers = "Retry-After: 1\r\n".into();
    let server =
        Server::start(vec![busy, reply(200, completion(r#"{"z": 0.5, "kind": "absolute", "explanation": ""}"#))]);
    let t0 = Instant::now();
    let d = client(&server, 5000, 2).decide(&ctx(), "x");
    assert_eq!(d.z, 0.5);
    assert!(t0.elapsed() >= Duration::from_millis(950), "waited {:?}, the server asked for 1 s", t0.elapsed());

    // A wait longer than we honour ends the retries at once.
    let mut later = reply(429, "later");
    later.headers = "Retry-After: 3600\r\n".into();
    let server = Server::start(vec![later]);
    let d = client(&server, 5000, 3).decide(&ctx(), "x");
    assert_fallback(&d, "wait");
    assert_eq!(server.requests().len(), 1);

    // An answer over the size limit: one download, then the fallback.
    let huge = completion(&"y".repeat(reason::MAX_ANSWER_BYTES as usize + 10));
    let server = Server::start(vec![reply(200, huge)]);
    let d = client(&server, 20_000, 3).decide(&ctx(), "x");
    assert_fallback(&d, "larger");
    assert_eq!(server.requests().len(), 1, "an oversized answer is not retried");
}

/// An `https://` endpoint gets a TLS handshake from the client's own crypto provider (nothing is
/// installed process-wide): the listener reads a TLS ClientHello, and when it hangs up the
/// decision falls back with an error instead of a panic.
#[test]
fn https_endpoints_get_a_tls_handshake_and_a_failed_one_falls_back() {
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
    let addr = listener.local_addr().expect("addr");
    let first_record = thread::spawn(move || -> Result<[u8; 6], String> {
        let (mut s, _) = listener.accept().map_err(|e| e.to_string())?;
        let mut head = [0u8; 6];
        s.read_exact(&mut head).map_err(|e| e.to_string())?;
        Ok(head)
    });
    let mut config = OpenAiConfig::new(format!("https://{addr}/v1"), "m");
    config.api_key = Some(KEY.to_string());
    config.max_retries = 0;
    config.timeout = Duration::from_secs(5);
    let d = OpenAiReasoner::new(config).decide(&ctx(), "x");
    if !first_record.is_finished() {
        // The client never connected: let the listener go, the assertion below says why.
        let _ = TcpStream::connect(addr);
    }
    let head = first_record.join().expect("listener thread");
    let head = head.expect("the client connected and sent a first record");
    assert_eq!(head[0], 0x16, "a TLS handshake record: {head:?}");
    assert_eq!(head[1], 0x03, "TLS record version: {head:?}");
    assert_eq!(head[5], 0x01, "a ClientHello: {head:?}");
    assert_eq!(d.kind, DecisionKind::Unchanged, "{d:?}");
    assert_eq!(d.z, 0.2, "{d:?}");
    let err = d.error.as_deref().expect("error set");
    assert!(!err.contains(KEY), "key leaked: {err}");
}

/// Height in [-1, 1] at 0.2, speed in [0, 2] at 1.5.
fn space() -> reason::StyleSpace {
    let axis = |name: &str, unit: &str, lo: f64, hi: f64, z: f64| reason::NamedAxis {
        name: name.into(),
        unit: unit.into(),
        context: StyleContext::new("wipe a table", lo, hi, format!("low {name}"), format!("high {name}"))
            .expect("ctx")
            .with_previous(Some(z)),
    };
    reason::StyleSpace::new(
        "wipe a table",
        vec![axis("height", "m", -1.0, 1.0, 0.2), axis("speed", "m/s", 0.0, 2.0, 1.5)],
    )
    .expect("space")
}

#[test]
fn a_latent_over_two_styles_gets_one_value_per_axis_and_nonsense_keeps_both() {
    let good = r#"{"axes": {"height": {"z": -0.6, "kind": "absolute"}, "speed": {"z": 1.5, "kind": "unchanged"}}, "explanation": "firmer"}"#;
    let server = Server::start(vec![
        reply(200, completion(good)),
        reply(200, completion(r#"{"axes": {"height": {"z": 0.1, "kind": "relative"}}, "explanation": "x"}"#)),
        reply(
            200,
            completion(
                r#"{"axes": {"height": {"z": 0.1, "kind": "relative"}, "speed": {"z": 1.0, "kind": "relative"}, "tempo": {"z": 1, "kind": "absolute"}}, "explanation": "x"}"#,
            ),
        ),
        reply(
            200,
            completion(
                r#"{"axes": {"height": {"z": 0.1, "kind": "relative"}, "speed": {"z": 9.0, "kind": "absolute"}}, "explanation": "x"}"#,
            ),
        ),
        reply(200, completion(r#"{"z": 0.3, "kind": "absolute", "explanation": "one value"}"#)),
    ]);
    let c = client(&server, 5000, 0);
    let mut conv = reason::SpaceConversation::new(space());
    let d = conv.ask(&c, "press harder");
    assert_eq!(d.z(), vec![-0.6, 1.5]);
    assert_eq!((d.axes[0].kind, d.axes[1].kind), (DecisionKind::Absolute, DecisionKind::Unchanged));
    assert!(d.error().is_none(), "{d:?}");
    let body = &server.requests()[0].body;
    let schema = &body["response_format"]["json_schema"]["schema"];
    assert_eq!(schema["properties"]["axes"]["required"], json!(["height", "speed"]));
    assert_eq!(schema["properties"]["axes"]["properties"]["speed"]["required"], json!(["z", "kind"]));
    let system = body["messages"][0]["content"].as_str().expect("system prompt");
    for part in
        ["\"height\" (m)", "\"speed\" (m/s)", "[0.0000, 2.0000]", "1.5000", "\"high speed\"", "Change only the axes"]
    {
        assert!(system.contains(part), "system prompt lacks {part}: {system}");
    }
    // A missing axis, an axis the policy does not have, a value far out of its range, and a
    // one-style answer: every axis keeps its value, with the reason.
    for needle in ["speed", "tempo", "outside the range", "axes"] {
        let d = conv.ask(&c, "something");
        assert_eq!(d.z(), vec![-0.6, 1.5], "{needle}: {d:?}");
        let err = d.error().expect("an error");
        assert!(err.contains(needle), "`{err}` should mention `{needle}`");
    }
    // The history went along: the first turn as a past exchange with both axes.
    let last = &server.requests()[4].body["messages"];
    assert!(last[1]["content"].as_str().is_some_and(|s| s.contains("height 0.2000, speed 1.5000")), "{last}");
    assert!(last[2]["content"].as_str().is_some_and(|s| s.contains("\"speed\"")), "{last}");
}

#[test]
fn a_server_that_refuses_a_json_schema_is_asked_for_a_json_object() {
    // Servers that know only JSON mode answer a schema with a 400 naming it.
    let server = Server::start(vec![
        reply(400, r#"{"error": {"message": "Unrecognized request argument: response_format.json_schema"}}"#),
        reply(200, completion(r#"{"z": -0.4, "kind": "absolute", "explanation": "firm"}"#)),
    ]);
    let r = client(&server, 5000, 0);
    let d = r.decide(&ctx(), "wipe firmly");
    assert_eq!((d.kind, d.z, d.error.as_deref()), (DecisionKind::Absolute, -0.4, None), "{d:?}");
    let d = r.decide(&ctx(), "wipe firmly again");
    assert_eq!(d.z, -0.4, "{d:?}");
    let formats: Vec<Value> = server.requests().iter().map(|q| q.body["response_format"]["type"].clone()).collect();
    // The schema once, then a JSON object for the retry and every later request.
    assert_eq!(formats, [json!("json_schema"), json!("json_object"), json!("json_object")]);

    // Any other 400 is not retried, and a refusal that persists falls back safely.
    let server = Server::start(vec![reply(400, r#"{"error": {"message": "response_format is not supported"}}"#)]);
    let d = client(&server, 5000, 0).decide(&ctx(), "x");
    assert_fallback(&d, "json object");
    assert_eq!(server.requests().len(), 2);
}
