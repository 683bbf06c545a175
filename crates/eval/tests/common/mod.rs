//! Shared by the closed-loop tests: train `ours` on the `default` preset, and the checks on what
//! its rollouts achieve.

use model::{Method, PolicyRunner, Preset, TrainOptions};

/// Writes `recs` as a dataset and trains `ours` (seed 0) on it; the folder lives as long as the
/// returned guard.
pub fn train_default(recs: &[sim::Recording]) -> (tempfile::TempDir, PolicyRunner) {
    train_default_seed(recs, 0, 0)
}

/// As `train_default`, with the dataset's seed and the training seed.
pub fn train_default_seed(recs: &[sim::Recording], data_seed: u64, seed: u64) -> (tempfile::TempDir, PolicyRunner) {
    train_default_target(recs, data_seed, seed, Preset::load("default").unwrap().train.target)
}

/// As `train_default_seed`, learning `target` (the default preset's is the commanded targets).
pub fn train_default_target(
    recs: &[sim::Recording],
    data_seed: u64,
    seed: u64,
    target: model::Target,
) -> (tempfile::TempDir, PolicyRunner) {
    // One compute thread, as `tacstyle train` uses: the trained weights are then bit-reproducible.
    let _ = rayon::ThreadPoolBuilder::new().num_threads(1).build_global();
    let tmp = tempfile::tempdir().unwrap();
    let ds = data::dataset_from_recordings(recs, data_seed).unwrap();
    let dir = tmp.path().join("demos");
    ds.write(&dir, false).unwrap();
    let ck = tmp.path().join("ours");
    let mut preset = Preset::load("default").unwrap();
    preset.train.target = target;
    model::train(&ds, &dir, &preset, &TrainOptions::new(Method::Ours, seed), &ck, |_| {}).unwrap();
    let runner = PolicyRunner::load(&ck).unwrap();
    (tmp, runner)
}

/// Mean |achieved − demonstrated| of rollouts at each demonstrated style's mean z.
pub fn error_at_demonstrated_styles(runner: &mut PolicyRunner, env: &mut dyn sim::Env) -> (f64, Vec<f64>) {
    let latents = runner.meta.latents.clone();
    let errors: Vec<f64> = latents
        .styles
        .iter()
        .map(|s| {
            let r = eval::rollout(runner, env, &s.mean_z, 1, false).unwrap();
            (r.achieved_style.expect("a measured style") - s.style_value).abs()
        })
        .collect();
    (errors.iter().sum::<f64>() / errors.len() as f64, errors)
}

/// The checkpoint's z → style sweep over `n` even z (and the calibrated grid), stored in the
/// checkpoint as `tacstyle train` does; the runner is reloaded so that it sees the calibration.
pub fn sweep_and_calibrate(runner: &mut PolicyRunner, env: &mut dyn sim::Env, n: usize) -> eval::sweep::Sweep {
    let opts = eval::sweep::SweepOptions { points: n, seed: 1, check_calibration: true, ..Default::default() };
    let s = eval::sweep::sweep(runner, env, &opts).unwrap();
    let dir = runner.meta.dir.clone();
    eval::sweep::save(&dir, &s).unwrap();
    *runner = PolicyRunner::load(&dir).unwrap();
    assert!(runner.meta.latents.calibration.is_some());
    print!("{}", eval::sweep::format_sweep(&s));
    s
}

/// The shipped corpus of a task through `tacstyle eval`'s evaluation with the built-in reasoner,
/// one rollout per decision: (absolute prompts, mean error as a fraction of the range, fraction of
/// relative steps the right way), on the linear or the calibrated axis.
pub fn corpus_eval(
    runner: &mut PolicyRunner,
    env: &mut dyn sim::Env,
    corpus: &str,
    calibration: eval::experiment::CalibrationChoice,
) -> (usize, f64, f64) {
    let lines = reason::parse_prompts(corpus, "corpus").unwrap();
    let context = eval::experiment::style_context(&runner.meta, &reason::Labels::builtin(), calibration).unwrap();
    let reasoner = reason::BuiltinReasoner::default();
    let conditioner = eval::experiment::Conditioner::Latent { reasoner: &reasoner, context };
    let opts = eval::experiment::EvalOptions { rollouts: 1, seed: 0, start_noise: 0.0 };
    let report = eval::experiment::evaluate(runner, env, &conditioner, &lines, &opts, |_, _| {}).unwrap();
    (
        report.prompts_absolute,
        report.mean_abs_error_fraction.unwrap(),
        report.relative_right_direction_fraction.unwrap(),
    )
}
