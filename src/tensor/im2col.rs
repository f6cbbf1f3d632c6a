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

    /// Fills one row (channel plane `plane`, kernel offset `i, j`) of the column matrix.
    fn fill_row(&self, plane: &[f32], i: usize, j: usize, row: &mut [f32]) {
        let (sh, sw) = self.stride;
        for (oy, out) in row.chunks_exact_mut(self.wo).enumerate() {
            let Some(iy) = Self::source(oy, i, sh, self.padding.0, self.dilation.0, self.h) else {
                out.fill(0.0);
                continue;
            };
            let src = &plane[iy * self.w..(iy + 1) * self.w];
            let off = j * self.dilation.1;
            for (ox, o) in out.iter_mut().enumerate() {
                let x = ox * sw + off;
                *o = if x >= self.padding.1 && x - self.padding.1 < self.w {
                    src[x - self.padding.1]
                } else {
                    0.0
                };
            }
        }
    }

    /// Adds one row of the column matrix back into a channel plane.
    fn add_row(&self, row: &[f32], i: usize, j: usize, plane: &mut [f32]) {
        let (sh, sw) = self.stride;
        for (oy, src) in row.chunks_exact(self.wo).enumerate() {
            let Some(iy) = Self::source(oy, i, sh, self.padding.0, self.dilation.0, self.h) else { continue };
            let dst = &mut plane[iy * self.w..(iy + 1) * self.w];
            let off = j * self.dilation.1;
            for (ox, &v) in src.iter().enumerate() {
                let x = ox * sw + off;
                if x >= self.padding.1 && x - self.padding.1 < self.w {
                    dst[x - self.padding.1] += v;
                }
            }
        }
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
