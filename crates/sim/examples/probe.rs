//! Prints per-height tactile means of a demonstration set (a development aid).
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let scene = sim::WipeSceneConfig::default();
    let seed: u64 = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(7);
    let demo = sim::WipeDemonstrator::new(sim::WipeDemoConfig::default());
    let t0 = std::time::Instant::now();
    let recs = demo.generate(&scene, seed, |_, _| {})?;
    for h in &demo.config.heights {
        let rs: Vec<_> = recs.iter().filter(|r| r.style_value == *h).collect();
        let sweep: Vec<f64> = rs
            .iter()
            .map(|r| {
                let x0 = r.grasp_pos[0][0];
                let sw: Vec<usize> = (0..r.len())
                    .filter(|&t| r.grasp_pos[t][0] - x0 >= 0.01)
                    .collect();
                sw.iter().map(|&t| r.tactile[t][0]).sum::<f64>() / sw.len() as f64
            })
            .collect();
        let ep: Vec<f64> = rs.iter().map(|r| r.mean_tactile(0)).collect();
        println!(
            "h {h:.3}: sweep normal mean {:.3} ep normal mean {:.3}  per-demo sweep {:.2?}",
            sweep.iter().sum::<f64>() / sweep.len() as f64,
            ep.iter().sum::<f64>() / ep.len() as f64,
            sweep
        );
    }
    println!(
        "{} demos in {:.2} s",
        recs.len(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
