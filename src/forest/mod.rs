//! The structured edge forest of Dollár and Zitnick ("Fast edge detection using structured
//! forests", 2015), on depth: the contour baseline of the paper's Table 1, with the
//! defaults of the authors' toolbox (`pdollar/edges`).
//!
//! A forest maps each 32×32 patch of 11 depth channels ([`channels`]) to a 16×16
//! segmentation ([`tree`]); detection ([`StructuredForest::detect`]) averages the
//! segmentations' boundaries over overlapping patches and trees. Training
//! ([`StructuredForest::train`]) samples patches near and away from the contours of
//! synthetic scenes and grows each tree on its own sample, its structured labels
//! rediscretised to 2 classes at each node ([`discretize`]).
//!
//! The forest works on depth in metres: the normalisation constant of the gradient
//! (`norm_const`, 0.01) is in metres per pixel.

pub mod channels;
mod detect;
pub mod discretize;
pub mod features;
mod file;
pub mod filters;
mod train;
pub mod tree;

pub use detect::{rings, Rings};
pub use file::{is_forest, FOREST_ARCHITECTURE};
pub use train::{TrainMap, TrainOptions, TrainReport, MAX_PATCHES};
use tree::Tree;

use serde::{Deserialize, Serialize};

/// The geometry, channels and tree growth of a forest (stored in its file).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForestOptions {
    /// Side of an input patch, pixels.
    pub patch: usize,
    /// Side of a label patch, pixels.
    pub label: usize,
    /// Channel downsampling.
    pub shrink: usize,
    /// Self-similarity grid side (cells).
    pub grid: usize,
    /// Gradient orientations.
    pub orients: usize,
    /// Radius of the gradient normalisation.
    pub norm_radius: usize,
    /// Constant of the gradient normalisation (metres per pixel).
    pub norm_const: f32,
    /// Smoothing of the pixel-feature channels (full-resolution pixels).
    pub chn_smooth: usize,
    /// Smoothing of the self-similarity channels (full-resolution pixels).
    pub sim_smooth: usize,
    /// Trees.
    pub trees: usize,
    /// Fraction of the features each tree samples.
    pub feature_fraction: f64,
    /// Nodes with at most this many patches are leaves.
    pub min_count: usize,
    /// Fewest patches on each side of a split.
    pub min_child: usize,
    /// Deepest split.
    pub max_depth: usize,
    /// Pixel pairs of a node's discretisation.
    pub pair_samples: usize,
    /// Stride of the detection locations, pixels.
    pub stride: usize,
    /// Trees evaluated per location.
    pub trees_eval: usize,
    /// Sharpening rings (0 to 2).
    pub sharpen: usize,
}

impl Default for ForestOptions {
    /// The toolbox's defaults, with the paper's 4 trees.
    fn default() -> Self {
        ForestOptions {
            patch: 32,
            label: 16,
            shrink: 2,
            grid: 5,
            orients: 4,
            norm_radius: 4,
            norm_const: 0.01,
            chn_smooth: 2,
            sim_smooth: 8,
            trees: 4,
            feature_fraction: 0.25,
            min_count: 1,
            min_child: 8,
            max_depth: 64,
            pair_samples: 256,
            stride: 2,
            trees_eval: 4,
            sharpen: 2,
        }
    }
}

impl ForestOptions {
    /// Checks the values a file or a caller may set: the geometry the detector assumes
    /// and limits on every size.
    pub fn validate(&self) -> crate::Result<()> {
        let bad = |msg: String| Err(crate::Error::invalid("forest options", msg));
        if self.shrink != 2 {
            return bad(format!("shrink {} (only 2 is supported)", self.shrink));
        }
        if !(8..=64).contains(&self.patch) || self.patch % 4 != 0 {
            return bad(format!("patch {} (a multiple of 4 in 8..=64)", self.patch));
        }
        if self.label < 2 || self.label > self.patch || self.label % 2 != 0 || self.label % self.stride != 0 {
            return bad(format!("label {} (even, at most the patch, a multiple of the stride)", self.label));
        }
        if !(1..=self.patch / self.shrink).contains(&self.grid) || !(1..=16).contains(&self.orients) {
            return bad(format!("grid {} or orients {}", self.grid, self.orients));
        }
        if !(self.norm_const.is_finite() && self.norm_const > 0.0) || self.norm_radius > 64 {
            return bad("norm_const must be finite and > 0, norm_radius at most 64".into());
        }
        if self.chn_smooth > 64 || self.sim_smooth > 64 {
            return bad("smoothing radii at most 64".into());
        }
        if !(1..=64).contains(&self.trees) || !(1..=self.trees).contains(&self.trees_eval) {
            return bad(format!(
                "{} trees, {} evaluated (1 to 64, at most the trees)",
                self.trees, self.trees_eval
            ));
        }
        if !(self.feature_fraction > 0.0 && self.feature_fraction <= 1.0) {
            return bad(format!("feature_fraction {} (in (0, 1])", self.feature_fraction));
        }
        if self.min_child == 0 || self.max_depth > 1024 || !(1..=256).contains(&self.pair_samples) {
            return bad("min_child ≥ 1, max_depth ≤ 1024, pair_samples in 1..=256".into());
        }
        if !matches!(self.stride, 2 | 4) || self.sharpen > 2 {
            return bad(format!("stride {} (2 or 4), sharpen {} (0 to 2)", self.stride, self.sharpen));
        }
        Ok(())
    }

    /// Number of features of a patch.
    pub fn feature_count(&self) -> usize {
        let cells = self.patch / self.shrink;
        let ch = channels::channel_count(self.orients);
        let g2 = self.grid * self.grid;
        cells * cells * ch + g2 * (g2 - 1) / 2 * ch
    }
}

/// Per-leaf data the detector derives from a tree.
#[derive(Clone, Debug)]
struct Prepared {
    nsegs: Vec<u8>,
    rings: Vec<Rings>,
}

/// A trained structured edge forest.
#[derive(Clone, Debug)]
pub struct StructuredForest {
    options: ForestOptions,
    trees: Vec<Tree>,
    prepared: Vec<Prepared>,
}

impl StructuredForest {
    /// A forest of `trees` grown with `options` (checked: every split's feature exists
    /// and every child index and leaf is in range).
    pub fn new(options: ForestOptions, trees: Vec<Tree>) -> crate::Result<Self> {
        options.validate()?;
        let features = options.feature_count() as u32;
        let g2 = options.label * options.label;
        for (t, tree) in trees.iter().enumerate() {
            let n = tree.fid.len();
            let bad = |msg: String| Err(crate::Error::invalid("forest", format!("tree {t}: {msg}")));
            if tree.thr.len() != n || tree.child.len() != n || tree.leaf.len() != n || n == 0 {
                return bad("node arrays of different lengths".into());
            }
            if tree.segs.len() % g2 != 0 {
                return bad("segmentations of the wrong size".into());
            }
            let leaves = tree.segs.len() / g2;
            for k in 0..n {
                let c = tree.child[k] as usize;
                if c != 0 {
                    if c <= k || c + 1 >= n || tree.fid[k] >= features {
                        return bad(format!("node {k}: child {c} or feature {}", tree.fid[k]));
                    }
                    if !tree.thr[k].is_finite() {
                        return bad(format!("node {k}: threshold not finite"));
                    }
                } else if tree.leaf[k] as usize >= leaves {
                    return bad(format!("node {k}: leaf {} of {leaves}", tree.leaf[k]));
                }
            }
        }
        if trees.len() != options.trees {
            return Err(crate::Error::invalid(
                "forest",
                format!("{} trees, the options say {}", trees.len(), options.trees),
            ));
        }
        let prepared = trees
            .iter()
            .map(|tree| {
                let segs: Vec<&[u8]> = tree.segs.chunks(g2).collect();
                Prepared {
                    nsegs: segs.iter().map(|s| s.iter().max().map_or(1, |&m| m.saturating_add(1))).collect(),
                    // A leaf of one segment has no boundary: no rings to find.
                    rings: segs
                        .iter()
                        .map(|s| {
                            if s.iter().all(|&l| l == 0) {
                                Rings::default()
                            } else {
                                rings(s, options.label, options.sharpen + 1)
                            }
                        })
                        .collect(),
                }
            })
            .collect();
        Ok(StructuredForest { options, trees, prepared })
    }

    /// The options the forest was grown with.
    pub fn options(&self) -> &ForestOptions {
        &self.options
    }

    /// The trees.
    pub fn trees(&self) -> &[Tree] {
        &self.trees
    }
}
