//! Click seeds for training and evaluation: the Euclidean distance transform of an
//! instance mask, the most interior pixel (the centroid-like click a person would make),
//! and random interior clicks on graspable instances.

use super::Scene;
use crate::Raster;
use rand::Rng;

/// One-dimensional squared distance transform (Felzenszwalb & Huttenlocher 2012):
/// `out[q] = min_p (q − p)² + f[p]`, the lower envelope of parabolas rooted at each `p`;
/// `v` holds the envelope's parabolas and `z` the boundaries between them. `f` is finite.
fn edt_1d(f: &[f64], out: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let mut k = 0;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        let mut s;
        loop {
            let p = v[k];
            s = ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q - p) as f64);
            if s <= z[k] {
                // The new parabola hides parabola k entirely (z[0] = -inf stops at k = 0).
                k -= 1;
            } else {
                break;
            }
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    k = 0;
    for (q, o) in out.iter_mut().enumerate().take(n) {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        *o = (q as f64 - v[k] as f64).powi(2) + f[v[k]];
    }
}

/// Euclidean distance (pixels) from each pixel of `mask` (nonzero = inside) to the nearest
/// pixel outside it; pixels beyond the image border count as outside, so a mask touching
/// the border gets distance 1 there. Outside pixels get 0.
pub fn distance_transform(mask: &Raster<u8>) -> Raster<f32> {
    let (w, h) = mask.size();
    // Pad by one background pixel on every side.
    let (pw, ph) = (w + 2, h + 2);
    // Inside pixels start "far": larger than any squared distance in the image.
    let far = ((pw * pw + ph * ph) as f64) * 4.0;
    let mut grid = vec![far; pw * ph];
    for y in 0..ph {
        for x in 0..pw {
            let inside = x >= 1 && y >= 1 && x <= w && y <= h && *mask.get(x - 1, y - 1) != 0;
            if !inside {
                grid[y * pw + x] = 0.0;
            }
        }
    }
    let n = pw.max(ph);
    let (mut f, mut out, mut v, mut z) = (vec![0.0; n], vec![0.0; n], vec![0usize; n], vec![0.0; n + 1]);
    for x in 0..pw {
        for y in 0..ph {
            f[y] = grid[y * pw + x];
        }
        edt_1d(&f[..ph], &mut out[..ph], &mut v, &mut z);
        for y in 0..ph {
            grid[y * pw + x] = out[y];
        }
    }
    for y in 0..ph {
        f[..pw].copy_from_slice(&grid[y * pw..(y + 1) * pw]);
        edt_1d(&f[..pw], &mut out[..pw], &mut v, &mut z);
        grid[y * pw..(y + 1) * pw].copy_from_slice(&out[..pw]);
    }
    let data = (0..w * h).map(|i| grid[(i / w + 1) * pw + i % w + 1].sqrt() as f32).collect();
    Raster { width: w, height: h, data }
}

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
