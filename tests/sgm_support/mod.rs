//! Synthetic stereo scenes with exact ground truth, shared by the SGM tests and the
//! `sgm/640x480_d128` bench: textured planar layers (slanted or not) seen by a
//! rectified pair, the right image rendered by solving where each right pixel lands on
//! the front-most layer, so shifts (integer or fractional) and occlusions are exact.

#![allow(dead_code, reason = "each test file uses part of the support module")]

use pileseg::Raster;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// A smooth random-dot texture: one Gaussian dot per `cell × cell` cell, jittered, with a
/// random sign and amplitude. Evaluated exactly at any real position.
pub struct DotTexture {
    cell: f64,
    sigma: f64,
    cols: usize,
    rows: usize,
    dots: Vec<(f64, f64, f64)>,
}

impl DotTexture {
    /// Dots covering `[-margin, width + margin] × [-margin, height + margin]`.
    pub fn new(width: f64, height: f64, seed: u64) -> Self {
        let (cell, sigma, margin) = (2.5, 0.9, 200.0);
        let cols = ((width + 2.0 * margin) / cell).ceil() as usize + 1;
        let rows = ((height + 2.0 * margin) / cell).ceil() as usize + 1;
        let mut rng = StdRng::seed_from_u64(seed);
        let dots = (0..cols * rows)
            .map(|i| {
                let (cx, cy) = ((i % cols) as f64 * cell - margin, (i / cols) as f64 * cell - margin);
                let amplitude = rng.random_range(-1.0..1.0);
                (cx + rng.random_range(0.0..cell), cy + rng.random_range(0.0..cell), amplitude)
            })
            .collect();
        DotTexture { cell, sigma, cols, rows, dots }
    }

    /// Texture value at `(x, y)`, about in [-1.5, 1.5].
    pub fn at(&self, x: f64, y: f64) -> f64 {
        let margin = 200.0;
        let (gx, gy) = (((x + margin) / self.cell) as i64, ((y + margin) / self.cell) as i64);
        let mut sum = 0.0;
        for cy in gy - 2..=gy + 2 {
            for cx in gx - 2..=gx + 2 {
                if cx < 0 || cy < 0 || cx as usize >= self.cols || cy as usize >= self.rows {
                    continue;
                }
                let (dx, dy, a) = self.dots[cy as usize * self.cols + cx as usize];
                let r2 = (x - dx).powi(2) + (y - dy).powi(2);
                sum += a * (-r2 / (2.0 * self.sigma * self.sigma)).exp();
            }
        }
        sum
    }
}

/// A planar layer: left-image rectangle `[x0, x1) × [y0, y1)` (pixels) with disparity
/// `a + b·x + c·y` (left coordinates) and its own texture.
pub struct Layer {
    pub rect: (f64, f64, f64, f64),
    pub plane: (f64, f64, f64),
    pub texture: DotTexture,
}

impl Layer {
    pub fn new(rect: (f64, f64, f64, f64), plane: (f64, f64, f64), seed: u64) -> Self {
        Layer { rect, plane, texture: DotTexture::new(rect.1 + 10.0, rect.3 + 10.0, seed) }
    }

    fn contains(&self, x: f64, y: f64) -> bool {
        let (x0, x1, y0, y1) = self.rect;
        x >= x0 && x < x1 && y >= y0 && y < y1
    }

    fn disparity(&self, x: f64, y: f64) -> f64 {
        self.plane.0 + self.plane.1 * x + self.plane.2 * y
    }
}

/// A rendered pair with its ground truth (left-reference disparity, and the left pixels
/// not visible in the right image).
pub struct Scene {
    pub left: Raster<u8>,
    pub right: Raster<u8>,
    pub disparity: Raster<f32>,
    pub occluded: Raster<bool>,
}

fn grey(t: f64) -> u8 {
    (128.0 + 70.0 * t).round().clamp(0.0, 255.0) as u8
}

/// Renders `layers` (listed back to front; later layers occlude earlier ones) at
/// `width × height`. Pixel `(x, y)` samples position `(x, y)`.
pub fn render(width: usize, height: usize, layers: &[Layer]) -> Scene {
    let mut left = Raster::filled(width, height, 0u8);
    let mut right = left.clone();
    let mut disparity = Raster::filled(width, height, f32::INFINITY);
    let mut occluded = Raster::filled(width, height, false);
    let front_left = |x: f64, y: f64| layers.iter().rposition(|l| l.contains(x, y));
    // The layer seen by right pixel (xr, y) and the left position it shows.
    let front_right = |xr: f64, y: f64| {
        layers.iter().enumerate().rev().find_map(|(i, l)| {
            let (a, b, c) = l.plane;
            let x = (xr + a + c * y) / (1.0 - b);
            l.contains(x, y).then_some((i, x))
        })
    };
    for y in 0..height {
        for x in 0..width {
            let (fx, fy) = (x as f64, y as f64);
            if let Some(i) = front_left(fx, fy) {
                let layer = &layers[i];
                *left.get_mut(x, y) = grey(layer.texture.at(fx, fy));
                let d = layer.disparity(fx, fy);
                *disparity.get_mut(x, y) = d as f32;
                let seen = front_right(fx - d, fy).map(|(j, _)| j);
                *occluded.get_mut(x, y) = seen != Some(i);
            }
            if let Some((i, lx)) = front_right(fx, fy) {
                *right.get_mut(x, y) = grey(layers[i].texture.at(lx, fy));
            }
        }
    }
    Scene { left, right, disparity, occluded }
}

/// One textured fronto-parallel plane at disparity `d` covering the whole image.
pub fn shifted_pair(width: usize, height: usize, d: f64, seed: u64) -> Scene {
    let big = (-500.0, width as f64 + 500.0, -10.0, height as f64 + 10.0);
    render(width, height, &[Layer::new(big, (d, 0.0, 0.0), seed)])
}

/// The bench and comparison scene: a slanted background, a slanted box and two
/// fronto-parallel boxes, disparities within [min_disp, min_disp + num_disp).
pub fn bench_scene(width: usize, height: usize, min_disp: f64, num_disp: f64, seed: u64) -> Scene {
    let (w, h) = (width as f64, height as f64);
    let lo = min_disp + 0.1 * num_disp;
    let span = 0.8 * num_disp;
    let layers = [
        Layer::new((-500.0, w + 500.0, -10.0, h + 10.0), (lo, 0.15 * span / w, 0.25 * span / h), seed),
        Layer::new(
            (0.15 * w, 0.55 * w, 0.2 * h, 0.7 * h),
            (lo + 0.45 * span, -0.1 * span / w, 0.0),
            seed + 1,
        ),
        Layer::new((0.5 * w, 0.8 * w, 0.45 * h, 0.9 * h), (lo + 0.75 * span, 0.0, 0.0), seed + 2),
        Layer::new((0.65 * w, 0.75 * w, 0.1 * h, 0.3 * h), (lo + span, 0.0, 0.0), seed + 3),
    ];
    render(width, height, &layers)
}
