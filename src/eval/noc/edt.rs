//! The exact squared Euclidean distance transform of a region, in integers (Meijster,
//! Roerdink & Hesselink, *A general algorithm for computing distance transforms in linear
//! time*, 2000): a column pass by row sweeps, then the lower envelope of parabolas along
//! each row. Both passes run row by row over the region's bounding box, so a click costs
//! O(pixels of the box) with sequential memory access.
//!
//! The image border counts as outside (the region zero-padded by one pixel): every pixel
//! beyond the bounding box is outside the region, and the cells just around the box, beyond
//! the image border where the box touches it, are the nearest of them.

use crate::data::distance::Window;
use crate::Raster;

/// Squared Euclidean distance from every pixel of `region` (nonzero = inside) to the
/// nearest pixel outside it, pixels beyond the image border counting as outside (so a
/// region pixel on the border gets 1); 0 outside the region. Exact (integers).
///
/// ```
/// use pileseg::{eval::noc::squared_edt, Raster};
/// let mut region = Raster::filled(7, 5, 0u8);
/// for y in 0..5 { for x in 1..6 { *region.get_mut(x, y) = 1; } }
/// let d = squared_edt(&region);
/// assert_eq!(d.row(2), &[0, 1, 4, 9, 4, 1, 0]);
/// assert_eq!(d.row(0), &[0, 1, 1, 1, 1, 1, 0]);
/// ```
pub fn squared_edt(region: &Raster<u8>) -> Raster<u64> {
    let size = region.size();
    let mut out = Raster::filled(size.0, size.1, 0u64);
    for_depths(size, |i| region.data[i] != 0, |i, d| out.data[i] = d);
    out
}

/// Calls `visit(i, d)`, in raster order, for every pixel `i` of the region `inside` of a
/// `w × h` image with its squared depth `d` (as [`squared_edt`]).
pub(super) fn for_depths(
    (w, h): (usize, usize),
    inside: impl Fn(usize) -> bool,
    mut visit: impl FnMut(usize, u64),
) {
    let Some(window) = Window::bounding(&inside, (w, h)) else { return };
    let (ww, wh) = window.size();
    let at = |x: usize, y: usize| (window.y0 + y) * w + window.x0 + x;
    // Column pass: g = distance along the column to the nearest outside cell, the rows just
    // above and below the box being outside. Down, then up.
    let mut g = vec![0u32; ww * wh];
    for y in 0..wh {
        for x in 0..ww {
            if inside(at(x, y)) {
                g[y * ww + x] = if y == 0 { 1 } else { g[(y - 1) * ww + x] + 1 };
            }
        }
    }
    for x in 0..ww {
        g[(wh - 1) * ww + x] = g[(wh - 1) * ww + x].min(1);
    }
    for y in (0..wh - 1).rev() {
        let (row, below) = g[y * ww..(y + 2) * ww].split_at_mut(ww);
        for (d, &b) in row.iter_mut().zip(below.iter()) {
            *d = (*d).min(b + 1);
        }
    }
    // Row pass over the row with one outside cell at each end.
    let m = ww + 2;
    let mut envelope = Envelope::new(m);
    for y in 0..wh {
        envelope.f[0] = 0;
        envelope.f[m - 1] = 0;
        for x in 0..ww {
            envelope.f[x + 1] = u64::from(g[y * ww + x]).pow(2) as i64;
        }
        envelope.solve();
        for x in 0..ww {
            // g ≥ 1 exactly on the region.
            if g[y * ww + x] != 0 {
                visit(at(x, y), envelope.out[x + 1] as u64);
            }
        }
    }
}

/// The lower envelope of the parabolas `u ↦ (u − i)² + f[i]` over a row: `out[u]` is
/// `min_i (u − i)² + f[i]`.
struct Envelope {
    f: Vec<i64>,
    out: Vec<i64>,
    /// Roots of the envelope's parabolas, left to right.
    s: Vec<usize>,
    /// First cell where each of them is the lowest.
    t: Vec<usize>,
}

impl Envelope {
    fn new(m: usize) -> Envelope {
        Envelope { f: vec![0; m], out: vec![0; m], s: vec![0; m], t: vec![0; m] }
    }

    /// The parabola rooted at `i`, at `u`.
    fn at(&self, u: usize, i: usize) -> i64 {
        (u as i64 - i as i64).pow(2) + self.f[i]
    }

    /// The first cell from which the parabola of `u` is at most that of `i < u`, less one:
    /// ⌊(u² − i² + f[u] − f[i]) / 2(u − i)⌋.
    fn separation(&self, i: usize, u: usize) -> i64 {
        let (i2, u2) = ((i * i) as i64, (u * u) as i64);
        (u2 - i2 + self.f[u] - self.f[i]).div_euclid(2 * (u - i) as i64)
    }

    fn solve(&mut self) {
        let m = self.f.len();
        let mut k = 1;
        self.s[0] = 0;
        self.t[0] = 0;
        for u in 1..m {
            while k > 0 && self.at(self.t[k - 1], self.s[k - 1]) > self.at(self.t[k - 1], u) {
                k -= 1;
            }
            if k == 0 {
                self.s[0] = u;
                self.t[0] = 0;
                k = 1;
            } else {
                let from = 1 + self.separation(self.s[k - 1], u);
                if from < m as i64 {
                    self.s[k] = u;
                    self.t[k] = from as usize;
                    k += 1;
                }
            }
        }
        for u in (0..m).rev() {
            self.out[u] = self.at(u, self.s[k - 1]);
            if u == self.t[k - 1] {
                k -= 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_is_the_minimum_of_its_parabolas() {
        let f = [0, 9, 1, 16, 4, 0, 25, 2, 2, 0];
        let mut e = Envelope::new(f.len());
        e.f.copy_from_slice(&f);
        e.solve();
        for u in 0..f.len() {
            let want = (0..f.len()).map(|i| (u as i64 - i as i64).pow(2) + f[i]).min().unwrap();
            assert_eq!(e.out[u], want, "at {u}");
        }
    }
}
