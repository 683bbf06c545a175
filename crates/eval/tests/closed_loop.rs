//! A `default` model trained on the wiping demonstrations reproduces its demonstrated styles in
//! closed loop, the achieved height is monotone in z, and with the built-in reasoner the shipped
//! prompt corpus lands within 15 % of the style range with ≥ 95 % of relative steps the right
//! way, on the linear and on the calibrated axis. On a model whose z → height map is S-shaped (the
//! same preset learning the next state, the reference's target) the label-free calibration makes
//! equal steps along the axis more even steps of height than equal steps of z.

mod common;

#[test]
fn default_model_reproduces_demonstrated_wiping_heights_in_closed_loop() {
    let demos = sim::WipeDemonstrator::new(sim::WipeDemoConfig::default());
    let recs = demos.generate(&sim::WipeSceneConfig::default(), 0, |_, _| {}).unwrap();
    let (_tmp, mut runner) = common::train_default(&recs);
    let mut env = eval::env_for(sim::Task::Wipe, 0.0).unwrap();

    let (mean, errors) = common::error_at_demonstrated_styles(&mut runner, env.as_mut());
    assert!(mean < 0.01, "mean |achieved − demonstrated| = {mean:.4} m, per style {errors:?}");
    let s = common::sweep_and_calibrate(&mut runner, env.as_mut(), 11);
    assert!(s.shape.monotone, "achieved height not monotone in z: {}", eval::sweep::describe_shape(&s.shape));
    let c = runner.meta.latents.calibration.clone().unwrap();
    assert!(c.position.windows(2).all(|w| w[1] > w[0]) && c.z.windows(2).all(|w| w[1] > w[0]));

    use eval::experiment::CalibrationChoice;
    for choice in [CalibrationChoice::None, CalibrationChoice::Auto] {
        let (absolute, err, right) =
            common::corpus_eval(&mut runner, env.as_mut(), reason::BUILTIN_WIPE_PROMPTS, choice);
        println!(
            "{choice:?}: mean error {:.1} % of the range, relative steps right {:.0} %",
            err * 100.0,
            right * 100.0
        );
        assert_eq!(absolute, 56);
        assert!(err < 0.15, "{choice:?}: absolute prompts: mean error {:.1} % of the range", err * 100.0);
        assert!(right >= 0.95, "{choice:?}: relative steps in the right direction: {:.1} %", right * 100.0);
    }
}

#[test]
fn the_calibration_makes_the_steps_of_an_s_shaped_map_more_even() {
    let demos = sim::WipeDemonstrator::new(sim::WipeDemoConfig::default());
    let recs = demos.generate(&sim::WipeSceneConfig::default(), 0, |_, _| {}).unwrap();
    let (_tmp, mut runner) = common::train_default_target(&recs, 0, 0, model::Target::NextState);
    let mut env = eval::env_for(sim::Task::Wipe, 0.0).unwrap();
    let s = common::sweep_and_calibrate(&mut runner, env.as_mut(), 11);
    let c = runner.meta.latents.calibration.clone().unwrap();
    assert!(c.position.windows(2).all(|w| w[1] > w[0]) && c.z.windows(2).all(|w| w[1] > w[0]));
    let cal = s.calibrated_shape.clone().unwrap();
    let (lin_rms, cal_rms) = (s.shape.linearity_error_rms.unwrap(), cal.linearity_error_rms.unwrap());
    assert!(
        cal_rms < lin_rms,
        "calibrated steps not more even: RMS distance from the line {cal_rms:.3} vs {lin_rms:.3}"
    );
}

#[test]
fn a_seed_whose_firm_end_once_turned_back_is_monotone() {
    // Training seed 1 on the demonstrations of seed 11 (default preset): with a constant learning
    // rate its 7-point sweep went 0.1607 0.1321 0.1172 0.0896 0.0624 0.0459 0.0637 m, turning
    // back at the firm end; the cosine schedule settles it.
    let demos = sim::WipeDemonstrator::new(sim::WipeDemoConfig::default());
    let recs = demos.generate(&sim::WipeSceneConfig::default(), 11, |_, _| {}).unwrap();
    let (_tmp, mut runner) = common::train_default_seed(&recs, 11, 1);
    let mut env = eval::env_for(sim::Task::Wipe, 0.0).unwrap();
    let opts = eval::sweep::SweepOptions { points: 7, seed: 0, check_calibration: false, ..Default::default() };
    let s = eval::sweep::sweep(&mut runner, env.as_mut(), &opts).unwrap();
    let styles: Vec<Option<f64>> = s.points.iter().map(|p| p.achieved_style).collect();
    assert!(s.shape.monotone, "{styles:?}: {}", eval::sweep::describe_shape(&s.shape));
}
