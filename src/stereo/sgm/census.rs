//! Census transform: each pixel becomes a bit string saying which neighbours of its
//! window are darker than it. Matching costs are then Hamming distances, which ignore
//! gain and offset differences between the two cameras.

use crate::Raster;
use rayon::prelude::*;

/// The census code of every pixel for a `window_width × window_height` window (both odd,
/// at most 64 neighbours). Bit order: the window's neighbours in row-major order, the
/// first one in the most significant used bit; a bit is 1 when that neighbour is darker
/// than the centre. Outside the image the border pixels are repeated.
///
/// # Panics
/// If the window is even or has more than 64 neighbours (validated by `SgmParams`).
pub fn census_transform(image: &Raster<u8>, window_width: usize, window_height: usize) -> Raster<u64> {
    assert!(window_width % 2 == 1 && window_height % 2 == 1 && window_width * window_height <= 65);
    let (w, h) = image.size();
    let (rx, ry) = (window_width / 2, window_height / 2);
    let padded_width = w + 2 * rx;
    let padded_row = |y: i64| -> Vec<u8> {
        let row = image.row(y.clamp(0, h as i64 - 1) as usize);
        (0..padded_width).map(|px| row[(px as i64 - rx as i64).clamp(0, w as i64 - 1) as usize]).collect()
    };
    let padded: Vec<Vec<u8>> = (0..h + 2 * ry).map(|py| padded_row(py as i64 - ry as i64)).collect();
    let mut codes = Raster::filled(w, h, 0u64);
    if w == 0 {
        return codes;
    }
    codes.data.par_chunks_mut(w).enumerate().for_each(|(y, code_row)| {
        let centre = &padded[y + ry][rx..rx + w];
        for oy in 0..window_height {
            for ox in 0..window_width {
                if oy == ry && ox == rx {
                    continue;
                }
                let neighbour = &padded[y + oy][ox..ox + w];
                for ((code, &n), &c) in code_row.iter_mut().zip(neighbour).zip(centre) {
                    *code = (*code << 1) | u64::from(n < c);
                }
            }
        }
    });
    codes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_a_direct_definition() {
        let data: Vec<u8> = (0..7 * 5).map(|i| ((i * 37 + 11) % 23) as u8).collect();
        let image = Raster::from_vec(7, 5, data).unwrap();
        let codes = census_transform(&image, 5, 3);
        for y in 0..5i64 {
            for x in 0..7i64 {
                let at = |x: i64, y: i64| *image.get(x.clamp(0, 6) as usize, y.clamp(0, 4) as usize);
                let mut expected = 0u64;
                for dy in -1..=1 {
                    for dx in -2..=2 {
                        if (dx, dy) != (0, 0) {
                            expected = (expected << 1) | u64::from(at(x + dx, y + dy) < at(x, y));
                        }
                    }
                }
                assert_eq!(*codes.get(x as usize, y as usize), expected, "({x}, {y})");
            }
        }
    }

    #[test]
    fn constant_image_has_empty_codes() {
        let image = Raster::filled(10, 4, 77u8);
        assert!(census_transform(&image, 9, 7).data.iter().all(|&c| c == 0));
    }
}
