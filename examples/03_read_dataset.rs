//! Reads a dataset made by `pileseg generate`, validating every scene, and prints what a
//! training loop would use: `cargo run --release --example 03_read_dataset -- DIR`.

use pileseg::data::seeds::{interior_clicks, sample_click};
use pileseg::data::Dataset;
use rand::SeedableRng;

fn main() -> pileseg::Result<()> {
    let root = std::env::args().nth(1).unwrap_or_else(|| "data".into());
    let dataset = Dataset::open(&root)?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(0);
    let (mut objects, mut graspable, mut valid, mut pixels) = (0, 0, 0usize, 0usize);
    for k in 0..dataset.len() {
        let scene = dataset.scene(k)?; // validated: sizes, labels vs scene.json, edges
        objects += scene.meta.objects.len();
        graspable += scene.meta.graspable().count();
        valid += scene.depth.data.iter().filter(|&&d| d != 0).count();
        pixels += scene.depth.data.len();
        let _click = sample_click(&scene, 3.0, &mut rng);
        let _centres = interior_clicks(&scene);
    }
    println!(
        "{} scenes valid: {objects} objects, {graspable} graspable ({:.1} per scene), {:.1}% valid SGM depth",
        dataset.len(),
        graspable as f64 / dataset.len().max(1) as f64,
        100.0 * valid as f64 / pixels.max(1) as f64
    );
    Ok(())
}
