//! The forest's 11 feature channels of a depth map (the original's `edgesChns` with depth
//! as the one colour channel): the depth at half resolution, and at full and half scale the
//! normalised gradient magnitude and its 4 orientation histograms, all at half resolution;
//! smoothed once for the pixel features and once, more, for the self-similarity ones.

use super::filters::{conv_tri, fold, gradient_hist, gradient_mag, half};
use super::ForestOptions;

/// Number of channels for depth input: 1 + 2 scales × (1 magnitude + orientations).
pub fn channel_count(orients: usize) -> usize {
    1 + 2 * (1 + orients)
}

/// The channels of one image at half resolution (`width × height` each, plane-major).
#[derive(Clone, Debug)]
pub struct Channels {
    /// Plane width (the image's / shrink).
    pub width: usize,
    /// Plane height.
    pub height: usize,
    /// Number of planes.
    pub count: usize,
    /// The planes smoothed for pixel features (triangle radius `chn_smooth / shrink`).
    pub reg: Vec<f32>,
    /// The planes smoothed for self-similarity features (radius `sim_smooth / shrink`).
    pub sim: Vec<f32>,
}

/// Replaces each invalid depth (non-finite or ≤ 0) by the farther of the nearest valid
/// depths left and right of it on its row (stereo holes are mostly occlusions, which belong
/// to the background); a row with no valid depth takes the median of the valid depth of
/// the image (1 m if there is none).
pub fn fill_invalid(depth: &[f32], width: usize) -> Vec<f32> {
    let valid = |d: f32| d.is_finite() && d > 0.0;
    let mut all: Vec<f32> = depth.iter().copied().filter(|&d| valid(d)).collect();
    let median = if all.is_empty() {
        1.0
    } else {
        let mid = all.len() / 2;
        *all.select_nth_unstable_by(mid, f32::total_cmp).1
    };
    let mut out = depth.to_vec();
    for row in out.chunks_mut(width) {
        let mut x = 0;
        while x < row.len() {
            if valid(row[x]) {
                x += 1;
                continue;
            }
            let start = x;
            while x < row.len() && !valid(row[x]) {
                x += 1;
            }
            let left = start.checked_sub(1).map(|i| row[i]);
            let right = row.get(x).copied();
            let fill = match (left, right) {
                (Some(a), Some(b)) => a.max(b),
                (Some(a), None) | (None, Some(a)) => a,
                (None, None) => median,
            };
            row[start..x].fill(fill);
        }
    }
    out
}

/// The channels of `depth` (metres, already valid everywhere: [`fill_invalid`]),
/// `width × height` both multiples of 4 (the callers pad to them).
pub fn compute(depth: &[f32], width: usize, height: usize, opts: &ForestOptions) -> Channels {
    let s = opts.shrink;
    let (w2, h2) = (width / s, height / s);
    let plane = w2 * h2;
    let orients = opts.orients;
    let count = channel_count(orients);
    let mut chns = Vec::with_capacity(count * plane);
    let shrunk = shrink_by(depth, width, height, s);
    chns.extend_from_slice(&shrunk);
    // Scale 1 (full resolution) then scale 2 (the image halved).
    for scale in [1usize, 2] {
        let (img, w, h) = if scale == s {
            (shrunk.clone(), w2, h2)
        } else if scale == 1 {
            (depth.to_vec(), width, height)
        } else {
            (shrink_by(depth, width, height, scale), width / scale, height / scale)
        };
        let (m, o) = gradient_mag(&img, w, h, opts.norm_radius, opts.norm_const);
        let bin = (s / scale).max(1);
        let hist = gradient_hist(&m, &o, w, h, bin, orients);
        // The magnitude to half resolution: `scale / shrink` of its size.
        let m_shrunk = if scale == s { m } else { shrink_by(&m, w, h, s / scale) };
        chns.extend_from_slice(&m_shrunk[..plane]);
        chns.extend_from_slice(&hist[..orients * plane]);
    }
    let smooth = |r: usize| -> Vec<f32> {
        let mut out = Vec::with_capacity(chns.len());
        for c in chns.chunks(plane) {
            out.extend(conv_tri(c, w2, h2, r));
        }
        out
    };
    let reg = smooth(radius(opts.chn_smooth, s));
    let sim = smooth(radius(opts.sim_smooth, s));
    Channels { width: w2, height: h2, count, reg, sim }
}

/// The smoothing radius at half resolution: `smooth / shrink`, rounded when above 1.
fn radius(smooth: usize, shrink: usize) -> usize {
    (smooth as f64 / shrink as f64).round() as usize
}

/// Downsamples by a power of two with 2×2 means.
fn shrink_by(src: &[f32], width: usize, height: usize, factor: usize) -> Vec<f32> {
    let (mut img, mut w, mut h) = (src.to_vec(), width, height);
    let mut f = factor;
    while f > 1 {
        img = half(&img, w, h);
        w /= 2;
        h /= 2;
        f /= 2;
    }
    img
}

/// `src` (`w × h`) padded symmetrically by `r` on every side, then on the right and bottom
/// up to `wp × hp` (≥ `w + 2r`, `h + 2r`).
pub fn pad<T: Copy>(src: &[T], w: usize, h: usize, r: usize, wp: usize, hp: usize) -> Vec<T> {
    let mut out = Vec::with_capacity(wp * hp);
    for y in 0..hp {
        let sy = fold(y as isize - r as isize, h);
        out.extend((0..wp).map(|x| src[sy * w + fold(x as isize - r as isize, w)]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padding_is_symmetric() {
        let src = vec![1.0, 2.0, 3.0, 4.0];
        let p = pad(&src, 2, 2, 1, 4, 4);
        assert_eq!(&p[..4], &[1.0, 1.0, 2.0, 2.0]);
        assert_eq!(&p[4..8], &[1.0, 1.0, 2.0, 2.0]);
        assert_eq!(&p[8..12], &[3.0, 3.0, 4.0, 4.0]);
    }

    #[test]
    fn holes_take_the_farther_neighbour_on_their_row() {
        let inf = f32::INFINITY;
        let d = vec![1.0, inf, inf, 2.0, 0.0, 3.0, f32::NAN, f32::NAN, inf, inf, inf, inf];
        let f = fill_invalid(&d, 4);
        assert_eq!(&f[..4], &[1.0, 2.0, 2.0, 2.0]);
        assert_eq!(&f[4..8], &[3.0, 3.0, 3.0, 3.0]);
        // The last row has no valid depth: the median of 1, 2, 3.
        assert_eq!(&f[8..], &[2.0; 4]);
    }

    #[test]
    fn a_flat_map_has_no_gradient_channels() {
        let opts = ForestOptions::default();
        let (w, h) = (40, 36);
        let c = compute(&vec![0.8; w * h], w, h, &opts);
        assert_eq!((c.width, c.height, c.count), (20, 18, 11));
        let plane = 20 * 18;
        assert!(c.reg[..plane].iter().all(|&v| (v - 0.8).abs() < 1e-5));
        assert!(c.reg[plane..].iter().all(|&v| v.abs() < 1e-6));
        assert!(c.sim[plane..].iter().all(|&v| v.abs() < 1e-6));
    }
}
