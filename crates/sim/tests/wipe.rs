//! The wiping scene against the robot description, the physics and the demonstrator's contract.

use sim::{wipe_style, Env, SimError, WipeDemoConfig, WipeDemonstrator, WipeEnv, WipeSceneConfig, TABLE_TOP};
use sim::{HOME_JOINTS_DEG, WIPE_ORIENTATION};

fn env() -> WipeEnv {
    WipeEnv::new(WipeSceneConfig::default()).expect("the default scene compiles")
}

#[test]
fn home_pose_matches_the_reference_forward_kinematics() {
    // The reference's own FK check puts the home grasp frame at about (1.433, 0.102, 1.001) m,
    // tool axis straight down.
    let mut env = env();
    let (pos, rot) = env.grasp_pose(&HOME_JOINTS_DEG.map(f64::to_radians));
    for (got, want) in pos.iter().zip([1.433, 0.102, 1.001]) {
        assert!((got - want).abs() < 1e-3, "grasp frame {pos:?}");
    }
    assert!((rot[8] + 1.0).abs() < 1e-9, "tool z points down: {rot:?}");
}

#[test]
fn inverse_kinematics_reaches_the_wiping_workspace() {
    let mut env = env();
    let mut q = WipeEnv::ready_joints();
    for (x, h) in [(0.10, 0.20), (0.10, 0.05), (0.35, 0.05), (0.35, 0.15)] {
        let target = [x, 0.0, TABLE_TOP + h];
        q = env.solve_ik(&q, target).expect("reachable");
        let (pos, rot) = env.grasp_pose(&q);
        for k in 0..3 {
            assert!((pos[k] - target[k]).abs() < 1e-5, "{pos:?} vs {target:?}");
        }
        for k in 0..9 {
            assert!((rot[k] - WIPE_ORIENTATION[k]).abs() < 1e-5);
        }
    }
    assert!(matches!(env.solve_ik(&q, [-0.8, 0.0, TABLE_TOP + 0.05]), Err(SimError::Unreachable { .. })));
}

#[test]
fn hanging_cloth_weighs_on_the_pad_and_nothing_presses() {
    // Held well above the table, the pad carries the free part of the cloth: 20 of 25 vertices.
    let mut env = env();
    let obs = env.reset(0).unwrap();
    let free_mass = 0.1 * 20.0 / 25.0;
    let weight = free_mass * 9.81;
    assert!((obs.tactile[1] - weight).abs() < 0.03 * weight, "shear along the tool {:?}", obs.tactile);
    assert!(obs.tactile[0].abs() < 0.02, "no drag, no normal force: {:?}", obs.tactile);
    assert!(obs.tactile[2].abs() < 0.02, "{:?}", obs.tactile);
}

#[test]
fn same_seed_gives_bit_identical_demonstrations() {
    let demo = WipeDemonstrator::new(WipeDemoConfig { heights: vec![0.05], per_style: 2, ..Default::default() });
    let a = demo.generate(&WipeSceneConfig::default(), 11, |_, _| {}).unwrap();
    let b = demo.generate(&WipeSceneConfig::default(), 11, |_, _| {}).unwrap();
    assert_eq!(a.len(), 2);
    for (x, y) in a.iter().zip(&b) {
        let bits = |r: &sim::Recording| -> Vec<u64> {
            r.states.iter().chain(&r.tactile).chain(&r.commands).flatten().map(|v| v.to_bits()).collect()
        };
        assert_eq!(bits(x), bits(y));
    }
    assert_ne!(a[0].states, a[1].states, "different episodes differ (height noise)");
    let c = demo.generate(&WipeSceneConfig::default(), 12, |_, _| {}).unwrap();
    assert_ne!(a[0].states, c[0].states, "another seed gives other demonstrations");
}

#[test]
fn demonstrations_follow_the_requested_height_and_shape() {
    let cfg = WipeDemoConfig { heights: vec![0.05, 0.15], per_style: 1, height_noise: 0.0, ..Default::default() };
    let recs = WipeDemonstrator::new(cfg).generate(&WipeSceneConfig::default(), 3, |_, _| {}).unwrap();
    for r in &recs {
        assert!((r.style_measured - r.style_value).abs() < 0.004, "{} vs {}", r.style_measured, r.style_value);
        assert!((55..=90).contains(&r.len()), "length {}", r.len());
        let x0 = r.grasp_pos[0][0];
        let x1 = r.grasp_pos[r.len() - 1][0];
        assert!((x1 - x0 - 0.25).abs() < 0.01, "sweeps 0.25 m along x: {x0} → {x1}");
        assert_eq!(r.states[0].len(), 7);
        assert_eq!(r.tactile[0].len(), 3);
        let actions = r.actions();
        assert!(actions.last().unwrap().iter().all(|&v| v == 0.0));
    }
}

#[test]
fn mean_tactile_normal_force_falls_as_the_wiping_height_rises() {
    let cfg = WipeDemoConfig { per_style: 3, ..Default::default() };
    let demo = WipeDemonstrator::new(cfg.clone());
    let recs = demo.generate(&WipeSceneConfig::default(), 5, |_, _| {}).unwrap();
    let means: Vec<f64> = cfg
        .heights
        .iter()
        .map(|h| {
            let per: Vec<f64> = recs
                .iter()
                .filter(|r| r.style_value == *h)
                .map(|r| {
                    let x0 = r.grasp_pos[0][0];
                    let sweep: Vec<f64> =
                        (0..r.len()).filter(|&t| r.grasp_pos[t][0] - x0 >= 0.01).map(|t| r.tactile[t][0]).collect();
                    sweep.iter().sum::<f64>() / sweep.len() as f64
                })
                .collect();
            per.iter().sum::<f64>() / per.len() as f64
        })
        .collect();
    for w in means.windows(2) {
        assert!(w[0] > w[1], "normal force must fall with height: {means:?}");
    }
    assert!(means[0] > 0.1, "firm wiping presses with more than 0.1 N: {means:?}");
    assert!(means[4] < 0.05, "the lightest style barely touches: {means:?}");
}

#[test]
fn bad_commands_are_rejected_or_limited_before_the_physics() {
    let mut env = env();
    env.reset(0).unwrap();
    let hold = env.hold_command();
    let mut bad = hold.clone();
    bad[2] = f64::NAN;
    assert!(matches!(env.step(&bad), Err(SimError::NonFiniteCommand { index: 2, .. })));
    assert!(matches!(env.step(&hold[..6]), Err(SimError::CommandDimension { expected: 7, got: 6, .. })));
    // A jump of 2 rad is limited to what 3.15 rad/s allows in one 50 ms step.
    let before = env.last_command().to_vec();
    let mut jump = before.clone();
    jump[0] -= 2.0;
    env.step(&jump).unwrap();
    let applied = before[0] - env.last_command()[0];
    assert!((applied - 3.15 * env.control_dt()).abs() < 1e-9, "applied {applied}");
}

#[test]
fn style_measure_uses_only_the_sweep() {
    let t = TABLE_TOP;
    let path = [[0.10, 0.0, t + 0.20], [0.10, 0.0, t + 0.06], [0.12, 0.0, t + 0.05], [0.30, 0.0, t + 0.07]];
    let s = wipe_style(&path, 0.10, 0.01).unwrap();
    assert!((s - 0.06).abs() < 1e-12);
    assert_eq!(wipe_style(&path[..2], 0.10, 0.01), None);
}

#[test]
fn invalid_scene_config_is_a_clear_error() {
    let cfg = WipeSceneConfig { cloth_mass: -1.0, ..Default::default() };
    let err = WipeEnv::new(cfg).err().expect("rejected").to_string();
    assert!(err.contains("cloth_mass"), "{err}");
    for bad in [-0.01, f64::NAN] {
        let err = WipeEnv::new(WipeSceneConfig { start_noise: bad, ..Default::default() }).err().expect("rejected");
        assert!(err.to_string().contains("start_noise"), "{err}");
    }
}

#[test]
fn the_env_measures_the_style_of_its_own_episode() {
    let mut e = env();
    e.reset(1).unwrap();
    assert_eq!(e.episode_style(), None, "no sweep yet");
    let demo = WipeDemonstrator::new(WipeDemoConfig { height_noise: 0.0, ..Default::default() });
    let rec = demo.demonstrate(&mut e, 0.1, 1).unwrap();
    let style = e.episode_style().expect("the demonstration swept");
    assert!((style - 0.1).abs() < 0.005, "{style}");
    let x0 = rec.grasp_pos[0][0];
    assert_eq!(Some(style), wipe_style(&rec.grasp_pos, x0, sim::SWEEP_THRESHOLD));
    e.reset(2).unwrap();
    assert_eq!(e.episode_style(), None, "reset starts a new episode");
}
