//! The drop stage of the `generate/scene_640x480` bench scenes alone (30 catalogue
//! objects, seeds 1, 2, 3, 4, 0 as the bench cycles them; an argument picks one): per scene the wall time, steps,
//! whether the pile rested, bodies outside the bin, the deepest penetration and the
//! final state hash (for determinism checks).

use pileseg::data::{mix_seed, GeneratorConfig, SceneGenerator};
use pileseg::sim::{run_drop, DropObject};

fn main() -> pileseg::Result<()> {
    let config = GeneratorConfig { objects: [30, 30], ..GeneratorConfig::default() };
    let generator = SceneGenerator::new(&config)?;
    // An optional argument picks one seed (for profiling).
    let only: Option<u64> = std::env::args().nth(1).and_then(|a| a.parse().ok());
    for seed in [1u64, 2, 3, 4, 0].into_iter().filter(|s| only.is_none_or(|o| o == *s)) {
        let instances = generator.draw_objects(seed)?;
        let drops: Vec<DropObject> = instances
            .iter()
            .map(|o| DropObject {
                shape: o.shape.clone(),
                density: config.density_kg_m3,
                friction: config.friction,
                restitution: config.restitution,
            })
            .collect();
        let start = std::time::Instant::now();
        let out = run_drop(&drops, &generator.scenario, mix_seed(seed, 2))?;
        println!(
            "seed {seed}: {:.2} s, {} steps, rest {}, outside {}, max penetration {:.3} mm, hash {:016x}",
            start.elapsed().as_secs_f64(),
            out.stats.steps,
            out.stats.rest_reached,
            out.stats.bodies_outside,
            out.stats.max_penetration * 1e3,
            out.state_hash
        );
        for (b, o) in out.bodies.iter().zip(&instances) {
            if !b.resting {
                println!("  still moving: {} (sleeping {}, inside {})", o.name, b.sleeping, b.inside_bin);
            }
        }
    }
    Ok(())
}
