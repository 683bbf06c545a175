//! A `default` model trained on the folding demonstrations reproduces the three tightness levels
//! in closed loop, the achieved tightness is monotone in z, and with the built-in reasoner the
//! shipped fold prompts land well inside what answering the midpoint would give.

mod common;

#[test]
fn default_model_reproduces_demonstrated_fold_tightness_in_closed_loop() {
    let demos = sim::FoldDemonstrator::new(sim::FoldDemoConfig::default());
    let recs = demos.generate(&sim::FoldSceneConfig::default(), 0, |_, _| {}).unwrap();
    let (_tmp, mut runner) = common::train_default(&recs);
    let mut env = eval::env_for("fold", 0.0).unwrap();

    let (mean, errors) = common::error_at_demonstrated_styles(&mut runner, env.as_mut());
    println!("per level |achieved − demonstrated|: {errors:?}");
    // Answering the middle level for all three would be off by 0.33 on average.
    assert!(mean < 0.25, "mean |achieved − demonstrated| = {mean:.3}, per level {errors:?}");
    let s = common::sweep_and_calibrate(&mut runner, env.as_mut(), 5);
    assert!(s.shape.monotone, "achieved tightness not monotone in z: {}", eval::sweep::describe_shape(&s.shape));

    let (absolute, err, right) = common::corpus_eval(
        &mut runner,
        env.as_mut(),
        reason::corpus::BUILTIN_FOLD_PROMPTS,
        eval::experiment::CalibrationChoice::None,
    );
    assert_eq!(absolute, 40);
    println!("fold corpus: mean error {:.1} % of the range, relative steps right {:.0} %", err * 100.0, right * 100.0);
    // Always answering the midpoint would score 30 % on these five evenly spaced targets.
    assert!(err < 0.25, "absolute prompts: mean error {:.1} % of the range", err * 100.0);
    assert!(right >= 0.9, "relative steps in the right direction: {:.1} %", right * 100.0);
}
