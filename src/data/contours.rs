//! Inter-instance contours for `edges.png`: the 3×3 rule of `docs/DESIGN.md` (pixel p is a
//! contour pixel if two pixels of its clipped 3×3 neighbourhood have different labels),
//! computed by [`crate::eval::contours_from_labels`] and stored as 0/1 bytes.

use crate::Raster;

/// The contour map of a label map: 1 where the 3×3 neighbourhood holds two labels.
pub fn edge_map(labels: &Raster<u16>) -> Raster<u8> {
    crate::eval::contours_from_labels(labels).map(|&c| u8::from(c))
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
        let c = edge_map(&labels);
        let expected: Vec<u8> = (0..6)
            .flat_map(|y: i64| {
                (0..8).map(move |x: i64| u8::from((1..=4).contains(&y) && (1..=5).contains(&x)))
            })
            .collect();
        assert_eq!(c.data, expected);
        assert!(edge_map(&Raster::filled(4, 4, 7u16)).data.iter().all(|&v| v == 0));
    }
}
