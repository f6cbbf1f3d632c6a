//! Disparity selection on one row of aggregated costs `S`: winner-takes-all, the
//! uniqueness test, parabola sub-pixel refinement, and the right image's disparities
//! read from the same row (as OpenCV's StereoSGBM does), for the left-right check.

/// The selected disparities of one image row, pixels; `f32::INFINITY` = invalid.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RowDisparity {
    /// Left (reference) disparity per column, sub-pixel if asked.
    pub left: Vec<f32>,
    /// Right-image disparity per column (integer): for right pixel `xr`, the disparity of
    /// the left pixel with the lowest aggregated cost among those whose winner maps to
    /// `xr`. Infinite where no left pixel maps there.
    pub right: Vec<f32>,
}

/// What `select_row` needs besides the costs.
#[derive(Clone, Copy, Debug)]
pub struct Selection {
    /// Image width.
    pub width: usize,
    /// Disparities per pixel.
    pub num_disp: usize,
    /// Values per pixel in a row of `S` (at least `num_disp`).
    pub stride: usize,
    /// Disparity of index 0.
    pub min_disp: i32,
    /// Uniqueness margin, percent (see `SgmParams::uniqueness_ratio`).
    pub uniqueness_ratio: u8,
    /// Parabola sub-pixel refinement on `S`.
    pub subpixel: bool,
    /// Pixels whose census window spans fewer grey levels are invalid.
    pub min_texture: u8,
}

/// Smallest value of `values` and its first index (`values` must not be empty).
#[inline]
fn argmin(values: &[u16]) -> (u16, usize) {
    // Packing (cost, index) into one u32 turns the arg-min into a plain minimum, which
    // vectorises; ties go to the lowest index.
    let packed =
        values.iter().enumerate().map(|(k, &s)| (s as u32) << 16 | k as u32).min().unwrap_or(u32::MAX);
    ((packed >> 16) as u16, (packed & 0xFFFF) as usize)
}

/// The sub-pixel offset in [-0.5, 0.5] of the parabola through `(-1, below)`,
/// `(0, best)`, `(1, above)`, where `best` is the smallest of the three.
#[inline]
pub fn parabola_offset(below: u16, best: u16, above: u16) -> f32 {
    parabola_offset_f64(below as f64, best as f64, above as f64) as f32
}

/// The vertex offset of the parabola through `(-1, below)`, `(0, centre)`, `(1, above)`,
/// clamped to [-0.5, 0.5]; 0 when the three points do not curve upwards.
#[inline]
pub fn parabola_offset_f64(below: f64, centre: f64, above: f64) -> f64 {
    let curvature = below + above - 2.0 * centre;
    if curvature <= 0.0 {
        return 0.0;
    }
    ((below - above) / (2.0 * curvature)).clamp(-0.5, 0.5)
}

/// Selects the disparities of one row. `s_row` is `width × stride` costs, disparity
/// index fastest (values past `num_disp` ignored); `valid(x)` gives the disparity indices of pixel `x` whose right pixel
/// lies inside the image; `texture` the grey-level range of each pixel's census window.
/// Fills `out.left` and `out.right` (resized to `width`).
pub fn select_row(
    s_row: &[u16],
    sel: &Selection,
    valid: impl Fn(usize) -> std::ops::Range<usize>,
    texture: &[u8],
    out: &mut RowDisparity,
) {
    let (w, stride) = (sel.width, sel.stride);
    debug_assert_eq!(s_row.len(), w * stride);
    out.left.clear();
    out.left.resize(w, f32::INFINITY);
    out.right.clear();
    out.right.resize(w, f32::INFINITY);
    let mut right_cost = vec![u16::MAX; w];
    let keep = 100 - sel.uniqueness_ratio as u32;
    for x in 0..w {
        let range = valid(x);
        let costs = &s_row[x * stride..][..sel.num_disp];
        let candidates = &costs[range.clone()];
        if candidates.len() < 3 || texture[x] < sel.min_texture {
            continue;
        }
        let (best, at) = argmin(candidates);
        // Best cost at least two disparities away; a tie (or no texture) is rejected.
        let far_below = candidates[..at.saturating_sub(1)].iter().copied().min().unwrap_or(u16::MAX);
        let far_above = candidates.get(at + 2..).and_then(|c| c.iter().copied().min()).unwrap_or(u16::MAX);
        let second = far_below.min(far_above);
        if second as u32 * keep <= best as u32 * 100 {
            continue;
        }
        let k = range.start + at;
        let disparity = (sel.min_disp as i64 + k as i64) as f32;
        let xr = x as i64 - sel.min_disp as i64 - k as i64;
        if (0..w as i64).contains(&xr) && best < right_cost[xr as usize] {
            right_cost[xr as usize] = best;
            out.right[xr as usize] = disparity;
        }
        let offset = if sel.subpixel && at > 0 && at + 1 < candidates.len() {
            parabola_offset(candidates[at - 1], best, candidates[at + 1])
        } else {
            0.0
        };
        out.left[x] = disparity + offset;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sel(width: usize, num_disp: usize) -> Selection {
        Selection {
            width,
            num_disp,
            stride: num_disp,
            min_disp: 2,
            uniqueness_ratio: 10,
            subpixel: true,
            min_texture: 0,
        }
    }

    #[test]
    fn parabola_finds_the_vertex() {
        // 64 (k - 0.25)^2 at k = -1, 0, 1 is 100, 4, 36: integers, vertex at 0.25.
        let f = |k: f32| (4.0 * (k - 0.25) * (k - 0.25) * 16.0) as u16;
        assert!((parabola_offset(f(-1.0), f(0.0), f(1.0)) - 0.25).abs() < 1e-6);
        assert_eq!(parabola_offset(5, 5, 5), 0.0);
    }

    #[test]
    fn picks_the_minimum_and_rejects_ambiguous_pixels() {
        // Pixel 0: clear minimum at index 3 with a symmetric neighbourhood.
        // Pixel 1: a second minimum far away, equal cost: rejected.
        let nd = 6;
        let mut s = vec![100u16; 2 * nd];
        s[3] = 10;
        s[2] = 40;
        s[4] = 40;
        s[nd + 1] = 20;
        s[nd + 5] = 20;
        let mut out = RowDisparity::default();
        select_row(&s, &sel(2, nd), |_| 0..nd, &[0; 2], &mut out);
        assert_eq!(out.left[0], 5.0);
        assert!(out.left[1].is_infinite());
    }

    #[test]
    fn right_disparity_comes_from_the_cheapest_left_pixel() {
        let nd = 4;
        let w = 8;
        let mut s = vec![200u16; w * nd];
        // Left pixels 5 and 6 both pick right pixel 2 (disparities 3 and 4).
        s[5 * nd + 1] = 30;
        s[6 * nd + 2] = 20;
        let mut out = RowDisparity::default();
        select_row(&s, &sel(w, nd), |x| 0..nd.min(x.saturating_sub(1)), &[0; 8], &mut out);
        assert_eq!(out.left[5], 3.0);
        assert_eq!(out.left[6], 4.0);
        assert_eq!(out.right[2], 4.0);
        assert!(out.right[3].is_infinite());
    }
}
