//! Shared by the server tests: small datasets and the checkpoints trained on them, a server on
//! loopback, plain HTTP. Each test binary uses its own part of these.
#![allow(dead_code)]

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

/// A dataset of `recs` and an Ours checkpoint trained on it for 3 epochs, under cargo's temporary
/// folder for tests (`<tag>-<pid>`).
pub fn train_small(tag: &str, recs: &[sim::Recording]) -> (PathBuf, data::Dataset) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let ds = data::dataset_from_recordings(recs, 0).unwrap();
    ds.write(&dir.join("demos"), false).unwrap();
    let mut preset = model::Preset::load("default").unwrap();
    preset.train.set_epochs(3);
    let ck = dir.join("ck");
    let opts = model::TrainOptions::new(model::Method::Ours, 0);
    model::train(&ds, &dir.join("demos"), &preset, &opts, &ck, |_| {}).unwrap();
    (ck, ds)
}

/// Wiping demonstrations of `cfg`, seed 0.
pub fn wipe_demos(cfg: sim::WipeDemoConfig) -> Vec<sim::Recording> {
    sim::WipeDemonstrator::new(cfg).generate(&sim::WipeSceneConfig::default(), 0, |_, _| {}).unwrap()
}

/// A small wipe dataset and a checkpoint trained on it, made once per test binary.
pub fn checkpoint() -> &'static (PathBuf, data::Dataset) {
    static CK: OnceLock<(PathBuf, data::Dataset)> = OnceLock::new();
    CK.get_or_init(|| {
        let cfg = sim::WipeDemoConfig { heights: vec![0.05, 0.15], per_style: 2, ..Default::default() };
        train_small("serve-checkpoint", &wipe_demos(cfg))
    })
}

/// What a server of `ck` shares, with the built-in reasoner and, for a baseline, `text`.
pub fn shared_for(ck: &Path, text: Option<Arc<dyn reason::Embedder>>) -> Result<serve::Shared, String> {
    let reasoner: Arc<dyn reason::Reasoner + Send + Sync> = Arc::new(reason::BuiltinReasoner::default());
    let labels = reason::Labels::builtin();
    let auto = eval::experiment::CalibrationChoice::Auto;
    serve::shared_from_checkpoint(ck, model::WeightPrecision::F32, reasoner, &labels, auto, text)
}

/// What a server built from [`checkpoint`] shares.
pub fn shared() -> Arc<serve::Shared> {
    Arc::new(shared_for(&checkpoint().0, None).unwrap())
}

/// A server running on a thread; dropping it stops the server and waits for it.
pub struct Running {
    pub url: String,
    pub addr: std::net::SocketAddr,
    pub stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Drop for Running {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Running {
    /// Waits for a stopped server's thread to end (a panic there fails the test).
    pub fn join(&mut self) {
        if let Some(t) = self.thread.take() {
            t.join().unwrap();
        }
    }
}

/// Serves `shared` on a free loopback port with `opts`.
pub fn start(shared: Arc<serve::Shared>, opts: serve::ServeOptions) -> Running {
    let server = serve::Server::bind(shared, serve::ServeOptions { port: 0, ..opts }).unwrap();
    let addr = server.local_addr().unwrap();
    let stop = server.stopper();
    let thread = std::thread::spawn(move || server.run());
    Running { url: format!("ws://{addr}"), addr, stop, thread: Some(thread) }
}

/// One plain HTTP request; the status code and the body.
pub fn http(addr: std::net::SocketAddr, request: &str) -> (u16, String) {
    let mut c = TcpStream::connect(addr).unwrap();
    c.write_all(request.as_bytes()).unwrap();
    let mut out = String::new();
    c.read_to_string(&mut out).unwrap();
    let code = out.split_whitespace().nth(1).and_then(|c| c.parse().ok()).unwrap_or(0);
    let body = out.split("\r\n\r\n").nth(1).unwrap_or("").to_string();
    (code, body)
}
