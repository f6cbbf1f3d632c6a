//! Where a model's masks go wrong, on one most-interior click per graspable instance of a
//! dataset (the clicks `pileseg eval model` makes), and whether post-processing the mask
//! helps (`docs/research-log.md`, finding 11).
//!
//! `cargo run --release --example mask_errors -- MODEL DATASET [SCENES]`
//!
//! Prints, for the mask cut at the model's threshold:
//! - the wrong pixels by their distance to the true boundary, and the IoU the masks would
//!   reach if every wrong pixel within 1.5 px (2.5 px) of it were right: the ceiling of a
//!   perfect boundary refinement;
//! - the IoU of the true masks eroded and dilated by one pixel (4-neighbourhood): what
//!   a mask exact but for one pixel of boundary all around would score;
//! - the IoU by instance area and the worst clicks;
//! - the IoU after each post-processing of the probability maps: the connected component
//!   holding the click with its holes filled; that grown into probabilities ≥ 0.5; that
//!   cut by the contour map (the region around the click bounded by contour probability ≥
//!   0.7, dilated by 2 px); and the resampled cut filtered by a joint bilateral filter on
//!   the depth (radius 3 px, σ 1 cm).

use pileseg::data::folder::scene_dirs;
use pileseg::data::read_scene;
use pileseg::data::seeds::distance_transform;
use pileseg::model::{iou, FcnDol, Segmenter, TrainScene};
use pileseg::Raster;
use std::collections::VecDeque;

/// The 4-neighbours of pixel `i` of a `w × h` image.
fn neighbours(i: usize, w: usize, h: usize) -> impl Iterator<Item = usize> {
    let (x, y) = (i % w, i / w);
    [(x > 0).then(|| i - 1), (x + 1 < w).then(|| i + 1), (y > 0).then(|| i - w), (y + 1 < h).then(|| i + w)]
        .into_iter()
        .flatten()
}

/// The pixels of `allowed` 4-connected to a pixel of `seed` that is allowed.
fn grow(seed: &[bool], allowed: &[bool], w: usize, h: usize) -> Vec<bool> {
    let mut out: Vec<bool> = seed.iter().zip(allowed).map(|(&s, &a)| s && a).collect();
    let mut queue: VecDeque<usize> = (0..w * h).filter(|&i| out[i]).collect();
    while let Some(i) = queue.pop_front() {
        for j in neighbours(i, w, h) {
            if allowed[j] && !out[j] {
                out[j] = true;
                queue.push_back(j);
            }
        }
    }
    out
}

/// `m` with its holes (background not 4-connected to the image border) filled.
fn fill_holes(m: &[bool], w: usize, h: usize) -> Vec<bool> {
    let background: Vec<bool> = m.iter().map(|&v| !v).collect();
    let border: Vec<bool> =
        (0..w * h).map(|i| i % w == 0 || i % w == w - 1 || i / w == 0 || i / w == h - 1).collect();
    grow(&border, &background, w, h).iter().map(|&outside| !outside).collect()
}

fn dilate(m: &[bool], w: usize, h: usize) -> Vec<bool> {
    (0..w * h).map(|i| m[i] || neighbours(i, w, h).any(|j| m[j])).collect()
}

/// Joint bilateral filter of the soft mask `m` guided by `depth` (non-finite = invalid,
/// weighted 0.3), cut at ½.
fn bilateral(m: &[f32], depth: &[f32], w: usize, h: usize, r: i64, sigma: f32) -> Vec<bool> {
    let (wi, hi) = (w as i64, h as i64);
    (0..w * h)
        .map(|i| {
            let (x, y, dp) = ((i % w) as i64, (i / w) as i64, depth[i]);
            let (mut sum, mut weight) = (0.0f32, 0.0f32);
            for qy in (y - r).max(0)..(y + r + 1).min(hi) {
                for qx in (x - r).max(0)..(x + r + 1).min(wi) {
                    let j = (qy * wi + qx) as usize;
                    let spatial = (-(((qx - x).pow(2) + (qy - y).pow(2)) as f32) / (r * r) as f32).exp();
                    let range = if dp.is_finite() && depth[j].is_finite() {
                        (-0.5 * ((dp - depth[j]) / sigma).powi(2)).exp()
                    } else {
                        0.3
                    };
                    sum += spatial * range * m[j];
                    weight += spatial * range;
                }
            }
            sum >= 0.5 * weight
        })
        .collect()
}

fn to_raster(m: &[bool], w: usize, h: usize) -> Raster<u8> {
    Raster { width: w, height: h, data: m.iter().map(|&v| u8::from(v)).collect() }
}

const VARIANTS: [&str; 5] = ["cut", "component+fill", "hysteresis 0.5", "contour cap 0.7", "depth bilateral"];

/// Mean IoU and matched count (IoU > 0.5) of each variant.
#[derive(Default)]
struct Tally {
    sum: f64,
    matched: usize,
    matched_sum: f64,
}

impl Tally {
    fn add(&mut self, v: f64) {
        self.sum += v;
        if v > 0.5 {
            self.matched += 1;
            self.matched_sum += v;
        }
    }
}

fn main() -> pileseg::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: mask_errors MODEL DATASET [SCENES]");
        std::process::exit(2);
    }
    let model = FcnDol::load(std::path::Path::new(&args[1]))?;
    let max: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(usize::MAX);
    let dirs = scene_dirs(std::path::Path::new(&args[2]))?;
    let mut seg = Segmenter::new(model);
    let threshold = seg.threshold();
    let mut variants: Vec<Tally> = VARIANTS.iter().map(|_| Tally::default()).collect();
    let mut fixed = [Tally::default(), Tally::default()];
    let mut shifted = [Tally::default(), Tally::default()];
    let mut bands = [0usize; 4];
    let mut by_area: Vec<(usize, f64)> = Vec::new();
    let mut worst: Vec<(f64, String)> = Vec::new();
    let mut mask = Raster::filled(0, 0, 0u8);
    for dir in dirs.iter().take(max) {
        let scene = TrainScene::at_input_size(&read_scene(dir)?);
        let (w, h) = scene.depth.size();
        for (id, click) in scene.interior_clicks() {
            seg.run(&scene.depth, click)?;
            seg.cut(threshold, &mut mask);
            let truth = scene.mask(id);
            let cut: Vec<bool> = mask.data.iter().map(|&v| v != 0).collect();
            let t: Vec<bool> = truth.data.iter().map(|&v| v != 0).collect();
            // Distance of every pixel to the true boundary, from either side.
            let inside = distance_transform(&truth);
            let outside = distance_transform(&truth.map(|&v| u8::from(v == 0)));
            let dist = |i: usize| if t[i] { inside.data[i] } else { outside.data[i] };
            for i in (0..w * h).filter(|&i| cut[i] != t[i]) {
                bands[[1.5, 2.5, 4.5].iter().position(|&b| dist(i) <= b).unwrap_or(3)] += 1;
            }
            for (k, limit) in [1.5f32, 2.5].into_iter().enumerate() {
                let m: Vec<bool> = (0..w * h).map(|i| if dist(i) <= limit { t[i] } else { cut[i] }).collect();
                fixed[k].add(iou(&to_raster(&m, w, h), &truth));
            }
            let not_t: Vec<bool> = t.iter().map(|&v| !v).collect();
            let eroded: Vec<bool> = dilate(&not_t, w, h).iter().map(|&v| !v).collect();
            shifted[0].add(iou(&to_raster(&eroded, w, h), &truth));
            shifted[1].add(iou(&to_raster(&dilate(&t, w, h), w, h), &truth));
            let p = &seg.mask_probability().data;
            let c = &seg.contour_probability().data;
            let mut seed = vec![false; w * h];
            seed[click.1 * w + click.0] = true;
            let component = fill_holes(&grow(&seed, &cut, w, h), w, h);
            let above: Vec<bool> = p.iter().map(|&v| v >= 0.5).collect();
            let hysteresis = fill_holes(&grow(&component, &above, w, h), w, h);
            let open: Vec<bool> = c.iter().map(|&v| v < 0.7).collect();
            let region = dilate(&dilate(&grow(&seed, &open, w, h), w, h), w, h);
            let capped: Vec<bool> = region.iter().zip(&cut).map(|(&a, &b)| a && b).collect();
            let smooth = bilateral(&seg.cut_resampled().data, &scene.depth.data, w, h, 3, 0.01);
            for (tally, m) in variants.iter_mut().zip([&cut, &component, &hysteresis, &capped, &smooth]) {
                tally.add(iou(&to_raster(m, w, h), &truth));
            }
            let score = iou(&mask, &truth);
            let area = t.iter().filter(|&&v| v).count();
            by_area.push((area, score));
            worst.push((score, format!("{} instance {id} ({area} px)", dir.display())));
        }
    }
    let n = by_area.len().max(1) as f64;
    let wrong = bands.iter().sum::<usize>().max(1) as f64;
    println!("{} clicks, mask cut at {threshold}", by_area.len());
    println!(
        "wrong pixels by distance to the true boundary: ≤ 1.5 px {:.3}, ≤ 2.5 {:.3}, ≤ 4.5 {:.3}, farther {:.3}",
        bands[0] as f64 / wrong,
        bands[1] as f64 / wrong,
        bands[2] as f64 / wrong,
        bands[3] as f64 / wrong
    );
    for (k, limit) in ["1.5", "2.5"].iter().enumerate() {
        let f = &fixed[k];
        println!(
            "with every wrong pixel within {limit} px of the boundary right: {} matched, avg best IoU {:.3}",
            f.matched,
            f.matched_sum / f.matched.max(1) as f64
        );
    }
    println!(
        "the true masks eroded by 1 px: avg best IoU {:.3}; dilated by 1 px: {:.3}",
        shifted[0].matched_sum / shifted[0].matched.max(1) as f64,
        shifted[1].matched_sum / shifted[1].matched.max(1) as f64
    );
    for (name, t) in VARIANTS.iter().zip(&variants) {
        println!(
            "{name:>16}: {} matched, avg best IoU {:.4}, over all {:.4}",
            t.matched,
            t.matched_sum / t.matched.max(1) as f64,
            t.sum / n
        );
    }
    let bins = [0, 300, 600, 1200, 2400, usize::MAX];
    for b in bins.windows(2) {
        let scores: Vec<f64> =
            by_area.iter().filter(|(a, _)| *a >= b[0] && *a < b[1]).map(|&(_, s)| s).collect();
        let matched: Vec<f64> = scores.iter().copied().filter(|&s| s > 0.5).collect();
        if scores.is_empty() {
            continue;
        }
        println!(
            "area [{}, {}) px: {} clicks, {} matched, avg best IoU {:.3}",
            b[0],
            if b[1] == usize::MAX { "∞".to_string() } else { b[1].to_string() },
            scores.len(),
            matched.len(),
            matched.iter().sum::<f64>() / matched.len().max(1) as f64
        );
    }
    worst.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (score, what) in worst.iter().take(10) {
        println!("IoU {score:.3}: {what}");
    }
    Ok(())
}
