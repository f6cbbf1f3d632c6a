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

/// The pixel offsets within the tolerance and their costs: for each row offset dy, the
/// column offsets |dx| ≤ `half_width[dy]` (the tolerance disc is convex).
#[derive(Clone, Debug)]
pub struct Neighbourhood {
    radius: usize,
    /// Indexed by dy + radius; -1 if the row holds no offset.
    half_width: Vec<isize>,
    /// Cost of offset (dx, dy) at `(dy + radius) * (2 radius + 1) + dx + radius`.
    costs: Vec<u32>,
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
        let side = 2 * radius + 1;
        let mut half_width = vec![-1isize; side as usize];
        let mut costs = vec![u32::MAX; (side * side) as usize];
        for dy in -radius..=radius {
            for dx in -radius..=radius {
                let d2 = (dx * dx + dy * dy) as f64;
                if d2 <= max_dist_px * max_dist_px {
                    costs[((dy + radius) * side + dx + radius) as usize] =
                        (d2.sqrt() * COST_MULTIPLIER).round_ties_even() as u32;
                    let h = &mut half_width[(dy + radius) as usize];
                    *h = (*h).max(dx.abs());
                }
            }
        }
        Ok(Neighbourhood { radius: radius as usize, half_width, costs })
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
    let matching = match_pairs(pred, gt, neighbourhood)?;
    let mut pred_matched = Raster::filled(pred.width, pred.height, false);
    for &(p, _) in &matching.pairs {
        pred_matched.data[p] = true;
    }
    Ok(Correspondence {
        pred_matched,
        matched: matching.pairs.len(),
        pred_total: matching.pred_total,
        gt_total: matching.gt_total,
        pairs: matching.pairs,
        cost: matching.cost,
    })
}

/// The pairs of [`correspond_with`] without the per-pixel map.
pub(crate) struct PixelPairs {
    /// `(pred, gt)` row-major pixel indices, in increasing `pred`.
    pub(crate) pairs: Vec<(usize, usize)>,
    pub(crate) pred_total: usize,
    pub(crate) gt_total: usize,
    pub(crate) cost: u64,
}

pub(crate) fn match_pairs(
    pred: &Raster<bool>,
    gt: &Raster<bool>,
    neighbourhood: &Neighbourhood,
) -> Result<PixelPairs> {
    if pred.size() != gt.size() {
        return Err(Error::shape(
            "correspond_pixels",
            format!("prediction {}x{} vs ground truth {}x{}", pred.width, pred.height, gt.width, gt.height),
        ));
    }
    let pred_total = pred.data.iter().filter(|&&b| b).count();
    let gt_total = gt.data.iter().filter(|&&b| b).count();
    // Build the pair graph from the side with fewer pixels (the look-ups dominate), and
    // solve it in that orientation: the objective is symmetric.
    let pred_is_left = pred_total <= gt_total;
    let (left_map, right_map) = if pred_is_left { (pred, gt) } else { (gt, pred) };
    let (graph, left_pixels, right_pixels) = pair_graph(left_map, right_map, neighbourhood);
    let assignment = min_cost_max_matching(&graph);
    let mut pairs = Vec::with_capacity(assignment.matched);
    for (k, &m) in assignment.left_mate.iter().enumerate() {
        if m != UNMATCHED {
            let (a, b) = (left_pixels[k], right_pixels[m as usize]);
            pairs.push(if pred_is_left { (a, b) } else { (b, a) });
        }
    }
    pairs.sort_unstable();
    Ok(PixelPairs { pairs, pred_total, gt_total, cost: assignment.cost })
}

/// The sparse graph of pairs within the tolerance. Left nodes are the `true` pixels of
/// `left_map` that have a partner, right nodes the `true` pixels of `right_map` reached
/// from them (numbered as first reached); returns the graph and both pixel lists.
fn pair_graph(
    left_map: &Raster<bool>,
    right_map: &Raster<bool>,
    neighbourhood: &Neighbourhood,
) -> (SparseBipartite, Vec<usize>, Vec<usize>) {
    let (width, height) = right_map.size();
    let bits = BitRows::new(right_map);
    let mut right_id = vec![UNMATCHED; right_map.data.len()];
    let mut right_pixels = Vec::new();
    let mut left_pixels = Vec::new();
    let mut start = vec![0];
    let mut right = Vec::new();
    let mut cost = Vec::new();
    let r = neighbourhood.radius as isize;
    let side = 2 * r + 1;
    for (p, _) in left_map.data.iter().enumerate().filter(|(_, &b)| b) {
        let (x, y) = ((p % width) as isize, (p / width) as isize);
        for dy in -r..=r {
            let h = neighbourhood.half_width[(dy + r) as usize];
            let qy = y + dy;
            if h < 0 || qy < 0 || qy >= height as isize {
                continue;
            }
            let (lo, hi) = ((x - h).max(0) as usize, (x + h).min(width as isize - 1) as usize);
            // The costs of this row offset, indexed by dx + r.
            let cost_row = &neighbourhood.costs[((dy + r) * side) as usize..((dy + r + 1) * side) as usize];
            bits.for_each_set(qy as usize, lo, hi, |qx| {
                let q = qy as usize * width + qx;
                if right_id[q] == UNMATCHED {
                    right_id[q] = right_pixels.len() as u32;
                    right_pixels.push(q);
                }
                right.push(right_id[q]);
                cost.push(cost_row[(qx as isize - x + r) as usize]);
            });
        }
        if right.len() > start[start.len() - 1] {
            left_pixels.push(p);
            start.push(right.len());
        }
    }
    (SparseBipartite::from_csr(right_pixels.len(), start, right, cost), left_pixels, right_pixels)
}

/// A binary map as rows of 64-bit words, to find the set pixels of a row segment fast.
struct BitRows {
    words_per_row: usize,
    words: Vec<u64>,
}

impl BitRows {
    fn new(map: &Raster<bool>) -> Self {
        let words_per_row = map.width.div_ceil(64);
        let mut words = vec![0u64; words_per_row * map.height];
        for y in 0..map.height {
            let row = &mut words[y * words_per_row..(y + 1) * words_per_row];
            for (word, chunk) in row.iter_mut().zip(map.row(y).chunks(64)) {
                *word = chunk.iter().enumerate().fold(0u64, |w, (i, &b)| w | (b as u64) << i);
            }
        }
        BitRows { words_per_row, words }
    }

    /// Calls `f(x)` for every set pixel of row `y` with `lo <= x <= hi`, increasing.
    #[inline]
    fn for_each_set(&self, y: usize, lo: usize, hi: usize, mut f: impl FnMut(usize)) {
        let row = &self.words[y * self.words_per_row..(y + 1) * self.words_per_row];
        for (w, &bits) in row.iter().enumerate().take(hi / 64 + 1).skip(lo / 64) {
            let mut word = bits;
            if w == lo / 64 {
                word &= u64::MAX << (lo % 64);
            }
            if w == hi / 64 && hi % 64 != 63 {
                word &= (1u64 << (hi % 64 + 1)) - 1;
            }
            while word != 0 {
                f(w * 64 + word.trailing_zeros() as usize);
                word &= word - 1;
            }
        }
    }
}
