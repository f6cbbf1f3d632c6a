//! The network input: a depth map resized to the working resolution, normalised robustly
//! per image, with its validity, and the click (see [`ClickEncoding`]).
//!
//! Normalisation: over the valid pixels (finite, > 0), `m` = median and
//! `s = 1.4826 · MAD` (the median absolute deviation, a robust standard deviation, floored
//! at 1e-6 · |m|); a valid pixel becomes `clamp((m − d) / s, −4, 4)` (positive = nearer
//! than the median), an invalid one 0, and the validity channel holds 1 or 0.
//!
//! Channels: 0 normalised depth, 1 validity, then for [`ClickEncoding::Translated`]
//! 2 and 3 the same two translated so that the click lands on the centre pixel
//! `(W/2, H/2)` (0 where the shifted copy has no source) and 4 the fixed centre prior
//! `max(0, 1 − |p − centre| / r)`; for [`ClickEncoding::Disk`] 2 the distance map
//! `max(0, 1 − |p − click| / r)`.
//!
//! The centre prior is our addition to the paper's encoding. The mask is predicted in the
//! click-centred frame, so every output pixel must know where the centre is; a fully
//! convolutional network only learns that from the zero padding, which our compact
//! network (receptive field about 95 px at 160×120) does not see from the centre. The
//! paper's VGG-16 (receptive field over 400 px) did. Without the prior the mask head
//! learned nothing on real scenes in 25 minutes of training (`docs/research-log.md`).

use super::config::{ClickEncoding, CLICK_DISK_RADIUS_PX, DISK_RADIUS_FRACTION};
use crate::{Click, Raster};

/// Whether a depth value is a measurement (finite and positive).
#[inline]
pub fn is_valid_depth(d: f32) -> bool {
    d.is_finite() && d > 0.0
}

/// Nearest-neighbour resampling of `src` to `width × height` into `out` (pixel centres
/// aligned: destination `x` reads source `⌊(x + ½) · W / width⌋`).
pub fn resize_nearest<T: Copy>(src: &Raster<T>, width: usize, height: usize, out: &mut Vec<T>) {
    out.clear();
    for y in 0..height {
        let sy = ((2 * y + 1) * src.height / (2 * height)).min(src.height - 1);
        let row = src.row(sy);
        out.extend((0..width).map(|x| row[((2 * x + 1) * src.width / (2 * width)).min(src.width - 1)]));
    }
}

/// The working-resolution pixel of input pixel `(x, y)` of an `input_w × input_h` map.
pub fn to_working(click: (usize, usize), input: (usize, usize), working: (usize, usize)) -> (usize, usize) {
    ((click.0 * working.0 / input.0).min(working.0 - 1), (click.1 * working.1 / input.1).min(working.1 - 1))
}

/// The shift `(dx, dy)` with `translated(p) = original(p + shift)`, putting `click` at the
/// centre of a `width × height` image.
pub fn centre_shift(click: (usize, usize), width: usize, height: usize) -> (i64, i64) {
    (click.0 as i64 - (width / 2) as i64, click.1 as i64 - (height / 2) as i64)
}

/// `out(x, y) = src(x + dx, y + dy)`, `fill` where that is outside; planes `width × height`.
pub fn translate(src: &[f32], width: usize, height: usize, (dx, dy): (i64, i64), fill: f32, out: &mut [f32]) {
    for y in 0..height {
        let sy = y as i64 + dy;
        let row = &mut out[y * width..(y + 1) * width];
        if sy < 0 || sy >= height as i64 {
            row.fill(fill);
            continue;
        }
        let src_row = &src[sy as usize * width..(sy as usize + 1) * width];
        for (x, o) in row.iter_mut().enumerate() {
            let sx = x as i64 + dx;
            *o = if sx < 0 || sx >= width as i64 { fill } else { src_row[sx as usize] };
        }
    }
}

/// The median and robust scale of the valid values of `depth` (`None` if none is valid);
/// `scratch` is reused.
pub fn robust_stats(depth: &[f32], scratch: &mut Vec<f32>) -> Option<(f32, f32)> {
    scratch.clear();
    scratch.extend(depth.iter().copied().filter(|&d| is_valid_depth(d)));
    if scratch.is_empty() {
        return None;
    }
    let mid = scratch.len() / 2;
    let median = *scratch.select_nth_unstable_by(mid, f32::total_cmp).1;
    scratch.iter_mut().for_each(|v| *v = (*v - median).abs());
    let mad = *scratch.select_nth_unstable_by(mid, f32::total_cmp).1;
    Some((median, (1.4826 * mad).max(1e-6 * median.abs()).max(f32::MIN_POSITIVE)))
}

/// Writes the network input `[C, H, W]` (see the module doc) of a working-resolution
/// `depth` (`width × height`, invalid = non-finite or ≤ 0) clicked at `click` into `out`
/// (length `C·H·W`). `scratch` is reused. A map without any valid pixel encodes as zeros.
pub fn encode_input(
    depth: &[f32],
    (width, height): (usize, usize),
    click: (usize, usize),
    encoding: ClickEncoding,
    scratch: &mut Vec<f32>,
    out: &mut [f32],
) {
    let hw = width * height;
    debug_assert_eq!(depth.len(), hw);
    let (median, scale) = robust_stats(depth, scratch).unwrap_or((0.0, 1.0));
    let (plane0, rest) = out.split_at_mut(hw);
    let (plane1, rest) = rest.split_at_mut(hw);
    for ((&d, n), v) in depth.iter().zip(plane0.iter_mut()).zip(plane1.iter_mut()) {
        let valid = is_valid_depth(d);
        *n = if valid { ((median - d) / scale).clamp(-4.0, 4.0) } else { 0.0 };
        *v = f32::from(u8::from(valid));
    }
    match encoding {
        ClickEncoding::Translated => {
            let shift = centre_shift(click, width, height);
            let (plane2, rest) = rest.split_at_mut(hw);
            let (plane3, plane4) = rest.split_at_mut(hw);
            translate(plane0, width, height, shift, 0.0, plane2);
            translate(plane1, width, height, shift, 0.0, plane3);
            distance_map((width, height), (width / 2, height / 2), &mut plane4[..hw]);
        }
        ClickEncoding::Disk => distance_map((width, height), click, &mut rest[..hw]),
        ClickEncoding::Clicks => {
            let (anchor, rest) = rest.split_at_mut(hw);
            distance_map((width, height), click, anchor);
            encode_corrections(std::iter::empty(), None, None, (width, height), rest);
        }
    }
}

/// Writes the network input of [`ClickEncoding::Clicks`] (see its documentation) of a
/// working-resolution `depth` with `clicks` (working pixels, in order; the first positive
/// one anchors the object, and without one the anchor channel is zero), the previous mask
/// `prev` and the exclusion mask `exclude` (nonzero = set; absent = all zero) into `out`
/// (length `7·H·W`).
pub fn encode_clicks(
    depth: &[f32],
    size: (usize, usize),
    clicks: &[Click],
    prev: Option<&[u8]>,
    exclude: Option<&[u8]>,
    scratch: &mut Vec<f32>,
    out: &mut [f32],
) {
    let hw = size.0 * size.1;
    let first = clicks.iter().position(|c| c.positive);
    let anchor = first.map_or((0, 0), |i| clicks[i].pixel());
    encode_input(depth, size, anchor, ClickEncoding::Disk, scratch, &mut out[..3 * hw]);
    if first.is_none() {
        out[2 * hw..3 * hw].fill(0.0);
    }
    let others = clicks.iter().enumerate().filter(|&(i, _)| Some(i) != first).map(|(_, c)| *c);
    encode_corrections(others, prev, exclude, size, &mut out[3 * hw..7 * hw]);
}

/// Channels 3..7 of [`ClickEncoding::Clicks`] into `out` (4 planes): the disks of the
/// positive and of the negative `clicks`, the previous mask and the exclusion mask.
fn encode_corrections(
    clicks: impl IntoIterator<Item = Click>,
    prev: Option<&[u8]>,
    exclude: Option<&[u8]>,
    (width, height): (usize, usize),
    out: &mut [f32],
) {
    let hw = width * height;
    let (pos, rest) = out.split_at_mut(hw);
    let (neg, rest) = rest.split_at_mut(hw);
    let (prev_out, excl_out) = rest.split_at_mut(hw);
    pos.fill(0.0);
    neg.fill(0.0);
    for c in clicks {
        disk((width, height), c.pixel(), if c.positive { &mut *pos } else { &mut *neg });
    }
    let copy = |m: Option<&[u8]>, o: &mut [f32]| match m {
        Some(m) => o.iter_mut().zip(&m[..hw]).for_each(|(o, &v)| *o = f32::from(u8::from(v != 0))),
        None => o.fill(0.0),
    };
    copy(prev, prev_out);
    copy(exclude, &mut excl_out[..hw]);
}

/// Sets to 1 the pixels of `out` within [`CLICK_DISK_RADIUS_PX`] of `centre`.
fn disk((width, height): (usize, usize), centre: (usize, usize), out: &mut [f32]) {
    let r = CLICK_DISK_RADIUS_PX;
    let reach = r as usize;
    let (cx, cy) = centre;
    for y in cy.saturating_sub(reach)..(cy + reach + 1).min(height) {
        for x in cx.saturating_sub(reach)..(cx + reach + 1).min(width) {
            let d2 = (x as f32 - cx as f32).powi(2) + (y as f32 - cy as f32).powi(2);
            if d2 <= r * r {
                out[y * width + x] = 1.0;
            }
        }
    }
}

/// `out(p) = max(0, 1 − |p − centre| / r)`, `r` = [`DISK_RADIUS_FRACTION`] of the diagonal.
fn distance_map((width, height): (usize, usize), centre: (usize, usize), out: &mut [f32]) {
    let r = DISK_RADIUS_FRACTION * ((width * width + height * height) as f32).sqrt();
    let (cx, cy) = (centre.0 as f32, centre.1 as f32);
    for (i, o) in out.iter_mut().enumerate() {
        let (x, y) = ((i % width) as f32, (i / width) as f32);
        *o = (1.0 - ((x - cx).powi(2) + (y - cy).powi(2)).sqrt() / r).max(0.0);
    }
}

/// Bilinear resampling of the plane `src` (`sw × sh`) to `dst` (pixel centres aligned,
/// edges clamped). Each output row blends two source rows; when the widths match (a
/// 320×240 map from the 320×256 working size) the columns need no interpolation.
pub fn resize_bilinear(src: &[f32], (sw, sh): (usize, usize), dst: &mut Raster<f32>) {
    let (dw, dh) = (dst.width, dst.height);
    let fx = sw as f32 / dw as f32;
    let fy = sh as f32 / dh as f32;
    for (y, out) in dst.data.chunks_exact_mut(dw).enumerate().take(dh) {
        let syf = ((y as f32 + 0.5) * fy - 0.5).clamp(0.0, (sh - 1) as f32);
        let (y0, ty) = (syf as usize, syf.fract());
        let y1 = (y0 + 1).min(sh - 1);
        let (r0, r1) = (&src[y0 * sw..(y0 + 1) * sw], &src[y1 * sw..(y1 + 1) * sw]);
        if sw == dw {
            // x samples x exactly: tx = 0 and `a · 1 + b · 0 = a`, as in the general path
            for ((o, &top), &bottom) in out.iter_mut().zip(r0).zip(r1) {
                *o = top * (1.0 - ty) + bottom * ty;
            }
            continue;
        }
        for (x, o) in out.iter_mut().enumerate() {
            let sxf = ((x as f32 + 0.5) * fx - 0.5).clamp(0.0, (sw - 1) as f32);
            let (x0, tx) = (sxf as usize, sxf.fract());
            let x1 = (x0 + 1).min(sw - 1);
            let top = r0[x0] * (1.0 - tx) + r0[x1] * tx;
            let bottom = r1[x0] * (1.0 - tx) + r1[x1] * tx;
            *o = top * (1.0 - ty) + bottom * ty;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robust_stats_ignore_invalid_and_outliers() {
        let mut d = vec![1.0f32, 1.1, 0.9, 1.0, 1.05, 0.95, 1.0];
        d.extend([0.0, f32::INFINITY, f32::NAN, 500.0]);
        let (m, s) = robust_stats(&d, &mut Vec::new()).unwrap();
        assert_eq!(m, 1.0);
        assert!(s > 0.01 && s < 0.2, "scale {s}");
        assert!(robust_stats(&[0.0, f32::INFINITY], &mut Vec::new()).is_none());
    }

    #[test]
    fn translated_copy_puts_the_click_at_the_centre() {
        let (w, h) = (8, 6);
        let depth: Vec<f32> = (0..w * h).map(|i| 1.0 + i as f32 * 0.01).collect();
        let mut out = vec![0.0; 5 * w * h];
        encode_input(&depth, (w, h), (1, 5), ClickEncoding::Translated, &mut Vec::new(), &mut out);
        let (plane0, plane2) = (&out[..w * h], &out[2 * w * h..3 * w * h]);
        assert_eq!(plane2[3 * w + 4], plane0[5 * w + 1]);
        // (0, 0) of the copy reads (−3, 2) of the original: outside, so 0 and invalid.
        assert_eq!(out[3 * w * h], 0.0);
        assert_eq!(out[3 * w * h + 3 * w + 4], 1.0);
    }

    #[test]
    fn centre_prior_is_the_same_for_every_click() {
        // 40×30: diagonal 50, so the prior's radius is 5 px.
        let (w, h) = (40, 30);
        let depth: Vec<f32> = (0..w * h).map(|i| 1.0 + i as f32 * 0.001).collect();
        let prior_of = |click| {
            let mut out = vec![0.0; 5 * w * h];
            encode_input(&depth, (w, h), click, ClickEncoding::Translated, &mut Vec::new(), &mut out);
            out[4 * w * h..].to_vec()
        };
        let prior = prior_of((3, 7));
        let centre = 15 * w + 20;
        assert_eq!(prior[centre], 1.0);
        assert!(
            (prior[centre + 1] - 0.8).abs() < 1e-6
                && (prior[centre + w + 2] - (1.0 - 5f32.sqrt() / 5.0)).abs() < 1e-6
        );
        assert_eq!(prior[centre + 5], 0.0);
        assert_eq!(prior_of((39, 0)), prior);
    }

    #[test]
    fn nearest_and_bilinear_keep_constants_and_corners() {
        let src = Raster::from_vec(4, 2, (0..8).map(|v| v as f32).collect()).unwrap();
        let mut out = Vec::new();
        resize_nearest(&src, 2, 1, &mut out);
        assert_eq!(out, vec![5.0, 7.0]);
        let mut big = Raster::filled(8, 4, 0.0f32);
        resize_bilinear(&[2.5; 8], (4, 2), &mut big);
        assert!(big.data.iter().all(|&v| (v - 2.5).abs() < 1e-6));
        resize_bilinear(&src.data, (4, 2), &mut big);
        assert_eq!(big.data[0], 0.0);
        assert_eq!(big.data[31], 7.0);
    }

    /// The equal-width path gives what the formula gives with its column taps.
    #[test]
    fn bilinear_between_equal_widths_is_the_formula() {
        let (sw, sh, dh) = (5, 3, 7);
        let src: Vec<f32> = (0..sw * sh).map(|i| (i * 37 % 11) as f32 / 11.0).collect();
        let mut dst = Raster::filled(sw, dh, 0.0f32);
        resize_bilinear(&src, (sw, sh), &mut dst);
        for y in 0..dh {
            let syf = ((y as f32 + 0.5) * sh as f32 / dh as f32 - 0.5).clamp(0.0, (sh - 1) as f32);
            let (y0, ty) = (syf as usize, syf.fract());
            let y1 = (y0 + 1).min(sh - 1);
            for x in 0..sw {
                let want = src[y0 * sw + x] * (1.0 - ty) + src[y1 * sw + x] * ty;
                assert_eq!(*dst.get(x, y), want, "({x}, {y})");
            }
        }
    }
}
