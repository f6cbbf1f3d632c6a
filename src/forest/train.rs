//! Forest training (the original's `edgesTrain`): each tree samples its own patches, half
//! centred within `contour_radius` pixels of a contour and half farther, the same number
//! from each map, and its own quarter of the features, then grows on them; trees train in
//! parallel.

use super::channels::{compute, fill_invalid, pad};
use super::features::FeatureLayout;
use super::tree::{canonical, grow, sample_features, GrowOptions, Tree};
use super::{ForestOptions, StructuredForest};
use crate::raster::Raster;
use crate::{Error, Result};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rayon::prelude::*;

/// One training map: depth (metres) and instance labels (0 is no instance), same size.
pub struct TrainMap {
    /// Depth in metres; invalid depth (non-finite or ≤ 0) is filled as detection fills it.
    pub depth: Raster<f32>,
    /// Instance labels.
    pub labels: Raster<u16>,
}

/// The sampling budget of a training run.
#[derive(Clone, Debug)]
pub struct TrainOptions {
    /// Patches per tree (the paper: 10⁶), split evenly over the maps.
    pub patches: usize,
    /// Fraction of them centred within `contour_radius` of a contour (the original: ½).
    pub positive_fraction: f64,
    /// Distance (pixels) from a contour under which a patch is a positive (the
    /// original: 8).
    pub contour_radius: f32,
    /// Seed of every random choice.
    pub seed: u64,
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions { patches: 1_000_000, positive_fraction: 0.5, contour_radius: 8.0, seed: 1 }
    }
}

/// What a training run did, per tree.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TrainReport {
    /// Patches each tree was grown on.
    pub patches: Vec<usize>,
    /// Nodes of each tree.
    pub nodes: Vec<usize>,
    /// Leaves of each tree.
    pub leaves: Vec<usize>,
    /// Wall-clock seconds of the whole run.
    pub seconds: f64,
}

/// Most patches per tree, so that a tree's features stay within memory (10⁷ × 1,529
/// features is 61 GB).
pub const MAX_PATCHES: usize = 4_000_000;

impl StructuredForest {
    /// Trains a forest on `maps` (each at least one patch wide and high). Same maps,
    /// options and seed give the same forest, whatever the thread count.
    ///
    /// Memory: each tree in training holds `patches × feature_count × feature_fraction`
    /// floats (10⁶ patches: 6.1 GB) and one tree trains per worker thread.
    pub fn train(
        maps: &[TrainMap],
        options: &ForestOptions,
        train: &TrainOptions,
    ) -> Result<(Self, TrainReport)> {
        options.validate()?;
        if maps.is_empty() {
            return Err(Error::invalid("maps", "no training maps"));
        }
        if train.patches < 2 || train.patches > MAX_PATCHES {
            return Err(Error::invalid(
                "patches",
                format!("{} (2 to {MAX_PATCHES} per tree)", train.patches),
            ));
        }
        let radius_ok = train.contour_radius.is_finite() && train.contour_radius >= 0.0;
        if !(0.0..=1.0).contains(&train.positive_fraction) || !radius_ok {
            return Err(Error::invalid("positive_fraction", "a fraction in [0, 1], and a radius ≥ 0"));
        }
        for (i, m) in maps.iter().enumerate() {
            let (w, h) = m.depth.size();
            if m.labels.size() != (w, h) || w < options.patch || h < options.patch {
                return Err(Error::invalid(
                    "maps",
                    format!(
                        "map {i}: depth {w}x{h}, labels {:?}, at least {} a side",
                        m.labels.size(),
                        options.patch
                    ),
                ));
            }
        }
        let start = std::time::Instant::now();
        let trees: Vec<(Tree, usize)> =
            (0..options.trees).into_par_iter().map(|t| train_tree(maps, options, train, t)).collect();
        let report = TrainReport {
            patches: trees.iter().map(|t| t.1).collect(),
            nodes: trees.iter().map(|t| t.0.fid.len()).collect(),
            leaves: trees.iter().map(|t| t.0.segs.len() / (options.label * options.label)).collect(),
            seconds: start.elapsed().as_secs_f64(),
        };
        let forest = StructuredForest::new(options.clone(), trees.into_iter().map(|t| t.0).collect())?;
        Ok((forest, report))
    }
}

/// The seed of tree `t`.
fn tree_seed(seed: u64, t: usize) -> u64 {
    seed ^ (t as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// Samples tree `t`'s patches and grows it; returns the tree and its patch count.
fn train_tree(maps: &[TrainMap], o: &ForestOptions, train: &TrainOptions, t: usize) -> (Tree, usize) {
    let mut rng = StdRng::seed_from_u64(tree_seed(train.seed, t));
    let total = o.feature_count();
    let fids =
        sample_features(&mut rng, total, (total as f64 * o.feature_fraction).round().max(1.0) as usize);
    let n_pos = (train.patches as f64 * train.positive_fraction).round() as usize;
    let per_pos = n_pos.div_ceil(maps.len());
    let per_neg = (train.patches - n_pos).div_ceil(maps.len());
    let g = o.label;
    // Feature-major, `train.patches` columns until the count is known.
    let cap = train.patches;
    let mut features = vec![0.0f32; fids.len() * cap];
    let mut labels: Vec<u8> = Vec::new();
    let mut count = 0usize;
    for map in maps {
        if count >= train.patches {
            break;
        }
        let (w, h) = map.depth.size();
        let (wp, hp) = (w.next_multiple_of(4), h.next_multiple_of(4));
        let depth = pad(&fill_invalid(&map.depth.data, w), w, h, 0, wp, hp);
        let lab = pad(&map.labels.data, w, h, 0, wp, hp);
        let lab = Raster { width: wp, height: hp, data: lab };
        let chns = compute(&depth, wp, hp, o);
        let layout = FeatureLayout::new(o.patch / o.shrink, o.grid, chns.count, chns.width, chns.height);
        let edges = crate::data::edge_map(&lab);
        let off_edge = edges.map(|&e| u8::from(e == 0));
        let dist = crate::data::distance::distance_transform(&off_edge);
        // Patch origins on the shrink grid, inside the map.
        let r = o.patch / 2;
        let (mut pos, mut neg) = (Vec::new(), Vec::new());
        for y0 in (0..=hp - o.patch).step_by(o.shrink) {
            for x0 in (0..=wp - o.patch).step_by(o.shrink) {
                let c = (y0 + r) * wp + x0 + r;
                if dist.data[c] < train.contour_radius {
                    pos.push((x0, y0));
                } else {
                    neg.push((x0, y0));
                }
            }
        }
        let mut chosen = Vec::new();
        for (set, want) in [(&pos, per_pos), (&neg, per_neg)] {
            let k = want.min(set.len());
            chosen.extend(rand::seq::index::sample(&mut rng, set.len(), k).into_iter().map(|i| set[i]));
        }
        chosen.truncate(train.patches - count);
        for &(x0, y0) in &chosen {
            let origin = (y0 / o.shrink) * chns.width + x0 / o.shrink;
            let i = labels.len() / (g * g);
            for (j, &f) in fids.iter().enumerate() {
                features[j * cap + i] = layout.get(&chns, origin, f as usize);
            }
            let (lx, ly) = (x0 + (o.patch - g) / 2, y0 + (o.patch - g) / 2);
            let patch: Vec<u16> = (0..g * g).map(|i| lab.data[(ly + i / g) * wp + lx + i % g]).collect();
            labels.extend(canonical(&patch));
        }
        count += chosen.len();
    }
    let n = count;
    for j in 1..fids.len() {
        features.copy_within(j * cap..j * cap + n, j * n);
    }
    features.truncate(fids.len() * n);
    features.shrink_to_fit();
    let data = super::tree::TreeData {
        features: &features,
        fids: &fids,
        samples: n,
        labels: &labels,
        label_pixels: g * g,
    };
    let grow_opts = GrowOptions {
        min_count: o.min_count,
        min_child: o.min_child,
        max_depth: o.max_depth,
        pair_samples: o.pair_samples,
        node_features: (fids.len() as f64).sqrt().round() as usize,
    };
    (grow(&data, &grow_opts, &mut rng), n)
}
