//! Generates one scene and prints its stage times: `cargo run --release --example
//! 02_generate_one -- [WIDTH HEIGHT OBJECTS SEED]`.

use pileseg::data::{GeneratorConfig, SceneGenerator};

fn main() -> pileseg::Result<()> {
    let args: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let (w, h, n, seed) = match args.as_slice() {
        [w, h, n, s] => (*w, *h, *n, *s as u64),
        _ => (640, 480, 30, 1),
    };
    let config = GeneratorConfig { objects: [n, n], ..GeneratorConfig::with_size(w, h) };
    let generator = SceneGenerator::new(&config)?;
    let start = std::time::Instant::now();
    let (scene, times) = generator.generate(seed)?;
    let total = start.elapsed().as_secs_f64();
    let graspable = scene.meta.graspable().count();
    let valid = scene.depth.data.iter().filter(|&&d| d != 0).count() as f64 / scene.depth.data.len() as f64;
    println!(
        "{w}x{h}, {n} objects: {total:.3} s (drop {:.3} s for {} steps / {:.2} simulated s, render {:.3}, sgm {:.3}, labels {:.3}); {graspable} graspable; {:.1}% valid depth",
        times.drop_s, times.drop_steps, times.simulated_s, times.render_s, times.sgm_s, times.labels_s, 100.0 * valid
    );
    let out = std::path::Path::new("target/generate_one");
    pileseg::data::write_scene(&out.join("scene_000000"), &scene)?;
    pileseg::data::preview::write_preview(&out.join("preview.png"), &scene)?;
    Ok(())
}
