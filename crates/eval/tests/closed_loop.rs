//! A `default` model trained on the wiping demonstrations reproduces its demonstrated styles in
//! closed loop, the achieved height is monotone in z, and with the built-in reasoner the shipped
//! prompt corpus lands within 15 % of the style range with ≥ 95 % of relative steps the right way.

use model::{Method, PolicyRunner, Preset, TrainOptions};

#[test]
fn default_model_reproduces_demonstrated_wiping_heights_in_closed_loop() {
    // One compute thread, as `tacstyle train` uses: the trained weights are then bit-reproducible.
    let _ = rayon::ThreadPoolBuilder::new().num_threads(1).build_global();
    let tmp = tempfile::tempdir().unwrap();
    let demos = sim::WipeDemonstrator::new(sim::WipeDemoConfig::default());
    let recs = demos.generate(&sim::WipeSceneConfig::default(), 0, |_, _| {}).unwrap();
    let ds = data::dataset_from_recordings(&recs, 0).unwrap();
    let dir = tmp.path().join("wipe");
    ds.write(&dir, false).unwrap();
    let ck = tmp.path().join("ours");
    let preset = Preset::load("default").unwrap();
    let opts = TrainOptions::new(Method::Ours, 0);
    model::train(&ds, &dir, &preset, &opts, &ck, |_| {}).unwrap();

    let mut runner = PolicyRunner::load(&ck).unwrap();
    let mut env = eval::env_for("wipe").unwrap();
    let latents = runner.meta.latents.clone();
    let mut errors = Vec::new();
    for s in &latents.styles {
        let r = eval::rollout(&mut runner, env.as_mut(), &s.mean_z, 1, false).unwrap();
        let achieved = r.achieved_style.expect("the rollout sweeps");
        errors.push((achieved - s.style_value).abs());
    }
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    assert!(mean < 0.01, "mean |achieved − demonstrated| = {mean:.4} m, per style {errors:?}");

    let (lo, hi) = (latents.z_min, latents.z_max);
    let heights: Vec<f64> = (0..7)
        .map(|i| {
            let z = lo + (hi - lo) * i as f64 / 6.0;
            eval::rollout(&mut runner, env.as_mut(), &[z], 1, false).unwrap().achieved_style.unwrap()
        })
        .collect();
    let rising = heights.windows(2).all(|w| w[1] > w[0]);
    let falling = heights.windows(2).all(|w| w[1] < w[0]);
    assert!(rising || falling, "achieved height not monotone in z: {heights:?}");

    // The prompt corpus through the evaluation behind `tacstyle eval` (one rollout per decision).
    let lines = reason::corpus::parse_prompts(reason::corpus::BUILTIN_WIPE_PROMPTS, "prompts/wipe.jsonl").unwrap();
    let context = eval::experiment::style_context(&runner.meta, &reason::Labels::builtin()).unwrap();
    let reasoner = reason::BuiltinReasoner::default();
    let conditioner = eval::experiment::Conditioner::Latent { reasoner: &reasoner, context };
    let opts = eval::experiment::EvalOptions { rollouts: 1, seed: 0 };
    let report = eval::experiment::evaluate(&mut runner, env.as_mut(), &conditioner, &lines, &opts, |_, _| {}).unwrap();
    assert_eq!(report.prompts_absolute, 56);
    let err = report.mean_abs_error_fraction.unwrap();
    let right = report.relative_right_direction_fraction.unwrap();
    assert!(err < 0.15, "absolute prompts: mean error {:.1} % of the range", err * 100.0);
    assert!(right >= 0.95, "relative steps in the right direction: {:.1} %", right * 100.0);
}
