//! Generators shared by the eval tests and `benches/eval.rs`: synthetic label maps and
//! contour maps, and proptest strategies. Every random choice comes from an explicit seed.

#![allow(dead_code, reason = "each test file uses part of the helpers")]

use pileseg::Raster;
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// A Voronoi partition with `cells` random sites; about a quarter of the cells are label 0.
pub fn voronoi_labels(width: usize, height: usize, cells: usize, seed: u64) -> Raster<u16> {
    let mut rng = StdRng::seed_from_u64(seed);
    let sites: Vec<(f64, f64, u16)> = (0..cells)
        .map(|k| {
            let label = if rng.random::<f64>() < 0.25 { 0 } else { k as u16 + 1 };
            (rng.random_range(0.0..width as f64), rng.random_range(0.0..height as f64), label)
        })
        .collect();
    let mut labels = Raster::filled(width, height, 0u16);
    for y in 0..height {
        for x in 0..width {
            let (fx, fy) = (x as f64, y as f64);
            let nearest = sites
                .iter()
                .min_by(|a, b| {
                    let da = (a.0 - fx).powi(2) + (a.1 - fy).powi(2);
                    let db = (b.0 - fx).powi(2) + (b.1 - fy).powi(2);
                    da.total_cmp(&db)
                })
                .unwrap();
            *labels.get_mut(x, y) = nearest.2;
        }
    }
    labels
}

/// Chamfer (3-4) distance in pixels to the nearest `true` pixel.
pub fn distance_to(mask: &Raster<bool>) -> Raster<f64> {
    let (w, h) = mask.size();
    let far = 1e9f64;
    let mut d = mask.map(|&b| if b { 0.0 } else { far });
    let steps = [(-1i64, -1i64, 4.0), (0, -1, 3.0), (1, -1, 4.0), (-1, 0, 3.0)];
    for pass in 0..2 {
        for yi in 0..h {
            for xi in 0..w {
                let (x, y) = if pass == 0 { (xi, yi) } else { (w - 1 - xi, h - 1 - yi) };
                let mut best: f64 = *d.get(x, y);
                for &(dx, dy, c) in &steps {
                    let (dx, dy) = if pass == 0 { (dx, dy) } else { (-dx, -dy) };
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    if d.contains(nx, ny) {
                        best = best.min(*d.get(nx as usize, ny as usize) + c);
                    }
                }
                *d.get_mut(x, y) = best;
            }
        }
    }
    d.map(|&v| v / 3.0)
}

/// A soft contour map like a network's: a Gaussian ridge of width `sigma` along
/// `contours`, shifted by `shift` pixels, with multiplicative and additive noise, quantized
/// to 8 bits (value / 255).
pub fn soft_contour_map(
    contours: &Raster<bool>,
    sigma: f64,
    noise: f64,
    shift: (i64, i64),
    seed: u64,
) -> Raster<f64> {
    let mut rng = StdRng::seed_from_u64(seed);
    let dist = distance_to(contours);
    let (w, h) = contours.size();
    let mut prob = Raster::filled(w, h, 0.0);
    for y in 0..h {
        for x in 0..w {
            let (sx, sy) =
                ((x as i64 - shift.0).clamp(0, w as i64 - 1), (y as i64 - shift.1).clamp(0, h as i64 - 1));
            let d = *dist.get(sx as usize, sy as usize);
            let ridge = (-d * d / (2.0 * sigma * sigma)).exp() * rng.random_range(0.6..1.0);
            let v = (ridge + noise * rng.random::<f64>()).clamp(0.0, 1.0);
            *prob.get_mut(x, y) = (v * 255.0).round() / 255.0;
        }
    }
    prob
}

/// The number of 8-connected components of the `true` pixels.
pub fn components8(mask: &Raster<bool>) -> usize {
    let (w, h) = mask.size();
    let mut seen = vec![false; w * h];
    let mut count = 0;
    for start in 0..w * h {
        if !mask.data[start] || seen[start] {
            continue;
        }
        count += 1;
        let mut stack = vec![start];
        seen[start] = true;
        while let Some(p) = stack.pop() {
            let (x, y) = ((p % w) as i64, (p / w) as i64);
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (nx, ny) = (x + dx, y + dy);
                    if mask.contains(nx, ny) {
                        let q = ny as usize * w + nx as usize;
                        if mask.data[q] && !seen[q] {
                            seen[q] = true;
                            stack.push(q);
                        }
                    }
                }
            }
        }
    }
    count
}

/// A random binary image of the given size range: random filled rectangles and lines.
pub fn binary_image(max_w: usize, max_h: usize) -> impl Strategy<Value = Raster<bool>> {
    (3..=max_w, 3..=max_h, any::<u64>()).prop_map(|(w, h, seed)| {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut r = Raster::filled(w, h, false);
        for _ in 0..rng.random_range(1..5) {
            let (x0, y0) = (rng.random_range(0..w), rng.random_range(0..h));
            let (x1, y1) = ((x0 + rng.random_range(0..w)).min(w), (y0 + rng.random_range(0..h)).min(h));
            for y in y0..y1.max(y0 + 1) {
                for x in x0..x1.max(x0 + 1) {
                    *r.get_mut(x, y) = true;
                }
            }
        }
        for p in r.data.iter_mut() {
            if rng.random::<f64>() < 0.05 {
                *p = !*p;
            }
        }
        r
    })
}
