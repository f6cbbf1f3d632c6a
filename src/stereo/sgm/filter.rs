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
        // Interior pixels: the median network over the whole row at once, on order-keeping
        // integer keys (vectorises); kept where all nine values are finite.
        let mut done = vec![false; w];
        if y > 0 && y + 1 < h && w > 2 {
            let rows = [disparity.row(y - 1), disparity.row(y), disparity.row(y + 1)];
            let mut lanes: [Vec<i32>; 9] = std::array::from_fn(|i| {
                rows[i / 3][i % 3..i % 3 + w - 2].iter().map(|&v| order_key(v)).collect()
            });
            let mut largest = lanes[0].clone();
            for lane in &lanes[1..] {
                for (m, &k) in largest.iter_mut().zip(lane) {
                    *m = (*m).max(k);
                }
            }
            for (a, b) in MEDIAN9_PAIRS {
                let (lo, hi) = lanes.split_at_mut(b.max(a));
                let (first, second) = if a < b { (&mut lo[a], &mut hi[0]) } else { (&mut hi[0], &mut lo[b]) };
                for (p, q) in first.iter_mut().zip(second.iter_mut()) {
                    let (small, large) = ((*p).min(*q), (*p).max(*q));
                    *p = small;
                    *q = large;
                }
            }
            let infinite = order_key(f32::INFINITY);
            for x in 1..w - 1 {
                if largest[x - 1] < infinite {
                    out_row[x] = from_order_key(lanes[4][x - 1]);
                    done[x] = true;
                }
            }
        }
        let mut window = [0f32; 9];
        for (x, value) in out_row.iter_mut().enumerate() {
            if done[x] || !value.is_finite() {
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

/// An `i32` that orders like the float (for non-NaN values).
#[inline]
fn order_key(v: f32) -> i32 {
    let bits = v.to_bits() as i32;
    bits ^ ((bits >> 31) & 0x7fff_ffff)
}

/// The inverse of [`order_key`].
#[inline]
fn from_order_key(key: i32) -> f32 {
    f32::from_bits((key ^ ((key >> 31) & 0x7fff_ffff)) as u32)
}

/// The compare-exchange pairs of Paeth's median-of-9 network (Devillard's `opt_med9`):
/// after them, element 4 is the median.
#[rustfmt::skip]
const MEDIAN9_PAIRS: [(usize, usize); 19] = [
    (1, 2), (4, 5), (7, 8), (0, 1), (3, 4), (6, 7), (1, 2), (4, 5), (7, 8), (0, 3),
    (5, 8), (4, 7), (3, 6), (1, 4), (2, 5), (4, 7), (4, 2), (6, 4), (4, 2),
];

/// The median of nine values by the network of [`MEDIAN9_PAIRS`].
#[cfg(test)]
fn median9(mut p: [f32; 9]) -> f32 {
    for (a, b) in MEDIAN9_PAIRS {
        let (lo, hi) = (p[a].min(p[b]), p[a].max(p[b]));
        p[a] = lo;
        p[b] = hi;
    }
    p[4]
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
    fn median_matches_a_direct_sort_on_a_random_map() {
        let (w, h) = (31, 17);
        let mut state = 99u64;
        let data = (0..w * h)
            .map(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let r = (state >> 33) % 100;
                if r < 15 {
                    f32::INFINITY
                } else {
                    r as f32 * 0.37 - 9.0
                }
            })
            .collect();
        let map = Raster::from_vec(w, h, data).unwrap();
        let filtered = median3x3(&map);
        for y in 0..h {
            for x in 0..w {
                let centre = *map.get(x, y);
                let mut window: Vec<f32> = (y.saturating_sub(1)..(y + 2).min(h))
                    .flat_map(|yy| (x.saturating_sub(1)..(x + 2).min(w)).map(move |xx| (xx, yy)))
                    .map(|(xx, yy)| *map.get(xx, yy))
                    .filter(|v| v.is_finite())
                    .collect();
                window.sort_by(f32::total_cmp);
                let n = window.len();
                let expected = if !centre.is_finite() {
                    f32::INFINITY
                } else if n % 2 == 1 {
                    window[n / 2]
                } else {
                    0.5 * (window[n / 2 - 1] + window[n / 2])
                };
                assert_eq!(filtered.get(x, y).to_bits(), expected.to_bits(), "({x}, {y})");
            }
        }
    }

    #[test]
    fn order_keys_sort_like_floats() {
        let values = [f32::NEG_INFINITY, -3.5, -0.0, 0.0, 1e-9, 2.25, 64.0, f32::INFINITY];
        for pair in values.windows(2) {
            assert!(order_key(pair[0]) <= order_key(pair[1]), "{pair:?}");
            assert_eq!(from_order_key(order_key(pair[0])).to_bits(), pair[0].to_bits());
        }
    }

    #[test]
    fn median_network_agrees_with_sorting() {
        let mut state = 12345u64;
        for _ in 0..2000 {
            let values: [f32; 9] = std::array::from_fn(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((state >> 40) % 17) as f32 * 0.5
            });
            let mut sorted = values;
            sorted.sort_by(f32::total_cmp);
            assert_eq!(median9(values), sorted[4], "{values:?}");
        }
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
