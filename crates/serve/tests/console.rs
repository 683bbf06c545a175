//! The web console in a real headless Chromium (Debian's package; `.ci/run` installs it), driven
//! over the DevTools protocol: two prompts typed, both rollouts awaited, the DOM checked against
//! what the policy does locally, any JavaScript error or failed request a failure, and a
//! screenshot written as a test artefact (`target/tmp/console-*.png`).

mod common;

use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use base64::Engine;
use serde_json::{json, Value};
use tungstenite::stream::MaybeTlsStream;
use tungstenite::Message;

/// A headless Chromium with one page, spoken to over the DevTools protocol.
struct Browser {
    child: Child,
    ws: tungstenite::WebSocket<MaybeTlsStream<TcpStream>>,
    session: String,
    next_id: u64,
    /// Every event received (console messages, exceptions, log entries).
    events: Vec<Value>,
    _profile: tempfile::TempDir,
}

fn chromium() -> PathBuf {
    let path =
        std::env::var("TACSTYLE_CHROMIUM").map(PathBuf::from).unwrap_or_else(|_| PathBuf::from("/usr/bin/chromium"));
    assert!(
        path.is_file(),
        "the console test needs Chromium at {} (Debian: apt-get install chromium; .ci/run installs it)",
        path.display()
    );
    path
}

impl Browser {
    fn launch() -> Self {
        let profile = tempfile::tempdir().unwrap();
        let child = Command::new(chromium())
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-dev-shm-usage",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-quic",
                "--no-first-run",
                "--window-size=1280,900",
                "--remote-debugging-port=0",
            ])
            .arg(format!("--user-data-dir={}", profile.path().display()))
            .arg("about:blank")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("Chromium starts");
        // Chromium writes the port it chose (and the browser's websocket path) into the profile.
        let port_file = profile.path().join("DevToolsActivePort");
        let deadline = Instant::now() + Duration::from_secs(30);
        let text = loop {
            if let Ok(t) = std::fs::read_to_string(&port_file) {
                if t.lines().count() >= 2 {
                    break t;
                }
            }
            assert!(Instant::now() < deadline, "Chromium did not open its DevTools port");
            std::thread::sleep(Duration::from_millis(100));
        };
        let mut lines = text.lines();
        let (port, path) = (lines.next().unwrap().trim().to_string(), lines.next().unwrap().trim().to_string());
        let (ws, _) = tungstenite::connect(format!("ws://127.0.0.1:{port}{path}")).unwrap();
        let mut b = Browser { child, ws, session: String::new(), next_id: 0, events: Vec::new(), _profile: profile };
        let target = b.call("Target.createTarget", json!({"url": "about:blank"}), false);
        let id = target["targetId"].as_str().unwrap().to_string();
        let attached = b.call("Target.attachToTarget", json!({"targetId": id, "flatten": true}), false);
        b.session = attached["sessionId"].as_str().unwrap().to_string();
        for domain in ["Runtime.enable", "Page.enable", "Log.enable"] {
            b.call(domain, json!({}), true);
        }
        b
    }

    /// One DevTools command; events arriving meanwhile are kept.
    fn call(&mut self, method: &str, params: Value, on_page: bool) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut msg = json!({"id": id, "method": method, "params": params});
        if on_page {
            msg["sessionId"] = json!(self.session);
        }
        self.ws.send(Message::text(msg.to_string())).unwrap();
        loop {
            let Message::Text(t) = self.ws.read().unwrap() else { continue };
            let v: Value = serde_json::from_str(&t).unwrap();
            if v["id"].as_u64() == Some(id) {
                assert!(v.get("error").is_none(), "{method}: {}", v["error"]);
                return v["result"].clone();
            }
            if v.get("method").is_some() {
                self.events.push(v);
            }
        }
    }

    fn eval(&mut self, expression: &str) -> Value {
        let r = self.call("Runtime.evaluate", json!({"expression": expression, "returnByValue": true}), true);
        assert!(r.get("exceptionDetails").is_none(), "{expression}: {}", r["exceptionDetails"]);
        r["result"]["value"].clone()
    }

    fn wait_for(&mut self, expression: &str, seconds: u64) {
        let deadline = Instant::now() + Duration::from_secs(seconds);
        while self.eval(expression) != json!(true) {
            assert!(Instant::now() < deadline, "waited {seconds} s for {expression}; errors: {:?}", self.errors());
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// JavaScript exceptions, console errors and failed loads seen so far.
    fn errors(&self) -> Vec<String> {
        self.events
            .iter()
            .filter_map(|e| match e["method"].as_str() {
                Some("Runtime.exceptionThrown") => Some(e["params"]["exceptionDetails"].to_string()),
                Some("Runtime.consoleAPICalled") if e["params"]["type"] == "error" => {
                    Some(e["params"]["args"].to_string())
                }
                Some("Log.entryAdded") if e["params"]["entry"]["level"] == "error" => {
                    Some(e["params"]["entry"].to_string())
                }
                _ => None,
            })
            .collect()
    }

    /// Opens the page at `url` and waits until it is ready for a prompt.
    fn open(&mut self, url: &str) {
        self.call("Page.navigate", json!({"url": url}), true);
        self.wait_for("document.getElementById('status')?.dataset.ready === '1'", 30);
    }

    /// Types each prompt into the page and waits for its rollout to end.
    fn converse(&mut self, prompts: &[&str]) {
        let before = self.eval("document.querySelectorAll('#turns .turn').length").as_u64().unwrap_or(0);
        for (i, p) in prompts.iter().enumerate() {
            self.eval(&format!(
                "(() => {{ document.getElementById('prompt').value = {}; document.getElementById('send').click(); return true; }})()",
                json!(p)
            ));
            let done = before + i as u64 + 1;
            self.wait_for(
                &format!("document.querySelectorAll('#turns .turn[data-done=\"1\"]').length === {done}"),
                120,
            );
        }
    }

    fn screenshot(&mut self, path: &Path) {
        let r = self.call("Page.captureScreenshot", json!({"format": "png"}), true);
        let png = base64::engine::general_purpose::STANDARD.decode(r["data"].as_str().unwrap()).unwrap();
        std::fs::write(path, png).unwrap();
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Serves `shared` with the console on a free port; the guard stops it.
fn serve(shared: Arc<serve::Shared>) -> (String, impl Drop) {
    struct Stop(Arc<std::sync::atomic::AtomicBool>, Option<std::thread::JoinHandle<()>>);
    impl Drop for Stop {
        fn drop(&mut self) {
            self.0.store(true, std::sync::atomic::Ordering::Relaxed);
            if let Some(t) = self.1.take() {
                let _ = t.join();
            }
        }
    }
    let server = serve::Server::bind(shared, serve::ServeOptions { port: 0, ui: true, ..Default::default() }).unwrap();
    let url = format!("http://{}/", server.local_addr().unwrap());
    let stop = server.stopper();
    let thread = std::thread::spawn(move || server.run());
    (url, Stop(stop, Some(thread)))
}

/// The three buttons after a conversation `shown`: download gives the session as JSON lines (one
/// per turn, the page's prompts and decisions), replay plays the last rollout again from its first
/// frame to its last, reset empties the conversation so the first prompt decides as it did at first.
fn buttons(b: &mut Browser, shown: &Value, first_prompt: &str) {
    let downloads = tempfile::tempdir().unwrap();
    b.call(
        "Browser.setDownloadBehavior",
        json!({"behavior": "allow", "downloadPath": downloads.path().display().to_string()}),
        false,
    );
    b.eval("document.getElementById('download').click(), true");
    let file = downloads.path().join("tacstyle-session.jsonl");
    let deadline = Instant::now() + Duration::from_secs(20);
    let text = loop {
        match std::fs::read_to_string(&file) {
            Ok(t) if t.ends_with('\n') => break t,
            _ => assert!(Instant::now() < deadline, "no download in {}", downloads.path().display()),
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let lines: Vec<Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let turns = shown["turns"].as_array().unwrap();
    assert_eq!(lines.len(), turns.len(), "{text}");
    for (line, turn) in lines.iter().zip(turns) {
        assert!(turn["text"].as_str().unwrap().contains(line["prompt"].as_str().unwrap()), "{line} vs {turn}");
        assert_eq!(line["decision"]["z"].as_f64(), turn["z"].as_f64(), "{line} vs {turn}");
        assert!(line["achieved_style"].is_number() && line["seed"].is_number(), "{line}");
        // A z-conditioned page logs its turns as `chat` does, for `chat --resume`.
        if line["decision"]["z"].is_number() || line["decision"]["axes"].is_array() {
            let logged = line["turns"].as_array().unwrap_or_else(|| panic!("no turns in {line}"));
            assert!(
                !logged.is_empty()
                    && logged.iter().all(|t| t["policy_z"].is_number() && t["turn"]["prompt"] == line["prompt"]),
                "{line}"
            );
        }
    }

    let frames = b.eval("window.tacstyle.turns[window.tacstyle.turns.length - 1].frames.length").as_u64().unwrap();
    assert!(frames > 1);
    b.eval("document.getElementById('replay').click(), true");
    b.wait_for(&format!("+document.getElementById('side').dataset.frames < {frames}"), 10);
    b.wait_for(
        &format!("+document.getElementById('side').dataset.frames === {frames} && window.tacstyle.playing === null"),
        30,
    );

    b.eval("document.getElementById('reset').click(), true");
    b.wait_for("document.querySelectorAll('#turns .turn').length === 0 && window.tacstyle.turns.length === 0", 10);
    b.converse(&[first_prompt]);
    let again = b.eval("JSON.stringify([...document.querySelectorAll('#turns .turn')].map(li => ({z: li.dataset.z === undefined ? null : +li.dataset.z, kind: li.dataset.kind})))");
    let again: Value = serde_json::from_str(again.as_str().unwrap()).unwrap();
    assert_eq!(again[0]["kind"], turns[0]["kind"], "{again}");
    assert_eq!(again[0]["z"], turns[0]["z"], "after a reset the first prompt decides as at first: {again}");
}

/// Two prompts through the page; checks the DOM against local rollouts.
fn converse(shared: Arc<serve::Shared>, checkpoint: &Path, task: &str) {
    let text = shared.text.clone();
    let (url, _server) = serve(shared.clone());
    let mut b = Browser::launch();
    b.open(&url);
    let prompts = match task {
        "wipe" => ["wipe firmly", "a bit more gently than before"],
        _ => ["fold it tightly", "a bit looser than before"],
    };
    b.converse(&prompts);
    // Let the playback of the last rollout run a little, then look.
    std::thread::sleep(Duration::from_millis(600));
    let shown = b.eval(
        "JSON.stringify({turns: [...document.querySelectorAll('#turns .turn')].map(li => ({z: li.dataset.z === undefined ? null : +li.dataset.z, kind: li.dataset.kind, achieved: li.dataset.achieved, text: li.textContent})), points: +document.getElementById('tactile').dataset.points, side: {...document.getElementById('side').dataset}, title: document.getElementById('side-title').textContent, placeholder: document.getElementById('prompt').placeholder, hello: window.tacstyle.hello})",
    );
    let shown: Value = serde_json::from_str(shown.as_str().unwrap()).unwrap();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let name = if text.is_some() { format!("{task}-baseline") } else { task.to_string() };
    b.screenshot(&dir.join(format!("console-{name}.png")));
    buttons(&mut b, &shown, prompts[0]);
    let errors = b.errors();
    assert!(errors.is_empty(), "JavaScript errors: {errors:?}");

    let turns = shown["turns"].as_array().unwrap();
    assert_eq!(turns.len(), 2, "{shown}");
    let (lo, hi) = (shown["hello"]["z_min"].as_f64().unwrap(), shown["hello"]["z_max"].as_f64().unwrap());
    match &text {
        None => {
            for t in turns {
                let z = t["z"].as_f64().unwrap();
                assert!(z >= lo && z <= hi, "z {z} outside [{lo}, {hi}]");
            }
            assert_eq!(turns[1]["kind"], "relative", "{shown}");
        }
        // A baseline has no z: each prompt's embedding is its input.
        Some(_) => assert!(turns.iter().all(|t| t["kind"] == "text" && t["z"].is_null()), "{shown}"),
    }
    assert!(shown["points"].as_u64().unwrap() > 0, "the tactile plot has data");
    // The side view drew the arm (8 links and the grasp), the whole cloth, and for folding the
    // partner's hand.
    let side = |k: &str| shown["side"][k].as_str().and_then(|v| v.parse::<usize>().ok()).unwrap_or(0);
    assert_eq!(side("arm"), 9, "{shown}");
    let vertices = match task {
        "wipe" => sim::WipeSceneConfig::default().cloth_count.pow(2),
        _ => sim::FoldSceneConfig::default().cloth_count.iter().product::<u32>(),
    };
    assert_eq!(side("cloth"), vertices as usize, "{shown}");
    assert_eq!(side("partners"), usize::from(task == "fold"), "{shown}");
    // The view's title names what it drew (a table for wiping, the partner's hand for folding),
    // and the prompt's example is in the task's words.
    let title = shown["title"].as_str().unwrap_or("");
    assert_eq!(title.contains("table"), task == "wipe", "{title}");
    assert_eq!(title.contains("partner"), task == "fold", "{title}");
    assert!(shown["placeholder"].as_str().unwrap_or("").contains(task), "{shown}");
    assert!(!shown["hello"]["cloth_edges"].as_array().unwrap().is_empty(), "{shown}");
    // The achieved styles are those the policy reaches locally with the same style input and seed
    // (the turn's index), in turn order.
    let mut runner = model::PolicyRunner::load(checkpoint).unwrap();
    let mut env = eval::env_for(task.parse::<sim::Task>().unwrap(), 0.0).unwrap();
    for (i, t) in turns.iter().enumerate() {
        let input: Vec<f64> = match &text {
            None => vec![t["z"].as_f64().unwrap()],
            Some(e) => e.embed(prompts[i]).unwrap().into_iter().map(f64::from).collect(),
        };
        let local = eval::rollout(&mut runner, env.as_mut(), &input, i as u64, false).unwrap();
        let here = local.achieved_style.map(|s| s.to_string()).unwrap_or_else(|| "null".into());
        assert_eq!(t["achieved"].as_str().unwrap(), here, "turn {}", i + 1);
    }
}

#[test]
fn the_console_in_chromium_shows_two_decisions_their_rollouts_and_no_error() {
    let (ck, _) = common::checkpoint();
    converse(common::shared(), ck, "wipe");
}

/// A fold dataset (one demonstration per tightness) and a checkpoint trained on it.
fn fold_checkpoint() -> PathBuf {
    let cfg = sim::FoldDemoConfig { per_style: 1, ..Default::default() };
    let recs = sim::FoldDemonstrator::new(cfg).generate(&sim::FoldSceneConfig::default(), 0, |_, _| {}).unwrap();
    common::train_small("console-fold", &recs).0
}

#[test]
fn the_console_works_for_a_fold_checkpoint_too() {
    let ck = fold_checkpoint();
    converse(Arc::new(common::shared_for(&ck, None).unwrap()), &ck, "fold");
}

#[test]
fn the_console_runs_a_text_conditioned_baseline_on_the_prompts_themselves() {
    // Baseline (2) on the shared wipe demonstrations, with the frozen text encoder the test
    // command fetches.
    let (_, ds) = common::checkpoint();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("console-baseline-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    ds.write(&dir.join("demos"), false).unwrap();
    let encoder = text::TextEncoder::load(&text::resolve_dir(None).unwrap()).unwrap();
    let training = eval::baseline::text_training(ds, &reason::Labels::builtin(), 2, &encoder).unwrap();
    let mut preset = model::Preset::load("default").unwrap();
    preset.train.set_epochs(3);
    let ck = dir.join("ck");
    let opts = model::TrainOptions { text: Some(training), ..model::TrainOptions::new(model::Method::Baseline, 0) };
    model::train(ds, &dir.join("demos"), &preset, &opts, &ck, |_| {}).unwrap();
    let embedder: Arc<dyn reason::Embedder> = Arc::new(eval::embedder::LazyTextEncoder::new(None));
    // Without the encoder it is refused in words; with it, the console runs.
    assert!(common::shared_for(&ck, None).err().is_some_and(|e| e.contains("text encoder")));
    let shared = common::shared_for(&ck, Some(embedder)).unwrap();
    // Over the robot protocol too: no step before a prompt, then the prompt's embedding.
    let shared = Arc::new(shared);
    let mut session = serve::Session::new("b".into(), shared.clone());
    let (s, t) = (ds.episodes[0].state[0].iter().map(|&v| v as f64).collect::<Vec<_>>(), vec![0.0; 3]);
    let early =
        session.handle(serve::Request { state: Some(s.clone()), tactile: Some(t.clone()), ..Default::default() });
    assert!(early.err().is_some_and(|e| e.contains("needs a prompt")));
    let ok = session.handle(serve::Request {
        state: Some(s),
        tactile: Some(t),
        prompt: Some("wipe firmly".into()),
        ..Default::default()
    });
    assert!(ok.is_ok(), "{:?}", ok.err());
    converse(shared, &ck, "wipe");
}

#[test]
fn the_console_answers_malformed_messages_with_errors_and_goes_on() {
    let (url, _server) = serve(common::shared());
    let ws_url = url.replace("http://", "ws://") + "console";
    let (mut ws, _) = tungstenite::connect(ws_url.as_str()).unwrap();
    let next = |ws: &mut tungstenite::WebSocket<MaybeTlsStream<TcpStream>>| -> Value {
        loop {
            if let Message::Text(t) = ws.read().unwrap() {
                return serde_json::from_str(&t).unwrap();
            }
        }
    };
    assert_eq!(next(&mut ws)["type"], "hello");
    let long = "a".repeat(serve::MAX_PROMPT_CHARS + 1);
    for bad in
        ["not json".to_string(), json!({"prompt": "  "}).to_string(), json!({"prompt": long}).to_string(), "{}".into()]
    {
        ws.send(Message::text(bad.clone())).unwrap();
        let m = next(&mut ws);
        assert_eq!(m["type"], "error", "{bad:.40}: {m}");
    }
    // Still working: a prompt gets its decision, its frames and its end.
    ws.send(Message::text(json!({"prompt": "wipe firmly"}).to_string())).unwrap();
    assert_eq!(next(&mut ws)["type"], "decision");
    let mut frames = 0;
    loop {
        let m = next(&mut ws);
        match m["type"].as_str() {
            Some("frame") => frames += 1,
            Some("done") => break,
            other => panic!("{other:?}: {m}"),
        }
    }
    assert!(frames > 10);
}

#[test]
fn the_console_draws_both_axes_of_a_two_style_checkpoint() {
    // A height × speed dataset (the corners of the grid, one demonstration each) and a 2-D
    // checkpoint trained on it.
    let cfg =
        sim::WipeDemoConfig { heights: vec![0.05, 0.15], speeds: vec![0.05, 0.15], per_style: 1, ..Default::default() };
    let (ck, _) = common::train_small("console-2d", &common::wipe_demos(cfg));
    let (url, _server) = serve(Arc::new(common::shared_for(&ck, None).unwrap()));
    let mut b = Browser::launch();
    b.open(&url);
    let status = b.eval("document.getElementById('status').textContent");
    assert!(status.as_str().unwrap().contains("2 style axes (height, speed)"), "{status}");
    let prompts = ["wipe firmly but slowly", "a bit faster, same pressure"];
    b.converse(&prompts);
    std::thread::sleep(Duration::from_millis(600));
    let shown = b.eval(
        "JSON.stringify({turns: [...document.querySelectorAll('#turns .turn')].map(li => ({z: li.dataset.z, kind: li.dataset.kind, achieved: li.dataset.achievedAxes, text: li.textContent})), plane: +document.getElementById('styles').dataset.points, points: +document.getElementById('tactile').dataset.points})",
    );
    let shown: Value = serde_json::from_str(shown.as_str().unwrap()).unwrap();
    b.screenshot(&PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("console-wipe2d.png"));
    let errors = b.errors();
    assert!(errors.is_empty(), "JavaScript errors: {errors:?}");
    let turns = shown["turns"].as_array().unwrap();
    assert_eq!(turns.len(), 2, "{shown}");
    assert_eq!(shown["plane"], 2, "both turns drawn in the (height, speed) plane: {shown}");
    assert!(shown["points"].as_u64().unwrap() > 0, "{shown}");
    // Each turn shows the decisions the reasoner makes locally, one per axis, and each axis's
    // style as a local rollout with that z and seed (the turn's index) achieves it.
    let meta = model::CheckpointMeta::load(&ck).unwrap();
    let mut local = reason::SpaceConversation::new(
        eval::space::style_space(&meta, eval::experiment::CalibrationChoice::Auto).unwrap(),
    );
    let builtin = reason::BuiltinReasoner::default();
    let mut runner = model::PolicyRunner::load(&ck).unwrap();
    let mut env = eval::env_for(sim::Task::Wipe, 0.0).unwrap();
    for (i, (t, p)) in turns.iter().zip(prompts).enumerate() {
        let d = local.ask(&builtin, p);
        let z = d.z();
        // The page writes numbers as JavaScript does; each parses back to the same f64.
        let numbers =
            |v: &Value| -> Vec<Option<f64>> { v.as_str().unwrap().split(',').map(|x| x.parse::<f64>().ok()).collect() };
        assert_eq!(numbers(&t["z"]), z.iter().map(|&v| Some(v)).collect::<Vec<_>>(), "turn {}: {shown}", i + 1);
        let kinds: Vec<String> =
            d.axes.iter().map(|a| serde_json::to_value(a.kind).unwrap().as_str().unwrap().to_string()).collect();
        assert_eq!(t["kind"].as_str().unwrap(), kinds.join(","), "turn {}", i + 1);
        eval::rollout(&mut runner, env.as_mut(), &z, i as u64, false).unwrap();
        let achieved: Vec<Option<f64>> = ["height", "speed"].iter().map(|n| env.episode_axis_style(n)).collect();
        assert_eq!(numbers(&t["achieved"]), achieved, "turn {}", i + 1);
        assert!(t["text"].as_str().unwrap().contains("height") && t["text"].as_str().unwrap().contains("speed"));
    }
    // "same pressure" kept the height's z; the speed moved.
    let z = |i: usize| -> Vec<String> { turns[i]["z"].as_str().unwrap().split(',').map(str::to_string).collect() };
    assert_eq!(z(1)[0], z(0)[0], "{shown}");
    assert_ne!(z(1)[1], z(0)[1], "{shown}");
}
