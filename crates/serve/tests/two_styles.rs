//! A server of a latent over two named styles (wipe height × sweep speed): its metadata names
//! both axes, a prompt over the socket or POST /style moves only the axes it names, exactly as
//! the reasoner does locally, the actions are the local policy's, and the console's websocket
//! decides and reports per axis.

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use rmpv::Value;
use tungstenite::Message;

mod common;

use common::{http, Running};

/// A small height × speed dataset and a 2-D checkpoint trained on it (3 epochs), once per binary.
fn checkpoint() -> &'static (PathBuf, data::Dataset) {
    static CK: OnceLock<(PathBuf, data::Dataset)> = OnceLock::new();
    CK.get_or_init(|| {
        let cfg = sim::WipeDemoConfig {
            heights: vec![0.05, 0.15],
            speeds: vec![0.05, 0.15],
            per_style: 1,
            ..Default::default()
        };
        common::train_small("serve-2d", &common::wipe_demos(cfg))
    })
}

fn start() -> Running {
    let shared = common::shared_for(&checkpoint().0, None).unwrap();
    common::start(Arc::new(shared), serve::ServeOptions { ui: true, ..Default::default() })
}

fn space() -> reason::SpaceConversation {
    let (ck, _) = checkpoint();
    let meta = model::CheckpointMeta::load(ck).unwrap();
    reason::SpaceConversation::new(eval::space::style_space(&meta, eval::experiment::CalibrationChoice::Auto).unwrap())
}

fn first_observation() -> (Vec<f64>, Vec<f64>) {
    let (_, ds) = checkpoint();
    let e = &ds.episodes[0];
    let f = |r: &Vec<f32>| r.iter().map(|&v| v as f64).collect::<Vec<f64>>();
    (f(&e.state[0]), f(&e.tactile[0]))
}

#[test]
fn a_two_style_server_names_its_axes_and_moves_only_those_a_prompt_names() {
    let server = start();
    let mut local = space();
    let builtin = reason::BuiltinReasoner::default();
    let mut remote = serve::RemotePolicy::connect(&server.url, None).unwrap();
    let m = &remote.metadata;
    let names: Vec<&str> = m["style_axes"].as_array().unwrap().iter().map(|a| a["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["height", "speed"]);
    assert_eq!(m["z_dim"], 2);
    assert_eq!(remote.last_z, local.current_z(), "z_start has one value per axis");
    assert_eq!(m["z_min"].as_array().map(Vec::len), Some(2));

    let (s, t) = first_observation();
    remote.step(&s, &t, vec![]).unwrap();
    let mut zs = Vec::new();
    for prompt in ["wipe firmly but slowly", "a bit faster, same pressure", "a little lighter"] {
        let here = local.ask(&builtin, prompt);
        let reply = remote.step(&s, &t, vec![("prompt", Value::String(prompt.into()))]).unwrap();
        assert_eq!(reply.z, here.z(), "{prompt}");
        let kinds: Vec<&str> = reply.decision.as_ref().unwrap()["axes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| a["kind"].as_str().unwrap())
            .collect();
        assert_eq!(kinds.len(), 2, "{prompt}");
        zs.push(reply.z);
    }
    assert_eq!(zs[1][0], zs[0][0], "\"same pressure\" keeps the height");
    assert_ne!(zs[1][1], zs[0][1], "\"a bit faster\" moves the speed");
    assert_eq!(zs[2][1], zs[1][1], "\"a little lighter\" keeps the speed");
    assert_ne!(zs[2][0], zs[1][0]);

    // The actions are the local policy's with that z, bit for bit (a new episode at this step).
    let (ck, _) = checkpoint();
    let mut runner = model::PolicyRunner::load(ck).unwrap();
    let z = zs[2].clone();
    let reply = remote.step(&s, &t, vec![("reset", Value::Boolean(true))]).unwrap();
    runner.reset(&z, &s).unwrap();
    let here = runner.act(&s, &t).unwrap();
    let env = eval::env_for(sim::Task::Wipe, 0.0).unwrap();
    assert_eq!(reply.actions, env.limits().filter(sim::Task::Wipe, &s, &here, env.control_dt()).unwrap());

    // POST /style with one value per axis; a single number is refused in words.
    let id = remote.session().unwrap().to_string();
    let post = |body: String| {
        http(
            server.addr,
            &format!(
                "POST /style HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
                body.len()
            ),
        )
    };
    // A z inside each axis's trained range (outside it, a z is clamped to the range).
    let meta = remote.metadata.clone();
    let range = |k: &str| -> Vec<f64> { meta[k].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect() };
    let (lo, hi) = (range("z_min"), range("z_max"));
    let set: Vec<f64> = (0..2).map(|a| lo[a] + [0.45, 0.55][a] * (hi[a] - lo[a])).collect();
    let (code, body) = post(format!("{{\"session\": \"{id}\", \"z\": [{}, {}]}}", set[0], set[1]));
    assert_eq!(code, 200, "{body}");
    assert_eq!(remote.step(&s, &t, vec![]).unwrap().z, set);
    let (code, body) = post(format!("{{\"session\": \"{id}\", \"z\": 0.05}}"));
    assert_eq!(code, 400);
    assert!(body.contains("2 finite value"), "{body}");
    // A relative prompt after a z set from outside starts from it, on the axis it names only.
    let (code, body) = post(format!("{{\"session\": \"{id}\", \"prompt\": \"much faster\"}}"));
    assert_eq!(code, 200, "{body}");
    let z: Vec<f64> = serde_json::from_str::<serde_json::Value>(&body).unwrap()["z"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    local.set_z(&set);
    assert_eq!(z, local.ask(&builtin, "much faster").z());
    assert_eq!(z[0], set[0]);

    // The console's websocket: a hello naming both axes, each prompt decided per axis as the
    // reasoner does locally, its rollout streamed, and each axis's achieved style at the end,
    // equal to a local rollout's with the same z and seed.
    let (mut ws, _) = tungstenite::connect(format!("{}/console", server.url)).unwrap();
    fn next<S: std::io::Read + std::io::Write>(ws: &mut tungstenite::WebSocket<S>) -> serde_json::Value {
        loop {
            match ws.read().unwrap() {
                Message::Text(t) => return serde_json::from_str(&t).unwrap(),
                Message::Close(_) => panic!("closed without a word"),
                _ => {}
            }
        }
    }
    let hello = next(&mut ws);
    assert_eq!(hello["type"], "hello", "{hello}");
    let axes = hello["axes"].as_array().unwrap();
    assert_eq!(axes.iter().map(|a| a["name"].as_str().unwrap()).collect::<Vec<_>>(), ["height", "speed"]);
    assert_eq!(axes[0]["style_range"], serde_json::json!([0.05, 0.15]), "{hello}");
    assert!(hello["z_min"].is_null(), "one-style fields stay empty: {hello}");
    let mut page = space();
    let mut runner = model::PolicyRunner::load(&checkpoint().0).unwrap();
    let mut env = eval::env_for(sim::Task::Wipe, 0.0).unwrap();
    for (turn, prompt) in ["wipe gently and slowly", "a bit faster, same pressure"].into_iter().enumerate() {
        let before = page.current_z();
        let here = page.ask(&builtin, prompt);
        ws.send(Message::text(serde_json::json!({ "prompt": prompt }).to_string())).unwrap();
        let decision = next(&mut ws);
        assert_eq!(decision["type"], "decision", "{decision}");
        assert_eq!(decision["z_before"], serde_json::json!(before), "{prompt}");
        let z: Vec<f64> =
            decision["decision"]["axes"].as_array().unwrap().iter().map(|a| a["z"].as_f64().unwrap()).collect();
        assert_eq!(z, here.z(), "{prompt}");
        let done = loop {
            let m = next(&mut ws);
            match m["type"].as_str() {
                Some("frame") => {}
                Some("done") => break m,
                other => panic!("{other:?}: {m}"),
            }
        };
        let local = eval::rollout(&mut runner, env.as_mut(), &z, turn as u64, false).unwrap();
        let achieved: Vec<Option<f64>> = ["height", "speed"].iter().map(|n| env.episode_axis_style(n)).collect();
        assert_eq!(done["achieved_axes"], serde_json::json!(achieved), "{prompt}");
        assert_eq!(done["achieved_style"], serde_json::json!(local.achieved_style), "{prompt}");
    }
}
