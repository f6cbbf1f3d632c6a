//! Edge detection with a trained forest (the original's `edgesDetect`, single scale):
//! the depth padded by half a patch, every `stride`-th location sent down `trees_eval`
//! trees (alternating between trees at neighbouring locations when there are more), each
//! leaf's segmentation sharpened to the local depth and its boundary pixels added to the
//! map, then the original's normalisation and a radius-1 triangle filter.

use super::channels::{compute, fill_invalid, pad};
use super::features::FeatureLayout;
use super::filters::conv_tri;
use super::tree::{Tree, NOT_A_LEAF};
use super::StructuredForest;
use crate::raster::Raster;
use crate::{Error, Result};
use rayon::prelude::*;

/// The boundary rings of one leaf's segmentation: ring 0 the pixels whose central
/// difference is nonzero, ring `j` the pixels a 3×3 dilation adds to rings `< j`.
#[derive(Clone, Debug, Default)]
pub struct Rings {
    /// Pixel indices of every ring, concatenated.
    pub pixels: Vec<u16>,
    /// `bounds[j]..bounds[j + 1]` are ring `j`'s.
    pub bounds: Vec<u32>,
}

/// The boundary rings (`count` of them) of a `side × side` segmentation (`side` ≤ 64).
pub fn rings(seg: &[u8], side: usize, count: usize) -> Rings {
    let at = |x: usize, y: usize| seg[y * side + x] as f32;
    let d = |a: f32, b: f32, end: bool| if end { b - a } else { 0.5 * (b - a) };
    // Each row as a bit mask (bit x = column x).
    let mut inside = vec![0u64; side];
    for (y, row) in inside.iter_mut().enumerate() {
        for x in 0..side {
            let gx = d(at(x.saturating_sub(1), y), at((x + 1).min(side - 1), y), x == 0 || x == side - 1);
            let gy = d(at(x, y.saturating_sub(1)), at(x, (y + 1).min(side - 1)), y == 0 || y == side - 1);
            if (gx * gx + gy * gy).sqrt() > 0.01 {
                *row |= 1 << x;
            }
        }
    }
    let full = if side == 64 { u64::MAX } else { (1u64 << side) - 1 };
    let mut taken = vec![0u64; side];
    let mut out = Rings { pixels: Vec::new(), bounds: vec![0] };
    for _ in 0..count {
        for y in 0..side {
            let mut new = inside[y] & !taken[y];
            taken[y] |= new;
            while new != 0 {
                let x = new.trailing_zeros() as usize;
                out.pixels.push((y * side + x) as u16);
                new &= new - 1;
            }
        }
        out.bounds.push(out.pixels.len() as u32);
        // The 3×3 dilation of everything taken.
        let grown: Vec<u64> = taken.iter().map(|&r| (r | (r << 1) | (r >> 1)) & full).collect();
        for y in 0..side {
            let up = if y > 0 { grown[y - 1] } else { 0 };
            let down = if y + 1 < side { grown[y + 1] } else { 0 };
            inside[y] = up | grown[y] | down;
        }
    }
    out
}

impl StructuredForest {
    /// The contour probability map of `depth` (metres; invalid depth, non-finite or ≤ 0,
    /// is filled from its row's farther neighbour), same size as `depth`.
    ///
    /// Errors if the map is empty or has a side above 16384 pixels.
    pub fn detect(&self, depth: &Raster<f32>) -> Result<Raster<f32>> {
        let (w, h) = depth.size();
        if w == 0 || h == 0 || w > 16384 || h > 16384 {
            return Err(Error::invalid(
                "depth",
                format!("{w}x{h}: the forest takes 1 to 16384 pixels a side"),
            ));
        }
        let o = &self.options;
        let r = o.patch / 2;
        // Pad by half a patch, then to a multiple of 4 (right and bottom).
        let (wp, hp) = (w + 2 * r, h + 2 * r);
        let (wp, hp) = (wp.next_multiple_of(4), hp.next_multiple_of(4));
        let filled = fill_invalid(&depth.data, w);
        let padded = pad(&filled, w, h, r, wp, hp);
        let chns = compute(&padded, wp, hp, o);
        let layout = FeatureLayout::new(o.patch / o.shrink, o.grid, chns.count, chns.width, chns.height);
        let smooth = conv_tri(&padded, wp, hp, 1);
        let (h1, w1) = ((hp - o.patch).div_ceil(o.stride), (wp - o.patch).div_ceil(o.stride));
        let g = o.label;
        let (h2, w2) = (h1 * o.stride + g, w1 * o.stride + g);
        // Bands of location rows, each adding into its own rows of counts.
        let band = 8usize;
        let partial: Vec<(usize, Vec<u32>)> = (0..h1.div_ceil(band))
            .into_par_iter()
            .map(|b| {
                let rows = (b * band)..((b + 1) * band).min(h1);
                let top = rows.start * o.stride;
                let mut counts = vec![0u32; (rows.len() * o.stride + g) * w2];
                for row in rows {
                    for col in 0..w1 {
                        let origin = (row * o.stride / o.shrink) * chns.width + col * o.stride / o.shrink;
                        for t in 0..o.trees_eval {
                            let t1 = (((row + col) % 2) * o.trees_eval + t) % self.trees.len();
                            let tree = &self.trees[t1];
                            let leaf = descend(tree, &layout, &chns, origin);
                            let at = (row * o.stride - top) * w2 + col * o.stride;
                            let image_at = (row * o.stride + (o.patch - g) / 2) * wp
                                + col * o.stride
                                + (o.patch - g) / 2;
                            self.add_leaf(t1, leaf, &smooth[image_at..], wp, &mut counts[at..], w2);
                        }
                    }
                }
                (top, counts)
            })
            .collect();
        let mut e = vec![0u32; h2 * w2];
        for (top, counts) in partial {
            for (d, s) in e[top * w2..].iter_mut().zip(&counts) {
                *d += s;
            }
        }
        let mut t = (o.stride * o.stride) as f32 / (g * g) as f32 / o.trees_eval as f32;
        t *= match o.sharpen {
            0 => 2.0,
            1 => 1.8,
            _ => 1.66,
        };
        let off = g / 2;
        let mut out = Vec::with_capacity(w * h);
        for y in 0..h {
            out.extend(e[(y + off) * w2 + off..][..w].iter().map(|&c| c as f32 * t));
        }
        Raster::from_vec(w, h, conv_tri(&out, w, h, 1))
    }

    /// Adds leaf `leaf` of tree `t`'s boundary (sharpened against `image`, the smoothed
    /// depth at the label patch's top-left, row stride `iw`) into `counts` (row stride `cw`).
    fn add_leaf(&self, t: usize, leaf: usize, image: &[f32], iw: usize, counts: &mut [u32], cw: usize) {
        let g = self.options.label;
        let prepared = &self.prepared[t];
        let nsegs = prepared.nsegs[leaf] as usize;
        if nsegs <= 1 {
            return;
        }
        let ring = &prepared.rings[leaf];
        let sharpen = self.options.sharpen.min(ring.bounds.len().saturating_sub(2));
        let mut buf = [0u8; 64 * 64];
        let s = &mut buf[..g * g];
        s.copy_from_slice(&self.trees[t].segs[leaf * g * g..(leaf + 1) * g * g]);
        let neighbours = |i: usize| -> [usize; 4] {
            let (x, y) = (i % g, i / g);
            [
                if x > 0 { i - 1 } else { i },
                if x + 1 < g { i + 1 } else { i },
                if y > 0 { i - g } else { i },
                if y + 1 < g { i + g } else { i },
            ]
        };
        if sharpen > 0 {
            // Each segment's mean depth over every other pixel.
            let mut sum = [0.0f32; 256];
            let mut num = [0u32; 256];
            for y in (0..g).step_by(2) {
                for x in (0..g).step_by(2) {
                    let l = s[y * g + x] as usize;
                    sum[l] += image[y * iw + x];
                    num[l] += 1;
                }
            }
            let mean: Vec<f32> =
                (0..nsegs).map(|l| if num[l] > 0 { sum[l] / num[l] as f32 } else { f32::NAN }).collect();
            for &p in &ring.pixels[..ring.bounds[sharpen] as usize] {
                let p = p as usize;
                let v = image[(p / g) * iw + p % g];
                let mut best = (f32::INFINITY, s[p]);
                for q in neighbours(p) {
                    let l = s[q];
                    let e = (mean[l as usize] - v).powi(2);
                    if e < best.0 {
                        best = (e, l);
                    }
                }
                s[p] = best.1;
            }
        }
        if sharpen == 0 {
            for &p in &ring.pixels[..ring.bounds[1] as usize] {
                counts[(p as usize / g) * cw + p as usize % g] += 1;
            }
            return;
        }
        for &p in &ring.pixels[..ring.bounds[sharpen + 1] as usize] {
            let p = p as usize;
            if neighbours(p).iter().any(|&q| s[q] != s[p]) {
                counts[(p / g) * cw + p % g] += 1;
            }
        }
    }
}

/// The leaf (index into the tree's leaves) that the patch at `origin` reaches.
#[inline]
pub fn descend(
    tree: &Tree,
    layout: &FeatureLayout,
    chns: &super::channels::Channels,
    origin: usize,
) -> usize {
    let mut k = 0usize;
    while tree.child[k] != 0 {
        let f = layout.get(chns, origin, tree.fid[k] as usize);
        k = tree.child[k] as usize + usize::from(f >= tree.thr[k]);
    }
    debug_assert_ne!(tree.leaf[k], NOT_A_LEAF);
    tree.leaf[k] as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_grow_from_the_boundary() {
        // 6×6, segment 1 in the right half.
        let seg: Vec<u8> = (0..36).map(|i| u8::from(i % 6 >= 3)).collect();
        let r = rings(&seg, 6, 3);
        // Ring 0: columns 2 and 3 (the central difference spans the step).
        let ring0: Vec<u16> = r.pixels[..r.bounds[1] as usize].to_vec();
        assert_eq!(ring0, (0..6).flat_map(|y| [y * 6 + 2, y * 6 + 3]).collect::<Vec<u16>>());
        // Ring 1: columns 1 and 4; ring 2: columns 0 and 5.
        let cols = |j: usize| {
            let mut c: Vec<u16> =
                r.pixels[r.bounds[j] as usize..r.bounds[j + 1] as usize].iter().map(|p| p % 6).collect();
            c.sort();
            c.dedup();
            c
        };
        assert_eq!(cols(1), vec![1, 4]);
        assert_eq!(cols(2), vec![0, 5]);
    }
}
