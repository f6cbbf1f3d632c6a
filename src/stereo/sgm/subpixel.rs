//! Sub-pixel refinement by a parabola through the window costs at the selected integer
//! disparity and its two neighbours. The aggregated costs `S` are a poor curve to fit
//! (the SGM penalties flatten it near the minimum); the zero-mean SSD of a small window
//! of intensities is close to a parabola around a true shift.

use super::select::parabola_offset_f64;
use crate::Raster;
use rayon::prelude::*;

/// Replaces every valid integer disparity `d` of `disparity` by `d + δ`, `δ ∈ [-0.5, 0.5]`
/// the vertex of the parabola through the zero-mean SSD between the `(2 radius + 1)²`
/// window around the left pixel and the right windows at disparities `d - 1, d, d + 1`
/// (coordinates clamped at the image border). Disparities in pixels, infinite = invalid.
pub fn refine_subpixel(left: &Raster<u8>, right: &Raster<u8>, disparity: &mut Raster<f32>, radius: usize) {
    let (w, h) = left.size();
    if w == 0 || radius == 0 {
        return;
    }
    disparity.data.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        let rows = y.saturating_sub(radius)..(y + radius + 1).min(h);
        for (x, value) in row.iter_mut().enumerate() {
            if !value.is_finite() {
                continue;
            }
            let d = value.round() as i64;
            let (x0, x1) = (x as i64 - radius as i64, x as i64 + radius as i64);
            // The fast path reads LANES left and LANES + 2 right values per window row.
            let n = 2 * radius + 1;
            let inside = x0 >= 0
                && x0 - d > 0
                && x0 + LANES as i64 <= w as i64
                && x0 - d - 1 + LANES as i64 + 2 <= w as i64;
            let sums = if inside && n <= LANES {
                let (lx, rx) = (x0 as usize, (x0 - d - 1) as usize);
                window_sums(n, rows.clone().map(|yy| (&left.row(yy)[lx..], &right.row(yy)[rx..])))
            } else {
                // At the border: the same sums over clamped coordinates.
                let clamp = |x: i64| x.clamp(0, w as i64 - 1) as usize;
                let mut sums = (0, 0, [0; 3], [0; 3]);
                for yy in rows.clone() {
                    let (lrow, rrow) = (left.row(yy), right.row(yy));
                    for (j, xx) in (x0..=x1).enumerate() {
                        let a = lrow[clamp(xx)] as i32;
                        sums.0 += 1;
                        sums.1 += a;
                        for k in 0..3 {
                            let b = rrow[clamp(x0 - d - 1 + (j + k) as i64)] as i32;
                            sums.2[k] += b;
                            sums.3[k] += (a - b) * (a - b);
                        }
                    }
                }
                sums
            };
            let zssd = |k: usize| {
                let (n, sum_left, sum_right, ssd) =
                    (sums.0 as f64, sums.1 as f64, sums.2[k] as f64, sums.3[k] as f64);
                ssd - (sum_left - sum_right) * (sum_left - sum_right) / n
            };
            // sums index k = 0, 1, 2 is right offset +1, 0, -1 from x - d: disparity d + 1, d, d - 1.
            *value = d as f32 + parabola_offset_f64(zssd(2), zssd(1), zssd(0)) as f32;
        }
    });
}

/// Window width handled by the vectorised sums (radius up to 3).
const LANES: usize = 8;

/// For window rows `(l, r)` (`l` at least `LANES` values, `r` at least `LANES + 2`; only
/// the first `n <= LANES` of `l` count): the count of left values, their sum, and for each
/// shift `k ∈ 0..3` the sum of `r[j + k]` and of `(l[j] - r[j + k])²` over `j < n`. The
/// sums run on `LANES`-wide arrays with the unused lanes masked, so they vectorise.
#[inline]
fn window_sums<'a>(
    n: usize,
    rows: impl Iterator<Item = (&'a [u8], &'a [u8])>,
) -> (i32, i32, [i32; 3], [i32; 3]) {
    let mask: [i32; LANES] = std::array::from_fn(|j| if j < n { -1 } else { 0 });
    let (mut count, mut sum_left) = (0i32, [0i32; LANES]);
    let (mut sum_right, mut ssd) = ([[0i32; LANES]; 3], [[0i32; LANES]; 3]);
    for (l, r) in rows {
        count += n as i32;
        let l: [i32; LANES] = std::array::from_fn(|j| l[j] as i32 & mask[j]);
        let r = &r[..LANES + 2];
        for j in 0..LANES {
            sum_left[j] += l[j];
        }
        for k in 0..3 {
            for j in 0..LANES {
                let b = r[j + k] as i32 & mask[j];
                let diff = l[j] - b;
                sum_right[k][j] += b;
                ssd[k][j] += diff * diff;
            }
        }
    }
    let total = |v: &[i32; LANES]| v.iter().sum::<i32>();
    (count, total(&sum_left), sum_right.each_ref().map(total), ssd.each_ref().map(total))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_and_border_paths_agree_with_a_direct_evaluation() {
        let (w, h) = (37, 11);
        let mut state = 7u64;
        let mut noise = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) as u32
        };
        let left = Raster::from_vec(w, h, (0..w * h).map(|_| (noise() % 256) as u8).collect()).unwrap();
        let right = Raster::from_vec(w, h, (0..w * h).map(|_| (noise() % 256) as u8).collect()).unwrap();
        let start = Raster::from_vec(w, h, (0..w * h).map(|_| (noise() % 9) as f32 - 1.0).collect()).unwrap();
        for radius in 1..=3usize {
            let mut refined = start.clone();
            refine_subpixel(&left, &right, &mut refined, radius);
            for y in 0..h {
                for x in 0..w {
                    let d = *start.get(x, y) as i64;
                    let r = radius as i64;
                    let clamp = |v: i64, n: usize| v.clamp(0, n as i64 - 1) as usize;
                    let zssd = |disp: i64| {
                        let (mut n, mut sl, mut sr, mut ssd) = (0.0, 0.0, 0.0, 0.0);
                        for yy in (y as i64 - r).max(0)..=(y as i64 + r).min(h as i64 - 1) {
                            for dx in -r..=r {
                                let a = *left.get(clamp(x as i64 + dx, w), yy as usize) as f64;
                                let b = *right.get(clamp(x as i64 + dx - disp, w), yy as usize) as f64;
                                n += 1.0;
                                sl += a;
                                sr += b;
                                ssd += (a - b) * (a - b);
                            }
                        }
                        ssd - (sl - sr) * (sl - sr) / n
                    };
                    let expected = d as f32 + parabola_offset_f64(zssd(d - 1), zssd(d), zssd(d + 1)) as f32;
                    assert_eq!(*refined.get(x, y), expected, "({x}, {y}) radius {radius}");
                }
            }
        }
    }

    #[test]
    fn recovers_a_half_pixel_shift_of_a_smooth_ramp_pattern() {
        // A smooth periodic pattern shifted by 0.5 px: the parabola vertex is exact by
        // symmetry of the SSD curve around the true shift.
        let (w, h) = (40, 9);
        let f = |x: f64| (100.0 + 60.0 * (x * 0.7).sin() + 40.0 * (x * 0.31).cos()).round() as u8;
        let left = Raster::from_vec(w, h, (0..w * h).map(|i| f((i % w) as f64)).collect()).unwrap();
        let right = Raster::from_vec(w, h, (0..w * h).map(|i| f((i % w) as f64 + 3.5)).collect()).unwrap();
        let mut disparity = Raster::filled(w, h, 3.0f32);
        *disparity.get_mut(0, 0) = f32::INFINITY;
        refine_subpixel(&left, &right, &mut disparity, 2);
        assert!(disparity.get(0, 0).is_infinite());
        let mean: f32 = (10..30).map(|x| (disparity.get(x, 4) - 3.5).abs()).sum::<f32>() / 20.0;
        assert!(mean < 0.06, "mean error {mean}");
        assert!(disparity.data.iter().filter(|d| d.is_finite()).all(|d| (2.5..=3.5).contains(d)));
    }
}
