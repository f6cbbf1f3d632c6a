//! The simulated operator of the NoC protocol (the RITM clicker): where the first click
//! goes, where each corrective click goes, and the displaced clicks of the realistic
//! variant.
//!
//! Depths are exact squared Euclidean distances, integers, to the nearest pixel outside a
//! region, the image border counting as outside (the region zero-padded by one pixel:
//! [`super::squared_edt`]). Comparing squared integers keeps every maximum and tie exact.

use super::edt::for_depths;
use crate::{Click, Error, Raster, Result};
use rand::Rng;

/// The deepest pixel of the region `inside` among those `admissible`: its squared depth
/// and index, the first in raster order among equals; `None` if no region pixel is
/// admissible.
fn deepest(
    size: (usize, usize),
    inside: impl Fn(usize) -> bool,
    admissible: impl Fn(usize) -> bool,
) -> Option<(u64, usize)> {
    let mut best: Option<(u64, usize)> = None;
    for_depths(size, inside, |i, d| {
        if best.is_none_or(|(b, _)| d > b) && admissible(i) {
            best = Some((d, i));
        }
    });
    best
}

/// Errors unless `mask` has the size of the GT.
pub(super) fn check_size(what: &str, mask: &Raster<u8>, size: (usize, usize)) -> Result<()> {
    if mask.size() != size {
        return Err(Error::invalid(
            what,
            format!("{}x{} mask for a {}x{} ground truth", mask.width, mask.height, size.0, size.1),
        ));
    }
    Ok(())
}

/// Errors unless every click lies inside a `w × h` image.
fn check_clicks(clicked: &[Click], (w, h): (usize, usize)) -> Result<()> {
    match clicked.iter().find(|c| c.x >= w || c.y >= h) {
        Some(c) => Err(Error::invalid("clicked", format!("({}, {}) is outside the {w}x{h} image", c.x, c.y))),
        None => Ok(()),
    }
}

/// Whether pixel `i` is clickable: nonzero in `clickable`, or any pixel without a mask.
fn is_clickable(clickable: Option<&Raster<u8>>, i: usize) -> bool {
    clickable.is_none_or(|c| c.data[i] != 0)
}

/// Whether pixel `i` of a `w`-wide image was already clicked.
fn was_clicked(clicked: &[Click], w: usize, i: usize) -> bool {
    clicked.iter().any(|c| c.y * w + c.x == i)
}

fn click_at(i: usize, w: usize, positive: bool) -> Click {
    Click { x: i % w, y: i / w, positive }
}

/// The first click: a positive click at the most interior pixel of `gt` (largest
/// [`super::squared_edt`]) among the `clickable` ones (nonzero; every pixel without a mask), the
/// first in raster order among equals. `None` if no GT pixel is clickable (the sample is
/// skipped). Errors if `clickable` is not the size of `gt`.
pub fn first_click(gt: &Raster<u8>, clickable: Option<&Raster<u8>>) -> Result<Option<Click>> {
    let size = gt.size();
    if let Some(c) = clickable {
        check_size("clickable", c, size)?;
    }
    let best = deepest(size, |i| gt.data[i] != 0, |i| is_clickable(clickable, i));
    Ok(best.map(|(_, i)| click_at(i, size.0, true)))
}

/// The next corrective click after prediction `pred` (nonzero = inside), given the
/// `clicked` pixels so far.
///
/// The error regions are the false negatives `gt & !pred` and the false positives
/// `!gt & pred`; each one's depth is its [`super::squared_edt`], taken of the region as is. Its
/// candidates are its pixels that are `clickable` (every pixel without a mask) and not
/// already clicked. The click goes to the deepest candidate of the region whose deepest
/// candidate is deeper, positive in the false negatives, negative in the false positives
/// (a tie is negative), the first in raster order among equals. `None` when neither
/// region has a candidate (no further click is possible). Errors if a mask is not the
/// size of `gt` or a click lies outside it.
pub fn next_click(
    gt: &Raster<u8>,
    pred: &Raster<u8>,
    clickable: Option<&Raster<u8>>,
    clicked: &[Click],
) -> Result<Option<Click>> {
    let size = gt.size();
    check_size("prediction", pred, size)?;
    if let Some(c) = clickable {
        check_size("clickable", c, size)?;
    }
    check_clicks(clicked, size)?;
    let admissible = |i: usize| is_clickable(clickable, i) && !was_clicked(clicked, size.0, i);
    let missed = deepest(size, |i| gt.data[i] != 0 && pred.data[i] == 0, admissible);
    let spilled = deepest(size, |i| gt.data[i] == 0 && pred.data[i] != 0, admissible);
    Ok(match (missed, spilled) {
        (None, None) => None,
        (Some((_, i)), None) => Some(click_at(i, size.0, true)),
        (Some((dn, i)), Some((dp, _))) if dn > dp => Some(click_at(i, size.0, true)),
        (_, Some((_, i))) => Some(click_at(i, size.0, false)),
    })
}

/// Where a click may land: the pixels of the region it was aimed at (the GT for the first
/// click, the false negatives of `pred` for a later positive one, its false positives for a
/// negative one) that are clickable and not already clicked.
pub(super) fn admissible(
    click: Click,
    gt: &Raster<u8>,
    pred: Option<&Raster<u8>>,
    clickable: Option<&Raster<u8>>,
    clicked: &[Click],
    i: usize,
) -> bool {
    let in_gt = gt.data[i] != 0;
    let in_region = match pred {
        None => in_gt,
        Some(p) => in_gt == click.positive && (p.data[i] != 0) != click.positive,
    };
    in_region && is_clickable(clickable, i) && !was_clicked(clicked, gt.width, i)
}

/// Draws of a displaced click before falling back to the click itself.
pub const JITTER_DRAWS: usize = 32;

/// `click` displaced by an integer offset `(dx, dy)` drawn uniformly among those with
/// `dx² + dy² ≤ radius²`, redrawn until the pixel reached lies in a `w × h` image and is
/// `allowed` (by index), at most [`JITTER_DRAWS`] times; `click` itself when no draw
/// lands. A radius below 1 never moves the click and draws nothing.
pub(super) fn displace(
    click: Click,
    radius: f64,
    (w, h): (usize, usize),
    allowed: impl Fn(usize) -> bool,
    rng: &mut impl Rng,
) -> Click {
    // Offsets beyond the image are never kept: the diagonal bounds every useful radius.
    let r = radius.min((w + h) as f64);
    let reach = r.floor() as i64;
    if reach < 1 {
        return click;
    }
    for _ in 0..JITTER_DRAWS {
        let (dx, dy) = (rng.random_range(-reach..=reach), rng.random_range(-reach..=reach));
        if ((dx * dx + dy * dy) as f64) > r * r {
            continue;
        }
        let (x, y) = (click.x as i64 + dx, click.y as i64 + dy);
        if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
            continue;
        }
        let i = y as usize * w + x as usize;
        if allowed(i) {
            return Click { x: x as usize, y: y as usize, positive: click.positive };
        }
    }
    click
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::SeedableRng;

    #[test]
    fn a_rectangle_is_deepest_along_its_middle_and_the_first_pixel_wins() {
        // 40×20 image, GT columns 5..35, rows 5..15: depth min(x − 4, 35 − x, y − 4, 15 − y).
        let gt = Raster::from_vec(
            40,
            20,
            (0..800).map(|i| u8::from((5..35).contains(&(i % 40)) && (5..15).contains(&(i / 40)))).collect(),
        )
        .unwrap();
        assert_eq!(first_click(&gt, None).unwrap(), Some(Click::positive(9, 9)));
        // Without the clickable pixels of row 9, the first maximum moves to row 10.
        let clickable = Raster::from_vec(40, 20, (0..800).map(|i| u8::from(i / 40 != 9)).collect()).unwrap();
        assert_eq!(first_click(&gt, Some(&clickable)).unwrap(), Some(Click::positive(9, 10)));
        assert_eq!(first_click(&gt, Some(&Raster::filled(40, 20, 0))).unwrap(), None);
        assert!(first_click(&gt, Some(&Raster::filled(40, 19, 1))).is_err());
    }

    #[test]
    fn displaced_clicks_stay_in_the_disk_and_the_allowed_pixels() {
        let mut rng = StdRng::seed_from_u64(1);
        let click = Click::negative(10, 10);
        let allowed = |i: usize| i % 30 != 10; // every column but the click's own
        let mut moved = 0;
        for _ in 0..500 {
            let c = displace(click, 3.0, (30, 30), allowed, &mut rng);
            assert!(!c.positive);
            let (dx, dy) = (c.x as i64 - 10, c.y as i64 - 10);
            assert!(dx * dx + dy * dy <= 9);
            assert!(allowed(c.y * 30 + c.x));
            moved += usize::from(c != click);
        }
        assert_eq!(moved, 500);
        // Nothing allowed: the click stays; below one pixel of radius nothing moves.
        assert_eq!(displace(click, 3.0, (30, 30), |_| false, &mut rng), click);
        assert_eq!(displace(click, 0.9, (30, 30), |_| true, &mut rng), click);
    }
}
