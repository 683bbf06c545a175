//! A latent over two named styles (wiping height × sweep speed): one z dimension per axis, each
//! held by its own proportionality term to its own style.

#[allow(dead_code)]
mod common;

use std::path::PathBuf;
use std::sync::OnceLock;

use common::tiny;
use model::{Method, Normalization, Prepared, TrainOptions, STATE_FLOOR, TACTILE_FLOOR};

/// 2 heights × 2 speeds × 2 demonstrations, written once per test binary.
fn dataset() -> &'static (tempfile::TempDir, PathBuf, data::Dataset) {
    static DS: OnceLock<(tempfile::TempDir, PathBuf, data::Dataset)> = OnceLock::new();
    let _ = rayon::ThreadPoolBuilder::new().num_threads(1).build_global();
    DS.get_or_init(|| {
        let cfg = sim::WipeDemoConfig {
            heights: vec![0.05, 0.15],
            speeds: vec![0.05, 0.15],
            per_style: 2,
            ..Default::default()
        };
        let recs = sim::WipeDemonstrator::new(cfg).generate(&sim::WipeSceneConfig::default(), 4, |_, _| {}).unwrap();
        let ds = data::dataset_from_recordings(&recs, 4).unwrap();
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("wipe2");
        ds.write(&dir, false).unwrap();
        (tmp, dir, ds)
    })
}

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn each_axis_distance_is_that_axis_own_normalised_difference() {
    let (_, _, ds) = dataset();
    let preset = tiny(1);
    let norm = Normalization::fit(&ds.episodes, STATE_FLOOR, TACTILE_FLOOR).unwrap();
    let prep = || Prepared::new(&ds.episodes, &norm, &preset.model, preset.train.align_len).unwrap();
    let p = prep().with_axes(&ds.episodes, &names(&["height", "speed"])).unwrap();
    assert_eq!(p.axes(), 2);
    let n = p.n;
    for i in 0..n {
        for j in 0..n {
            for (a, axis) in p.axes.iter().enumerate() {
                let want = (axis.values[i] - axis.values[j]).abs() / axis.span;
                let got = p.axis_distances[(i * n + j) * 2 + a] as f64;
                assert!((got - want).abs() < 1e-6, "{} ({i}, {j}): {got} vs {want}", axis.name);
                assert!(got <= 1.0 + 1e-6);
            }
        }
    }
    // The episodes are in (height, speed) order: 0 and 2 differ in speed only, 0 and 4 in height
    // only. Each axis sees its own difference as large and the other's as small.
    let d = |i: usize, j: usize, a: usize| p.axis_distances[(i * n + j) * 2 + a];
    assert!(d(0, 2, 1) > 0.7 && d(0, 2, 0) < 0.2, "speed step: {} / {}", d(0, 2, 1), d(0, 2, 0));
    assert!(d(0, 4, 0) > 0.7 && d(0, 4, 1) < 0.2, "height step: {} / {}", d(0, 4, 0), d(0, 4, 1));
    // What L_prop compares is what the episode showed, where every episode measured it.
    assert!(p.axes.iter().all(|a| a.values.iter().zip(&a.asked).any(|(v, q)| v != q)));
    // An axis the dataset does not record, and one that does not vary, are clear errors.
    let err = prep().with_axes(&ds.episodes, &names(&["height", "tempo"])).unwrap_err().to_string();
    assert!(err.contains("tempo"), "{err}");
    let mut flat = ds.episodes.clone();
    for e in &mut flat {
        e.axes[1].value = 0.1;
        e.axes[1].measured = f64::NAN;
    }
    let err = prep().with_axes(&flat, &names(&["speed"])).unwrap_err().to_string();
    assert!(err.contains("does not vary"), "{err}");
}

/// For each z dimension, how far apart the two values of `axis` put the demonstrations' mean z,
/// over the z spread of that dimension.
fn separation(latents: &model::Latents, dim: usize, axis: usize) -> f64 {
    let values: Vec<f64> = latents.demos.iter().map(|d| d.axes[axis]).collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let mean = |low: bool| {
        let z: Vec<f64> = latents.demos.iter().filter(|d| (d.axes[axis] == lo) == low).map(|d| d.z[dim]).collect();
        z.iter().sum::<f64>() / z.len() as f64
    };
    (mean(true) - mean(false)).abs() / (latents.axes[dim].z_max - latents.axes[dim].z_min)
}

#[test]
fn a_two_style_dataset_trains_a_latent_whose_dimensions_follow_their_own_styles() {
    let _serial = common::serial();
    let (_, dir, ds) = dataset();
    let mut preset = tiny(120);
    preset.train.lambda_prop = 1.0;
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("ckpt");
    let opts =
        TrainOptions { method: Method::Ours, seed: 2, resume: false, stop_after: None, overwrite: false, text: None };
    model::train(ds, dir, &preset, &opts, &out, |_| {}).unwrap();
    let meta = model::CheckpointMeta::load(&out).unwrap();
    let m = &meta.config.preset.model;
    assert_eq!((m.style_dim, m.style_axes.clone()), (2, names(&["height", "speed"])), "one z dimension per axis");
    let l = &meta.latents;
    let axes: Vec<(&str, &str, usize)> = l.axes.iter().map(|a| (a.name.as_str(), a.unit.as_str(), a.dim)).collect();
    assert_eq!(axes, [("height", "m", 0), ("speed", "m/s", 1)]);
    for a in &l.axes {
        assert!(a.z_max > a.z_min && a.beta.is_finite() && a.beta > 0.0, "{a:?}");
        assert!(a.z_min_label.starts_with(&a.name) && a.z_max_label.starts_with(&a.name), "{a:?}");
        assert_ne!(a.z_min_style, a.z_max_style, "the two ends are the two demonstrated values");
        assert_eq!(a.styles.len(), 2);
    }
    assert!(l.demos.iter().all(|d| d.axes.len() == 2 && d.z.len() == 2));
    // Each dimension separates its own style's two values and hardly the other's.
    for (dim, other) in [(0, 1), (1, 0)] {
        let own = separation(l, dim, dim);
        let cross = separation(l, dim, other);
        assert!(own > 0.6 && cross < 0.5 * own, "z[{dim}]: own style {own:.2}, other style {cross:.2}");
    }
    // A one-style preset on the same data is told to follow one named axis.
    let mut one = tiny(1);
    one.model.style_axes = names(&["speed"]);
    let out1 = tmp.path().join("one");
    model::train(ds, dir, &one, &opts, &out1, |_| {}).unwrap();
    let meta1 = model::CheckpointMeta::load(&out1).unwrap();
    assert_eq!(meta1.config.preset.model.style_dim, 1);
    assert_eq!(meta1.latents.axes.iter().map(|a| a.name.as_str()).collect::<Vec<_>>(), ["speed"]);
}
