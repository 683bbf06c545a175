//! Wiping demonstrations over two styles at once: height × sweep speed.

use sim::{wipe_speed, Env, WipeDemoConfig, WipeDemonstrator, WipeEnv, WipeSceneConfig, SWEEP_THRESHOLD};

#[test]
fn a_height_by_speed_grid_records_both_axes_and_each_follows_its_own_request() {
    let cfg = WipeDemoConfig {
        heights: vec![0.05, 0.15],
        speeds: vec![0.05, 0.15],
        per_style: 1,
        height_noise: 0.0,
        ..Default::default()
    };
    let demo = WipeDemonstrator::new(cfg);
    assert_eq!(demo.total(), 4);
    let recs = demo.generate(&WipeSceneConfig::default(), 3, |_, _| {}).expect("demonstrations");
    assert_eq!(recs.len(), 4);
    let cells: Vec<(f64, f64)> = recs.iter().map(|r| (r.axes[0].value, r.axes[1].value)).collect();
    assert_eq!(cells, vec![(0.05, 0.05), (0.05, 0.15), (0.15, 0.05), (0.15, 0.15)], "heights outermost");
    for r in &recs {
        let [h, v] = [&r.axes[0], &r.axes[1]];
        assert_eq!(
            (h.name.as_str(), h.unit.as_str(), v.name.as_str(), v.unit.as_str()),
            ("height", "m", "speed", "m/s")
        );
        assert_eq!(r.style_value, h.value, "the first axis is the one style_value holds");
        assert_eq!(r.style_measured, h.measured);
        assert!(r.style_label.contains(&h.label) && r.style_label.contains(&v.label), "{}", r.style_label);
        assert!((h.measured - h.value).abs() < 0.004, "height {} asked {}", h.measured, h.value);
        assert!((v.measured - v.value).abs() < 0.1 * v.value, "speed {} m/s asked {}", v.measured, v.value);
        let x0 = r.grasp_pos[0][0];
        let again = wipe_speed(&r.grasp_pos, x0, SWEEP_THRESHOLD, 1.0 / r.fps).expect("swept");
        assert!((again - v.measured).abs() < 1e-9, "the recorded speed is the measure's: {again} vs {}", v.measured);
    }
    // The speed leaves the height where it was, and a slower sweep takes longer.
    for pair in recs.chunks(2) {
        let (slow, fast) = (&pair[0], &pair[1]);
        assert!((slow.axes[0].measured - fast.axes[0].measured).abs() < 0.004, "height moved with the speed");
        assert!(slow.len() > fast.len() + 40, "{} vs {} frames", slow.len(), fast.len());
    }
}

#[test]
fn the_environment_measures_each_axis_of_the_episode_it_ran() {
    let demo = WipeDemonstrator::new(WipeDemoConfig { speeds: vec![0.05], ..Default::default() });
    let mut env = WipeEnv::new(WipeSceneConfig::default()).expect("scene");
    for (h, v) in [(0.06, 0.07), (0.14, 0.13)] {
        let rec = demo.demonstrate_styles(&mut env, h, Some(v), 5).expect("demonstration");
        for axis in &rec.axes {
            let m = env.episode_axis_style(&axis.name).expect("measured");
            assert!(
                (m - axis.measured).abs() < 0.02 * axis.measured,
                "{}: env {m} vs demo {}",
                axis.name,
                axis.measured
            );
        }
        assert_eq!(env.episode_axis_style("height"), env.episode_style());
        assert_eq!(env.episode_axis_style("tempo"), None, "an axis the scene does not know");
    }
}

#[test]
fn one_style_demonstrations_have_no_axes_and_bad_speeds_are_clear_errors() {
    let one = WipeDemoConfig { heights: vec![0.1], per_style: 1, ..Default::default() };
    let recs = WipeDemonstrator::new(one.clone()).generate(&WipeSceneConfig::default(), 0, |_, _| {}).expect("demo");
    assert!(recs[0].axes.is_empty());
    for (speeds, noise) in [(vec![0.1, -0.1], 0.0), (vec![0.1, f64::NAN], 0.0), (vec![0.05], 0.05), (vec![0.1], -0.01)]
    {
        let bad = WipeDemoConfig { speeds: speeds.clone(), speed_noise: noise, ..one.clone() };
        let err = WipeDemonstrator::new(bad).generate(&WipeSceneConfig::default(), 0, |_, _| {});
        let msg = err.expect_err("a bad speed is refused").to_string();
        assert!(msg.contains("speed"), "{speeds:?} ± {noise}: {msg}");
    }
}

#[test]
fn the_speed_measure_of_a_steady_stroke_is_its_speed() {
    // 0.01 m per frame at 10 frames per second, then a stop: 0.1 m/s.
    let mut p: Vec<[f64; 3]> = (0..30).map(|k| [0.4 + 0.01 * k as f64, 0.0, 0.1]).collect();
    p.extend(std::iter::repeat_n([0.69, 0.0, 0.1], 20));
    let v = wipe_speed(&p, 0.4, 0.01, 0.1).expect("swept");
    assert!((v - 0.1).abs() < 1e-9, "{v}");
    assert_eq!(wipe_speed(&p[..1], 0.4, 0.01, 0.1), None, "never sweeps");
    assert_eq!(wipe_speed(&[[0.5, 0.0, 0.1]], 0.4, 0.01, 0.1), None, "one sweeping frame");
}

#[test]
fn a_zero_or_nan_descent_speed_is_a_clear_error_not_an_endless_move() {
    for speed in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        let cfg = WipeDemoConfig { heights: vec![0.1], per_style: 1, speed, ..Default::default() };
        let err = WipeDemonstrator::new(cfg).generate(&WipeSceneConfig::default(), 0, |_, _| {});
        let msg = err.expect_err("a bad speed is refused").to_string();
        assert!(msg.contains("speed") && msg.contains("positive"), "{speed}: {msg}");
    }
}

#[test]
fn the_speed_measure_ends_where_the_stroke_ends_not_at_a_twitch_after_it() {
    // 20 frames still, a 0.25 m stroke at 0.125 m/s (0.00625 m per 0.05 s frame), then 80 frames
    // at rest with ±3 mm jitter whose largest excursion comes last.
    let dt = 0.05;
    let mut track: Vec<[f64; 3]> = vec![[0.1, 0.0, 0.2]; 20];
    for k in 1..=40 {
        track.push([0.1 + 0.00625 * k as f64, 0.0, 0.2]);
    }
    let end = 0.35;
    for k in 0..80 {
        let jitter = if k == 75 { 0.003 } else { 0.002 * ((k as f64) * 0.7).sin() };
        track.push([end + jitter, 0.0, 0.2]);
    }
    let v = wipe_speed(&track, 0.1, SWEEP_THRESHOLD, dt).expect("swept");
    assert!((v - 0.125).abs() < 0.01, "the stroke's speed, not its wait: {v} m/s");
    // A drift of 1.5 cm over the four seconds at rest (a policy's, seen at 3 mm/s) is not.
    let mut drift = track[..60].to_vec();
    drift.extend((1..=80).map(|k| [end + 0.015 * k as f64 / 80.0, 0.0, 0.2]));
    let drifting = wipe_speed(&drift, 0.1, SWEEP_THRESHOLD, dt).expect("swept");
    assert!((drifting - 0.125).abs() < 0.01, "the stroke's speed, not its drift: {drifting} m/s");
    // A slow creep that covers real distance after a pause is part of the sweep.
    let mut creep = track[..60].to_vec();
    creep.extend((1..=40).map(|k| [end + 0.001 * k as f64, 0.0, 0.2]));
    let slower = wipe_speed(&creep, 0.1, SWEEP_THRESHOLD, dt).expect("swept");
    assert!(slower < 0.9 * v, "{slower} vs {v}");
    // Nothing that is not a sweep has a speed.
    assert_eq!(wipe_speed(&track[..20], 0.1, SWEEP_THRESHOLD, dt), None, "never left the start");
    assert_eq!(wipe_speed(&track, 0.1, SWEEP_THRESHOLD, 0.0), None, "no time step");
    assert_eq!(wipe_speed(&track[..23], 0.1, SWEEP_THRESHOLD, dt), None, "no further than its first sweeping frame");
}
