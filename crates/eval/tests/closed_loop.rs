//! A `default` model trained on the wiping demonstrations reproduces its demonstrated styles in
//! closed loop, the achieved height is monotone in z, and with the built-in reasoner the shipped
//! prompt corpus lands within 15 % of the style range with ≥ 95 % of relative steps the right way.

mod common;

#[test]
fn default_model_reproduces_demonstrated_wiping_heights_in_closed_loop() {
    let demos = sim::WipeDemonstrator::new(sim::WipeDemoConfig::default());
    let recs = demos.generate(&sim::WipeSceneConfig::default(), 0, |_, _| {}).unwrap();
    let (_tmp, mut runner) = common::train_default(&recs);
    let mut env = eval::env_for("wipe", 0.0).unwrap();

    let (mean, errors) = common::error_at_demonstrated_styles(&mut runner, env.as_mut());
    assert!(mean < 0.01, "mean |achieved − demonstrated| = {mean:.4} m, per style {errors:?}");
    let (heights, monotone) = common::sweep_z(&mut runner, env.as_mut(), 7);
    assert!(monotone, "achieved height not monotone in z: {heights:?}");

    let (absolute, err, right) = common::corpus_eval(&mut runner, env.as_mut(), reason::corpus::BUILTIN_WIPE_PROMPTS);
    assert_eq!(absolute, 56);
    assert!(err < 0.15, "absolute prompts: mean error {:.1} % of the range", err * 100.0);
    assert!(right >= 0.95, "relative steps in the right direction: {:.1} %", right * 100.0);
}
