//! Drop cost per catalogue type: 15 instances of one type dropped into the bin, with the
//! data generator's scenario; prints steps and wall time per type.

use pileseg::data::{GeneratorConfig, SceneGenerator};
use pileseg::sim::{run_drop, DropObject};
use rand::SeedableRng;

fn main() -> pileseg::Result<()> {
    let generator = SceneGenerator::new(&GeneratorConfig::default())?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    for (i, t) in generator.catalogue.types.iter().enumerate() {
        let objects: Vec<DropObject> = (0..15)
            .map(|_| {
                t.instantiate(i, &mut rng).map(|o| DropObject {
                    shape: o.shape,
                    density: 500.0,
                    friction: 0.5,
                    restitution: 0.1,
                })
            })
            .collect::<pileseg::Result<_>>()?;
        let start = std::time::Instant::now();
        let out = run_drop(&objects, &generator.scenario, 3)?;
        println!(
            "{:14} {:2} pieces: {:.2} s, {} steps, rest {}",
            t.name,
            t.shape.pieces().len(),
            start.elapsed().as_secs_f64(),
            out.stats.steps,
            out.stats.rest_reached
        );
    }
    Ok(())
}
