//! Left-right consistency: a left pixel is kept only if the right image, matched from the
//! same aggregated costs, points back to (about) the same disparity. Occluded pixels and
//! most mismatches fail it.

use crate::Raster;

/// Invalidates (sets to `f32::INFINITY`) every left disparity that the right disparity
/// map contradicts. For left pixel `x` with disparity `d`, both integer neighbours
/// `c ∈ {⌊d⌋, ⌈d⌉}` are tried: `c` contradicts if `x - c` falls outside the image or the
/// right disparity there is known and differs from `c` by more than `max_diff` pixels.
/// The pixel is invalidated when every `c` contradicts (OpenCV's rule). Both maps are in
/// pixels, infinite = invalid / unknown.
///
/// # Panics
/// If the two maps differ in size (a programmer error).
pub fn left_right_check(left: &mut Raster<f32>, right: &Raster<f32>, max_diff: u32) {
    assert_eq!(left.size(), right.size(), "left and right disparity maps differ in size");
    let w = left.width;
    let max_diff = max_diff as f32;
    for (left_row, right_row) in left.data.chunks_exact_mut(w).zip(right.data.chunks_exact(w)) {
        for (x, disparity) in left_row.iter_mut().enumerate() {
            if !disparity.is_finite() {
                continue;
            }
            let contradicts = |c: f32| {
                let xr = x as f32 - c;
                if xr < 0.0 || xr >= w as f32 {
                    return true;
                }
                let back = right_row[xr as usize];
                back.is_finite() && (back - c).abs() > max_diff
            };
            if contradicts(disparity.floor()) && contradicts(disparity.ceil()) {
                *disparity = f32::INFINITY;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_consistent_and_drops_contradicted_pixels() {
        let inf = f32::INFINITY;
        let mut left = Raster::from_vec(6, 1, vec![inf, 1.0, 1.3, 4.0, 2.0, 9.0]).unwrap();
        // right[0] = 1 confirms x = 1 and x = 2 (floor 1); right[2] = 5 contradicts x = 4;
        // x = 3 maps to right[-1]: outside; x = 5 maps outside as well.
        let right = Raster::from_vec(6, 1, vec![1.0, 1.0, 5.0, inf, inf, inf]).unwrap();
        left_right_check(&mut left, &right, 1);
        assert!(left.data[0].is_infinite());
        assert_eq!(left.data[1], 1.0);
        assert_eq!(left.data[2], 1.3);
        assert!(left.data[3].is_infinite() && left.data[4].is_infinite() && left.data[5].is_infinite());
    }
}
