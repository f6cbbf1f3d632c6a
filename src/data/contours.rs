//! Inter-instance contours by the 3×3 rule of `DESIGN.md`: pixel p is a contour pixel
//! if two pixels of its 3×3 neighbourhood (p included, clipped at the image border) have
//! different labels.

use crate::Raster;

/// The contour map of a label map: 1 where the 3×3 neighbourhood holds two labels.
pub fn contours_from_labels(labels: &Raster<u16>) -> Raster<u8> {
    let (w, h) = labels.size();
    let mut out = Raster::filled(w, h, 0u8);
    for y in 0..h {
        let rows = y.saturating_sub(1)..(y + 2).min(h);
        for x in 0..w {
            let cols = x.saturating_sub(1)..(x + 2).min(w);
            let centre = *labels.get(x, y);
            let mixed = rows.clone().any(|yy| labels.row(yy)[cols.clone()].iter().any(|&l| l != centre));
            out.data[y * w + x] = u8::from(mixed);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_on_background_gives_a_two_pixel_band() {
        let mut labels = Raster::filled(8, 6, 0u16);
        for y in 2..4 {
            for x in 2..5 {
                *labels.get_mut(x, y) = 3;
            }
        }
        let c = contours_from_labels(&labels);
        let expected: Vec<u8> = (0..6)
            .flat_map(|y: i64| {
                (0..8).map(move |x: i64| u8::from((1..=4).contains(&y) && (1..=5).contains(&x)))
            })
            .collect();
        assert_eq!(c.data, expected);
        assert!(contours_from_labels(&Raster::filled(4, 4, 7u16)).data.iter().all(|&v| v == 0));
    }
}
