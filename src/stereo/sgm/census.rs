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
    let padded = padded_rows(image, rx, ry);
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

/// The image rows `-ry..h + ry`, each extended by `rx` columns on both sides, border
/// pixels repeated.
fn padded_rows(image: &Raster<u8>, rx: usize, ry: usize) -> Vec<Vec<u8>> {
    let (w, h) = image.size();
    let padded_row = |y: i64| -> Vec<u8> {
        let row = image.row(y.clamp(0, h as i64 - 1) as usize);
        (0..w + 2 * rx).map(|px| row[(px as i64 - rx as i64).clamp(0, w as i64 - 1) as usize]).collect()
    };
    (0..h + 2 * ry).map(|py| padded_row(py as i64 - ry as i64)).collect()
}

/// The grey-level range (max − min) of each pixel's `window_width × window_height`
/// window (clipped at the border): 0 where the window is flat, which census cannot match.
pub fn window_range(image: &Raster<u8>, window_width: usize, window_height: usize) -> Raster<u8> {
    let (w, h) = image.size();
    let (rx, ry) = (window_width / 2, window_height / 2);
    // Repeating the border pixels leaves the minimum and maximum of a clipped window as
    // they are, and makes every pass a plain element-wise min/max of shifted rows.
    let padded = padded_rows(image, rx, ry);
    let (low, high): (Vec<Vec<u8>>, Vec<Vec<u8>>) = padded
        .iter()
        .map(|row| {
            let (mut lo, mut hi) = (row[..w].to_vec(), row[..w].to_vec());
            for ox in 1..window_width {
                for ((l, u), &v) in lo.iter_mut().zip(hi.iter_mut()).zip(&row[ox..ox + w]) {
                    *l = (*l).min(v);
                    *u = (*u).max(v);
                }
            }
            (lo, hi)
        })
        .unzip();
    let mut range = Raster::filled(w, h, 0u8);
    if w == 0 {
        return range;
    }
    range.data.par_chunks_mut(w).enumerate().for_each(|(y, out)| {
        let (mut lo, mut hi) = (low[y].clone(), high[y].clone());
        for oy in 1..window_height {
            for (((l, u), &a), &b) in lo.iter_mut().zip(hi.iter_mut()).zip(&low[y + oy]).zip(&high[y + oy]) {
                *l = (*l).min(a);
                *u = (*u).max(b);
            }
        }
        for ((r, l), u) in out.iter_mut().zip(&lo).zip(&hi) {
            *r = u - l;
        }
    });
    range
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
    fn window_range_is_max_minus_min() {
        let data: Vec<u8> = (0..6 * 5).map(|i| ((i * 41 + 5) % 29) as u8).collect();
        let image = Raster::from_vec(6, 5, data).unwrap();
        let range = window_range(&image, 3, 5);
        for y in 0..5usize {
            for x in 0..6usize {
                let window: Vec<u8> = (y.saturating_sub(2)..(y + 3).min(5))
                    .flat_map(|yy| (x.saturating_sub(1)..(x + 2).min(6)).map(move |xx| (xx, yy)))
                    .map(|(xx, yy)| *image.get(xx, yy))
                    .collect();
                let expected = window.iter().max().unwrap() - window.iter().min().unwrap();
                assert_eq!(*range.get(x, y), expected);
            }
        }
    }

    #[test]
    fn constant_image_has_empty_codes() {
        let image = Raster::filled(10, 4, 77u8);
        assert!(census_transform(&image, 9, 7).data.iter().all(|&c| c == 0));
    }
}
