use sim::Env;
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scene = sim::WipeSceneConfig::default();
    let mut env = sim::WipeEnv::new(scene)?;
    let demo = sim::WipeDemonstrator::new(sim::WipeDemoConfig {
        height_noise: 0.0,
        ..Default::default()
    });
    for h in [0.05, 0.075, 0.1] {
        let obs = env.reset(1)?;
        let pts = demo.waypoints(&env, obs.grasp_pos, h);
        let mut q = env.arm_joints();
        for (i, p) in pts.iter().enumerate() {
            q = env.solve_ik(&q, *p)?;
            let mut c = q.to_vec();
            c.push(0.006);
            let o = env.step(&c)?;
            if i % 15 == 0 || i + 1 == pts.len() {
                let g = o.grasp_pos;
                let d = &env.data_flex();
                let rel: Vec<String> = d
                    .iter()
                    .map(|v| format!("({:.2},{:.2})", v[0] - g[0], v[2] - sim::TABLE_TOP))
                    .collect();
                println!(
                    "h {h} step {i} tactile {:.3?} cloth(dx,z) {}",
                    o.tactile,
                    rel.join(" ")
                );
            }
        }
    }
    Ok(())
}
