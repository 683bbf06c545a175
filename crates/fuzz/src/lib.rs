//! `fuzz` owns the mutation fuzzing of every reader of untrusted input: the dataset reader
//! (`info.json`, the tasks, episodes and data parquet files), the checkpoint loader
//! (`config.json`, `normalization.json`, `latents.json`, the `safetensors` framing), the preset and
//! scene TOML, and the LLM answer parser. Each target starts from valid files made here (a tiny
//! synthetic dataset, a checkpoint trained on it for one epoch), mutates them with a seeded
//! generator (bit flips, interesting bytes and numbers, cuts, duplications, splices) and calls
//! the reader; a panic is a finding, recorded with the input that caused it. Errors are the
//! expected outcome. It runs on stable Rust, in-process (no sanitizer build): CI runs every target
//! for a few seconds (`tests/fuzz.rs`), `tacstyle-fuzz --iterations N` runs longer.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A seeded xorshift64* generator: the same seed gives the same inputs.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in `0..n` (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
}

/// Numbers that break parsers and bounds: zero, signs, the edges of the integer and float types,
/// non-finite spellings.
const NUMBERS: [&str; 16] = [
    "0",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "18446744073709551615",
    "18446744073709551616",
    "9223372036854775808",
    "4294967296",
    "1000000000000",
    "NaN",
    "inf",
    "-0",
    "3.0e38",
    "1e999",
    "0.5",
];

/// Bytes that break binary formats.
const BYTES: [u8; 8] = [0x00, 0xff, 0x7f, 0x80, 0x01, 0xfe, b'"', b'\\'];

/// One mutation of `input` (with `others` to splice from).
pub fn mutate(input: &[u8], others: &[Vec<u8>], rng: &mut Rng) -> Vec<u8> {
    let mut v = input.to_vec();
    let rounds = 1 + rng.below(4);
    for _ in 0..rounds {
        if v.is_empty() {
            v.push(rng.next_u64() as u8);
            continue;
        }
        let at = rng.below(v.len());
        match rng.below(9) {
            0 => v[at] ^= 1 << rng.below(8),
            1 => v[at] = BYTES[rng.below(BYTES.len())],
            2 => v[at] = rng.next_u64() as u8,
            3 => {
                let n = 1 + rng.below(16.min(v.len() - at));
                v.drain(at..at + n);
            }
            4 => {
                let n = 1 + rng.below(64.min(v.len() - at));
                let chunk = v[at..at + n].to_vec();
                let to = rng.below(v.len());
                v.splice(to..to, chunk);
            }
            5 => v.truncate(at),
            6 => {
                // A number in text replaced by an interesting one.
                if let Some((s, e)) = number_at(&v, at) {
                    let n = NUMBERS[rng.below(NUMBERS.len())].as_bytes().to_vec();
                    v.splice(s..e, n);
                } else {
                    v[at] = b'9';
                }
            }
            7 => {
                // A little-endian integer field overwritten with a large value.
                let n = [u32::MAX as u64, u64::MAX, 1 << 40, 0][rng.below(4)];
                let bytes = n.to_le_bytes();
                let w = [4usize, 8][rng.below(2)];
                for (k, b) in bytes.iter().take(w).enumerate() {
                    if let Some(x) = v.get_mut(at + k) {
                        *x = *b;
                    }
                }
            }
            _ => {
                // A splice from another input.
                if let Some(o) = others.get(rng.below(others.len().max(1))).filter(|o| !o.is_empty()) {
                    let s = rng.below(o.len());
                    let n = 1 + rng.below(256.min(o.len() - s));
                    let to = rng.below(v.len());
                    v.splice(to..(to + n).min(v.len()), o[s..s + n].iter().copied());
                }
            }
        }
    }
    v
}

/// The span of the ASCII number around `at`, if any.
fn number_at(v: &[u8], at: usize) -> Option<(usize, usize)> {
    let is_num = |b: u8| b.is_ascii_digit() || b == b'.' || b == b'-' || b == b'e' || b == b'E' || b == b'+';
    if !v.get(at).is_some_and(|b| b.is_ascii_digit()) {
        return None;
    }
    let mut s = at;
    while s > 0 && is_num(v[s - 1]) {
        s -= 1;
    }
    let mut e = at;
    while e < v.len() && is_num(v[e]) {
        e += 1;
    }
    Some((s, e))
}

/// The call of a target on one input.
pub type Call = Box<dyn Fn(&[u8]) + Send + Sync>;

/// A reader under test: valid seed inputs and the call.
pub struct Target {
    pub name: &'static str,
    pub seeds: Vec<Vec<u8>>,
    pub run: Call,
}

/// What a run of one target found.
#[derive(Clone, Debug)]
pub struct Report {
    pub target: &'static str,
    pub inputs: u64,
    pub seconds: f64,
    /// Inputs that made the reader panic (saved under the run's crash folder).
    pub panics: Vec<PathBuf>,
}

/// Runs `target` on mutated inputs until `iterations` inputs or `budget` time, whichever comes
/// first. Panics are caught, the input written to `crashes/`, and the run goes on.
pub fn run(target: &Target, iterations: u64, budget: Duration, seed: u64, crashes: &Path) -> Report {
    let mut rng = Rng::new(seed ^ fnv(target.name));
    let t0 = Instant::now();
    let mut panics = Vec::new();
    let mut inputs = 0u64;
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    // The seeds themselves first: they must read.
    let mut queue: Vec<Vec<u8>> = target.seeds.clone();
    while inputs < iterations && t0.elapsed() < budget {
        let input = if let Some(q) = queue.pop() {
            q
        } else {
            let base = &target.seeds[rng.below(target.seeds.len())];
            mutate(base, &target.seeds, &mut rng)
        };
        inputs += 1;
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| (target.run)(&input)));
        if r.is_err() && panics.len() < 20 {
            let _ = std::fs::create_dir_all(crashes);
            let p = crashes.join(format!("{}-{inputs}.bin", target.name));
            let _ = std::fs::write(&p, &input);
            panics.push(p);
        }
    }
    std::panic::set_hook(previous);
    Report { target: target.name, inputs, seconds: t0.elapsed().as_secs_f64(), panics }
}

fn fnv(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

/// A synthetic wiping dataset (no simulator): `episodes` episodes of `frames` frames.
pub fn synthetic_dataset(episodes: usize, frames: usize) -> data::Dataset {
    let state_names: Vec<String> = (1..=6).map(|j| format!("j{j}_rad")).chain(["gripper_opening_m".into()]).collect();
    let tactile_names: Vec<String> = (0..4).map(|k| format!("taxel_{k}_n")).collect();
    let eps = (0..episodes)
        .map(|i| {
            let style = 0.05 + 0.1 * (i % 2) as f64;
            let state: Vec<Vec<f32>> = (0..frames)
                .map(|t| (0..7).map(|k| (0.1 * k as f64 + 0.01 * t as f64 + style) as f32).collect())
                .collect();
            let tactile: Vec<Vec<f32>> =
                (0..frames).map(|t| (0..4).map(|k| ((t + k + i) % 3) as f32 * 0.5).collect()).collect();
            let action: Vec<Vec<f32>> = (0..frames)
                .map(|t| (0..7).map(|k| if t + 1 < frames { state[t + 1][k] - state[t][k] } else { 0.0 }).collect())
                .collect();
            data::Episode {
                index: i,
                task: "wipe the table".into(),
                style_value: style,
                style_label: format!("height {style:.2}"),
                style_measured: style,
                seed: i as u64,
                axes: Vec::new(),
                grasp_pos: (0..frames).map(|t| vec![0.4, 0.0, style as f32 + 0.001 * t as f32]).collect(),
                command: state.clone(),
                state,
                tactile,
                action,
                commanded: None,
            }
        })
        .collect();
    data::Dataset {
        fps: 20,
        robot_type: "fuzz".into(),
        names: data::FeatureNames { state: state_names, tactile: tactile_names },
        keys: data::FeatureKeys::default(),
        meta: data::TacStyleInfo {
            task: Some(sim::Task::Wipe),
            style_unit: "m".into(),
            seed: 0,
            style_axes: Vec::new(),
        },
        episodes: eps,
        recorded_commands: false,
    }
}

/// The valid files every target starts from.
pub struct Corpus {
    _tmp: tempfile::TempDir,
    pub dataset_dir: PathBuf,
    pub info: Vec<u8>,
    pub tasks: Vec<u8>,
    pub episodes: Vec<u8>,
    pub data: Vec<u8>,
    pub checkpoint_dir: PathBuf,
    pub config: Vec<u8>,
    pub normalization: Vec<u8>,
    pub latents: Vec<u8>,
    pub safetensors: Vec<u8>,
}

impl Corpus {
    /// Writes the synthetic dataset and trains a one-epoch checkpoint on it (a few seconds).
    pub fn build() -> Result<Self, String> {
        let tmp = tempfile::tempdir().map_err(|e| e.to_string())?;
        let ds = synthetic_dataset(4, 12);
        let dir = tmp.path().join("ds");
        ds.write(&dir, false).map_err(|e| e.to_string())?;
        let read = |p: PathBuf| std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()));
        // Without the content hashes, so that mutations reach the parsers (with them, every
        // mutation of a parquet file stops at the hash check).
        let mut info: serde_json::Value =
            serde_json::from_slice(&read(dir.join(data::INFO_PATH))?).map_err(|e| e.to_string())?;
        if let Some(o) = info.as_object_mut() {
            o.remove("tacstyle_sha256");
        }
        let info = serde_json::to_vec_pretty(&info).map_err(|e| e.to_string())?;
        let mut preset = model::Preset::load("default").map_err(|e| e.to_string())?;
        preset.model.d_model = 16;
        preset.model.n_heads = 2;
        preset.model.n_layers = 1;
        preset.model.d_ff = 32;
        preset.model.gru_hidden = 8;
        preset.train.set_epochs(1);
        preset.train.batch_size = 2;
        preset.train.align_len = 8;
        let ck = tmp.path().join("ck");
        model::train(&ds, &dir, &preset, &model::TrainOptions::new(model::Method::Ours, 0), &ck, |_| {})
            .map_err(|e| e.to_string())?;
        Ok(Self {
            info,
            tasks: read(dir.join(data::TASKS_PATH))?,
            episodes: read(dir.join(data::EPISODES_PATH))?,
            data: read(dir.join(data::DATA_PATH))?,
            dataset_dir: dir,
            config: read(ck.join(model::CONFIG_FILE))?,
            normalization: read(ck.join(model::NORMALIZATION_FILE))?,
            latents: read(ck.join(model::LATENTS_FILE))?,
            safetensors: read(ck.join(model::MODEL_FILE))?,
            checkpoint_dir: ck,
            _tmp: tmp,
        })
    }
}

/// A temporary copy of a folder tree (regular files only).
fn copy_tree(from: &Path) -> std::io::Result<tempfile::TempDir> {
    let tmp = tempfile::tempdir()?;
    let mut stack = vec![from.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d)? {
            let e = e?;
            let rel = e.path().strip_prefix(from).map(Path::to_path_buf).unwrap_or_default();
            if e.file_type()?.is_dir() {
                std::fs::create_dir_all(tmp.path().join(&rel))?;
                stack.push(e.path());
            } else {
                std::fs::copy(e.path(), tmp.path().join(&rel))?;
            }
        }
    }
    Ok(tmp)
}

/// Every target, on `corpus`.
pub fn targets(corpus: &Corpus) -> Vec<Target> {
    let dir = corpus.dataset_dir.clone();
    let (info, tasks, episodes, dat) =
        (corpus.info.clone(), corpus.tasks.clone(), corpus.episodes.clone(), corpus.data.clone());
    let ck = corpus.checkpoint_dir.clone();
    let (config, norm, latents) = (corpus.config.clone(), corpus.normalization.clone(), corpus.latents.clone());
    let mut out: Vec<Target> = Vec::new();
    {
        let (d, t, e, x) = (dir.clone(), tasks.clone(), episodes.clone(), dat.clone());
        out.push(Target {
            name: "dataset-info-json",
            seeds: vec![info.clone()],
            run: Box::new(move |b| drop(data::Dataset::parse(&d, b, &t, &e, &x))),
        });
    }
    {
        let (d, i, e, x) = (dir.clone(), info.clone(), episodes.clone(), dat.clone());
        out.push(Target {
            name: "dataset-tasks-parquet",
            seeds: vec![tasks.clone()],
            run: Box::new(move |b| drop(data::Dataset::parse(&d, &i, b, &e, &x))),
        });
    }
    {
        let (d, i, t, x) = (dir.clone(), info.clone(), tasks.clone(), dat.clone());
        out.push(Target {
            name: "dataset-episodes-parquet",
            seeds: vec![episodes.clone()],
            run: Box::new(move |b| drop(data::Dataset::parse(&d, &i, &t, b, &x))),
        });
    }
    {
        let (d, i, t, e) = (dir.clone(), info.clone(), tasks.clone(), episodes.clone());
        out.push(Target {
            name: "dataset-data-parquet",
            seeds: vec![dat.clone()],
            run: Box::new(move |b| drop(data::Dataset::parse(&d, &i, &t, &e, b))),
        });
    }
    {
        let (c, n, l) = (ck.clone(), norm.clone(), latents.clone());
        out.push(Target {
            name: "checkpoint-config-json",
            seeds: vec![config.clone()],
            run: Box::new(move |b| drop(model::CheckpointMeta::parse(&c, b, &n, &l))),
        });
    }
    {
        let (c, cf, l) = (ck.clone(), config.clone(), latents.clone());
        out.push(Target {
            name: "checkpoint-normalization-json",
            seeds: vec![norm.clone()],
            run: Box::new(move |b| drop(model::CheckpointMeta::parse(&c, &cf, b, &l))),
        });
    }
    {
        let (c, cf, n) = (ck.clone(), config.clone(), norm.clone());
        out.push(Target {
            name: "checkpoint-latents-json",
            seeds: vec![latents.clone()],
            run: Box::new(move |b| {
                if let Ok(meta) = model::CheckpointMeta::parse(&c, &cf, &n, b) {
                    // What the reasoners build from it must hold too.
                    if let Some(cal) = &meta.latents.calibration {
                        let _ = reason::Calibration::new(cal.z.clone(), cal.position.clone());
                    }
                }
            }),
        });
    }
    // The reader of datasets recorded elsewhere, on a copy of a lerobot-written fixture whose
    // episodes or data file is replaced by each input.
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/tests/fixtures/lerobot/wipe-tasks");
    if let Ok(copy) = copy_tree(&fixture) {
        let copy = std::sync::Arc::new(copy);
        for (name, rel) in
            [("lerobot-episodes-parquet", data::EPISODES_PATH), ("lerobot-data-parquet", data::DATA_PATH)]
        {
            let Ok(seed) = std::fs::read(copy.path().join(rel)) else { continue };
            let copy = std::sync::Arc::clone(&copy);
            out.push(Target {
                name,
                seeds: vec![seed.clone()],
                run: Box::new(move |b| {
                    let path = copy.path().join(rel);
                    if std::fs::write(&path, b).is_ok() {
                        let opts = data::ForeignOptions { style: data::StyleSource::Task, ..Default::default() };
                        let _ = data::read_lerobot(copy.path(), &opts);
                    }
                    let _ = std::fs::write(&path, &seed);
                }),
            });
        }
    }
    out.push(Target {
        name: "safetensors-header",
        seeds: vec![corpus.safetensors.clone()],
        run: Box::new(|b| drop(model::check_safetensors_bytes(b))),
    });
    out.push(Target {
        name: "preset-toml",
        seeds: vec![
            include_bytes!("../../model/presets/default.toml").to_vec(),
            include_bytes!("../../model/presets/reference.toml").to_vec(),
        ],
        run: Box::new(|b| {
            if let Ok(text) = std::str::from_utf8(b) {
                let _ = model::Preset::parse(text);
            }
        }),
    });
    out.push(Target {
        name: "scene-toml",
        seeds: vec![
            toml::to_string(&sim::WipeSceneConfig::default()).unwrap_or_default().into_bytes(),
            toml::to_string(&sim::FoldSceneConfig::default()).unwrap_or_default().into_bytes(),
        ],
        run: Box::new(|b| {
            if let Ok(text) = std::str::from_utf8(b) {
                if let Ok(c) = toml::from_str::<sim::WipeSceneConfig>(text) {
                    let _ = c.validate();
                }
                if let Ok(c) = toml::from_str::<sim::FoldSceneConfig>(text) {
                    let _ = c.validate();
                }
            }
        }),
    });
    let answer = |content: &str| {
        serde_json::json!({"choices": [{"index": 0, "finish_reason": "stop",
            "message": {"role": "assistant", "content": content}}]})
        .to_string()
        .into_bytes()
    };
    out.push(Target {
        name: "llm-answer",
        seeds: vec![
            answer(r#"{"z": 0.25, "kind": "absolute", "explanation": "firm"}"#),
            answer(r#"{"z": -0.5, "kind": "relative", "explanation": "a bit lighter"}"#),
            answer("```json\n{\"z\": 0.1, \"kind\": \"unchanged\", \"explanation\": \"\"}\n```"),
        ],
        run: Box::new(|b| {
            let Ok(text) = std::str::from_utf8(b) else { return };
            let Ok(ctx) = reason::StyleContext::new("wipe", -1.0, 1.0, "firm", "light") else { return };
            let ctx = ctx.with_previous(Some(0.2));
            if let Ok(d) = reason::parse_response(text, &ctx) {
                let d = ctx.validate(d);
                assert!(d.z.is_finite() && d.z >= -1.0 && d.z <= 1.0, "a validated z out of range: {}", d.z);
            }
        }),
    });
    out
}
