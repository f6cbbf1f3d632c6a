//! Per-image counts of the BSDS boundary benchmark (`evaluation_bdry_image.m`): for each
//! threshold t, the prediction is binarized with `>= t`, thinned, and matched to every
//! ground-truth boundary map.

use crate::eval::matching::{match_pairs, tolerance_px, Neighbourhood};
use crate::eval::thinning::thin;
use crate::{Error, Raster, Result};
use rayon::prelude::*;

/// Settings of the contour benchmark.
#[derive(Clone, Debug, PartialEq)]
pub struct ContourOptions {
    /// Number of thresholds, evenly spaced in (0, 1) (see [`thresholds`]); BSDS uses 99.
    pub thresholds: usize,
    /// Match tolerance as a fraction of the image diagonal; BSDS uses 0.0075.
    pub max_dist: f64,
}

impl Default for ContourOptions {
    fn default() -> Self {
        ContourOptions { thresholds: 99, max_dist: 0.0075 }
    }
}

/// The benchmark's counts at one threshold.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Counts {
    /// Predicted pixels matched in at least one annotator's map (BSDS `cntP`).
    pub matched_pred: u64,
    /// Predicted pixels after thinning (BSDS `sumP`).
    pub total_pred: u64,
    /// GT pixels matched, summed over annotators (BSDS `cntR`).
    pub matched_gt: u64,
    /// GT pixels, summed over annotators (BSDS `sumR`).
    pub total_gt: u64,
}

impl std::ops::Add for Counts {
    type Output = Counts;

    /// Element-wise sum.
    fn add(self, other: Counts) -> Counts {
        Counts {
            matched_pred: self.matched_pred + other.matched_pred,
            total_pred: self.total_pred + other.total_pred,
            matched_gt: self.matched_gt + other.matched_gt,
            total_gt: self.total_gt + other.total_gt,
        }
    }
}

impl Counts {
    /// `[matched_pred, total_pred, matched_gt, total_gt]`, the JSON layout.
    pub fn to_array(self) -> [u64; 4] {
        [self.matched_pred, self.total_pred, self.matched_gt, self.total_gt]
    }

    /// Precision cntP / sumP (0 when nothing is predicted).
    pub fn precision(self) -> f64 {
        ratio(self.matched_pred, self.total_pred)
    }

    /// Recall cntR / sumR (0 when there is no GT boundary).
    pub fn recall(self) -> f64 {
        ratio(self.matched_gt, self.total_gt)
    }
}

fn ratio(num: u64, den: u64) -> f64 {
    if den == 0 {
        0.0
    } else {
        num as f64 / den as f64
    }
}

/// The counts of one image at every threshold.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImageCounts {
    /// The thresholds, increasing.
    pub thresholds: Vec<f64>,
    /// The counts at each threshold.
    pub counts: Vec<Counts>,
}

/// `n` thresholds evenly spaced strictly inside (0, 1): `linspace(1/(n+1), 1 − 1/(n+1), n)`
/// computed as NumPy's `linspace` does (start + k·step, the last one set to the end), so
/// 99 thresholds are 0.01, 0.02, …, 0.99. One threshold is 0.5.
pub fn thresholds(n: usize) -> Vec<f64> {
    let start = 1.0 / (n as f64 + 1.0);
    let stop = 1.0 - start;
    if n <= 1 {
        return vec![start; n];
    }
    let step = (stop - start) / (n - 1) as f64;
    let mut t: Vec<f64> = (0..n).map(|k| k as f64 * step + start).collect();
    t[n - 1] = stop;
    t
}

/// Scores one contour map against one or more GT boundary maps (one per annotator, used as
/// given: not thinned). `prob` holds contour probabilities in [0, 1] (a PNG value divided
/// by the maximum of its type, or a network output); every map must have its size.
///
/// ```
/// use pileseg::{eval::{contour_counts, ContourOptions}, Raster};
/// let mut gt = Raster::filled(40, 30, false);
/// for x in 5..35 { *gt.get_mut(x, 15) = true; }
/// let prob = gt.map(|&b| if b { 0.9f32 } else { 0.0 });
/// let counts = contour_counts(&prob, &[gt], &ContourOptions::default())?;
/// // Below 0.9 the line is found exactly: 30 of 30 pixels both ways.
/// assert_eq!(counts.counts[50].to_array(), [30, 30, 30, 30]);
/// assert_eq!(counts.counts[95].to_array(), [0, 0, 0, 30]);
/// # Ok::<(), pileseg::Error>(())
/// ```
pub fn contour_counts<T>(
    prob: &Raster<T>,
    gts: &[Raster<bool>],
    options: &ContourOptions,
) -> Result<ImageCounts>
where
    T: Copy + Into<f64> + Sync,
{
    if options.thresholds == 0 {
        return Err(Error::invalid("thresholds", "need at least one threshold"));
    }
    for gt in gts {
        if gt.size() != prob.size() {
            return Err(Error::shape(
                "contour_counts",
                format!(
                    "prediction {}x{} vs ground truth {}x{}",
                    prob.width, prob.height, gt.width, gt.height
                ),
            ));
        }
    }
    let (width, height) = prob.size();
    let neighbourhood = Neighbourhood::new(tolerance_px(width, height, options.max_dist))?;
    let thresholds = thresholds(options.thresholds);
    let levels = threshold_levels(prob, &thresholds)?;
    // Thresholds that binarize to the same map as the previous one share its counts.
    let mut changes = vec![false; thresholds.len()];
    changes[0] = true;
    for &level in &levels.data {
        let level = level as usize;
        if level < thresholds.len() {
            changes[level] = true;
        }
    }
    let distinct: Vec<usize> = (0..thresholds.len()).filter(|&k| changes[k]).collect();
    let counted = distinct
        .par_iter()
        .map(|&k| {
            let bmap = thin(&levels.map(|&level| level as usize > k));
            threshold_counts(&bmap, gts, &neighbourhood)
        })
        .collect::<Result<Vec<Counts>>>()?;
    let mut counts = Vec::with_capacity(thresholds.len());
    let mut next = 0;
    for &change in &changes {
        if change {
            next += 1;
        }
        counts.push(counted[next - 1]);
    }
    Ok(ImageCounts { thresholds, counts })
}

/// Counts of one thinned binary map against every annotator's boundary map.
pub fn threshold_counts(
    bmap: &Raster<bool>,
    gts: &[Raster<bool>],
    neighbourhood: &Neighbourhood,
) -> Result<Counts> {
    let total_pred = bmap.data.iter().filter(|&&b| b).count() as u64;
    let mut counts = Counts { total_pred, ..Counts::default() };
    if gts.len() == 1 {
        let c = match_pairs(bmap, &gts[0], neighbourhood)?;
        counts.matched_pred = c.pairs.len() as u64;
        counts.matched_gt = c.pairs.len() as u64;
        counts.total_gt = c.gt_total as u64;
        return Ok(counts);
    }
    let mut matched_any = vec![false; bmap.data.len()];
    for gt in gts {
        let c = match_pairs(bmap, gt, neighbourhood)?;
        counts.matched_gt += c.pairs.len() as u64;
        counts.total_gt += c.gt_total as u64;
        for &(p, _) in &c.pairs {
            matched_any[p] = true;
        }
    }
    counts.matched_pred = matched_any.iter().filter(|&&b| b).count() as u64;
    Ok(counts)
}

/// For each pixel, how many thresholds it reaches (`value >= t`): the binarized map at
/// threshold k is `level > k`.
fn threshold_levels<T: Copy + Into<f64>>(prob: &Raster<T>, thresholds: &[f64]) -> Result<Raster<u32>> {
    let mut levels = Raster::filled(prob.width, prob.height, 0u32);
    for (i, (&value, level)) in prob.data.iter().zip(levels.data.iter_mut()).enumerate() {
        let value: f64 = value.into();
        if value.is_nan() {
            return Err(Error::invalid(
                "contour map",
                format!("NaN at ({}, {})", i % prob.width, i / prob.width),
            ));
        }
        *level = thresholds.partition_point(|&t| value >= t) as u32;
    }
    Ok(levels)
}
