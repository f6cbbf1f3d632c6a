//! The image filters of the structured edge forest's channels, as the original toolbox
//! (Dollár's `convTri`, `gradientMag`, `gradientHist`, `imResample` at ½) computes them,
//! on row-major `f32` planes.

/// Index of `i` (possibly outside `0..n`) under symmetric padding: `-1 → 0`, `-2 → 1`,
/// `n → n-1`, … (the edge sample is repeated, as `imPad(…, 'symmetric')`). Folds again if
/// the pad is longer than the plane.
pub(crate) fn fold(i: isize, n: usize) -> usize {
    let n = n as isize;
    let period = 2 * n;
    let mut i = i.rem_euclid(period);
    if i >= n {
        i = period - 1 - i;
    }
    i as usize
}

/// Triangle filter of integer radius `r` (kernel `[1 2 … r+1 … 2 1] / (r+1)²` along each
/// axis), symmetric padding; `r = 0` copies.
pub fn conv_tri(src: &[f32], width: usize, height: usize, r: usize) -> Vec<f32> {
    if r == 0 {
        return src.to_vec();
    }
    let kernel: Vec<f32> = (0..=2 * r).map(|k| (r + 1 - k.abs_diff(r)) as f32).collect();
    let norm = 1.0 / ((r + 1) * (r + 1)) as f32;
    let ri = r as isize;
    let mut rows = vec![0.0f32; width * height];
    for y in 0..height {
        let line = &src[y * width..(y + 1) * width];
        for x in 0..width {
            let mut acc = 0.0f32;
            for (k, &w) in kernel.iter().enumerate() {
                acc += w * line[fold(x as isize + k as isize - ri, width)];
            }
            rows[y * width + x] = acc * norm;
        }
    }
    let mut out = vec![0.0f32; width * height];
    for y in 0..height {
        for (k, &w) in kernel.iter().enumerate() {
            let sy = fold(y as isize + k as isize - ri, height);
            let (src_row, dst) = (&rows[sy * width..(sy + 1) * width], &mut out[y * width..(y + 1) * width]);
            for (d, &s) in dst.iter_mut().zip(src_row) {
                *d += w * s;
            }
        }
        for d in &mut out[y * width..(y + 1) * width] {
            *d *= norm;
        }
    }
    out
}

/// Halves a plane (even `width` and `height`): each output sample is the mean of its 2×2
/// block (`imResample` at scale ½).
pub fn half(src: &[f32], width: usize, height: usize) -> Vec<f32> {
    let (w2, h2) = (width / 2, height / 2);
    let mut out = Vec::with_capacity(w2 * h2);
    for y in 0..h2 {
        let (a, b) = (&src[2 * y * width..], &src[(2 * y + 1) * width..]);
        for x in 0..w2 {
            out.push(0.25 * (a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1]));
        }
    }
    out
}

/// Central difference along one axis: `(v[i+1] - v[i-1]) / 2` inside, one-sided at the two
/// ends (`v[1] - v[0]`, `v[n-1] - v[n-2]`); 0 for a single sample.
fn diff(prev: f32, next: f32, at_end: bool) -> f32 {
    if at_end {
        next - prev
    } else {
        0.5 * (next - prev)
    }
}

/// Gradient magnitude and orientation (`gradientMag(I, 0, norm_radius, norm_const)`):
/// `M = √(Gx² + Gy²)` from central differences, normalised as
/// `M / (conv_tri(M, norm_radius) + norm_const)`; `O` the gradient's angle folded into
/// `[0, π]`.
pub fn gradient_mag(
    src: &[f32],
    width: usize,
    height: usize,
    norm_radius: usize,
    norm_const: f32,
) -> (Vec<f32>, Vec<f32>) {
    let mut m = vec![0.0f32; width * height];
    let mut o = vec![0.0f32; width * height];
    for y in 0..height {
        for x in 0..width {
            let at = |xx: usize, yy: usize| src[yy * width + xx];
            let gx = if width < 2 {
                0.0
            } else {
                let (a, b) = (x.saturating_sub(1), (x + 1).min(width - 1));
                diff(at(a, y), at(b, y), x == 0 || x == width - 1)
            };
            let gy = if height < 2 {
                0.0
            } else {
                let (a, b) = (y.saturating_sub(1), (y + 1).min(height - 1));
                diff(at(x, a), at(x, b), y == 0 || y == height - 1)
            };
            let mag = (gx * gx + gy * gy).sqrt();
            m[y * width + x] = mag;
            // acos(±Gx / M), the sign that of Gy: the angle of (Gx, Gy) or of its opposite,
            // whichever lies in [0, π].
            let c = if mag > 0.0 { (gx / mag).clamp(-1.0, 1.0) } else { 0.0 };
            o[y * width + x] = if gy < 0.0 { (-c).acos() } else { c.acos() };
        }
    }
    let smooth = conv_tri(&m, width, height, norm_radius);
    for (v, s) in m.iter_mut().zip(&smooth) {
        *v /= s + norm_const;
    }
    (m, o)
}

/// Orientation histograms over `bin × bin` blocks (`gradientHist(M, O, bin, orients, 0)`):
/// each pixel's magnitude is split linearly between the two nearest of `orients` bins over
/// `[0, π)`, summed over its block and divided by `bin²`. Output: `orients` planes of
/// `(width / bin) × (height / bin)`, plane-major; the pixels past the last whole block are
/// ignored.
pub fn gradient_hist(
    m: &[f32],
    o: &[f32],
    width: usize,
    height: usize,
    bin: usize,
    orients: usize,
) -> Vec<f32> {
    let (wb, hb) = (width / bin, height / bin);
    let mut h = vec![0.0f32; orients * wb * hb];
    let scale = orients as f32 / std::f32::consts::PI;
    let norm = 1.0 / (bin * bin) as f32;
    for y in 0..hb * bin {
        for x in 0..wb * bin {
            let i = y * width + x;
            let t = o[i] * scale;
            let lo = t as usize;
            let frac = t - lo as f32;
            let lo = if lo >= orients { 0 } else { lo };
            let hi = if lo + 1 == orients { 0 } else { lo + 1 };
            let mag = m[i] * norm;
            let cell = (y / bin) * wb + x / bin;
            h[lo * wb * hb + cell] += mag - frac * mag;
            h[hi * wb * hb + cell] += frac * mag;
        }
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn symmetric_padding_repeats_the_edge_sample() {
        let got: Vec<usize> = (-3..7).map(|i| fold(i, 4)).collect();
        assert_eq!(got, vec![2, 1, 0, 0, 1, 2, 3, 3, 2, 1]);
    }

    #[test]
    fn triangle_filter_keeps_constants_and_matches_a_direct_sum() {
        let (w, h) = (7, 5);
        let ones = vec![3.0f32; w * h];
        for v in conv_tri(&ones, w, h, 4) {
            assert_abs_diff_eq!(v, 3.0, epsilon = 1e-5);
        }
        let img: Vec<f32> = (0..w * h).map(|i| ((i * 37) % 11) as f32).collect();
        let out = conv_tri(&img, w, h, 1);
        // (x, y) = (0, 0): the padded neighbourhood repeats row 0 and column 0.
        let at = |x: isize, y: isize| img[fold(y, h) * w + fold(x, w)];
        let k = [1.0, 2.0, 1.0];
        let mut want = 0.0;
        for (j, ky) in k.iter().enumerate() {
            for (i, kx) in k.iter().enumerate() {
                want += ky * kx * at(i as isize - 1, j as isize - 1);
            }
        }
        assert_abs_diff_eq!(out[0], want / 16.0, epsilon = 1e-5);
    }

    #[test]
    fn a_ramp_has_its_gradient_along_x_and_orientation_zero() {
        let (w, h) = (6, 4);
        let img: Vec<f32> = (0..w * h).map(|i| 0.1 * (i % w) as f32).collect();
        let (m, o) = gradient_mag(&img, w, h, 0, 0.0);
        // Normalised by itself (radius 0, no constant): 1 wherever the slope is nonzero.
        assert!(m.iter().all(|&v| (v - 1.0).abs() < 1e-5));
        assert!(o.iter().all(|&v| v.abs() < 1e-3));
        let hist = gradient_hist(&m, &o, w, h, 2, 4);
        assert_eq!(hist.len(), 4 * 3 * 2);
        assert!(hist[..6].iter().all(|&v| (v - 1.0).abs() < 1e-4));
        assert!(hist[6..].iter().all(|&v| v.abs() < 1e-4));
    }

    #[test]
    fn halving_averages_blocks() {
        let img = vec![1.0, 3.0, 5.0, 7.0, 1.0, 3.0, 5.0, 7.0];
        assert_eq!(half(&img, 4, 2), vec![2.0, 6.0]);
    }
}
