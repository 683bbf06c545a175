//! A `default` model trained on the folding demonstrations reproduces the three tightness levels
//! in closed loop, the achieved tightness is monotone in z, and with the built-in reasoner the
//! shipped fold prompts land well inside what answering the midpoint would give.

use model::{Method, PolicyRunner, Preset, TrainOptions};

#[test]
fn default_model_reproduces_demonstrated_fold_tightness_in_closed_loop() {
    // One compute thread, as `tacstyle train` uses: the trained weights are then bit-reproducible.
    let _ = rayon::ThreadPoolBuilder::new().num_threads(1).build_global();
    let tmp = tempfile::tempdir().unwrap();
    let demos = sim::FoldDemonstrator::new(sim::FoldDemoConfig::default());
    let recs = demos.generate(&sim::FoldSceneConfig::default(), 0, |_, _| {}).unwrap();
    let ds = data::dataset_from_recordings(&recs, 0).unwrap();
    let dir = tmp.path().join("fold");
    ds.write(&dir, false).unwrap();
    let ck = tmp.path().join("ours");
    let preset = Preset::load("default").unwrap();
    model::train(&ds, &dir, &preset, &TrainOptions::new(Method::Ours, 0), &ck, |_| {}).unwrap();

    let mut runner = PolicyRunner::load(&ck).unwrap();
    let mut env = eval::env_for("fold").unwrap();
    let latents = runner.meta.latents.clone();
    let mut errors = Vec::new();
    for s in &latents.styles {
        let r = eval::rollout(&mut runner, env.as_mut(), &s.mean_z, 1, false).unwrap();
        errors.push((r.achieved_style.unwrap() - s.style_value).abs());
    }
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    println!("per level |achieved − demonstrated|: {errors:?}");
    // Answering the middle level for all three would be off by 0.33 on average.
    assert!(mean < 0.25, "mean |achieved − demonstrated| = {mean:.3}, per level {errors:?}");

    let (lo, hi) = (latents.z_min, latents.z_max);
    let tightness: Vec<f64> = (0..5)
        .map(|i| {
            let z = lo + (hi - lo) * i as f64 / 4.0;
            eval::rollout(&mut runner, env.as_mut(), &[z], 1, false).unwrap().achieved_style.unwrap()
        })
        .collect();
    let rising = tightness.windows(2).all(|w| w[1] > w[0]);
    let falling = tightness.windows(2).all(|w| w[1] < w[0]);
    assert!(rising || falling, "achieved tightness not monotone in z: {tightness:?}");

    let lines = reason::corpus::parse_prompts(reason::corpus::BUILTIN_FOLD_PROMPTS, "prompts/fold.jsonl").unwrap();
    let context = eval::experiment::style_context(&runner.meta, &reason::Labels::builtin()).unwrap();
    let reasoner = reason::BuiltinReasoner::default();
    let conditioner = eval::experiment::Conditioner::Latent { reasoner: &reasoner, context };
    let opts = eval::experiment::EvalOptions { rollouts: 1, seed: 0 };
    let report = eval::experiment::evaluate(&mut runner, env.as_mut(), &conditioner, &lines, &opts, |_, _| {}).unwrap();
    assert_eq!(report.prompts_absolute, 40);
    let err = report.mean_abs_error_fraction.unwrap();
    let right = report.relative_right_direction_fraction.unwrap();
    println!("fold corpus: mean error {:.1} % of the range, relative steps right {:.0} %", err * 100.0, right * 100.0);
    // Always answering the midpoint would score 30 % on these five evenly spaced targets.
    assert!(err < 0.25, "absolute prompts: mean error {:.1} % of the range", err * 100.0);
    assert!(right >= 0.9, "relative steps in the right direction: {:.1} %", right * 100.0);
}
