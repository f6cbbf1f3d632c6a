//! Synthetic stand-in scenes for tests and examples: boxes dropped in depth order onto a
//! flat bin floor, seen from above (no physics, no stereo). Each box is an axis-aligned
//! rectangle with a gently tilted top; later boxes occlude earlier ones where they are
//! nearer. About 2 % of pixels are invalid, as SGM holes are.

use super::FcnDolConfig;
use super::TrainScene;
use crate::{Raster, Result};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Depth (metres) and labels of a `width × height` pile of `boxes` boxes from `seed`;
/// every box with at least 1 % of the pixels visible is graspable.
pub fn box_pile(
    width: usize,
    height: usize,
    boxes: usize,
    seed: u64,
) -> (Raster<f32>, Raster<u16>, Vec<u16>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let floor = 1.0f32;
    let mut depth = Raster::filled(width, height, floor);
    let mut labels = Raster::filled(width, height, 0u16);
    for id in 1..=boxes as u16 {
        let bw = rng.random_range(width / 8..width / 3);
        let bh = rng.random_range(height / 8..height / 3);
        let x0 = rng.random_range(0..width - bw);
        let y0 = rng.random_range(0..height - bh);
        let top = floor - rng.random_range(0.05f32..0.25);
        let (tx, ty) = (rng.random_range(-4e-4f32..4e-4), rng.random_range(-4e-4f32..4e-4));
        for y in y0..y0 + bh {
            for x in x0..x0 + bw {
                let d = top + tx * (x - x0) as f32 + ty * (y - y0) as f32;
                if d < *depth.get(x, y) {
                    *depth.get_mut(x, y) = d;
                    *labels.get_mut(x, y) = id;
                }
            }
        }
    }
    for d in depth.data.iter_mut() {
        if rng.random::<f32>() < 0.02 {
            *d = 0.0;
        } else {
            *d += rng.random_range(-1e-3f32..1e-3);
        }
    }
    let mut counts = vec![0usize; boxes + 1];
    labels.data.iter().for_each(|&l| counts[l as usize] += 1);
    let graspable = (1..=boxes as u16).filter(|&id| counts[id as usize] * 100 >= width * height).collect();
    (depth, labels, graspable)
}

/// `count` box piles (seeds `seed..seed + count`) as training scenes of `config`.
pub fn box_piles(count: usize, seed: u64, config: &FcnDolConfig) -> Result<Vec<TrainScene>> {
    (0..count as u64)
        .map(|i| {
            let (d, l, g) = box_pile(config.width, config.height, 6, seed + i);
            TrainScene::new(&d, &l, g, config)
        })
        .collect()
}
