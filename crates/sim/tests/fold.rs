//! The folding scene: kinematics, the partner, the taxels, the demonstrator and the style measure.

use sim::{fold_orientation, TAXEL_COLS, TAXEL_ROWS};
use sim::{
    fold_style, Env, FoldDemoConfig, FoldDemonstrator, FoldEnv, FoldSceneConfig, Recording, FOLD_TACTILE_WINDOW, TAXELS,
};

fn demos(per_style: usize, seed: u64) -> Vec<Recording> {
    let demo = FoldDemonstrator::new(FoldDemoConfig { per_style, ..Default::default() });
    demo.generate(&FoldSceneConfig::default(), seed, |_, _| {}).expect("the demonstrations run")
}

/// Mean taxel force (N) over the last frames of an episode.
fn end_taxel_mean(r: &Recording) -> f64 {
    let rows = &r.tactile[r.len() - FOLD_TACTILE_WINDOW..];
    rows.iter().flatten().sum::<f64>() / (rows.len() * TAXELS) as f64
}

#[test]
fn at_rest_the_taxels_carry_the_grip_and_the_partner_holds_the_far_corner() {
    let config = FoldSceneConfig::default();
    let mut env = FoldEnv::new(config.clone()).expect("the default scene compiles");
    let obs = env.reset(0).unwrap();
    let total: f64 = obs.tactile.iter().sum();
    // The grip spring presses the clamp with 1 N; the slack cloth adds little.
    assert!((total - config.grip_force).abs() < 0.3 * config.grip_force, "taxel sum {total} N: {:?}", obs.tactile);
    assert!(obs.tactile.iter().all(|&f| f > 0.0), "every taxel touches the clamp: {:?}", obs.tactile);
    let corner = env.view().cloth[config.partner_vertex()];
    let partner = env.partner_pos();
    let gap =
        ((corner[0] - partner[0]).powi(2) + (corner[1] - partner[1]).powi(2) + (corner[2] - partner[2]).powi(2)).sqrt();
    assert!(gap < 0.003, "the partner holds the corner: {gap} m");
    assert_eq!(partner, config.partner_start(config.start));
    assert!(env.episode_style().is_none(), "no style before the first step");
    // The rotation phase leaves the grasp in place and turns finger1 toward the partner.
    let mut q = env.arm_joints();
    for i in 1..=25 {
        q = env.solve_ik(&q, config.start, &fold_orientation(std::f64::consts::FRAC_PI_2 * i as f64 / 25.0)).unwrap();
        let mut c = q.to_vec();
        c.push(config.grip_opening);
        env.step(&c).unwrap();
    }
    let (_, rot) = env.grasp_pose(&env.arm_joints());
    // Row-major: the gripper x axis (the closing direction, finger1 at −x) is the first column.
    assert!(rot[0].abs() < 0.05 && (rot[3] - 1.0).abs() < 0.01, "fingers close along world y: {rot:?}");
    assert_eq!(env.partner_pos(), config.partner_start(config.start), "the partner waits during the rotation");
    assert!(env.step(&[f64::NAN; 7]).is_err(), "a NaN command is refused");
    assert!(env.step(&[0.0; 6]).is_err(), "a short command is refused");
}

#[test]
fn the_style_measure_puts_the_three_aims_at_zero_half_and_one() {
    let config = FoldSceneConfig::default();
    let anchors = config.anchor_ratios();
    println!("separation ratios aimed for: {anchors:?}");
    assert!(anchors[0] < 0.8 && anchors[2] > 1.0, "loose sags, tight stretches: {anchors:?}");
    for (a, level) in anchors.iter().zip([0.0, 0.5, 1.0]) {
        assert!((fold_style(*a, anchors) - level).abs() < 1e-12);
    }
    assert!(fold_style(anchors[2] + 0.05, anchors) > 1.0, "extrapolated beyond the tightest");
    assert!(fold_style(anchors[0] - 0.05, anchors) < 0.0);
    let bad =
        FoldSceneConfig { style_offsets: [[0.0, -0.2, -0.28], [0.0, -0.3, -0.28], [0.0, -0.35, -0.28]], ..config };
    assert!(FoldEnv::new(bad).is_err(), "offsets whose separations shrink with tightness are refused");
    let err = FoldEnv::new(FoldSceneConfig { start_noise: -0.01, ..config }).err().expect("rejected");
    assert!(err.to_string().contains("start_noise"), "{err}");
}

#[test]
fn same_seed_gives_bit_identical_fold_demonstrations() {
    let a = demos(1, 21);
    let b = demos(1, 21);
    let bits = |r: &Recording| -> Vec<u64> {
        r.states.iter().chain(&r.tactile).chain(&r.commands).flatten().map(|v| v.to_bits()).collect()
    };
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(bits(x), bits(y));
        assert_eq!(x.style_measured.to_bits(), y.style_measured.to_bits());
    }
    let c = demos(1, 22);
    assert_ne!(a[0].states, c[0].states, "another seed gives other demonstrations");
    assert_eq!(TAXEL_ROWS * TAXEL_COLS, a[0].tactile_names.len());
}

#[test]
fn demonstrations_separate_the_three_tightness_levels_and_press_harder_when_tight() {
    let recs = demos(3, 5);
    assert_eq!(recs.len(), 9);
    let mut by_level: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
    for r in &recs {
        assert_eq!(r.len(), 76, "25 rotation + 50 translation steps + the final frame");
        assert_eq!(r.tactile[0].len(), TAXELS);
        assert!(r.tactile.iter().flatten().all(|v| v.is_finite() && *v >= 0.0), "normal forces are non-negative");
        match by_level.iter_mut().find(|(l, _, _)| *l == r.style_value) {
            Some((_, s, t)) => {
                s.push(r.style_measured);
                t.push(end_taxel_mean(r));
            }
            None => by_level.push((r.style_value, vec![r.style_measured], vec![end_taxel_mean(r)])),
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    for (level, styles, taxels) in &by_level {
        println!("level {level}: measured {styles:?}, end taxel mean {taxels:?}");
        for s in styles {
            assert!((s - level).abs() < 0.15, "level {level}: measured {s}");
        }
    }
    // Every demonstration of a level is closer to its own level than to any other.
    for w in by_level.windows(2) {
        let hi_of_lower = w[0].1.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let lo_of_upper = w[1].1.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(hi_of_lower < lo_of_upper, "levels {} and {} overlap", w[0].0, w[1].0);
    }
    let forces: Vec<f64> = by_level.iter().map(|(_, _, t)| mean(t)).collect();
    assert!(forces[0] < forces[1] && forces[1] < forces[2], "mean taxel force rises with tightness: {forces:?}");
}

#[test]
fn resets_depend_on_the_seed_exactly_when_the_scene_says_so() {
    // Evaluation repeats a rollout per seed only when `reset_depends_on_seed` says the seed matters.
    for noise in [0.0, 0.01] {
        let mut fold =
            FoldEnv::new(FoldSceneConfig { start_noise: noise, settle_steps: 50, ..Default::default() }).unwrap();
        let mut wipe =
            sim::WipeEnv::new(sim::WipeSceneConfig { start_noise: noise, settle_steps: 50, ..Default::default() })
                .unwrap();
        for env in [&mut fold as &mut dyn Env, &mut wipe as &mut dyn Env] {
            let a = env.reset(1).unwrap();
            let b = env.reset(2).unwrap();
            let again = env.reset(1).unwrap();
            assert_eq!(a, again, "the same seed gives the same start");
            assert_eq!(env.reset_depends_on_seed(), a != b, "{:?} with start noise {noise}", env.task());
        }
    }
}

#[test]
fn a_restored_settled_reset_continues_exactly_as_a_simulated_one() {
    // Both scenes, with and without reusing the settled state: the episodes that follow a reset
    // are bit-identical, the first reset and every later one (which restores the snapshot).
    fn episode(env: &mut dyn Env, seed: u64) -> Vec<sim::Observation> {
        let mut obs = vec![env.reset(seed).unwrap()];
        for k in 0..8 {
            let mut command = env.last_command().to_vec();
            command[0] += 0.002 * k as f64;
            command[3] -= 0.003 * k as f64;
            obs.push(env.step(&command).unwrap());
        }
        obs
    }
    let fold = |reuse| FoldEnv::new(FoldSceneConfig { settle_steps: 200, reuse_settled: reuse, ..Default::default() });
    let wipe = |reuse| {
        sim::WipeEnv::new(sim::WipeSceneConfig { settle_steps: 200, reuse_settled: reuse, ..Default::default() })
    };
    let (mut f_fresh, mut f_reused) = (fold(false).unwrap(), fold(true).unwrap());
    let (mut w_fresh, mut w_reused) = (wipe(false).unwrap(), wipe(true).unwrap());
    let pairs: [(&mut dyn Env, &mut dyn Env); 2] = [(&mut f_fresh, &mut f_reused), (&mut w_fresh, &mut w_reused)];
    for (fresh, reused) in pairs {
        let reference = episode(fresh, 0);
        for seed in [0, 3, 0] {
            assert_eq!(episode(reused, seed), reference, "{:?}, seed {seed}", fresh.task());
            assert_eq!(episode(fresh, seed), reference, "{:?} simulated again", fresh.task());
        }
        assert_eq!(reused.episode_style(), fresh.episode_style());
    }
}
