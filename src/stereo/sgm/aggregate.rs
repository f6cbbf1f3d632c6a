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
//! keeps `L_r ≤ C + P2'`, so everything fits `u16` (`255 + 1024` per path, 16 paths).
//!
//! The paths are run in two sweeps over the image: the forward sweep (top to bottom,
//! left to right) carries every direction with `dy > 0` or `dy = 0, dx > 0`, the backward
//! sweep (bottom to top, right to left) the opposite ones. Each sweep keeps only the last
//! `dy + 1` rows of `L_r` per direction. The two sweeps run in parallel: in a first phase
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

/// Larger than any real `L_r` (at most `255 + 1024`), and `BIG + P1` does not overflow:
/// the value of the two padding disparities `-1` and `num_disp` around each pixel.
const BIG: u16 = 0x4000;

/// One step of the recurrence for one pixel and one direction. `prev` holds
/// `L_r(p - r, ·)` between two `BIG` pads (`num_disp + 2` values), `prev_min` its minimum;
/// writes `L_r(p, ·)` into `out[1..=num_disp]`, adds it to `sum`, returns its minimum.
#[inline(always)]
fn path_step(
    prev: &[u16],
    prev_min: u16,
    cost: &[u8],
    p1: u16,
    p2: u16,
    out: &mut [u16],
    sum: &mut [u16],
) -> u16 {
    let n = cost.len();
    let (below, same, above) = (&prev[..n], &prev[1..n + 1], &prev[2..n + 2]);
    let (out, sum) = (&mut out[1..n + 1], &mut sum[..n]);
    let jump = prev_min + p2;
    let mut new_min = u16::MAX;
    for d in 0..n {
        let best = same[d].min(below[d] + p1).min(above[d] + p1).min(jump);
        let value = cost[d] as u16 + best - prev_min;
        out[d] = value;
        sum[d] += value;
        new_min = new_min.min(value);
    }
    new_min
}

/// The first pixel of a path: `L_r(p, ·) = C(p, ·)`.
#[inline(always)]
fn path_start(cost: &[u8], out: &mut [u16], sum: &mut [u16]) -> u16 {
    let n = cost.len();
    let (out, sum) = (&mut out[1..n + 1], &mut sum[..n]);
    let mut new_min = u16::MAX;
    for d in 0..n {
        let value = cost[d] as u16;
        out[d] = value;
        sum[d] += value;
        new_min = new_min.min(value);
    }
    new_min
}

/// The last `dy + 1` rows of `L_r` (and of its per-pixel minimum) for one direction.
struct PathRows {
    dir: Direction,
    lr: Vec<Vec<u16>>,
    min: Vec<Vec<u16>>,
}

/// The state of one sweep: its directions' recent rows and a cost-row buffer.
struct Sweep<'a> {
    volume: &'a CostVolume,
    image: &'a Raster<u8>,
    backward: bool,
    p1: u16,
    p2_table: [u16; 256],
    paths: Vec<PathRows>,
    costs: Vec<u8>,
}

impl<'a> Sweep<'a> {
    fn new(volume: &'a CostVolume, image: &'a Raster<u8>, params: &SgmParams, backward: bool) -> Self {
        let (w, nd) = (volume.width(), volume.num_disp());
        let paths = sweep_directions(params.paths)
            .into_iter()
            .map(|dir| {
                let slots = dir.dy as usize + 1;
                PathRows { dir, lr: vec![vec![BIG; w * (nd + 2)]; slots], min: vec![vec![0; w]; slots] }
            })
            .collect();
        Sweep {
            volume,
            image,
            backward,
            p1: params.p1,
            p2_table: params.p2_table(),
            paths,
            costs: vec![0; w * nd],
        }
    }

    /// Runs every direction of the sweep over sweep row `r` and adds `L_r` of each into
    /// `sum` (`width × num_disp`, image column order).
    fn scan_row(&mut self, r: usize, sum: &mut [u16]) {
        let (w, nd) = (self.volume.width(), self.volume.num_disp());
        let stride = nd + 2;
        let (image, backward, p1) = (self.image, self.backward, self.p1);
        // Image column and row of sweep column `i`, sweep row `r`.
        let real = |i: usize, r: usize| if backward { (w - 1 - i, image.height - 1 - r) } else { (i, r) };
        let (_, y) = real(0, r);
        self.volume.row(y, &mut self.costs);
        for path in &mut self.paths {
            let Direction { dx, dy } = path.dir;
            let slots = dy as usize + 1;
            let cur = r % slots;
            let has_prev_row = r >= dy as usize;
            let prev = (r + slots - dy as usize) % slots;
            for i in 0..w {
                let (x, _) = real(i, r);
                let cost = &self.costs[x * nd..(x + 1) * nd];
                let acc = &mut sum[x * nd..(x + 1) * nd];
                let pred = i as i64 - dx as i64;
                if !has_prev_row || pred < 0 || pred >= w as i64 {
                    let out = &mut path.lr[cur][i * stride..(i + 1) * stride];
                    path.min[cur][i] = path_start(cost, out, acc);
                    continue;
                }
                let pred = pred as usize;
                let (px, py) = real(pred, r - dy as usize);
                let step = image.get(x, y).abs_diff(*image.get(px, py));
                let p2 = self.p2_table[step as usize];
                let prev_min = path.min[prev][pred];
                let new_min = if dy == 0 {
                    // Same row: the predecessor (pred < i) was written earlier in this loop.
                    let (before, after) = path.lr[cur].split_at_mut(i * stride);
                    let prev_lr = &before[pred * stride..(pred + 1) * stride];
                    path_step(prev_lr, prev_min, cost, p1, p2, &mut after[..stride], acc)
                } else {
                    let (prev_row, cur_row) = two_rows(&mut path.lr, prev, cur);
                    let prev_lr = &prev_row[pred * stride..(pred + 1) * stride];
                    let out = &mut cur_row[i * stride..(i + 1) * stride];
                    path_step(prev_lr, prev_min, cost, p1, p2, out, acc)
                };
                path.min[cur][i] = new_min;
            }
        }
    }
}

/// Shared access to ring slot `a` and mutable access to slot `b` (`a != b`).
fn two_rows(rows: &mut [Vec<u16>], a: usize, b: usize) -> (&[u16], &mut [u16]) {
    debug_assert_ne!(a, b);
    if a < b {
        let (lo, hi) = rows.split_at_mut(b);
        (&lo[a], &mut hi[0])
    } else {
        let (lo, hi) = rows.split_at_mut(a);
        (&hi[0], &mut lo[b])
    }
}

/// Aggregates the costs of `volume` along the paths of `params` and calls
/// `finish(y, s_row, &mut rows[y])` once per image row with the complete `S` of that row
/// (`width × num_disp`, disparity index fastest). `image` is the left (reference) image
/// that `P2'` adapts to; `rows.len()` must be the image height. Runs the two sweeps on
/// two rayon tasks; the output does not depend on the thread count.
pub fn aggregate_rows<R: Send>(
    volume: &CostVolume,
    image: &Raster<u8>,
    params: &SgmParams,
    rows: &mut [R],
    finish: impl Fn(usize, &[u16], &mut R) + Sync,
) {
    let (w, h, nd) = (image.width, image.height, volume.num_disp());
    debug_assert_eq!(rows.len(), h);
    if w == 0 || h == 0 {
        return;
    }
    let row_len = w * nd;
    let mid = h / 2;
    let mut partial = vec![0u16; h * row_len];
    let (partial_top, partial_bottom) = partial.split_at_mut(mid * row_len);
    let mut forward = Sweep::new(volume, image, params, false);
    let mut backward = Sweep::new(volume, image, params, true);
    // Phase 1: forward over rows 0..mid, backward over rows h-1 down to mid, storing.
    rayon::join(
        || {
            for (y, sum) in partial_top.chunks_exact_mut(row_len).enumerate() {
                forward.scan_row(y, sum);
            }
        },
        || {
            for (offset, sum) in partial_bottom.chunks_exact_mut(row_len).enumerate().rev() {
                backward.scan_row(h - 1 - (mid + offset), sum);
            }
        },
    );
    // Phase 2: each sweep crosses into the other's half and completes its rows.
    let (rows_top, rows_bottom) = rows.split_at_mut(mid);
    let (partial_top, partial_bottom) = (&*partial_top, &*partial_bottom);
    let finish = &finish;
    rayon::join(
        || {
            for (offset, out) in rows_bottom.iter_mut().enumerate() {
                let y = mid + offset;
                let mut sum = partial_bottom[offset * row_len..(offset + 1) * row_len].to_vec();
                forward.scan_row(y, &mut sum);
                finish(y, &sum, out);
            }
        },
        || {
            for (y, out) in rows_top.iter_mut().enumerate().rev() {
                let mut sum = partial_top[y * row_len..(y + 1) * row_len].to_vec();
                backward.scan_row(h - 1 - y, &mut sum);
                finish(y, &sum, out);
            }
        },
    );
}
