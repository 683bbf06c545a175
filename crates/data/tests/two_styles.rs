//! Datasets of demonstrations over two styles (wipe height × sweep speed): both axes stored per
//! episode, read back, and malformed axis metadata refused in words.

use data::{DataError, Dataset, INFO_PATH};
use sim::{WipeDemoConfig, WipeDemonstrator, WipeSceneConfig};

fn grid_dataset() -> Dataset {
    let cfg = WipeDemoConfig {
        heights: vec![0.05, 0.15],
        speeds: vec![0.05, 0.15],
        speed_noise: 0.01,
        per_style: 1,
        ..Default::default()
    };
    let recs = WipeDemonstrator::new(cfg).generate(&WipeSceneConfig::default(), 8, |_, _| {}).expect("demos");
    data::dataset_from_recordings(&recs, 8).expect("dataset")
}

fn edit_info(dir: &std::path::Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let path = dir.join(INFO_PATH);
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).expect("info")).expect("json");
    edit(&mut v);
    std::fs::write(&path, serde_json::to_vec_pretty(&v).expect("json")).expect("write info");
}

#[test]
fn both_axes_round_trip_and_info_json_names_them() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("ds");
    let ds = grid_dataset();
    let names: Vec<(&str, &str)> = ds.meta.style_axes.iter().map(|a| (a.name.as_str(), a.unit.as_str())).collect();
    assert_eq!(names, vec![("height", "m"), ("speed", "m/s")]);
    ds.write(&dir, false).expect("write");
    let back = Dataset::read(&dir).expect("read");
    assert_eq!(back, ds, "every axis value, label and measured value comes back");
    let speeds: Vec<f64> = back.episodes.iter().map(|e| e.axes[1].value).collect();
    assert_eq!(speeds, vec![0.05, 0.15, 0.05, 0.15]);
    assert!(back.episodes.iter().all(|e| e.axes[1].measured.is_finite()));
    let info: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join(INFO_PATH)).expect("info")).expect("json");
    assert_eq!(info["tacstyle"]["style_axes"][1]["name"], "speed");
}

#[test]
fn our_own_dataset_can_teach_the_commanded_joint_targets_and_keeps_its_axes() {
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("ds");
    let ds = grid_dataset();
    ds.write(&dir, false).expect("write");
    let opts = |action| data::ForeignOptions { action, ..Default::default() };
    let plain = data::open(&dir, &opts(data::ActionSource::NextState)).expect("open");
    assert_eq!(plain, ds, "the default reads the dataset as written");
    let commanded = data::open(&dir, &opts(data::ActionSource::Absolute(data::COMMAND.into()))).expect("open");
    assert_eq!(commanded.keys.action, data::ActionSource::Absolute(data::COMMAND.into()));
    assert_eq!((commanded.meta.task, &commanded.meta.style_axes), (ds.meta.task, &ds.meta.style_axes));
    for (c, e) in commanded.episodes.iter().zip(&ds.episodes) {
        assert_eq!(c.axes, e.axes, "both axes kept");
        assert_eq!(c.commanded.as_ref(), Some(&e.command), "the target is what the demonstrator sent");
        // The sent target leads the observed state: under the cloth's friction it is not the next state.
        let lead = (0..e.len() - 1).any(|t| c.target_state(t) != e.state[t + 1].as_slice());
        assert!(lead);
    }
    // The stored next-state step as a delta: the next state, and a "stop" at the last frame.
    let delta = data::open(&dir, &opts(data::ActionSource::Delta(data::ACTION.into()))).expect("open");
    for (d, e) in delta.episodes.iter().zip(&ds.episodes) {
        assert_eq!(d.axes, e.axes);
        let last = e.len() - 1;
        for t in 0..last {
            let next = d.target_state(t).iter().zip(&e.state[t + 1]).all(|(a, b)| (a - b).abs() < 1e-5);
            assert!(next, "frame {t}");
        }
        assert_eq!(d.target_state(last), e.state[last].as_slice(), "stop");
    }
}

#[test]
fn a_one_style_dataset_writes_no_axis_metadata() {
    let cfg = WipeDemoConfig { heights: vec![0.1], per_style: 1, ..Default::default() };
    let recs = WipeDemonstrator::new(cfg).generate(&WipeSceneConfig::default(), 1, |_, _| {}).expect("demos");
    let tmp = tempfile::tempdir().expect("tmp");
    let dir = tmp.path().join("ds");
    data::dataset_from_recordings(&recs, 1).expect("dataset").write(&dir, false).expect("write");
    let info = std::fs::read_to_string(dir.join(INFO_PATH)).expect("info");
    assert!(!info.contains("style_axes"), "{info}");
}

#[test]
fn malformed_axes_are_refused_in_words() {
    let tmp = tempfile::tempdir().expect("tmp");
    let ds = grid_dataset();

    // An episode without the dataset's axes is refused before anything is written.
    let mut mixed = ds.clone();
    mixed.episodes[2].axes.truncate(1);
    let dir = tmp.path().join("mixed");
    let err = mixed.write(&dir, false).expect_err("mixed axes").to_string();
    assert!(err.contains("episode 2") && err.contains("speed"), "{err}");
    assert!(!dir.exists(), "nothing written");

    let mut nan = ds.clone();
    nan.episodes[1].axes[1].value = f64::NAN;
    let err = nan.write(&tmp.path().join("nan"), false).expect_err("NaN axis value").to_string();
    assert!(err.contains("speed") && err.contains("NaN"), "{err}");

    // info.json naming an axis the episodes file does not hold: the missing column is named.
    let dir = tmp.path().join("ds");
    ds.write(&dir, false).expect("write");
    edit_info(&dir, |v| {
        v["tacstyle"]["style_axes"]
            .as_array_mut()
            .expect("axes")
            .push(serde_json::json!({"name": "pace", "unit": "1/s"}))
    });
    let err = Dataset::read(&dir).expect_err("missing axis columns");
    assert!(matches!(err, DataError::MissingField { .. }), "{err:?}");
    assert!(err.to_string().contains("style_pace_value"), "{err}");

    for bad in ["Speed", "", "spe ed", "height"] {
        ds.write(&dir, true).expect("rewrite");
        edit_info(&dir, |v| v["tacstyle"]["style_axes"][1]["name"] = serde_json::json!(bad));
        let err = Dataset::read(&dir).expect_err("bad axis name").to_string();
        assert!(err.contains("style axis"), "{bad:?}: {err}");
    }
}
