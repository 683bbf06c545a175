//! Datasets damaged the ways a disk, a foreign writer or a hostile user damages them: each is a
//! clear error naming the file (or is read correctly), never a panic, an abort, a hang or values
//! silently changed.

mod common;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use arrow_array::Int64Array;
use common::replace_column;
use data::{Dataset, DATA_PATH, EPISODES_PATH, INFO_PATH};
use sim::{WipeDemoConfig, WipeDemonstrator, WipeSceneConfig};

fn small_dataset() -> Dataset {
    let cfg = WipeDemoConfig { heights: vec![0.05, 0.15], per_style: 2, ..Default::default() };
    let recs = WipeDemonstrator::new(cfg).generate(&WipeSceneConfig::default(), 3, |_, _| {}).unwrap();
    data::dataset_from_recordings(&recs, 3).unwrap()
}

fn written() -> (tempfile::TempDir, PathBuf, Dataset) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("ds");
    let ds = small_dataset();
    ds.write(&dir, false).unwrap();
    (tmp, dir, ds)
}

fn info(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(INFO_PATH)).unwrap()).unwrap()
}

fn set_info(dir: &Path, v: &serde_json::Value) {
    std::fs::write(dir.join(INFO_PATH), v.to_string()).unwrap();
}

/// Removes the content hashes, as a foreign writer's dataset would lack them: what is checked
/// then is the reader's own validation.
fn drop_hashes(dir: &Path) {
    let mut v = info(dir);
    v.as_object_mut().unwrap().remove("tacstyle_sha256");
    set_info(dir, &v);
}

fn read_err(dir: &Path) -> String {
    Dataset::read(dir).expect_err("a damaged dataset must not read").to_string()
}

#[test]
fn an_episode_length_beyond_the_file_is_an_error_before_allocating() {
    let (_t, dir, _) = written();
    drop_hashes(&dir);
    replace_column(&dir.join(EPISODES_PATH), "length", |a| {
        let a = a.as_any().downcast_ref::<Int64Array>().unwrap();
        Arc::new(Int64Array::from_iter_values((0..a.len()).map(|i| if i == 0 { 1i64 << 62 } else { a.value(i) })))
    });
    let err = read_err(&dir);
    assert!(err.contains("length") && err.contains("episodes"), "{err}");
    // One frame too many is caught as well.
    let (_t, dir, _) = written();
    drop_hashes(&dir);
    replace_column(&dir.join(EPISODES_PATH), "length", |a| {
        let a = a.as_any().downcast_ref::<Int64Array>().unwrap();
        Arc::new(Int64Array::from_iter_values((0..a.len()).map(|i| a.value(i) + i64::from(i == 1))))
    });
    let err = read_err(&dir);
    assert!(err.contains("add up to"), "{err}");
}

#[test]
fn a_nan_style_value_is_refused_on_write_and_on_read() {
    let (_t, dir, mut ds) = written();
    ds.episodes[2].style_value = f64::NAN;
    let err = ds.write(&dir.with_extension("nan"), false).unwrap_err().to_string();
    assert!(err.contains("style value"), "{err}");
    data::write_unvalidated(&ds, &dir).unwrap();
    let err = read_err(&dir);
    assert!(err.contains("episode 2") && err.contains("style_value") && err.contains("episodes"), "{err}");
}

#[test]
fn absurd_feature_shapes_are_refused_at_once() {
    for shape in [1_000_000_000_000u64, 100_000_000, 0] {
        let (_t, dir, _) = written();
        let mut v = info(&dir);
        v["features"]["observation.state"]["shape"] = serde_json::json!([shape]);
        set_info(&dir, &v);
        let t0 = Instant::now();
        let err = read_err(&dir);
        assert!(err.contains("observation.state") && err.contains("info.json"), "{err}");
        assert!(t0.elapsed() < Duration::from_secs(5), "shape {shape}: {:?}", t0.elapsed());
    }
}

#[test]
fn a_flipped_byte_in_a_data_page_is_detected() {
    let (_t, dir, ds) = written();
    let p = dir.join(DATA_PATH);
    let mut bytes = std::fs::read(&p).unwrap();
    let at = bytes.len() / 3;
    bytes[at] ^= 0x5a;
    std::fs::write(&p, &bytes).unwrap();
    let err = read_err(&dir);
    assert!(err.contains("SHA-256") && err.contains("file-000.parquet"), "{err}");
    // Undamaged, the same files read back unchanged.
    bytes[at] ^= 0x5a;
    std::fs::write(&p, &bytes).unwrap();
    assert_eq!(Dataset::read(&dir).unwrap(), ds);
}

#[test]
fn a_huge_state_value_names_the_file_episode_and_frame() {
    let (_t, dir, mut ds) = written();
    ds.episodes[1].state[7][2] = 3.0e38;
    data::write_unvalidated(&ds, &dir).unwrap();
    let err = read_err(&dir);
    assert!(err.contains("episode 1, frame 7") && err.contains("observation.state[2"), "{err}");
    assert!(err.contains("file-000.parquet"), "{err}");
    // Ordinary contact spikes in a few frames are not outliers: the written dataset reads.
    let (_t, dir, mut ds) = written();
    let t = ds.episodes[0].tactile.len() / 2;
    for v in ds.episodes[0].tactile[t].iter_mut() {
        *v += 40.0;
    }
    data::write_unvalidated(&ds, &dir).unwrap();
    Dataset::read(&dir).unwrap();
}

#[test]
fn directory_links_and_fifos_neither_loop_nor_block() {
    let (_t, dir, _) = written();
    let before = data::fingerprint(&dir).unwrap();
    std::os::unix::fs::symlink(".", dir.join("self")).unwrap();
    std::os::unix::fs::symlink("..", dir.join("meta/up")).unwrap();
    let t0 = Instant::now();
    assert_eq!(data::fingerprint(&dir).unwrap(), before, "directory links are not followed");
    assert!(t0.elapsed() < Duration::from_secs(5));
    Dataset::read(&dir).unwrap();

    // A FIFO in place of the data file: an error, not a reader blocked for ever.
    let p = dir.join(DATA_PATH);
    std::fs::remove_file(&p).unwrap();
    let made = std::process::Command::new("mkfifo").arg(&p).status().unwrap();
    assert!(made.success());
    let err = read_err(&dir);
    assert!(err.contains("not a regular file") && err.contains("file-000.parquet"), "{err}");
    drop_hashes(&dir);
    let err = read_err(&dir);
    assert!(err.contains("not a regular file"), "{err}");
    // The fingerprint skips it.
    data::fingerprint(&dir).unwrap();
}

#[test]
fn an_unknown_task_is_refused_when_read() {
    let (_t, dir, _) = written();
    let mut v = info(&dir);
    v["tacstyle"]["task"] = serde_json::json!("juggle");
    set_info(&dir, &v);
    let err = read_err(&dir);
    assert!(err.contains("juggle") && err.contains("info.json"), "{err}");
}

#[test]
fn only_datasets_and_empty_folders_are_replaced() {
    let (t, dir, ds) = written();
    let file = t.path().join("notes.txt");
    std::fs::write(&file, "keep me").unwrap();
    let err = ds.write(&file, true).unwrap_err().to_string();
    assert!(err.contains("not a folder"), "{err}");
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
    let other = t.path().join("home");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("thesis.tex"), "years of work").unwrap();
    let err = ds.write(&other, true).unwrap_err().to_string();
    assert!(err.contains("holds no dataset"), "{err}");
    assert!(other.join("thesis.tex").is_file());
    // An existing dataset and an empty folder are replaced.
    ds.write(&dir, true).unwrap();
    let empty = t.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    ds.write(&empty, true).unwrap();
    assert_eq!(Dataset::read(&empty).unwrap(), ds);
}

#[test]
fn a_write_killed_between_its_renames_loses_nothing() {
    let (t, dir, ds) = written();
    // A pid that is certainly gone: a child that has exited.
    let mut child = std::process::Command::new("true").spawn().unwrap();
    child.wait().unwrap();
    let dead = child.id();
    // The killed run had set the old dataset aside and not yet put the new one in place, and
    // left its staging folder.
    let old = t.path().join(format!(".ds.old-{dead}"));
    std::fs::rename(&dir, &old).unwrap();
    let partial = t.path().join(format!(".ds.partial-{dead}"));
    std::fs::create_dir_all(partial.join("meta")).unwrap();
    // The next write puts the old dataset back first (and so refuses to replace it unasked).
    let err = ds.write(&dir, false).unwrap_err().to_string();
    assert!(err.contains("already exists"), "{err}");
    assert_eq!(Dataset::read(&dir).unwrap(), ds);
    assert!(!old.exists() && !partial.exists());
}
