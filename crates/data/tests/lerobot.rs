//! Datasets on disk: determinism, round trip, what pyarrow sees, and every malformed input.

use std::path::{Path, PathBuf};
use std::process::Command;

use data::{DataError, Dataset, DATA_PATH, INFO_PATH};
use sim::{WipeDemoConfig, WipeDemonstrator, WipeSceneConfig};

fn small_dataset(seed: u64) -> Dataset {
    let cfg = WipeDemoConfig { heights: vec![0.05, 0.15], per_style: 2, ..Default::default() };
    let recs = WipeDemonstrator::new(cfg).generate(&WipeSceneConfig::default(), seed, |_, _| {}).unwrap();
    data::dataset_from_recordings(&recs, seed).unwrap()
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((p.strip_prefix(dir).unwrap().display().to_string(), std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn same_seed_writes_identical_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    small_dataset(4).write(&a, false).unwrap();
    small_dataset(4).write(&b, false).unwrap();
    let (fa, fb) = (files(&a), files(&b));
    assert_eq!(fa.len(), 5, "info, stats, tasks, episodes, data: {:?}", fa.iter().map(|f| &f.0).collect::<Vec<_>>());
    assert_eq!(fa, fb);
    let c = tmp.path().join("c");
    small_dataset(5).write(&c, false).unwrap();
    assert_ne!(files(&c), fa);
}

#[test]
fn dataset_round_trips() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("ds");
    let ds = small_dataset(1);
    ds.write(&dir, false).unwrap();
    let back = Dataset::read(&dir).unwrap();
    assert_eq!(back, ds);
    assert_eq!(back.episodes.len(), 4);
    assert_eq!(back.meta.task, Some(base::Task::Wipe));
    assert!(matches!(ds.write(&dir, false), Err(DataError::Invalid { .. })), "no silent overwrite");
    ds.write(&dir, true).unwrap();
    assert_eq!(Dataset::read(&dir).unwrap(), ds);
}

/// A Python with pyarrow: `TACSTYLE_PYTHON`, or a virtual environment under `.deps/pyenv`
/// that this test creates and fills from PyPI on first use.
fn python_with_pyarrow() -> PathBuf {
    if let Ok(p) = std::env::var("TACSTYLE_PYTHON") {
        return PathBuf::from(p);
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let venv = root.join(".deps/pyenv");
    let py = venv.join("bin/python");
    let ok = |py: &Path| Command::new(py).args(["-c", "import pyarrow"]).status().map(|s| s.success()).unwrap_or(false);
    if !ok(&py) {
        let status = Command::new("python3").arg("-m").arg("venv").arg(&venv).status().expect("python3 runs");
        assert!(status.success(), "creating {}", venv.display());
        let status = Command::new(&py)
            .args(["-m", "pip", "install", "--quiet", "--no-cache-dir", "pyarrow==23.0.1"])
            .status()
            .expect("pip runs");
        assert!(status.success(), "installing pyarrow");
    }
    py
}

#[test]
fn pyarrow_reads_our_files_with_the_lerobot_schema() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("ds");
    let ds = small_dataset(2);
    ds.write(&dir, false).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scripts/check_lerobot.py");
    let out = Command::new(python_with_pyarrow()).arg(&script).arg(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["fps"], 20);
    assert_eq!(v["total_episodes"], 4);
    assert_eq!(v["row_groups"], 4, "one row group per episode");
    for col in [
        "observation.state",
        "observation.tactile",
        "action",
        "timestamp",
        "frame_index",
        "episode_index",
        "index",
        "task_index",
    ] {
        assert!(v["data_columns"].as_array().unwrap().iter().any(|c| c == col), "{col}");
    }
    for col in
        ["episode_index", "tasks", "length", "dataset_from_index", "dataset_to_index", "style_value", "style_label"]
    {
        assert!(v["episode_columns"].as_array().unwrap().iter().any(|c| c == col), "{col}");
    }
    assert_eq!(v["tasks"]["task"][0], "wipe the table with the cloth");
    assert_eq!(v["pandas_index"][0], "task");
    assert_eq!(v["style_values"], serde_json::json!([0.05, 0.05, 0.15, 0.15]));
    let first = v["first_state"].as_array().unwrap();
    assert_eq!(first.len(), 7);
    assert!((first[0].as_f64().unwrap() - ds.episodes[0].state[0][0] as f64).abs() < 1e-6);
}

fn written() -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("ds");
    small_dataset(3).write(&dir, false).unwrap();
    (tmp, dir)
}

#[test]
fn missing_info_json_names_the_file() {
    let (_t, dir) = written();
    std::fs::remove_file(dir.join(INFO_PATH)).unwrap();
    let err = Dataset::read(&dir).unwrap_err();
    assert!(matches!(err, DataError::Io { .. }));
    assert!(err.to_string().contains("meta/info.json"), "{err}");
}

#[test]
fn malformed_info_json_is_a_json_error() {
    let (_t, dir) = written();
    std::fs::write(dir.join(INFO_PATH), "{\"codebase_version\": ").unwrap();
    let err = Dataset::read(&dir).unwrap_err();
    assert!(matches!(err, DataError::Json { .. }) && err.to_string().contains("info.json"), "{err}");
}

#[test]
fn truncated_parquet_names_the_file() {
    let (_t, dir) = written();
    let p = dir.join(DATA_PATH);
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
    // Our writer's content hashes catch it first.
    let err = Dataset::read(&dir).unwrap_err();
    assert!(
        err.to_string().contains("SHA-256") && err.to_string().contains("data/chunk-000/file-000.parquet"),
        "{err}"
    );
    // Without them (a foreign writer's dataset) the parquet reader does.
    let ip = dir.join(INFO_PATH);
    let mut info: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&ip).unwrap()).unwrap();
    info.as_object_mut().unwrap().remove("tacstyle_sha256");
    std::fs::write(&ip, info.to_string()).unwrap();
    let err = Dataset::read(&dir).unwrap_err();
    assert!(matches!(err, DataError::Parquet { .. }), "{err}");
    assert!(err.to_string().contains("data/chunk-000/file-000.parquet"), "{err}");
}

#[test]
fn feature_of_the_wrong_shape_names_the_field() {
    let (_t, dir) = written();
    let p = dir.join(INFO_PATH);
    let mut info: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    info["features"]["observation.tactile"]["shape"] = serde_json::json!([4]);
    std::fs::write(&p, info.to_string()).unwrap();
    let err = Dataset::read(&dir).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, DataError::Shape { .. }), "{msg}");
    assert!(msg.contains("observation.tactile") && msg.contains("file-000.parquet"), "{msg}");
}

#[test]
fn nan_values_are_rejected_on_write_and_on_read() {
    let (_t, dir) = written();
    let mut ds = Dataset::read(&dir).unwrap();
    ds.episodes[1].tactile[5][0] = f32::NAN;
    let err = ds.write(&dir.with_extension("nan"), false).unwrap_err();
    assert!(matches!(err, DataError::NonFinite { row: 5, .. }), "{err}");
    assert!(err.to_string().contains("observation.tactile"));
    // A file written by someone else with a NaN inside is refused when read.
    data::write_unvalidated(&ds, &dir).unwrap();
    let err = Dataset::read(&dir).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, DataError::NonFinite { .. }) && msg.contains("observation.tactile"), "{msg}");
    assert!(msg.contains("file-000.parquet"), "{msg}");
}

#[test]
fn inconsistent_metadata_is_an_error() {
    let (_t, dir) = written();
    let p = dir.join(INFO_PATH);
    let mut info: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    info["total_frames"] = serde_json::json!(3);
    std::fs::write(&p, info.to_string()).unwrap();
    let err = Dataset::read(&dir).unwrap_err().to_string();
    assert!(err.contains("total_frames"), "{err}");
}
