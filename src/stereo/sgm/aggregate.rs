//! Semi-global cost aggregation: the one direction-parameterised path scan.
//!
//! For a path direction `r`, the aggregated cost of pixel `p` at disparity `d` is
//!
//! ```text
//! L_r(p, d) = C(p, d) + min( L_r(p - r, d),
//!                            L_r(p - r, d - 1) + P1,
//!                            L_r(p - r, d + 1) + P1,
//!                            min_k L_r(p - r, k) + P2'(p, r) )
//!                     - min_k L_r(p - r, k)
//! ```
//!
//! with `L_r(p, d) = C(p, d)` where the path enters the image, `P2'(p, r) =
//! max(P1 + 1, P2 · g / (g + |I(p) - I(p - r)|))` (see [`SgmParams::p2_table`]) and
//! `S(p, d) = Σ_r L_r(p, d)` the sum over all paths. Subtracting the previous minimum
//! keeps `0 ≤ L_r ≤ C + P2'`, and `SgmParams` requires the largest cost plus `P2` to be at
//! most 255, so `L_r` is exact in a byte (32 disparities per 256-bit vector) and `S` in
//! `u16` (16 paths of 255).
//!
//! The paths are run in two sweeps over the image: the forward sweep (top to bottom,
//! left to right) carries every direction with `dy > 0` or `dy = 0, dx > 0`, the backward
//! sweep (bottom to top, right to left) the opposite ones. Each sweep keeps only the last
//! `max dy + 1` rows of `L_r` for its directions. The two sweeps run in parallel: in a first phase
//! the forward sweep covers the top half and the backward sweep the bottom half, each
//! storing its row sums; in the second phase each sweep crosses into the other half, adds
//! the stored sums of the other sweep and hands the complete rows of `S` on. Only one
//! `u16` volume of partial sums is stored, and sums are exact integers, so the result
//! is the same for any thread count.

use super::cost::CostVolume;
use super::params::{Paths, SgmParams};
use crate::Raster;

/// A path direction `(dx, dy)` in the frame of its sweep: the predecessor of pixel
/// `(i, r)` is `(i - dx, r - dy)`. In the backward sweep the frame is mirrored in both
/// axes, so the same list gives the opposite real directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Direction {
    /// Column step.
    pub dx: i32,
    /// Row step (0, 1 or 2).
    pub dy: i32,
}

/// The directions of one sweep (half of the paths; the other sweep mirrors them).
pub fn sweep_directions(paths: Paths) -> Vec<Direction> {
    let d = |dx, dy| Direction { dx, dy };
    let mut dirs = vec![d(1, 0), d(0, 1)];
    if matches!(paths, Paths::Eight | Paths::Sixteen) {
        dirs.extend([d(1, 1), d(-1, 1)]);
    }
    if paths == Paths::Sixteen {
        dirs.extend([d(2, 1), d(1, 2), d(-1, 2), d(-2, 1)]);
    }
    dirs
}

/// Disparities handled per vector step. Rows of costs and of `S` hold
/// [`disparity_stride`] values per pixel (`num_disp` rounded up to a multiple of this);
/// the padding lanes hold `BIG` in `L_r` and are never selected.
pub const LANES: usize = 32;

/// Values per pixel in cost rows and `S` rows: `num_disp` rounded up to [`LANES`].
pub fn disparity_stride(num_disp: usize) -> usize {
    num_disp.div_ceil(LANES) * LANES
}

/// At most this many directions per sweep (16 paths).
const MAX_DIRS: usize = 8;

/// The value of the padding disparities around each pixel (index `-1`, and `num_disp` up
/// to the stride): never below a real `L_r`, and `BIG + P1` saturates to `BIG`, so it
/// never wins the minimum over a real value.
const BIG: u8 = u8::MAX;

type Lane = [u8; LANES];

#[inline(always)]
fn lane(values: &[u8], at: usize) -> Lane {
    values[at..at + LANES].try_into().expect("a lane is LANES values")
}

/// The recurrence for one pixel and every direction of a sweep, `LANES` disparities at a
/// time. For direction `j`: `prev[j]` holds `L_r(p - r_j, ·)` between pads (`stride + 2`
/// values; an all-zero row where the path enters the image, which makes `L_r = C`),
/// `prev_min[j]` its minimum, `p2[j]` the adapted `P2'`. Writes `L_r(p, ·)` of direction
/// `j` into `out[j * (stride + 2) + 1..][..stride]`, `base + Σ_j L_r(p, ·)` into `sum`
/// (`base` = 0 if `None`) and each direction's minimum into `new_min`. `keep` and `pad`
/// (one lane mask each per disparity) force the padding disparities to `BIG`.
#[allow(clippy::too_many_arguments, reason = "the hot kernel takes plain slices, not a struct")]
#[inline(always)]
fn scan_pixel(
    prev: &[&[u8]],
    prev_min: &[u8],
    p2: &[u8],
    p1: u8,
    cost: &[u8],
    (keep, pad): (&[u8], &[u8]),
    base: Option<&[u16]>,
    out: &mut [u8],
    sum: &mut [u16],
    new_min: &mut [u8],
) {
    let stride = sum.len();
    let segment = stride + 2;
    let mut mins = [[u8::MAX; LANES]; MAX_DIRS];
    for c in (0..stride).step_by(LANES) {
        let (cost_c, keep_c, pad_c) = (lane(cost, c), lane(keep, c), lane(pad, c));
        let mut acc: [u16; LANES] = match base {
            Some(b) => b[c..c + LANES].try_into().expect("a lane is LANES values"),
            None => [0; LANES],
        };
        for (j, (&prev_j, min_j)) in prev.iter().zip(mins.iter_mut()).enumerate() {
            let (below, same, above) = (lane(prev_j, c), lane(prev_j, c + 1), lane(prev_j, c + 2));
            let (pm, jump) = (prev_min[j], prev_min[j] + p2[j]);
            let mut value = [0u8; LANES];
            for l in 0..LANES {
                let best =
                    same[l].min(below[l].saturating_add(p1)).min(above[l].saturating_add(p1)).min(jump);
                value[l] = ((cost_c[l] + (best - pm)) & keep_c[l]) | pad_c[l];
                acc[l] += value[l] as u16;
                min_j[l] = min_j[l].min(value[l]);
            }
            out[j * segment + 1 + c..][..LANES].copy_from_slice(&value);
        }
        sum[c..c + LANES].copy_from_slice(&acc);
    }
    for (m, lanes) in new_min.iter_mut().zip(&mins) {
        *m = lanes.iter().copied().min().unwrap_or(u8::MAX);
    }
}

/// The state of one sweep: the last rows of `L_r` for all its directions (a ring of
/// `max dy + 1` slots, each `width × directions × (stride + 2)`, and their per-pixel
/// minima), and a cost-row buffer.
struct Sweep<'a> {
    volume: &'a CostVolume,
    image: &'a Raster<u8>,
    backward: bool,
    p1: u8,
    p2_table: [u8; 256],
    dirs: Vec<Direction>,
    stride: usize,
    lr: Vec<Vec<u8>>,
    min: Vec<Vec<u8>>,
    costs: Vec<u8>,
    zero: Vec<u8>,
    keep: Vec<u8>,
    pad: Vec<u8>,
}

impl<'a> Sweep<'a> {
    fn new(volume: &'a CostVolume, image: &'a Raster<u8>, params: &SgmParams, backward: bool) -> Self {
        let (w, nd) = (volume.width(), volume.num_disp());
        let stride = disparity_stride(nd);
        let dirs = sweep_directions(params.paths);
        let slots = dirs.iter().map(|d| d.dy as usize).max().unwrap_or(0) + 1;
        let block = dirs.len() * (stride + 2);
        Sweep {
            volume,
            image,
            backward,
            // Both fit a byte: validated P1 < P2 <= 255 - largest cost.
            p1: params.p1 as u8,
            p2_table: params.p2_table().map(|p2| p2 as u8),
            stride,
            lr: vec![vec![BIG; w * block]; slots],
            min: vec![vec![0; w * dirs.len()]; slots],
            dirs,
            costs: vec![0; w * stride],
            zero: vec![0; stride + 2],
            keep: (0..stride).map(|k| if k < nd { u8::MAX } else { 0 }).collect(),
            pad: (0..stride).map(|k| if k < nd { 0 } else { BIG }).collect(),
        }
    }

    /// Runs every direction of the sweep over sweep row `r` and writes `base + Σ_r L_r`
    /// (`base` = 0 if `None`) into `out`; both are `width × stride`, image column order.
    fn scan_row(&mut self, r: usize, base: Option<&[u16]>, out: &mut [u16]) {
        let (w, h, stride) = (self.image.width, self.image.height, self.stride);
        let (ndirs, segment) = (self.dirs.len(), stride + 2);
        let block = ndirs * segment;
        let backward = self.backward;
        let real_y = |r: usize| if backward { h - 1 - r } else { r };
        let real_x = |i: usize| if backward { w - 1 - i } else { i };
        let y = real_y(r);
        self.volume.row(y, &mut self.costs);
        let (image, p1, p2_table) = (self.image, self.p1, &self.p2_table);
        let here = image.row(y);
        let slots = self.lr.len();
        let cur = r % slots;
        // Per direction: (dx, predecessor slot, image row of the predecessors) when the
        // predecessor row exists.
        let geometry: Vec<Option<(i64, usize, &[u8])>> = self
            .dirs
            .iter()
            .map(|d| {
                let dy = d.dy as usize;
                (r >= dy).then(|| (d.dx as i64, (r - dy) % slots, image.row(real_y(r - dy))))
            })
            .collect();
        let (lr_before, lr_rest) = self.lr.split_at_mut(cur);
        let (lr_cur, lr_after) = lr_rest.split_first_mut().expect("cur < slots");
        let (min_before, min_rest) = self.min.split_at_mut(cur);
        let (min_cur, min_after) = min_rest.split_first_mut().expect("cur < slots");
        let masks = (&self.keep[..], &self.pad[..]);
        for i in 0..w {
            let x = real_x(i);
            let (lr_done, lr_here) = lr_cur.split_at_mut(i * block);
            let (min_done, min_here) = min_cur.split_at_mut(i * ndirs);
            let mut prev: [&[u8]; MAX_DIRS] = [&self.zero; MAX_DIRS];
            let mut prev_min = [0u8; MAX_DIRS];
            let mut p2 = [0u8; MAX_DIRS];
            for (j, geo) in geometry.iter().enumerate() {
                let Some((dx, slot, pred_row)) = *geo else { continue };
                let pred = i as i64 - dx;
                if pred < 0 || pred >= w as i64 {
                    continue;
                }
                let pred = pred as usize;
                let (lr_src, min_src): (&[u8], &[u8]) = match slot.cmp(&cur) {
                    std::cmp::Ordering::Equal => (lr_done, min_done),
                    std::cmp::Ordering::Less => (&lr_before[slot], &min_before[slot]),
                    std::cmp::Ordering::Greater => (&lr_after[slot - cur - 1], &min_after[slot - cur - 1]),
                };
                prev[j] = &lr_src[pred * block + j * segment..][..segment];
                prev_min[j] = min_src[pred * ndirs + j];
                p2[j] = p2_table[here[x].abs_diff(pred_row[real_x(pred)]) as usize];
            }
            scan_pixel(
                &prev[..ndirs],
                &prev_min,
                &p2,
                p1,
                &self.costs[x * stride..][..stride],
                masks,
                base.map(|b| &b[x * stride..][..stride]),
                &mut lr_here[..block],
                &mut out[x * stride..][..stride],
                &mut min_here[..ndirs],
            );
        }
    }
}

/// Aggregates the costs of `volume` along the paths of `params` and calls
/// `finish(y, s_row, &mut rows[y])` once per image row with the complete `S` of that row
/// (`width × disparity_stride(num_disp)`, disparity index fastest; the padding values past
/// `num_disp` are meaningless). `image` is the left (reference) image
/// that `P2'` adapts to; `rows.len()` must be the image height. Runs the two sweeps on
/// two rayon tasks; the output does not depend on the thread count.
pub fn aggregate_rows<R: Send>(
    volume: &CostVolume,
    image: &Raster<u8>,
    params: &SgmParams,
    rows: &mut [R],
    finish: impl Fn(usize, &[u16], &mut R) + Sync,
) {
    let (w, h) = (image.width, image.height);
    debug_assert_eq!(rows.len(), h);
    if w == 0 || h == 0 {
        return;
    }
    let row_len = w * disparity_stride(volume.num_disp());
    let mid = h / 2;
    let mut partial = vec![0u16; h * row_len];
    let (partial_top, partial_bottom) = partial.split_at_mut(mid * row_len);
    let mut forward = Sweep::new(volume, image, params, false);
    let mut backward = Sweep::new(volume, image, params, true);
    // Phase 1: forward over rows 0..mid, backward over rows h-1 down to mid, storing.
    rayon::join(
        || {
            for (y, sum) in partial_top.chunks_exact_mut(row_len).enumerate() {
                forward.scan_row(y, None, sum);
            }
        },
        || {
            for (offset, sum) in partial_bottom.chunks_exact_mut(row_len).enumerate().rev() {
                backward.scan_row(h - 1 - (mid + offset), None, sum);
            }
        },
    );
    // Phase 2: each sweep crosses into the other's half and completes its rows.
    let (rows_top, rows_bottom) = rows.split_at_mut(mid);
    let (partial_top, partial_bottom) = (&*partial_top, &*partial_bottom);
    let finish = &finish;
    rayon::join(
        || {
            let mut sum = vec![0u16; row_len];
            for (offset, out) in rows_bottom.iter_mut().enumerate() {
                let y = mid + offset;
                forward.scan_row(
                    y,
                    Some(&partial_bottom[offset * row_len..(offset + 1) * row_len]),
                    &mut sum,
                );
                finish(y, &sum, out);
            }
        },
        || {
            let mut sum = vec![0u16; row_len];
            for (y, out) in rows_top.iter_mut().enumerate().rev() {
                backward.scan_row(h - 1 - y, Some(&partial_top[y * row_len..(y + 1) * row_len]), &mut sum);
                finish(y, &sum, out);
            }
        },
    );
}
