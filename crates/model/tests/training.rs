//! Training on real wiping demonstrations: gradients, the proportionality loss, checkpoints,
//! resume, and cached inference.

mod common;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor};
use common::{net_values, tiny};
use model::{block_causal_mask, TacStyleNet};
use model::{losses, STATE_FLOOR, TACTILE_FLOOR};
use model::{Method, Normalization, PolicyRunner, Prepared, Preset, TrainOptions};

/// A small wiping dataset (2 heights × 3 demonstrations), written once per test binary. Also
/// pins the compute pool to one thread, as `tacstyle train` does: bit-identical results are
/// promised for a single-threaded pool (a parallel reduction may add in another order).
fn dataset() -> &'static (tempfile::TempDir, PathBuf, data::Dataset) {
    static DS: OnceLock<(tempfile::TempDir, PathBuf, data::Dataset)> = OnceLock::new();
    let _ = rayon::ThreadPoolBuilder::new().num_threads(1).build_global();
    DS.get_or_init(|| {
        let cfg = sim::WipeDemoConfig { heights: vec![0.05, 0.15], per_style: 3, ..Default::default() };
        let recs = sim::WipeDemonstrator::new(cfg).generate(&sim::WipeSceneConfig::default(), 21, |_, _| {}).unwrap();
        let ds = data::dataset_from_recordings(&recs, 21).unwrap();
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("wipe");
        ds.write(&dir, false).unwrap();
        (tmp, dir, ds)
    })
}

struct GradCheck<'a> {
    grads: &'a GradientsParams,
    missing: Vec<String>,
    count: usize,
}

impl ModuleVisitor for GradCheck<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        self.count += 1;
        let nonzero =
            self.grads.get::<D>(param.id).map(|g| g.abs().sum().into_scalar::<f32>() as f64 > 0.0).unwrap_or(false);
        if !nonzero {
            self.missing.push(format!("{:?} {:?}", param.id, param.val().dims()));
        }
    }
}

/// A fresh tiny network and one batch of four demonstrations (with training noise or without).
struct OneBatch {
    preset: Preset,
    device: Device,
    net: TacStyleNet,
    batch: model::Batch,
    mask: Tensor<4>,
}

fn one_batch(noise: bool) -> OneBatch {
    let (_, _, ds) = dataset();
    let preset = tiny(1);
    let device = Device::default().autodiff();
    device.seed(3);
    let norm = Normalization::fit(&ds.episodes, STATE_FLOOR, TACTILE_FLOOR).unwrap();
    let prep = Prepared::new(&ds.episodes, &norm, &preset.model, preset.train.align_len).unwrap();
    let net = TacStyleNet::new(&preset.model, prep.state_dim, prep.tactile_dim, &device);
    let mut rng = <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(1);
    let batch = prep.batch(&[0, 1, 3, 4], &norm, &preset, &mut rng, noise, &device);
    let mask = block_causal_mask(prep.len, &device);
    OneBatch { preset, device, net, batch, mask }
}

#[test]
fn every_parameter_receives_a_gradient() {
    let _serial = common::serial();
    let OneBatch { preset, net, batch, mask, .. } = one_batch(true);
    let (loss, _, prop) = losses(&net, &batch, &mask, preset.model.pad_len, 0.1, 0.0);
    assert!(prop.into_scalar::<f32>() as f64 > 0.0);
    let grads = GradientsParams::from_grads(loss.backward(), &net);
    let mut check = GradCheck { grads: &grads, missing: vec![], count: 0 };
    net.visit(&mut check);
    assert!(check.count > 40, "visited {} parameters", check.count);
    assert!(check.missing.is_empty(), "parameters without gradient: {:?}", check.missing);
}

#[test]
fn noise_on_the_policys_z_changes_behaviour_cloning_but_not_the_proportionality_term() {
    let _serial = common::serial();
    let OneBatch { preset, device, net, batch, mask } = one_batch(false);
    let value = |t: Tensor<1>| t.into_scalar::<f32>() as f64;
    let run = |z_noise: f64, seed: u64| {
        device.seed(seed);
        let (_, bc, prop) = losses(&net, &batch, &mask, preset.model.pad_len, 0.1, z_noise);
        (value(bc), value(prop))
    };
    let (clean, clean_prop) = run(0.0, 7);
    assert_eq!(run(0.0, 8), (clean, clean_prop), "no noise: no draw, the same losses");
    let (noisy, noisy_prop) = run(0.5, 7);
    assert_ne!(noisy, clean, "the policy saw a different z");
    assert_eq!(noisy_prop, clean_prop, "L_prop compares the encoder's own z");
    assert_eq!(run(0.5, 7).0, noisy, "the noise comes from the seeded device generator");
    let mut bad = preset.clone();
    bad.train.z_noise = f64::NAN;
    assert!(bad.validate().is_err());
}

fn train(preset: &Preset, method: Method, out: &Path, resume: bool, stop_after: Option<usize>) -> Vec<model::EpochLog> {
    let (_, dir, ds) = dataset();
    let mut logs = Vec::new();
    let opts = TrainOptions { method, seed: 5, resume, stop_after, overwrite: false, text: None };
    model::train(ds, dir, preset, &opts, out, |l| logs.push(l.clone())).unwrap();
    logs
}

#[test]
fn proportionality_loss_decreases_when_lambda_is_positive() {
    let _serial = common::serial();
    let mut preset = tiny(12);
    preset.train.lambda_prop = 1.0;
    let tmp = tempfile::tempdir().unwrap();
    let logs = train(&preset, Method::Ours, tmp.path(), false, None);
    let first = logs.first().unwrap().prop;
    let last = logs.last().unwrap().prop;
    assert!(last < 0.5 * first, "L_prop {first} → {last}");
    // ours-p ignores it: the logged total is the behaviour-cloning loss alone.
    let tmp = tempfile::tempdir().unwrap();
    let logs = train(&preset, Method::OursP, tmp.path(), false, None);
    assert!(logs.iter().all(|l| (l.loss - l.bc).abs() < 1e-12));
}

#[test]
fn checkpoint_folder_holds_weights_config_normalization_and_latents() {
    let _serial = common::serial();
    let tmp = tempfile::tempdir().unwrap();
    train(&tiny(3), Method::Ours, tmp.path(), false, None);
    for f in ["model.safetensors", "config.json", "normalization.json", "latents.json"] {
        assert!(tmp.path().join(f).is_file(), "{f}");
    }
    let latents: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("latents.json")).unwrap()).unwrap();
    let (lo, hi) = (latents["z_min"].as_f64().unwrap(), latents["z_max"].as_f64().unwrap());
    assert!(lo < hi);
    assert_eq!(latents["demos"].as_array().unwrap().len(), 6);
    let config: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("config.json")).unwrap()).unwrap();
    assert_eq!(config["method"], "ours");
    assert_eq!(config["seed"], 5);
    assert_eq!(config["dataset_fingerprint"].as_str().unwrap().len(), 64);
    assert!(!tmp.path().read_dir().unwrap().any(|e| e.unwrap().file_name().to_string_lossy().contains(".tmp-")));
}

/// The runner's encoder reads a demonstration as the training did: each training
/// demonstration, encoded from its frames alone, gets the z `latents.json` stores for it; a
/// trajectory with a wrong dimension or a NaN is refused in words.
#[test]
fn encoding_a_training_demonstration_gives_its_stored_z() {
    let _serial = common::serial();
    let tmp = tempfile::tempdir().unwrap();
    train(&tiny(2), Method::Ours, tmp.path(), false, None);
    let (_, _, ds) = dataset();
    let runner = PolicyRunner::load(tmp.path()).unwrap();
    let rows = |v: &[Vec<f32>]| v.iter().map(|r| r.iter().map(|x| *x as f64).collect()).collect::<Vec<Vec<f64>>>();
    for (ep, demo) in ds.episodes.iter().zip(&runner.meta.latents.demos) {
        let z = runner.encode_trajectory(&rows(&ep.state), &rows(&ep.tactile), Some(&rows(&ep.command))).unwrap();
        assert_eq!(z.len(), demo.z.len());
        for (a, b) in z.iter().zip(&demo.z) {
            assert!((a - b).abs() < 1e-5, "episode {}: encoded {a}, stored {b}", ep.index);
        }
    }
    let ep = &ds.episodes[0];
    let mut short = rows(&ep.state);
    short[3].pop();
    assert!(runner
        .encode_trajectory(&short, &rows(&ep.tactile), Some(&rows(&ep.command)))
        .unwrap_err()
        .to_string()
        .contains("state"));
    let mut nan = rows(&ep.tactile);
    nan[2][0] = f64::NAN;
    assert!(runner
        .encode_trajectory(&rows(&ep.state), &nan, Some(&rows(&ep.command)))
        .unwrap_err()
        .to_string()
        .contains("non-finite"));
    assert!(runner.encode_trajectory(&[], &[], None).is_err());
    // The policy learned the commanded targets: its encoder needs them, and says so.
    let e = runner.encode_trajectory(&rows(&ep.state), &rows(&ep.tactile), None).unwrap_err().to_string();
    assert!(e.contains("commanded target"), "{e}");
}

/// Every weight of a checkpoint, in visiting order (the safetensors byte layout is not canonical).
fn weights(dir: &Path) -> Vec<Vec<u32>> {
    use burn::store::{ModuleSnapshot, SafetensorsStore};
    let meta = model::CheckpointMeta::load(dir).unwrap();
    let c = &meta.config;
    let device = Device::default();
    let mut net = TacStyleNet::new(&c.preset.model, c.state_dim, c.tactile_dim, &device);
    net.load_from(&mut SafetensorsStore::from_file(dir.join("model.safetensors"))).unwrap();
    net_values(&net)
}

#[test]
fn resuming_an_interrupted_run_ends_at_the_same_weights() {
    let _serial = common::serial();
    let preset = tiny(6);
    let whole = tempfile::tempdir().unwrap();
    train(&preset, Method::Ours, whole.path(), false, None);
    let parts = tempfile::tempdir().unwrap();
    let first = train(&preset, Method::Ours, parts.path(), false, Some(3));
    assert_eq!(first.len(), 3);
    assert!(!parts.path().join("latents.json").exists(), "an interrupted run is not a finished checkpoint");
    let rest = train(&preset, Method::Ours, parts.path(), true, None);
    assert_eq!(rest.first().unwrap().epoch, 4);
    assert!(weights(whole.path()) == weights(parts.path()), "weights differ after resume");
    assert_eq!(
        std::fs::read_to_string(whole.path().join("latents.json")).unwrap(),
        std::fs::read_to_string(parts.path().join("latents.json")).unwrap()
    );
    // Resuming with another seed is refused.
    let (_, dir, ds) = dataset();
    let opts =
        TrainOptions { method: Method::Ours, seed: 6, resume: true, stop_after: None, overwrite: false, text: None };
    assert!(model::train(ds, dir, &preset, &opts, parts.path(), |_| {}).is_err());
}

#[test]
fn cached_inference_matches_full_recompute_and_rejects_nan() {
    let _serial = common::serial();
    let tmp = tempfile::tempdir().unwrap();
    train(&tiny(2), Method::Ours, tmp.path(), false, None);
    let (_, _, ds) = dataset();
    let ep = &ds.episodes[0];
    let z = [0.1];
    let mut cached = PolicyRunner::load(tmp.path()).unwrap();
    let mut full = PolicyRunner::load(tmp.path()).unwrap();
    let mut half = PolicyRunner::load_with(tmp.path(), model::WeightPrecision::F16).unwrap();
    assert_eq!(half.weight_precision(), model::WeightPrecision::F16);
    let mut int8 = PolicyRunner::load_with(tmp.path(), model::WeightPrecision::I8).unwrap();
    let s0: Vec<f64> = ep.state[0].iter().map(|&v| v as f64).collect();
    cached.reset(&z, &s0).unwrap();
    full.reset(&z, &s0).unwrap();
    half.reset(&z, &s0).unwrap();
    int8.reset(&z, &s0).unwrap();
    let (mut worst_half, mut worst_int8, mut scale) = (0.0f64, 0.0f64, 0.0f64);
    for t in 0..20 {
        let s: Vec<f64> = ep.state[t].iter().map(|&v| v as f64).collect();
        let tac: Vec<f64> = ep.tactile[t].iter().map(|&v| v as f64).collect();
        let a = cached.act(&s, &tac).unwrap();
        let b = full.act_full(&s, &tac).unwrap();
        let h = half.act(&s, &tac).unwrap();
        let q = int8.act(&s, &tac).unwrap();
        for (((x, y), v), w) in a.iter().zip(&b).zip(&h).zip(&q) {
            assert!((x - y).abs() < 1e-4, "step {t}: cached {a:?} vs full {b:?}");
            worst_half = worst_half.max((x - v).abs());
            worst_int8 = worst_int8.max((x - w).abs());
            scale = scale.max(x.abs());
        }
    }
    // Half-precision weights: rounded (the actions differ), by little (11 significant bits).
    assert!(worst_half > 0.0 && worst_half < 1e-3 * scale, "f16 off by {worst_half} on actions up to {scale}");
    // 8-bit weights: coarser (steps of max|w|/127 per column), still a small fraction.
    assert!(worst_int8 > worst_half && worst_int8 < 2e-2 * scale, "i8 off by {worst_int8} on actions up to {scale}");
    let mut bad: Vec<f64> = ep.tactile[0].iter().map(|&v| v as f64).collect();
    bad[0] = f64::NAN;
    assert!(matches!(cached.act(&s0, &bad), Err(model::ModelError::NonFinite { field: "tactile", .. })));
    assert!(matches!(cached.act(&s0[..3], &bad), Err(model::ModelError::Dimension { field: "state", .. })));
    assert!(matches!(cached.reset(&[f64::INFINITY], &s0), Err(model::ModelError::NonFinite { field: "z", .. })));
}

#[test]
fn a_malformed_checkpoint_is_a_clear_error() {
    let _serial = common::serial();
    let tmp = tempfile::tempdir().unwrap();
    train(&tiny(1), Method::Ours, tmp.path(), false, None);
    std::fs::write(tmp.path().join("latents.json"), "{").unwrap();
    let err = PolicyRunner::load(tmp.path()).err().unwrap().to_string();
    assert!(err.contains("latents.json"), "{err}");
    std::fs::remove_file(tmp.path().join("model.safetensors")).unwrap();
    let err = PolicyRunner::load(tmp.path()).err().unwrap().to_string();
    assert!(err.contains("model.safetensors"), "{err}");
}

fn edit_json(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    edit(&mut v);
    std::fs::write(path, v.to_string()).unwrap();
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_file() {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

#[test]
fn a_checkpoint_that_claims_what_its_files_do_not_hold_is_refused() {
    let _serial = common::serial();
    let mut preset = tiny(1);
    preset.model.n_layers = 2;
    let tmp = tempfile::tempdir().unwrap();
    train(&preset, Method::Ours, tmp.path(), false, None);
    PolicyRunner::load(tmp.path()).unwrap();
    let case = |name: &str, edit: &dyn Fn(&mut serde_json::Value)| -> String {
        let dir = tmp.path().join(name);
        copy_dir(tmp.path(), &dir);
        edit_json(&dir.join("config.json"), edit);
        let t0 = std::time::Instant::now();
        let err = PolicyRunner::load(&dir).err().unwrap_or_else(|| panic!("{name}: loaded")).to_string();
        assert!(t0.elapsed().as_secs() < 5, "{name}");
        err
    };
    let err = case("steps", &|v| v["rollout_steps"] = serde_json::json!(1_000_000_000u64));
    assert!(err.contains("rollout_steps"), "{err}");
    let err = case("pad", &|v| v["preset"]["model"]["pad_len"] = serde_json::json!(1_000_000_000u64));
    assert!(err.contains("pad_len"), "{err}");
    let err = case("zero-layers", &|v| v["preset"]["model"]["n_layers"] = serde_json::json!(0));
    assert!(err.contains("n_layers"), "{err}");
    // One layer fewer than the weights hold: the stored block is not silently dropped.
    let err = case("fewer-layers", &|v| v["preset"]["model"]["n_layers"] = serde_json::json!(1));
    assert!(err.contains("not part of the model"), "{err}");
    let err = case("more-layers", &|v| v["preset"]["model"]["n_layers"] = serde_json::json!(3));
    assert!(err.contains("missing"), "{err}");
    let err = case("huge-width", &|v| v["preset"]["model"]["d_model"] = serde_json::json!(1u64 << 40));
    assert!(err.contains("d_model"), "{err}");
    // A safetensors header that claims more than the file holds.
    let dir = tmp.path().join("header");
    copy_dir(tmp.path(), &dir);
    let p = dir.join("model.safetensors");
    let mut bytes = std::fs::read(&p).unwrap();
    bytes[..8].copy_from_slice(&(1u64 << 50).to_le_bytes());
    std::fs::write(&p, &bytes).unwrap();
    let err = PolicyRunner::load(&dir).err().unwrap().to_string();
    assert!(err.contains("header length"), "{err}");
}

#[test]
fn a_finished_checkpoint_is_not_overwritten_unasked_and_resume_without_one_starts_fresh() {
    let _serial = common::serial();
    let (_, dir, ds) = dataset();
    let preset = tiny(3);
    let whole = tempfile::tempdir().unwrap();
    train(&preset, Method::Ours, whole.path(), false, None);
    let config = std::fs::read(whole.path().join("config.json")).unwrap();
    // Another seed into the finished checkpoint: refused before anything is written.
    let opts = TrainOptions { seed: 1, ..TrainOptions::new(Method::Ours, 1) };
    let err = model::train(ds, dir, &preset, &opts, whole.path(), |_| {}).err().unwrap().to_string();
    assert!(err.contains("already holds a finished checkpoint") && err.contains("--overwrite"), "{err}");
    assert_eq!(std::fs::read(whole.path().join("config.json")).unwrap(), config);
    // With overwrite it is replaced.
    let other = tempfile::tempdir().unwrap();
    train(&preset, Method::Ours, other.path(), false, None);
    let opts = TrainOptions { overwrite: true, ..TrainOptions::new(Method::Ours, 1) };
    model::train(ds, dir, &preset, &opts, other.path(), |_| {}).unwrap();
    assert!(weights(other.path()) != weights(whole.path()), "seed 1 replaced seed 5");
    // --resume in a folder with no committed checkpoint (killed before the first one, leaving a
    // config and a temporary file) trains from the start, to the uninterrupted run's weights.
    let fresh = tempfile::tempdir().unwrap();
    std::fs::copy(whole.path().join("config.json"), fresh.path().join("config.json")).unwrap();
    std::fs::write(fresh.path().join("model.safetensors.tmp-4000000"), b"half").unwrap();
    let opts = TrainOptions { resume: true, ..TrainOptions::new(Method::Ours, 5) };
    let s = model::train(ds, dir, &preset, &opts, fresh.path(), |_| {}).unwrap();
    assert!(s.finished && s.resumed_from.is_none());
    assert!(weights(fresh.path()) == weights(whole.path()));
    assert!(!fresh.path().join("model.safetensors.tmp-4000000").exists(), "a dead run's temporary file is removed");
    assert!(!fresh.path().join("resume").exists(), "a finished checkpoint keeps no resume snapshots");
}

#[test]
fn a_save_killed_half_way_resumes_from_the_last_committed_snapshot() {
    let _serial = common::serial();
    let preset = tiny(6);
    let whole = tempfile::tempdir().unwrap();
    train(&preset, Method::Ours, whole.path(), false, None);
    let parts = tempfile::tempdir().unwrap();
    train(&preset, Method::Ours, parts.path(), false, Some(4));
    let state: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(parts.path().join("training_state.json")).unwrap()).unwrap();
    assert_eq!(state["snapshot"]["dir"], "resume/epoch-000004");
    // What a kill during the next save leaves: a newer snapshot folder with half-written weights
    // that no state commits to, and temporary files.
    let next = parts.path().join("resume/epoch-000005");
    std::fs::create_dir_all(&next).unwrap();
    std::fs::write(next.join("model.safetensors"), b"\x08\0\0\0\0\0\0\0{}").unwrap();
    std::fs::write(next.join("optimizer.bin.tmp-4000001"), b"x").unwrap();
    let rest = train(&preset, Method::Ours, parts.path(), true, None);
    assert_eq!(rest.first().unwrap().epoch, 5);
    assert!(weights(whole.path()) == weights(parts.path()), "weights differ after resume");
    // A damaged committed snapshot is an error, not other weights.
    let broken = tempfile::tempdir().unwrap();
    train(&preset, Method::Ours, broken.path(), false, Some(2));
    let snap = broken.path().join("resume/epoch-000002/optimizer.bin");
    let mut b = std::fs::read(&snap).unwrap();
    let last = b.len() - 1;
    b[last] ^= 1;
    std::fs::write(&snap, b).unwrap();
    let (_, dir, ds) = dataset();
    let opts = TrainOptions { resume: true, ..TrainOptions::new(Method::Ours, 5) };
    let err = model::train(ds, dir, &preset, &opts, broken.path(), |_| {}).err().unwrap().to_string();
    assert!(err.contains("SHA-256") && err.contains("optimizer.bin"), "{err}");
}
