//! Exact Euclidean distance transforms (Felzenszwalb & Huttenlocher 2012), computed only
//! over the window that can hold an answer: an instance's bounding box (plus a margin where
//! distances outside it matter). Squared distances are integers, so the windowed results
//! equal the whole-image ones bit for bit.

use crate::Raster;

/// One-dimensional squared distance transform: `out[q] = min_p (q − p)² + f[p]`, the lower
/// envelope of parabolas rooted at each `p`; `v` holds the envelope's parabolas and `z` the
/// boundaries between them. `f` is finite.
fn edt_1d(f: &[f64], out: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let mut k = 0;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        let mut s;
        loop {
            let p = v[k];
            s = ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q - p) as f64);
            if s <= z[k] {
                // The new parabola hides parabola k entirely (z[0] = -inf stops at k = 0).
                k -= 1;
            } else {
                break;
            }
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    k = 0;
    for (q, o) in out.iter_mut().enumerate().take(n) {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        *o = (q as f64 - v[k] as f64).powi(2) + f[v[k]];
    }
}

/// In place on a `w × h` grid holding 0 at the sites and [`far`] elsewhere: the squared
/// distance of every cell to its nearest site (exact wherever a site exists; `far` stays
/// `far` or more where none does).
fn squared_edt(grid: &mut [f64], (w, h): (usize, usize)) {
    debug_assert_eq!(grid.len(), w * h);
    let n = w.max(h);
    let (mut f, mut out, mut v, mut z) = (vec![0.0; n], vec![0.0; n], vec![0usize; n], vec![0.0; n + 1]);
    for x in 0..w {
        for y in 0..h {
            f[y] = grid[y * w + x];
        }
        edt_1d(&f[..h], &mut out[..h], &mut v, &mut z);
        for y in 0..h {
            grid[y * w + x] = out[y];
        }
    }
    for row in grid.chunks_exact_mut(w) {
        f[..w].copy_from_slice(row);
        edt_1d(&f[..w], &mut out[..w], &mut v, &mut z);
        row.copy_from_slice(&out[..w]);
    }
}

/// A squared distance larger than any within a `w × h` grid.
fn far((w, h): (usize, usize)) -> f64 {
    ((w * w + h * h) as f64) * 4.0
}

/// A window of an image: columns `x0..x1`, rows `y0..y1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    /// First column.
    pub x0: usize,
    /// First row.
    pub y0: usize,
    /// One past the last column.
    pub x1: usize,
    /// One past the last row.
    pub y1: usize,
}

impl Window {
    /// The bounding box of the cells of a `w × h` image where `inside` holds, `None` if
    /// there are none.
    pub fn bounding(inside: impl Fn(usize) -> bool, (w, h): (usize, usize)) -> Option<Window> {
        let mut b: Option<Window> = None;
        for y in 0..h {
            let row = y * w;
            let Some(first) = (0..w).find(|&x| inside(row + x)) else { continue };
            let last = (first..w).rev().find(|&x| inside(row + x)).expect("first is inside");
            b = Some(match b {
                None => Window { x0: first, y0: y, x1: last + 1, y1: y + 1 },
                Some(b) => Window { x0: b.x0.min(first), y0: b.y0, x1: b.x1.max(last + 1), y1: y + 1 },
            });
        }
        b
    }

    /// Grown by `margin` on every side, clipped to a `w × h` image.
    pub fn grown(self, margin: usize, (w, h): (usize, usize)) -> Window {
        Window {
            x0: self.x0.saturating_sub(margin),
            y0: self.y0.saturating_sub(margin),
            x1: (self.x1 + margin).min(w),
            y1: (self.y1 + margin).min(h),
        }
    }

    /// Columns and rows.
    pub fn size(&self) -> (usize, usize) {
        (self.x1 - self.x0, self.y1 - self.y0)
    }
}

/// Squared distances, over `window` of a `w`-wide image, from each cell to the nearest
/// site (`site(i)` for image index `i`) inside the window; with `ring`, the cells just
/// outside the window count as sites too. Row-major over the window; `None` where no site
/// is in reach.
pub fn squared_distances_in(
    window: Window,
    w: usize,
    site: impl Fn(usize) -> bool,
    ring: bool,
) -> Vec<Option<f64>> {
    let (ww, wh) = window.size();
    let pad = usize::from(ring);
    let (gw, gh) = (ww + 2 * pad, wh + 2 * pad);
    let big = far((gw, gh));
    let mut grid = vec![0.0; gw * gh];
    for gy in 0..gh {
        for gx in 0..gw {
            let within = gx >= pad && gy >= pad && gx < ww + pad && gy < wh + pad;
            let is_site = if within { site((window.y0 + gy - pad) * w + window.x0 + gx - pad) } else { true };
            grid[gy * gw + gx] = if is_site { 0.0 } else { big };
        }
    }
    squared_edt(&mut grid, (gw, gh));
    (0..ww * wh)
        .map(|i| {
            let d = grid[(i / ww + pad) * gw + i % ww + pad];
            (d < big).then_some(d)
        })
        .collect()
}

/// Euclidean distance (pixels) from each pixel of `mask` (nonzero = inside) to the nearest
/// pixel outside it; pixels beyond the image border count as outside, so a mask touching
/// the border gets distance 1 there. Outside pixels get 0.
///
/// Computed over the mask's bounding box with a ring of outside pixels around it: every
/// pixel beyond the box is outside, and the nearest of them is never farther than the
/// ring pixel it projects to.
pub fn distance_transform(mask: &Raster<u8>) -> Raster<f32> {
    let size = mask.size();
    let mut out = Raster::filled(size.0, size.1, 0.0f32);
    let Some(window) = Window::bounding(|i| mask.data[i] != 0, size) else { return out };
    let d = squared_distances_in(window, size.0, |i| mask.data[i] == 0, true);
    let ww = window.size().0;
    for (i, d) in d.into_iter().enumerate() {
        let at = (window.y0 + i / ww) * size.0 + window.x0 + i % ww;
        if mask.data[at] != 0 {
            out.data[at] = d.expect("the ring is all sites").sqrt() as f32;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The squared distance to the nearest site by scanning every site.
    fn brute(sites: &[bool], (w, h): (usize, usize), at: usize) -> Option<f64> {
        (0..w * h)
            .filter(|&j| sites[j])
            .map(|j| {
                let (dx, dy) = ((j % w) as f64 - (at % w) as f64, (j / w) as f64 - (at / w) as f64);
                dx * dx + dy * dy
            })
            .min_by(f64::total_cmp)
    }

    proptest! {
        #[test]
        fn windowed_distances_equal_brute_force(
            w in 1usize..14, h in 1usize..14, bits in proptest::collection::vec(0u8..5, 196),
            x0 in 0usize..14, y0 in 0usize..14, dx in 1usize..14, dy in 1usize..14,
        ) {
            let sites: Vec<bool> = bits[..w * h].iter().map(|&b| b == 0).collect();
            let (x0, y0) = (x0 % w, y0 % h);
            let window = Window { x0, y0, x1: (x0 + dx).min(w), y1: (y0 + dy).min(h) };
            let (ww, _) = window.size();
            let got = squared_distances_in(window, w, |i| sites[i], false);
            for (i, g) in got.iter().enumerate() {
                let at = (y0 + i / ww) * w + x0 + i % ww;
                // The sites of the window only.
                let local: Vec<bool> = (0..w * h)
                    .map(|j| sites[j] && (x0..window.x1).contains(&(j % w)) && (y0..window.y1).contains(&(j / w)))
                    .collect();
                prop_assert_eq!(*g, brute(&local, (w, h), at));
            }
        }
    }

    #[test]
    fn the_bounding_window_holds_exactly_the_inside_cells() {
        let (w, h) = (7, 5);
        let inside = |i: usize| i == 2 * w + 3 || i == 4 * w + 1 || i == 3 * w + 5;
        assert_eq!(Window::bounding(inside, (w, h)), Some(Window { x0: 1, y0: 2, x1: 6, y1: 5 }));
        assert_eq!(Window::bounding(|_| false, (w, h)), None);
        let grown = Window { x0: 1, y0: 2, x1: 6, y1: 5 }.grown(2, (w, h));
        assert_eq!(grown, Window { x0: 0, y0: 0, x1: 7, y1: 5 });
    }
}
