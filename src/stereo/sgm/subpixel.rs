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
    let r = radius as i64;
    let clamp_x = |x: i64| x.clamp(0, w as i64 - 1) as usize;
    disparity.data.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, value) in row.iter_mut().enumerate() {
            if !value.is_finite() {
                continue;
            }
            let d = value.round() as i64;
            let (mut sum_left, mut sum_right, mut ssd) = (0i64, [0i64; 3], [0i64; 3]);
            let mut n = 0i64;
            for yy in (y as i64 - r).max(0)..=(y as i64 + r).min(h as i64 - 1) {
                let (lrow, rrow) = (left.row(yy as usize), right.row(yy as usize));
                for dx in -r..=r {
                    let a = lrow[clamp_x(x as i64 + dx)] as i64;
                    sum_left += a;
                    n += 1;
                    for (k, shift) in (-1..=1).enumerate() {
                        let b = rrow[clamp_x(x as i64 + dx - d - shift)] as i64;
                        sum_right[k] += b;
                        ssd[k] += (a - b) * (a - b);
                    }
                }
            }
            let zssd = |k: usize| ssd[k] as f64 - ((sum_left - sum_right[k]) as f64).powi(2) / n as f64;
            *value = d as f32 + parabola_offset_f64(zssd(0), zssd(1), zssd(2)) as f32;
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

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
