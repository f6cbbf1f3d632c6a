//! The paper's contour rule: a pixel is a contour pixel when its 3×3 window, clipped at
//! the image border, holds two different labels. Used for the GT contours of a scene
//! (`edges.png`, `--gt-labels`) and for the boundaries of binary instance masks.

use crate::Raster;

/// Contour pixels of an instance label map (0 = bin and floor, 1..K = objects): `true`
/// where the 3×3 window around the pixel, clipped at the image border, holds two different
/// labels. Contours are two pixels thick between two instances (one on each side) and are
/// not thinned here (see [`crate::eval::thin`]).
///
/// ```
/// use pileseg::{eval::contours_from_labels, Raster};
/// let labels = Raster::from_vec(4, 1, vec![1u16, 1, 2, 2])?;
/// assert_eq!(contours_from_labels(&labels).data, vec![false, true, true, false]);
/// # Ok::<(), pileseg::Error>(())
/// ```
pub fn contours_from_labels(labels: &Raster<u16>) -> Raster<bool> {
    boundaries(labels)
}

/// The GT contour map of an instance label map as the benchmark uses it with
/// `--gt-labels` (and `eval model`): [`contours_from_labels`], then thinned to one pixel
/// ([`crate::eval::thin`]) so that a perfect prediction can reach recall 1.
pub fn gt_contours(labels: &Raster<u16>) -> Raster<bool> {
    crate::eval::thin(&contours_from_labels(labels))
}

/// Boundary pixels of a binary mask by the same 3×3 rule: pixels inside the mask next to
/// the outside, and outside pixels next to the mask (the image border is not a boundary).
pub fn mask_boundary(mask: &Raster<bool>) -> Raster<bool> {
    boundaries(mask)
}

/// The 3×3 rule for any label type: `true` where some pixel of the clipped 3×3 window
/// differs from the centre (which is the same as the window holding two different labels).
pub fn boundaries<T: PartialEq + Clone>(labels: &Raster<T>) -> Raster<bool> {
    let (width, height) = labels.size();
    let mut out = Raster::filled(width, height, false);
    for y in 0..height {
        let rows = y.saturating_sub(1)..(y + 2).min(height);
        for x in 0..width {
            let centre = labels.get(x, y);
            let columns = x.saturating_sub(1)..(x + 2).min(width);
            out.data[y * width + x] =
                rows.clone().any(|yy| labels.row(yy)[columns.clone()].iter().any(|v| v != centre));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition read literally: collect the clipped window, look for two labels.
    fn window_has_two_labels(labels: &Raster<u16>, x: usize, y: usize) -> bool {
        let mut seen = Vec::new();
        for yy in y.saturating_sub(1)..=(y + 1).min(labels.height - 1) {
            for xx in x.saturating_sub(1)..=(x + 1).min(labels.width - 1) {
                seen.push(*labels.get(xx, yy));
            }
        }
        seen.iter().any(|&v| v != seen[0])
    }

    #[test]
    fn matches_the_literal_definition() {
        let labels = Raster::from_vec(
            6,
            5,
            vec![0, 0, 0, 1, 1, 1, 0, 2, 2, 1, 1, 1, 0, 2, 2, 1, 1, 1, 0, 0, 0, 0, 3, 3, 0, 0, 0, 0, 3, 3u16],
        )
        .unwrap();
        let contours = contours_from_labels(&labels);
        for y in 0..5 {
            for x in 0..6 {
                assert_eq!(*contours.get(x, y), window_has_two_labels(&labels, x, y), "({x}, {y})");
            }
        }
    }

    #[test]
    fn uniform_image_and_border_have_no_contour() {
        let labels = Raster::filled(5, 4, 7u16);
        assert!(contours_from_labels(&labels).data.iter().all(|&c| !c));
        let mut mask = Raster::filled(5, 4, false);
        for y in 0..4 {
            for x in 0..3 {
                *mask.get_mut(x, y) = true;
            }
        }
        let b = mask_boundary(&mask);
        // Columns 2 (inside) and 3 (outside) are the boundary; the image border is not.
        for y in 0..4 {
            assert_eq!(b.row(y), &[false, false, true, true, false]);
        }
    }
}
