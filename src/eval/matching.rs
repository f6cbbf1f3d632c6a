//! Pixel correspondence between two boundary maps, as the BSDS `correspondPixels`: a pixel
//! of one map may match a pixel of the other if their Euclidean distance is at most
//! `max_dist_px`; the matching is one-to-one, of maximum size, and among those of minimum
//! total cost, the cost of a pair being rint(100 × distance).

use crate::eval::assignment::{min_cost_max_matching, SparseBipartite, UNMATCHED};
use crate::{Error, Raster, Result};

/// BSDS's cost multiplier: a pair at distance d costs rint(100 d).
const COST_MULTIPLIER: f64 = 100.0;

/// The result of matching a predicted boundary map against a ground-truth one.
#[derive(Clone, Debug, PartialEq)]
pub struct Correspondence {
    /// `true` on predicted pixels that are matched.
    pub pred_matched: Raster<bool>,
    /// Number of matched pairs (matched predicted pixels = matched GT pixels).
    pub matched: usize,
    /// Number of predicted boundary pixels.
    pub pred_total: usize,
    /// Number of GT boundary pixels.
    pub gt_total: usize,
    /// The matched pairs as row-major pixel indices `(pred, gt)`, in increasing `pred`.
    pub pairs: Vec<(usize, usize)>,
    /// Total cost of the pairs, Σ rint(100 × distance in pixels).
    pub cost: u64,
}

/// The pixel offsets within the tolerance and their costs, cheapest first.
#[derive(Clone, Debug)]
pub struct Neighbourhood {
    radius: usize,
    offsets: Vec<(isize, isize, u32)>,
}

impl Neighbourhood {
    /// All offsets (dx, dy) with dx² + dy² ≤ max_dist_px², as the BSDS code enumerates
    /// them (a square of radius ⌈max_dist_px⌉ filtered by the squared distance).
    pub fn new(max_dist_px: f64) -> Result<Self> {
        if !(max_dist_px.is_finite() && max_dist_px >= 0.0) {
            return Err(Error::invalid(
                "max_dist",
                format!("{max_dist_px} pixels is not a finite distance >= 0"),
            ));
        }
        let radius = max_dist_px.ceil() as isize;
        let mut offsets = Vec::new();
        for dy in -radius..=radius {
            for dx in -radius..=radius {
                let d2 = (dx * dx + dy * dy) as f64;
                if d2 <= max_dist_px * max_dist_px {
                    let cost = (d2.sqrt() * COST_MULTIPLIER).round_ties_even() as u32;
                    offsets.push((dx, dy, cost));
                }
            }
        }
        offsets.sort_by_key(|&(dx, dy, c)| (c, dy, dx));
        Ok(Neighbourhood { radius: radius as usize, offsets })
    }

    /// The search radius ⌈max_dist_px⌉.
    pub fn radius(&self) -> usize {
        self.radius
    }
}

/// The BSDS tolerance in pixels: `max_dist` (a fraction) × the image diagonal.
pub fn tolerance_px(width: usize, height: usize, max_dist: f64) -> f64 {
    max_dist * ((width * width + height * height) as f64).sqrt()
}

/// Matches predicted boundary pixels to GT boundary pixels within `max_dist_px` pixels:
/// one-to-one, maximum number of pairs, then minimum Σ rint(100 × distance).
///
/// ```
/// use pileseg::{eval::correspond_pixels, Raster};
/// let mut pred = Raster::filled(5, 5, false);
/// let mut gt = pred.clone();
/// *pred.get_mut(1, 2) = true;
/// *gt.get_mut(2, 2) = true; // one pixel away
/// let c = correspond_pixels(&pred, &gt, 1.5)?;
/// assert_eq!((c.matched, c.cost), (1, 100));
/// assert_eq!(correspond_pixels(&pred, &gt, 0.5)?.matched, 0);
/// # Ok::<(), pileseg::Error>(())
/// ```
pub fn correspond_pixels(pred: &Raster<bool>, gt: &Raster<bool>, max_dist_px: f64) -> Result<Correspondence> {
    let neighbourhood = Neighbourhood::new(max_dist_px)?;
    correspond_with(pred, gt, &neighbourhood)
}

/// [`correspond_pixels`] with the neighbourhood computed once (for many calls).
pub fn correspond_with(
    pred: &Raster<bool>,
    gt: &Raster<bool>,
    neighbourhood: &Neighbourhood,
) -> Result<Correspondence> {
    if pred.size() != gt.size() {
        return Err(Error::shape(
            "correspond_pixels",
            format!("prediction {}x{} vs ground truth {}x{}", pred.width, pred.height, gt.width, gt.height),
        ));
    }
    let (width, height) = pred.size();
    let pred_pixels: Vec<usize> = (0..pred.data.len()).filter(|&p| pred.data[p]).collect();
    let gt_pixels: Vec<usize> = (0..gt.data.len()).filter(|&p| gt.data[p]).collect();
    let mut gt_id = vec![UNMATCHED; gt.data.len()];
    for (k, &p) in gt_pixels.iter().enumerate() {
        gt_id[p] = k as u32;
    }
    let mut start = Vec::with_capacity(pred_pixels.len() + 1);
    let mut right = Vec::new();
    let mut cost = Vec::new();
    start.push(0);
    let r = neighbourhood.radius as isize;
    for &p in &pred_pixels {
        let (x, y) = ((p % width) as isize, (p / width) as isize);
        let inside = x >= r && y >= r && x + r < width as isize && y + r < height as isize;
        for &(dx, dy, c) in &neighbourhood.offsets {
            let (qx, qy) = (x + dx, y + dy);
            if !inside && (qx < 0 || qy < 0 || qx >= width as isize || qy >= height as isize) {
                continue;
            }
            let id = gt_id[qy as usize * width + qx as usize];
            if id != UNMATCHED {
                right.push(id);
                cost.push(c);
            }
        }
        start.push(right.len());
    }
    let graph = SparseBipartite::from_csr(gt_pixels.len(), start, right, cost);
    let assignment = min_cost_max_matching(&graph);
    let mut pred_matched = Raster::filled(width, height, false);
    let mut pairs = Vec::with_capacity(assignment.matched);
    for (k, &j) in assignment.left_mate.iter().enumerate() {
        if j != UNMATCHED {
            pred_matched.data[pred_pixels[k]] = true;
            pairs.push((pred_pixels[k], gt_pixels[j as usize]));
        }
    }
    Ok(Correspondence {
        pred_matched,
        matched: assignment.matched,
        pred_total: pred_pixels.len(),
        gt_total: gt_pixels.len(),
        pairs,
        cost: assignment.cost,
    })
}
