//! Shared by the server tests: one small wipe dataset and a checkpoint trained on it.

use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

/// A small wipe dataset and a checkpoint trained on it, made once per test binary (under
/// cargo's temporary folder for tests).
pub fn checkpoint() -> &'static (PathBuf, data::Dataset) {
    static CK: OnceLock<(PathBuf, data::Dataset)> = OnceLock::new();
    CK.get_or_init(|| {
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("serve-checkpoint-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let cfg = sim::WipeDemoConfig { heights: vec![0.05, 0.15], per_style: 2, ..Default::default() };
        let recs = sim::WipeDemonstrator::new(cfg).generate(&sim::WipeSceneConfig::default(), 0, |_, _| {}).unwrap();
        let ds = data::dataset_from_recordings(&recs, 0).unwrap();
        ds.write(&dir.join("demos"), false).unwrap();
        let mut preset = model::Preset::load("default").unwrap();
        preset.train.set_epochs(3);
        let ck = dir.join("ck");
        let opts = model::TrainOptions::new(model::Method::Ours, 0);
        model::train(&ds, &dir.join("demos"), &preset, &opts, &ck, |_| {}).unwrap();
        (ck, ds)
    })
}

/// What a server built from that checkpoint shares.
pub fn shared() -> Arc<serve::Shared> {
    let (ck, _) = checkpoint();
    let reasoner: Arc<dyn reason::Reasoner + Send + Sync> = Arc::new(reason::BuiltinReasoner::default());
    Arc::new(
        serve::shared_from_checkpoint(
            ck,
            model::WeightPrecision::F32,
            reasoner,
            &reason::Labels::builtin(),
            eval::experiment::CalibrationChoice::Auto,
            None,
        )
        .unwrap(),
    )
}
