//! A `default` model trained on the folding demonstrations reproduces the three tightness levels
//! in closed loop, the achieved tightness is monotone in z, the calibrated axis has the three
//! demonstrated groups at its ends and middle, and with the built-in reasoner the shipped fold
//! prompts land well inside what answering the midpoint would give — closer still on the
//! calibrated axis.

mod common;

#[test]
fn default_model_reproduces_demonstrated_fold_tightness_in_closed_loop() {
    let demos = sim::FoldDemonstrator::new(sim::FoldDemoConfig::default());
    let recs = demos.generate(&sim::FoldSceneConfig::default(), 0, |_, _| {}).unwrap();
    let (_tmp, mut runner) = common::train_default(&recs);
    let mut env = eval::env_for(sim::Task::Fold, 0.0).unwrap();

    let (mean, errors) = common::error_at_demonstrated_styles(&mut runner, env.as_mut());
    println!("per level |achieved − demonstrated|: {errors:?}");
    // Answering the middle level for all three would be off by 0.33 on average.
    assert!(mean < 0.25, "mean |achieved − demonstrated| = {mean:.3}, per level {errors:?}");
    let s = common::sweep_and_calibrate(&mut runner, env.as_mut(), 5);
    assert!(s.shape.monotone, "achieved tightness not monotone in z: {}", eval::sweep::describe_shape(&s.shape));

    let (absolute, err, right) = common::corpus_eval(
        &mut runner,
        env.as_mut(),
        reason::BUILTIN_FOLD_PROMPTS,
        eval::experiment::CalibrationChoice::None,
    );
    assert_eq!(absolute, 40);
    println!("fold corpus: mean error {:.1} % of the range, relative steps right {:.0} %", err * 100.0, right * 100.0);
    // Always answering the midpoint would score 30 % on these five evenly spaced targets.
    assert!(err < 0.25, "absolute prompts: mean error {:.1} % of the range", err * 100.0);
    assert!(right >= 0.9, "relative steps in the right direction: {:.1} %", right * 100.0);

    // The calibration puts the demonstrated groups' mean z at positions 0, ½ and 1.
    let c = runner.meta.latents.calibration.clone().unwrap();
    let axis = reason::Calibration::new(c.z.clone(), c.position.clone()).unwrap();
    let mut means: Vec<f64> = runner.meta.latents.styles.iter().map(|s| s.mean_z[0]).collect();
    means.sort_by(f64::total_cmp);
    for (k, m) in means.iter().enumerate() {
        assert!((axis.position_of(*m) - k as f64 / 2.0).abs() < 1e-9, "{}: {:?}", c.method, c.position);
    }
    let (_, calibrated, right) = common::corpus_eval(
        &mut runner,
        env.as_mut(),
        reason::BUILTIN_FOLD_PROMPTS,
        eval::experiment::CalibrationChoice::Auto,
    );
    println!(
        "calibrated: mean error {:.1} % of the range, relative steps right {:.0} %",
        calibrated * 100.0,
        right * 100.0
    );
    assert!(
        calibrated < 0.15 && calibrated < err,
        "calibrated {:.1} % against linear {:.1} %",
        calibrated * 100.0,
        err * 100.0
    );
    assert!(right >= 0.9, "calibrated relative steps in the right direction: {:.1} %", right * 100.0);
}
