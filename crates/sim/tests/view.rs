//! What a drawing of a scene gets (`Env::view`, `Env::cloth_edges`): the arm as a rigid chain
//! ending at the grasp, the whole cloth with a connected edge list, the folding partner, the table
//! and the taxel grid.

use sim::{Env, FoldEnv, FoldSceneConfig, SceneView, WipeEnv, WipeSceneConfig};

fn spacing(v: &SceneView) -> Vec<f64> {
    v.arm.windows(2).map(|w| (0..3).map(|k| (w[1][k] - w[0][k]).powi(2)).sum::<f64>().sqrt()).collect()
}

fn check(env: &mut dyn Env, vertices: usize) {
    let obs = env.reset(0).unwrap();
    let first = env.view();
    assert_eq!(first.arm.len(), 9, "8 links and the grasp");
    assert_eq!(*first.arm.last().unwrap(), obs.grasp_pos);
    assert_eq!(first.cloth.len(), vertices);
    let edges = env.cloth_edges();
    assert!(edges.len() >= vertices - 1, "{} edges for {vertices} vertices", edges.len());
    let mut touched = vec![false; vertices];
    for [i, j] in &edges {
        assert!(*i < vertices && *j < vertices && i != j, "edge {i}-{j}");
        touched[*i] = true;
        touched[*j] = true;
    }
    assert!(touched.iter().all(|&t| t), "every cloth vertex is on an edge");
    // Move the arm: the grasp and the cloth follow, the base stays, the links keep their lengths.
    let mut command = env.last_command().to_vec();
    command[0] += 0.05;
    command[1] += 0.05;
    let mut obs = obs;
    for _ in 0..10 {
        obs = env.step(&command).unwrap();
    }
    let moved = env.view();
    assert_eq!(*moved.arm.last().unwrap(), obs.grasp_pos);
    assert_eq!(moved.arm[0], first.arm[0], "the base does not move");
    assert_ne!(moved.arm[8], first.arm[8], "the grasp moved");
    for (a, b) in spacing(&first).iter().zip(spacing(&moved)) {
        assert!((a - b).abs() < 1e-6, "a link changed length: {a} → {b}");
    }
    assert_ne!(moved.cloth, first.cloth, "the cloth moved with the gripper");
    assert!(moved.cloth.iter().flatten().all(|v| v.is_finite()));
}

#[test]
fn the_wiping_scene_shows_its_arm_and_cloth_along_the_sweep() {
    let config = WipeSceneConfig::default();
    let mut env = WipeEnv::new(config.clone()).unwrap();
    check(&mut env, (config.cloth_count * config.cloth_count) as usize);
    assert_eq!(env.side_axis(), 0);
    assert!(env.view().partners.is_empty());
    assert_eq!(env.table_top(), Some(sim::TABLE_TOP));
    assert_eq!(env.tactile_grid(), None, "three separate pad channels");
}

#[test]
fn the_folding_scene_shows_the_partner_holding_the_far_corner() {
    let config = FoldSceneConfig::default();
    let mut env = FoldEnv::new(config.clone()).unwrap();
    check(&mut env, config.cloth_count.iter().product::<u32>() as usize);
    assert_eq!(env.side_axis(), 1, "robot to partner runs along y");
    assert_eq!(env.table_top(), None);
    assert_eq!(env.tactile_grid(), Some([sim::TAXEL_ROWS, sim::TAXEL_COLS]));
    let v = env.view();
    assert_eq!(v.partners, vec![env.partner_pos()]);
    let corner = v.cloth[config.partner_vertex()];
    let gap = (0..3).map(|k| (corner[k] - v.partners[0][k]).powi(2)).sum::<f64>().sqrt();
    assert!(gap < 0.02, "the partner holds the far corner ({gap} m away)");
}
