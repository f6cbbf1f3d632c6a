//! Click seeds for training and evaluation: the most interior pixel of an instance mask
//! (the centroid-like click a person would make, by the distance transform of
//! [`super::distance`]) and random interior clicks on graspable instances.

pub use super::distance::distance_transform;
use super::Scene;
use crate::Raster;
use rand::Rng;

/// The most interior pixel `(x, y)` of `mask` (largest [`distance_transform`], first in
/// row-major order on ties), or `None` for an empty mask.
pub fn most_interior_pixel(mask: &Raster<u8>) -> Option<(usize, usize)> {
    let dt = distance_transform(mask);
    let (mut best, mut at) = (0.0f32, None);
    for (i, &d) in dt.data.iter().enumerate() {
        if d > best {
            best = d;
            at = Some((i % mask.width, i / mask.width));
        }
    }
    at
}

/// A random pixel of `mask` at least `min_margin_px` from its outside (or, if no pixel is
/// that deep, at least half the deepest pixel's distance), `None` for an empty mask.
pub fn random_interior_pixel(
    mask: &Raster<u8>,
    min_margin_px: f32,
    rng: &mut impl Rng,
) -> Option<(usize, usize)> {
    let dt = distance_transform(mask);
    let deepest = dt.data.iter().copied().fold(0.0f32, f32::max);
    if deepest <= 0.0 {
        return None;
    }
    let margin = if deepest >= min_margin_px { min_margin_px } else { deepest * 0.5 }.max(f32::MIN_POSITIVE);
    let candidates: Vec<usize> = (0..dt.data.len()).filter(|&i| dt.data[i] >= margin).collect();
    let i = candidates[rng.random_range(0..candidates.len())];
    Some((i % mask.width, i / mask.width))
}

/// A training click: a graspable instance id of `scene` drawn uniformly, and a random
/// interior pixel of it ([`random_interior_pixel`]); `None` if nothing is graspable.
pub fn sample_click(scene: &Scene, min_margin_px: f32, rng: &mut impl Rng) -> Option<(u16, (usize, usize))> {
    let ids: Vec<u16> = scene.meta.graspable().map(|o| o.id).collect();
    if ids.is_empty() {
        return None;
    }
    let id = ids[rng.random_range(0..ids.len())];
    random_interior_pixel(&scene.mask(id), min_margin_px, rng).map(|p| (id, p))
}

/// The most interior pixel of every graspable instance of `scene`, by id (the
/// `--seeds centroid` clicks of `eval model`).
pub fn interior_clicks(scene: &Scene) -> Vec<(u16, (usize, usize))> {
    scene.meta.graspable().filter_map(|o| most_interior_pixel(&scene.mask(o.id)).map(|p| (o.id, p))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::SeedableRng;

    fn brute(mask: &Raster<u8>) -> Vec<f32> {
        let (w, h) = (mask.width as i64, mask.height as i64);
        let outside =
            |x: i64, y: i64| x < 0 || y < 0 || x >= w || y >= h || *mask.get(x as usize, y as usize) == 0;
        let mut out = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let mut best = f64::INFINITY;
                for oy in -1..=h {
                    for ox in -1..=w {
                        if outside(ox, oy) {
                            best = best.min((((ox - x).pow(2) + (oy - y).pow(2)) as f64).sqrt());
                        }
                    }
                }
                out.push(if outside(x, y) { 0.0 } else { best as f32 });
            }
        }
        out
    }

    proptest! {
        #[test]
        fn distance_transform_equals_brute_force(w in 1usize..12, h in 1usize..12, bits in proptest::collection::vec(0u8..4, 144)) {
            let mask = Raster::from_vec(w, h, bits[..w * h].iter().map(|&b| u8::from(b > 0)).collect()).unwrap();
            let dt = distance_transform(&mask);
            for (a, b) in dt.data.iter().zip(brute(&mask)) {
                prop_assert!((a - b).abs() < 1e-5, "{a} vs {b}");
            }
        }
    }

    #[test]
    fn the_most_interior_pixel_of_a_rectangle_is_its_centre_and_random_ones_are_deep() {
        let mut mask = Raster::filled(30, 20, 0u8);
        for y in 5..16 {
            for x in 3..24 {
                *mask.get_mut(x, y) = 1;
            }
        }
        assert_eq!(most_interior_pixel(&mask), Some((8, 10)));
        let dt = distance_transform(&mask);
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        for _ in 0..50 {
            let (x, y) = random_interior_pixel(&mask, 4.0, &mut rng).unwrap();
            assert!(*dt.get(x, y) >= 4.0);
        }
        assert_eq!(most_interior_pixel(&Raster::filled(4, 4, 0u8)), None);
    }
}
