//! Generates a dataset for FCN-DOL training until `pileseg generate` lands:
//! `cargo run --release --example model_dataset -- OUT SCENES SEED [multi|mono] [WIDTH HEIGHT]`.
//! Scene `i` uses seed `mix_seed(SEED, i)`; complete scenes are skipped, so a killed run
//! continues where it stopped.

use pileseg::data::scene::mix_seed;
use pileseg::data::{folder, GeneratorConfig, SceneGenerator, SceneKind};
use std::path::PathBuf;

fn main() -> pileseg::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage =
        || pileseg::Error::invalid("usage", "model_dataset OUT SCENES SEED [multi|mono] [WIDTH HEIGHT]");
    let out = PathBuf::from(args.first().ok_or_else(usage)?);
    let scenes: u64 = args.get(1).and_then(|s| s.parse().ok()).ok_or_else(usage)?;
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).ok_or_else(usage)?;
    let kind: SceneKind = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(SceneKind::Multi);
    let width = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(320);
    let height = args.get(5).and_then(|s| s.parse().ok()).unwrap_or(240);
    let objects = if kind == SceneKind::Mono { [1, 1] } else { [10, 20] };
    let config = GeneratorConfig { width, height, kind, objects, ..GeneratorConfig::default() };
    let generator = SceneGenerator::new(&config)?;
    for i in 0..scenes {
        let dir = folder::scene_dir(&out, i);
        if folder::is_complete(&dir) {
            continue;
        }
        let start = std::time::Instant::now();
        let (scene, _) = generator.generate(mix_seed(seed, i))?;
        folder::write_scene(&dir, &scene)?;
        println!(
            "{} {:.1} s, {} graspable",
            dir.display(),
            start.elapsed().as_secs_f64(),
            scene.meta.graspable().count()
        );
    }
    Ok(())
}
