//! Datasets written by lerobot 0.6.1 itself (fixtures): one data file, 14 data files and 3
//! episode files, and a merge with variable-length list vectors — read with the styles from the
//! task sentences or from a side file, and the same frames as our own demonstrations.

mod common;

use std::path::PathBuf;
use std::sync::Arc;

use arrow_array::Int64Array;
use data::{ActionSource, Dataset, ForeignOptions, StyleSource};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/lerobot").join(name)
}

fn by_task() -> ForeignOptions {
    ForeignOptions { style: StyleSource::Task, task: Some(sim::Task::Wipe), ..Default::default() }
}

#[test]
fn every_layout_lerobot_writes_reads_to_the_same_episodes() {
    let tasks = data::open(&fixture("wipe-tasks"), &by_task()).unwrap();
    assert_eq!(tasks.episodes.len(), 30);
    assert_eq!(tasks.total_frames(), 2083);
    assert_eq!(tasks.fps, 20);
    assert_eq!(tasks.names.state.len(), 7);
    assert_eq!(tasks.names.tactile, ["normal_n", "shear_tool_n", "shear_lateral_n"]);
    let labels: std::collections::BTreeSet<&str> = tasks.episodes.iter().map(|e| e.style_label.as_str()).collect();
    assert_eq!(labels.len(), 5, "{labels:?}");
    assert!(labels.contains("wipe the table with firm pressure"));
    // 14 data files and 3 episode files: the same episodes, value for value.
    let multi = data::open(&fixture("wipe-multi"), &by_task()).unwrap();
    assert_eq!(multi.episodes.len(), tasks.episodes.len());
    for (a, b) in multi.episodes.iter().zip(&tasks.episodes) {
        assert_eq!(
            (&a.state, &a.tactile, &a.action, &a.style_label),
            (&b.state, &b.tactile, &b.action, &b.style_label)
        );
    }
    // Merged by lerobot (even and odd halves; vectors as variable-length lists): the same
    // episodes, in the merge's order.
    let merged = data::open(&fixture("wipe-merged"), &by_task()).unwrap();
    assert_eq!(merged.episodes.len(), 30);
    let key = |d: &Dataset| {
        let mut v: Vec<(Vec<u32>, String)> = d
            .episodes
            .iter()
            .map(|e| {
                (
                    e.state.iter().flatten().chain(e.tactile.iter().flatten()).map(|x| x.to_bits()).collect(),
                    e.style_label.clone(),
                )
            })
            .collect();
        v.sort();
        v
    };
    assert_eq!(key(&merged), key(&tasks));
}

#[test]
fn a_side_file_of_styles_gives_values_and_keeps_the_sentences_as_labels() {
    let opts = ForeignOptions {
        style: StyleSource::File(fixture("styles.csv")),
        task: Some(sim::Task::Wipe),
        ..Default::default()
    };
    let ds = data::open(&fixture("wipe-tasks"), &opts).unwrap();
    let tasks = data::open(&fixture("wipe-tasks"), &by_task()).unwrap();
    let values: std::collections::BTreeSet<u64> = ds.episodes.iter().map(|e| e.style_value.to_bits()).collect();
    assert_eq!(values.len(), 5);
    assert_eq!(ds.meta.style_unit, sim::Task::Wipe.style_unit(), "values from a file are in the task's unit");
    assert_ne!(tasks.meta.style_unit, sim::Task::Wipe.style_unit(), "task sentences are categories");
    // One value per sentence, firmer sentences lower: the file and the sentences agree.
    for (a, b) in ds.episodes.iter().zip(&tasks.episodes) {
        assert_eq!(a.style_label, b.style_label);
        assert_eq!(a.state, b.state);
    }
    let firm = ds.episodes.iter().find(|e| e.style_label == "wipe the table with firm pressure").unwrap();
    let light = ds.episodes.iter().find(|e| e.style_label == "wipe the table with a very light touch").unwrap();
    assert_eq!((firm.style_value, light.style_value), (0.05, 0.15));
}

#[test]
fn the_frames_are_those_of_our_own_demonstrations() {
    let opts = ForeignOptions { action: ActionSource::Delta("action".into()), ..by_task() };
    let ds = data::open(&fixture("wipe-tasks"), &opts).unwrap();
    let recs = sim::WipeDemonstrator::new(sim::WipeDemoConfig::default())
        .generate(&sim::WipeSceneConfig::default(), 0, |_, _| {})
        .unwrap();
    let ours = data::dataset_from_recordings(&recs, 0).unwrap();
    assert_eq!(ours.episodes.len(), ds.episodes.len());
    for (a, b) in ours.episodes.iter().zip(&ds.episodes) {
        assert_eq!(a.state, b.state, "episode {}", a.index);
        assert_eq!(a.tactile, b.tactile, "episode {}", a.index);
        assert_eq!(a.action, b.action, "episode {}: actions as next-state deltas", a.index);
    }
}

#[test]
fn the_policy_learns_the_recorded_action_when_asked_as_a_step_or_as_a_target() {
    let path = fixture("wipe-tasks");
    let plain = data::open(&path, &by_task()).unwrap();
    assert!(plain.episodes.iter().all(|e| e.commanded.is_none()));
    // The fixture's `action` is the step to the next state: read as a step it commands (to
    // float rounding) the next recorded state, and the last frame stays where it is.
    let delta =
        data::open(&path, &ForeignOptions { action: ActionSource::Delta("action".into()), ..by_task() }).unwrap();
    assert_eq!(delta.keys.action, ActionSource::Delta("action".into()));
    for e in &delta.episodes {
        let c = e.commanded.as_ref().unwrap();
        let n = e.len();
        for (t, ct) in c.iter().enumerate() {
            let next = &e.state[(t + 1).min(n - 1)];
            let worst = ct.iter().zip(next).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
            assert!(worst < 1e-5, "episode {} frame {t}: {worst}", e.index);
            assert_eq!(e.target_state(t), ct.as_slice());
        }
        assert_eq!(e.target_state(n + 5), e.state[n - 1].as_slice(), "past the end: at rest");
    }
    // Read as an absolute target, the same numbers are positions near zero: the step to them is
    // minus the state, which is what a policy trained that way learns.
    let abs =
        data::open(&path, &ForeignOptions { action: ActionSource::Absolute("action".into()), ..by_task() }).unwrap();
    let (e, d) = (&abs.episodes[0], &delta.episodes[0]);
    assert_eq!(e.commanded.as_ref().unwrap(), &d.action);
    for (k, v) in e.action[3].iter().enumerate() {
        assert_eq!(*v, d.action[3][k] - e.state[3][k]);
    }
    // A key that is not there, or a vector that is not of the state's size, in words.
    let err = data::open(&path, &ForeignOptions { action: ActionSource::Absolute("action.ee".into()), ..by_task() })
        .unwrap_err()
        .to_string();
    assert!(err.contains("no feature 'action.ee'") && err.contains("\"action\""), "{err}");
    let err =
        data::open(&path, &ForeignOptions { action: ActionSource::Delta("observation.tactile".into()), ..by_task() })
            .unwrap_err()
            .to_string();
    assert!(err.contains("observation.tactile has 3 entries") && err.contains("7"), "{err}");
}

#[test]
fn what_a_foreign_dataset_lacks_is_said_in_words() {
    // No style columns and no other source named.
    let err = data::open(&fixture("wipe-tasks"), &ForeignOptions::default()).unwrap_err().to_string();
    assert!(err.contains("--style-from task") && err.contains("--style-file"), "{err}");
    // A feature that is not there: the error lists the ones that are.
    let opts = ForeignOptions { state_key: "observation.joints".into(), ..by_task() };
    let err = data::open(&fixture("wipe-tasks"), &opts).unwrap_err().to_string();
    assert!(err.contains("observation.joints") && err.contains("observation.state"), "{err}");
    // A side file missing an episode.
    let tmp = tempfile::tempdir().unwrap();
    let f = tmp.path().join("s.csv");
    std::fs::write(&f, "episode_index,style_value\n0,0.05\n").unwrap();
    let opts = ForeignOptions { style: StyleSource::File(f), ..by_task() };
    let err = data::open(&fixture("wipe-tasks"), &opts).unwrap_err().to_string();
    assert!(err.contains("no style for episode 1"), "{err}");
    // The strict reader of our own layout still refuses a dataset without our metadata.
    let err = Dataset::read(&fixture("wipe-tasks")).unwrap_err().to_string();
    assert!(err.contains("tacstyle"), "{err}");
}

/// An episode whose frames belong to two tasks has no one style in its task sentences: an error
/// naming it and both sentences, and the other sources of styles still read it.
#[test]
fn an_episode_of_several_tasks_is_no_style_of_its_task_sentence() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("mixed");
    common::copy_dir(&fixture("wipe-tasks"), &dir);
    // Frame 1 of episode 0 (the file's second row, in its first batch) gets another task.
    let first = std::cell::Cell::new(true);
    common::replace_column(&dir.join("data/chunk-000/file-000.parquet"), "task_index", |a| {
        let a = a.as_any().downcast_ref::<Int64Array>().unwrap();
        let other = i64::from(a.value(0) == 0);
        let change = first.replace(false);
        Arc::new(Int64Array::from_iter_values((0..a.len()).map(|i| if change && i == 1 { other } else { a.value(i) })))
    });
    let err = data::open(&dir, &by_task()).unwrap_err().to_string();
    assert!(err.contains("episode 0 holds frames of 2 tasks") && err.contains("--style-file"), "{err}");
    let f = tmp.path().join("s.csv");
    let rows: String = (0..30).map(|e| format!("{e},{}\n", 0.05 + 0.025 * (e / 6) as f64)).collect();
    std::fs::write(&f, format!("episode_index,style_value\n{rows}")).unwrap();
    let opts = ForeignOptions { style: StyleSource::File(f), ..by_task() };
    assert_eq!(data::open(&dir, &opts).unwrap().episodes.len(), 30);
}

/// Feature names as older lerobot datasets write them, an object holding one list
/// (`{"motors": […]}`), are those names; names of the wrong count are replaced by indices.
#[test]
fn feature_names_in_an_object_are_read_as_its_list() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("named");
    common::copy_dir(&fixture("wipe-tasks"), &dir);
    let path = dir.join("meta/info.json");
    let mut info: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let names: Vec<String> = (1..=7).map(|k| format!("motor_{k}")).collect();
    info["features"]["observation.state"]["names"] = serde_json::json!({ "motors": names });
    info["features"]["observation.tactile"]["names"] = serde_json::json!({ "axes": ["only_one"] });
    std::fs::write(&path, serde_json::to_string_pretty(&info).unwrap()).unwrap();
    let ds = data::open(&dir, &by_task()).unwrap();
    assert_eq!(ds.names.state, names);
    let dim = ds.episodes[0].tactile[0].len();
    assert!(dim > 1);
    assert_eq!(ds.names.tactile, (0..dim).map(|i| format!("observation.tactile[{i}]")).collect::<Vec<_>>());
}

/// The arrow schema of a parquet file and its key/value metadata.
fn schema_of(path: &std::path::Path) -> arrow_schema::Schema {
    let file = std::fs::File::open(path).unwrap();
    let builder = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
    builder.schema().as_ref().clone()
}

#[test]
fn our_files_match_lerobots_own_column_for_column() {
    // Our own demonstrations written by us, then compared key by key with lerobot's own files:
    // every column both have is of the same type (list child names and nullability included),
    // and the data file carries the Hugging Face feature types lerobot stores.
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("ours");
    let recs = sim::WipeDemonstrator::new(sim::WipeDemoConfig { per_style: 1, ..Default::default() })
        .generate(&sim::WipeSceneConfig::default(), 0, |_, _| {})
        .unwrap();
    data::dataset_from_recordings(&recs, 0).unwrap().write(&dir, false).unwrap();
    for rel in [data::DATA_PATH, data::EPISODES_PATH, data::TASKS_PATH] {
        let ours = schema_of(&dir.join(rel));
        let theirs = schema_of(&fixture("wipe-tasks").join(rel));
        let mut shared = 0;
        for f in theirs.fields() {
            if let Ok(o) = ours.field_with_name(f.name()) {
                assert_eq!(o, f.as_ref(), "{rel}: column {}", f.name());
                shared += 1;
            }
        }
        assert!(shared >= 2, "{rel}: {shared} shared columns");
        let hf = |s: &arrow_schema::Schema| -> Option<serde_json::Value> {
            s.metadata().get("huggingface").map(|m| serde_json::from_str::<serde_json::Value>(m).unwrap())
        };
        match (hf(&ours), hf(&theirs)) {
            (Some(o), Some(t)) => {
                for (k, v) in t["info"]["features"].as_object().unwrap() {
                    assert_eq!(&o["info"]["features"][k], v, "{rel}: huggingface feature {k}");
                }
            }
            (None, None) => {}
            (o, t) => panic!("{rel}: huggingface metadata ours {o:?}, lerobot's {t:?}"),
        }
    }
    // And our reader takes the nullable, `element`-named columns it now writes.
    assert_eq!(Dataset::read(&dir).unwrap().episodes.len(), recs.len());
}
