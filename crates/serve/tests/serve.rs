//! The server on loopback against real clients: our Rust client, raw websocket frames of every
//! malformed kind, plain HTTP, and `openpi-client` from PyPI.

use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::Ordering;

mod common;

use common::{checkpoint, http, Running};
use rmpv::Value;
use serve::wire;
use tungstenite::Message;

fn start(opts: serve::ServeOptions) -> Running {
    common::start(common::shared(), opts)
}

fn start_default() -> Running {
    start(serve::ServeOptions::default())
}

/// The observations of the dataset's first episode, as f64.
fn episode_observations(episode: usize) -> Vec<(Vec<f64>, Vec<f64>)> {
    let (_, ds) = checkpoint();
    let e = &ds.episodes[episode];
    let f = |r: &Vec<f32>| r.iter().map(|&v| v as f64).collect::<Vec<f64>>();
    e.state.iter().zip(&e.tactile).map(|(s, t)| (f(s), f(t))).collect()
}

/// What the policy gives locally for these observations with style z, through the same safety
/// filter the server applies.
fn local_actions(z: f64, obs: &[(Vec<f64>, Vec<f64>)]) -> Vec<Vec<f64>> {
    let (ck, _) = checkpoint();
    let mut runner = model::PolicyRunner::load(ck).unwrap();
    let env = eval::env_for(sim::Task::Wipe, 0.0).unwrap();
    runner.reset(&[z], &obs[0].0).unwrap();
    let mut prev = obs[0].0.clone();
    obs.iter()
        .map(|(s, t)| {
            let a = runner.act(s, t).unwrap();
            let f = env.limits().filter(sim::Task::Wipe, &prev, &a, env.control_dt()).unwrap();
            prev = f.clone();
            f
        })
        .collect()
}

#[test]
fn each_session_gets_exactly_the_local_policys_actions_without_touching_the_others() {
    let server = start_default();
    let mut a = serve::RemotePolicy::connect(&server.url, None).unwrap();
    let mut b = serve::RemotePolicy::connect(&server.url, None).unwrap();
    assert_ne!(a.session(), b.session());
    assert_eq!(a.metadata["task"], "wipe");
    assert_eq!(a.metadata["observation"]["observation.tactile"]["shape"][0], 3);
    let (obs_a, obs_b) = (episode_observations(0), episode_observations(3));
    let (za, zb) = (-0.2, 0.2);
    let mut got_a = Vec::new();
    let mut got_b = Vec::new();
    // Interleaved, with different styles and different episodes.
    for (i, ((sa, ta), (sb, tb))) in obs_a.iter().zip(&obs_b).enumerate() {
        let extra = |z: f64| {
            if i == 0 {
                vec![("reset", Value::Boolean(true)), ("z", Value::Array(vec![Value::F64(z)]))]
            } else {
                Vec::new()
            }
        };
        let ra = a.step(sa, ta, extra(za)).unwrap();
        got_a.push(ra.actions);
        let rb = b.step(sb, tb, extra(zb)).unwrap();
        got_b.push(rb.actions);
        assert_eq!((ra.step, rb.step), (i as u64 + 1, i as u64 + 1));
    }
    let n = got_a.len();
    assert_eq!(got_a, local_actions(za, &obs_a[..n]), "session a, bit for bit");
    assert_eq!(got_b, local_actions(zb, &obs_b[..n]), "session b, bit for bit");
    assert_ne!(got_a, got_b);
}

#[test]
fn a_remote_rollout_is_the_local_rollout() {
    let server = start_default();
    let (ck, _) = checkpoint();
    let mut runner = model::PolicyRunner::load(ck).unwrap();
    let mut remote = serve::RemotePolicy::connect(&server.url, None).unwrap();
    for z in [-0.1, 0.15] {
        let mut env = eval::env_for(sim::Task::Wipe, 0.01).unwrap();
        let local = eval::rollout(&mut runner, env.as_mut(), &[z], 3, true).unwrap();
        let there = eval::rollout(&mut remote, env.as_mut(), &[z], 3, true).unwrap();
        assert_eq!(local.achieved_style, there.achieved_style);
        assert_eq!(local.frames.len(), there.frames.len());
        for (x, y) in local.frames.iter().zip(&there.frames) {
            assert_eq!((&x.state, &x.tactile, &x.command), (&y.state, &y.tactile, &y.command), "frame {}", x.t);
        }
    }
}

#[test]
fn a_prompt_over_the_socket_moves_the_sessions_z_as_ask_does() {
    let server = start_default();
    let (ck, _) = checkpoint();
    let meta = model::CheckpointMeta::load(ck).unwrap();
    let ctx =
        eval::experiment::style_context(&meta, &reason::Labels::builtin(), eval::experiment::CalibrationChoice::Auto)
            .unwrap();
    let mut conv = reason::Conversation::new(ctx);
    let builtin = reason::BuiltinReasoner::default();
    let mut remote = serve::RemotePolicy::connect(&server.url, None).unwrap();
    let (s, t) = episode_observations(0)[0].clone();
    remote.step(&s, &t, vec![]).unwrap();
    for prompt in ["wipe firmly", "a bit more gently than before", "a little lighter still"] {
        let here = conv.ask(&builtin, prompt);
        let reply = remote.step(&s, &t, vec![("prompt", Value::String(prompt.into()))]).unwrap();
        assert_eq!(reply.z, vec![here.z], "{prompt}");
        assert_eq!(reply.decision.as_ref().unwrap()["kind"], here.kind.name());
    }
    // The same prompt again, as openpi clients send their instruction with every observation, is
    // not a new request: a relative one does not keep moving z.
    let again = remote.step(&s, &t, vec![("prompt", Value::String("a little lighter still".into()))]).unwrap();
    assert!(again.decision.is_none());
    assert_eq!(again.z, vec![conv.current_z()]);
    // A prompt with no observation answers the decision alone.
    let r = remote.prompt("wipe very lightly").unwrap();
    assert!(r.actions.is_empty());
    assert_eq!(r.z, vec![conv.ask(&builtin, "wipe very lightly").z]);
}

/// A raw websocket to the server, its metadata frame read.
fn raw(server: &Running) -> tungstenite::WebSocket<tungstenite::stream::MaybeTlsStream<TcpStream>> {
    let (mut ws, _) = tungstenite::connect(server.url.as_str()).unwrap();
    assert!(matches!(ws.read().unwrap(), Message::Binary(_)), "the metadata frame first");
    ws
}

fn answer(ws: &mut tungstenite::WebSocket<tungstenite::stream::MaybeTlsStream<TcpStream>>, m: Message) -> Message {
    ws.send(m).unwrap();
    loop {
        match ws.read().unwrap() {
            Message::Ping(_) | Message::Pong(_) => continue,
            other => return other,
        }
    }
}

fn ndarray(data: Vec<u8>, dtype: &str, shape: Vec<u64>) -> Value {
    Value::Map(vec![
        (Value::Binary(b"__ndarray__".to_vec()), Value::Boolean(true)),
        (Value::Binary(b"data".to_vec()), Value::Binary(data)),
        (Value::Binary(b"dtype".to_vec()), Value::String(dtype.into())),
        (Value::Binary(b"shape".to_vec()), Value::Array(shape.into_iter().map(Value::from).collect())),
    ])
}

fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

#[test]
fn observations_the_policy_does_not_read_are_ignored_and_named() {
    // A client written for another openpi policy sends camera images beside the state.
    let server = start(serve::ServeOptions::default());
    let mut ws = raw(&server);
    let good_state = ndarray(f32s(&[0.1; 7]), "<f4", vec![7]);
    let good_tactile = ndarray(f32s(&[0.0; 3]), "<f4", vec![3]);
    let image = ndarray(vec![7u8; 8 * 8 * 3], "|u1", vec![8, 8, 3]);
    let frame = wire::map(vec![
        ("observation/state", good_state.clone()),
        ("observation/tactile", good_tactile.clone()),
        ("observation/wrist_image", image.clone()),
        ("observation.images.front", image.clone()),
        ("images", wire::map(vec![("cam_high", image)])),
    ]);
    let reply = match answer(&mut ws, Message::binary(wire::encode(&frame))) {
        Message::Binary(b) => wire::decode(&b).unwrap(),
        other => panic!("answered {other:?}"),
    };
    let entries = wire::entries(&reply, "reply").unwrap();
    assert!(entries.iter().any(|(k, _)| k == "actions"), "{reply:?}");
    let ignored = entries.iter().find(|(k, _)| k == "ignored").map(|(_, v)| *v).expect("ignored");
    let names: Vec<&str> = ignored.as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(names, ["images", "observation.images.front", "observation/wrist_image"]);
    // A frame with only what the policy reads names nothing.
    let frame = wire::map(vec![("observation.state", good_state), ("observation.tactile", good_tactile)]);
    let reply = match answer(&mut ws, Message::binary(wire::encode(&frame))) {
        Message::Binary(b) => wire::decode(&b).unwrap(),
        other => panic!("answered {other:?}"),
    };
    assert!(!wire::entries(&reply, "reply").unwrap().iter().any(|(k, _)| k == "ignored"));
}

#[test]
fn every_malformed_frame_gets_an_error_answer_and_harms_no_one() {
    let server = start(serve::ServeOptions { max_frame_bytes: 64 * 1024, ..Default::default() });
    let mut ws = raw(&server);
    let mut other = serve::RemotePolicy::connect(&server.url, None).unwrap();
    let (s, t) = episode_observations(1)[0].clone();
    let before = other.step(&s, &t, vec![]).unwrap();
    let good_state = ndarray(f32s(&[0.1; 7]), "<f4", vec![7]);
    let good_tactile = ndarray(f32s(&[0.0; 3]), "<f4", vec![3]);
    let frame = |entries: Vec<(&str, Value)>| Message::binary(wire::encode(&wire::map(entries)));
    let cases: Vec<(&str, Message, &str)> = vec![
        ("bad msgpack", Message::binary(vec![0xc1, 0x00]), "msgpack"),
        ("truncated msgpack", Message::binary(vec![0x82, 0xa1]), "not a msgpack"),
        ("not a map", Message::binary(wire::encode(&Value::from(7))), "must be a map"),
        ("text frame", Message::text("{\"observation.state\": [0]}"), "text frame"),
        (
            "wrong dtype",
            frame(vec![
                ("observation.state", ndarray(vec![0; 56], "<c8", vec![7])),
                ("observation.tactile", good_tactile.clone()),
            ]),
            "not supported",
        ),
        (
            "object dtype",
            frame(vec![
                ("observation.state", ndarray(vec![0; 7], "|O", vec![7])),
                ("observation.tactile", good_tactile.clone()),
            ]),
            "not supported",
        ),
        (
            "wrong shape",
            frame(vec![
                ("observation.state", ndarray(f32s(&[0.1; 6]), "<f4", vec![6])),
                ("observation.tactile", good_tactile.clone()),
            ]),
            "shape [6]",
        ),
        (
            "data shorter than the shape",
            frame(vec![
                ("observation.state", ndarray(f32s(&[0.1; 5]), "<f4", vec![7])),
                ("observation.tactile", good_tactile.clone()),
            ]),
            "data bytes",
        ),
        (
            "NaN",
            frame(vec![
                ("observation.state", ndarray(f32s(&[0.1, f32::NAN, 0.1, 0.1, 0.1, 0.1, 0.1]), "<f4", vec![7])),
                ("observation.tactile", good_tactile.clone()),
            ]),
            "finite",
        ),
        (
            "unknown key",
            frame(vec![
                ("observation.state", good_state.clone()),
                ("observation.tactile", good_tactile.clone()),
                ("promt", Value::String("wipe firmly".into())),
            ]),
            "unknown key 'promt'",
        ),
        (
            "a misspelt tactile key",
            frame(vec![("observation.state", good_state.clone()), ("observation.tactle", good_tactile.clone())]),
            "reads touch",
        ),
        (
            "a huge array claimed",
            frame(vec![("observation.state", ndarray(vec![], "<f4", vec![1 << 20, 1 << 20]))]),
            "more than",
        ),
        ("tactile missing", frame(vec![("observation.state", good_state.clone())]), "reads touch"),
        ("prompt not text", frame(vec![("prompt", Value::from(3))]), "prompt must be a string"),
        ("z of two values", frame(vec![("z", Value::Array(vec![Value::F64(0.0), Value::F64(1.0)]))]), "z has 2"),
        ("z not finite", frame(vec![("z", Value::F64(f64::INFINITY))]), "finite"),
        ("z past f32", frame(vec![("z", Value::F64(1e40))]), "below"),
        ("unknown control", frame(vec![("__ctrl__", Value::String("reboot".into()))]), "__ctrl__"),
    ];
    for (name, msg, expect) in cases {
        match answer(&mut ws, msg) {
            Message::Text(e) => assert!(e.contains(expect), "{name}: {e}"),
            other => panic!("{name}: answered {other:?}"),
        }
        // The same session still answers a good request.
        match answer(
            &mut ws,
            frame(vec![("observation.state", good_state.clone()), ("observation.tactile", good_tactile.clone())]),
        ) {
            Message::Binary(b) => {
                let v = wire::decode(&b).unwrap();
                assert!(wire::entries(&v, "reply").unwrap().iter().any(|(k, _)| k == "actions"), "{name}");
            }
            other => panic!("after {name}: {other:?}"),
        }
    }
    // A frame over the limit closes that connection only ("message too big").
    let _ = ws.send(Message::binary(vec![0u8; 100 * 1024]));
    let mut closed = false;
    for _ in 0..10 {
        match ws.read() {
            Ok(Message::Close(Some(c))) => {
                assert_eq!(c.code, tungstenite::protocol::frame::coding::CloseCode::Size);
                closed = true;
                break;
            }
            Ok(_) => continue,
            Err(_) => {
                closed = true;
                break;
            }
        }
    }
    assert!(closed, "the oversized frame ends its connection");
    // The other session never noticed: it goes on from its step count, and new ones open.
    let after = other.step(&s, &t, vec![]).unwrap();
    assert_eq!(after.step, before.step + 1);
    serve::RemotePolicy::connect(&server.url, None).unwrap().step(&s, &t, vec![]).unwrap();
}

#[test]
fn the_request_rate_is_limited_per_session() {
    let server = start(serve::ServeOptions { max_rate_hz: 5.0, ..Default::default() });
    let mut p = serve::RemotePolicy::connect(&server.url, None).unwrap();
    let (s, t) = episode_observations(0)[0].clone();
    let results: Vec<_> = (0..12).map(|_| p.step(&s, &t, vec![])).collect();
    let refused = results.iter().filter(|r| r.as_ref().is_err_and(|e| e.to_string().contains("rate limit"))).count();
    assert!(refused >= 5, "{refused} of 12 refused at 5 Hz");
    // Another session has its own budget.
    let mut q = serve::RemotePolicy::connect(&server.url, None).unwrap();
    q.step(&s, &t, vec![]).unwrap();
}

#[test]
fn tokens_health_metadata_and_the_style_endpoint() {
    // Anything but loopback needs a token.
    let shared = common::shared();
    let open = serve::ServeOptions { host: "0.0.0.0".into(), port: 0, ..Default::default() };
    let err = serve::Server::bind(shared, open).err().unwrap().to_string();
    assert!(err.contains("token"), "{err}");

    let server = start(serve::ServeOptions { token: Some("s3cret".into()), ..Default::default() });
    assert!(serve::RemotePolicy::connect(&server.url, None).is_err(), "no token, no session");
    assert!(serve::RemotePolicy::connect(&server.url, Some("wrong")).is_err());
    let mut p = serve::RemotePolicy::connect(&server.url, Some("s3cret")).unwrap();
    assert_eq!(http(server.addr, "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"), (200, "OK".into()));
    assert_eq!(http(server.addr, "GET /metadata HTTP/1.1\r\nHost: x\r\n\r\n").0, 401);
    let (code, body) = http(server.addr, "GET /metadata HTTP/1.1\r\nHost: x\r\nAuthorization: Api-Key s3cret\r\n\r\n");
    assert_eq!(code, 200);
    let meta: serde_json::Value = serde_json::from_str(&body).unwrap();
    assert_eq!(meta["z_max"], p.metadata["z_max"]);
    assert_eq!(http(server.addr, "GET /nothing HTTP/1.1\r\nHost: x\r\nAuthorization: Api-Key s3cret\r\n\r\n").0, 404);

    // POST /style moves a running session's z from outside; it applies from its next step.
    let (s, t) = episode_observations(0)[0].clone();
    p.step(&s, &t, vec![]).unwrap();
    let id = p.session().unwrap().to_string();
    let post = |body: String| {
        http(
            server.addr,
            &format!(
                "POST /style HTTP/1.1\r\nHost: x\r\nAuthorization: Api-Key s3cret\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
                body.len()
            ),
        )
    };
    let (code, body) = post(format!("{{\"session\": \"{id}\", \"z\": 0.05}}"));
    assert_eq!(code, 200, "{body}");
    assert_eq!(p.step(&s, &t, vec![]).unwrap().z, vec![0.05]);
    let (code, body) = post(format!("{{\"session\": \"{id}\", \"prompt\": \"wipe firmly\"}}"));
    assert_eq!(code, 200, "{body}");
    let z: f64 = serde_json::from_str::<serde_json::Value>(&body).unwrap()["z"][0].as_f64().unwrap();
    assert_eq!(p.step(&s, &t, vec![]).unwrap().z, vec![z]);
    assert_eq!(post("{\"session\": \"nope\", \"z\": 0.1}".into()).0, 404);
    assert_eq!(post("not json".into()).0, 400);
    assert_eq!(post(format!("{{\"session\": \"{id}\"}}")).0, 400);
}

#[test]
fn stopping_the_server_closes_its_sessions_as_going_away() {
    let mut server = start_default();
    let mut ws = raw(&server);
    server.stop.store(true, Ordering::Relaxed);
    let mut code = None;
    for _ in 0..50 {
        match ws.read() {
            Ok(Message::Close(c)) => {
                code = c.map(|c| c.code);
                break;
            }
            Ok(_) => continue,
            Err(_) => break,
        }
    }
    assert_eq!(code, Some(tungstenite::protocol::frame::coding::CloseCode::Away));
    server.join();
    assert!(TcpStream::connect(server.addr).is_err(), "the listener is gone");
}

/// A Python with openpi-client from PyPI: `TACSTYLE_OPENPI_PYTHON`, or a virtual environment under
/// `.deps/openpi-venv` that this test creates on first use.
fn python_with_openpi_client() -> PathBuf {
    if let Ok(p) = std::env::var("TACSTYLE_OPENPI_PYTHON") {
        return PathBuf::from(p);
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let venv = root.join(".deps/openpi-venv");
    let py = venv.join("bin/python");
    let ok = |py: &Path| {
        Command::new(py)
            .args(["-c", "import openpi_client.websocket_client_policy"])
            .status()
            .map(|s| s.success())
            .unwrap_or(false)
    };
    if !ok(&py) {
        let status = Command::new("python3").arg("-m").arg("venv").arg(&venv).status().expect("python3 runs");
        assert!(status.success(), "creating {}", venv.display());
        // openpi-client 0.1.2 imports typing_extensions without declaring it.
        let status = Command::new(&py)
            .args(["-m", "pip", "install", "--quiet", "--no-cache-dir", "openpi-client==0.1.2", "typing_extensions"])
            .status()
            .expect("pip runs");
        assert!(status.success(), "installing openpi-client");
    }
    py
}

#[test]
fn openpi_client_from_pypi_gets_the_local_policys_actions_to_the_last_bit() {
    let server = start_default();
    let obs = episode_observations(2);
    let z = 0.1;
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("episode.json");
    let rows: Vec<serde_json::Value> = obs.iter().map(|(s, t)| serde_json::json!({"state": s, "tactile": t})).collect();
    std::fs::write(&input, serde_json::to_string(&rows).unwrap()).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/openpi_episode.py");
    let out = Command::new(python_with_openpi_client())
        .arg(&script)
        .arg(server.addr.port().to_string())
        .arg(&input)
        .arg(z.to_string())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["metadata"]["task"], "wipe");
    assert_eq!(v["metadata"]["observation"]["observation.state"]["shape"][0], 7);
    assert_eq!(v["dtype"], "float64");
    assert_eq!(v["shape"], serde_json::json!([1, 7]));
    let remote: Vec<Vec<f64>> = serde_json::from_value(v["actions"].clone()).unwrap();
    // The observations went as float32 arrays, as a robot process built from a dataset sends
    // them; the values are those of the dataset, so the local policy sees the same numbers.
    assert_eq!(remote, local_actions(z, &obs), "to the last bit");
    // The camera image sent with the second observation changed nothing and is named back.
    assert_eq!(v["ignored"], serde_json::json!(["observation/image"]), "{}", v["ignored"]);
    // Its error path: a wrong shape raises with our message in it.
    assert!(v["error"].as_str().unwrap().contains("expected [7] or [1, 7]"), "{}", v["error"]);
}
