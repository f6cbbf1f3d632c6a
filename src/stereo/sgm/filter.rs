//! Post-filters on a disparity map (pixels, `f32::INFINITY` = invalid): the speckle
//! filter, which removes small connected regions, and a 3×3 median of valid values.

use crate::Raster;
use rayon::prelude::*;

/// Invalidates every 4-connected region of at most `max_size` valid pixels, where two
/// neighbours belong to one region when their disparities differ by at most `max_step`
/// pixels (OpenCV's `filterSpeckles`). `max_size = 0` does nothing.
pub fn remove_speckles(disparity: &mut Raster<f32>, max_size: usize, max_step: f32) {
    if max_size == 0 {
        return;
    }
    let (w, h) = disparity.size();
    const UNSEEN: u32 = u32::MAX;
    let mut region = vec![UNSEEN; w * h];
    let mut regions = 0u32;
    let mut stack = Vec::new();
    let mut members = Vec::new();
    for start in 0..w * h {
        if region[start] != UNSEEN || !disparity.data[start].is_finite() {
            continue;
        }
        let id = regions;
        regions += 1;
        region[start] = id;
        stack.push(start);
        members.clear();
        while let Some(p) = stack.pop() {
            members.push(p);
            let (x, y) = (p % w, p / w);
            let here = disparity.data[p];
            let neighbours = [
                (x > 0).then(|| p - 1),
                (x + 1 < w).then(|| p + 1),
                (y > 0).then(|| p - w),
                (y + 1 < h).then(|| p + w),
            ];
            for q in neighbours.into_iter().flatten() {
                let there = disparity.data[q];
                if region[q] == UNSEEN && there.is_finite() && (there - here).abs() <= max_step {
                    region[q] = id;
                    stack.push(q);
                }
            }
        }
        if members.len() <= max_size {
            for &p in &members {
                disparity.data[p] = f32::INFINITY;
            }
        }
    }
}

/// The 3×3 median of the valid disparities around each valid pixel (the window is
/// clipped at the image border; with an even count, the mean of the two middle values).
/// Invalid pixels stay invalid.
pub fn median3x3(disparity: &Raster<f32>) -> Raster<f32> {
    let (w, h) = disparity.size();
    let mut out = disparity.clone();
    if w == 0 {
        return out;
    }
    out.data.par_chunks_mut(w).enumerate().for_each(|(y, out_row)| {
        let mut window = [0f32; 9];
        for (x, value) in out_row.iter_mut().enumerate() {
            if !value.is_finite() {
                continue;
            }
            let mut n = 0;
            for yy in y.saturating_sub(1)..(y + 2).min(h) {
                for xx in x.saturating_sub(1)..(x + 2).min(w) {
                    let v = *disparity.get(xx, yy);
                    if v.is_finite() {
                        window[n] = v;
                        n += 1;
                    }
                }
            }
            let window = &mut window[..n];
            window.sort_unstable_by(f32::total_cmp);
            *value = if n % 2 == 1 { window[n / 2] } else { 0.5 * (window[n / 2 - 1] + window[n / 2]) };
        }
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_regions_go_and_large_ones_stay() {
        let inf = f32::INFINITY;
        #[rustfmt::skip]
        let data = vec![
            5.0, 5.5, 6.0, 20.0, inf,
            5.0, 5.0, 6.5, 20.5, inf,
            5.0, 5.0, 7.0, inf, 30.0,
        ];
        let mut map = Raster::from_vec(5, 3, data).unwrap();
        remove_speckles(&mut map, 2, 1.0);
        // The 9-pixel ramp region stays; {20, 20.5} (2 pixels) and {30} go.
        assert_eq!(map.data.iter().filter(|v| v.is_finite()).count(), 9);
        assert!(map.data[3].is_infinite() && map.data[8].is_infinite() && map.data[14].is_infinite());
    }

    #[test]
    fn median_removes_an_outlier_and_keeps_a_plane() {
        let mut map =
            Raster::from_vec(5, 5, (0..25).map(|i| (i % 5) as f32 * 0.5 + (i / 5) as f32).collect()).unwrap();
        let plane = map.clone();
        assert_eq!(median3x3(&map).data[12], plane.data[12]);
        *map.get_mut(2, 2) = 40.0;
        *map.get_mut(1, 1) = f32::INFINITY;
        let filtered = median3x3(&map);
        // The 8 valid values {2, 2.5, 2.5, 3.5, 3.5, 4, 4.5, 40}: the two middle ones are 3.5.
        assert_eq!(*filtered.get(2, 2), 3.5);
        assert!(filtered.get(1, 1).is_infinite());
    }
}
