//! im2col and its adjoint col2im on plain slices, for one image of a batch.
//!
//! The column matrix has one row per (channel, kernel row, kernel column) and one column
//! per output pixel: `col[(c·kh + i)·kw + j][oy·wo + ox] = x[c][oy·s − p + i·d][ox·s − p + j·d]`
//! (zero outside the image). col2im adds each column entry back into the pixel it came from.

use rayon::prelude::*;

/// The geometry linking an image plane (`h × w`, `channels` of them) to a column matrix
/// with `kh·kw·channels` rows and `ho·wo` columns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct ColGeom {
    pub channels: usize,
    pub h: usize,
    pub w: usize,
    pub kh: usize,
    pub kw: usize,
    pub ho: usize,
    pub wo: usize,
    pub stride: (usize, usize),
    pub padding: (usize, usize),
    pub dilation: (usize, usize),
}

impl ColGeom {
    /// Rows of the column matrix.
    pub fn rows(&self) -> usize {
        self.channels * self.kh * self.kw
    }

    /// Columns of the column matrix (output pixels).
    pub fn cols(&self) -> usize {
        self.ho * self.wo
    }

    /// The source index along one axis, or `None` when it falls in the padding.
    #[inline]
    fn source(o: usize, k: usize, stride: usize, pad: usize, dil: usize, size: usize) -> Option<usize> {
        let v = (o * stride + k * dil).checked_sub(pad)?;
        (v < size).then_some(v)
    }

    /// The output columns `ox` whose source `ox·s − p + off` lies inside `0..w`, as a
    /// range, and the source of its first (so the branch-free loops need no test per pixel).
    #[inline]
    fn inside(&self, off: usize) -> (std::ops::Range<usize>, usize) {
        let (sw, pad, w) = (self.stride.1, self.padding.1, self.w);
        // first ox with ox·s + off ≥ pad, and one past the last with ox·s + off < pad + w
        let lo = pad.saturating_sub(off).div_ceil(sw);
        let hi = (pad + w).saturating_sub(off).div_ceil(sw).min(self.wo);
        let lo = lo.min(hi);
        (lo..hi, (lo * sw + off).saturating_sub(pad))
    }

    /// Fills one row (channel plane `plane`, kernel offset `i, j`) of the column matrix.
    fn fill_row(&self, plane: &[f32], i: usize, j: usize, row: &mut [f32]) {
        let (sh, sw) = self.stride;
        let (cols, first) = self.inside(j * self.dilation.1);
        for (oy, out) in row.chunks_exact_mut(self.wo).enumerate() {
            let Some(iy) = Self::source(oy, i, sh, self.padding.0, self.dilation.0, self.h) else {
                out.fill(0.0);
                continue;
            };
            let src = &plane[iy * self.w..(iy + 1) * self.w];
            if cols.is_empty() {
                out.fill(0.0);
                continue;
            }
            out[..cols.start].fill(0.0);
            out[cols.end..].fill(0.0);
            let dst = &mut out[cols.clone()];
            if sw == 1 {
                dst.copy_from_slice(&src[first..first + dst.len()]);
            } else {
                dst.iter_mut().zip(src[first..].iter().step_by(sw)).for_each(|(o, &v)| *o = v);
            }
        }
    }

    /// Adds one row of the column matrix back into a channel plane.
    fn add_row(&self, row: &[f32], i: usize, j: usize, plane: &mut [f32]) {
        let (sh, sw) = self.stride;
        let (cols, first) = self.inside(j * self.dilation.1);
        if cols.is_empty() {
            return;
        }
        for (oy, src) in row.chunks_exact(self.wo).enumerate() {
            let Some(iy) = Self::source(oy, i, sh, self.padding.0, self.dilation.0, self.h) else { continue };
            let dst = &mut plane[iy * self.w..(iy + 1) * self.w];
            let src = &src[cols.clone()];
            dst[first..].iter_mut().step_by(sw).zip(src).for_each(|(d, &v)| *d += v);
        }
    }

    /// Whether every image pixel takes exactly one column entry (kernel = stride, no
    /// padding, dilation 1, and the image exactly covered: a ×s up-convolution).
    pub fn disjoint(&self) -> bool {
        (self.kh, self.kw) == self.stride
            && self.padding == (0, 0)
            && self.dilation == (1, 1)
            && (self.h, self.w) == (self.ho * self.kh, self.wo * self.kw)
    }
}

/// Writes the column matrix of `image` (`channels × h × w`) into `col`
/// (`rows() × cols()`). With `parallel`, rows are spread over the rayon pool.
pub(crate) fn im2col(g: &ColGeom, image: &[f32], col: &mut [f32], parallel: bool) {
    debug_assert_eq!(image.len(), g.channels * g.h * g.w);
    debug_assert_eq!(col.len(), g.rows() * g.cols());
    let plane_len = g.h * g.w;
    let kk = g.kh * g.kw;
    let fill = |(r, row): (usize, &mut [f32])| {
        let (c, ij) = (r / kk, r % kk);
        g.fill_row(&image[c * plane_len..(c + 1) * plane_len], ij / g.kw, ij % g.kw, row);
    };
    if parallel {
        col.par_chunks_mut(g.cols()).enumerate().for_each(fill);
    } else {
        col.chunks_mut(g.cols()).enumerate().for_each(fill);
    }
}

/// Adds the column matrix `col` back into `image` (which the caller zeroes first if it
/// wants a plain col2im). With `parallel`, channels are spread over the rayon pool.
pub(crate) fn col2im_add(g: &ColGeom, col: &[f32], image: &mut [f32], parallel: bool) {
    debug_assert_eq!(image.len(), g.channels * g.h * g.w);
    debug_assert_eq!(col.len(), g.rows() * g.cols());
    let kk = g.kh * g.kw;
    let rows_per_channel = kk * g.cols();
    let add = |(c, plane): (usize, &mut [f32])| {
        let rows = &col[c * rows_per_channel..(c + 1) * rows_per_channel];
        for (ij, row) in rows.chunks_exact(g.cols()).enumerate() {
            g.add_row(row, ij / g.kw, ij % g.kw, plane);
        }
    };
    let plane_len = (g.h * g.w).max(1);
    if parallel {
        image.par_chunks_mut(plane_len).enumerate().for_each(add);
    } else {
        image.chunks_mut(plane_len).enumerate().for_each(add);
    }
}

/// For a [`ColGeom::disjoint`] geometry: writes `relu?(col + bias[c])` into `image` (each
/// pixel exactly once, so `image` needs no zeroing). With `parallel`, channels are spread
/// over the rayon pool.
pub(crate) fn col2im_disjoint(
    g: &ColGeom,
    col: &[f32],
    image: &mut [f32],
    bias: Option<&[f32]>,
    relu: bool,
    parallel: bool,
) {
    debug_assert!(g.disjoint());
    debug_assert_eq!(image.len(), g.channels * g.h * g.w);
    let (kh, kw, cols) = (g.kh, g.kw, g.cols());
    let set = |(c, plane): (usize, &mut [f32])| {
        let b = bias.map_or(0.0, |b| b[c]);
        let f = |v: f32| if relu { (v + b).max(0.0) } else { v + b };
        let rows = &col[c * kh * kw * cols..(c + 1) * kh * kw * cols];
        for (oy, band) in plane.chunks_exact_mut(kh * g.w).enumerate() {
            for (i, line) in band.chunks_exact_mut(g.w).enumerate() {
                // the column rows of kernel row i, restricted to input row oy
                let src = |j: usize| &rows[(i * kw + j) * cols + oy * g.wo..][..g.wo];
                if kw == 2 {
                    let pairs = line.chunks_exact_mut(2).zip(src(0).iter().zip(src(1)));
                    pairs.for_each(|(px, (&a, &b))| {
                        px[0] = f(a);
                        px[1] = f(b);
                    });
                } else {
                    for j in 0..kw {
                        line.chunks_exact_mut(kw).zip(src(j)).for_each(|(px, &v)| px[j] = f(v));
                    }
                }
            }
        }
    };
    let plane_len = (g.h * g.w).max(1);
    if parallel {
        image.par_chunks_mut(plane_len).enumerate().for_each(set);
    } else {
        image.chunks_mut(plane_len).enumerate().for_each(set);
    }
}
