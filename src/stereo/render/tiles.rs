//! Parallel image loops: bands of [`TILE`] rows run on rayon's pool, and within a band
//! pixels are visited tile by tile (`TILE × TILE`), so neighbouring rays — which visit the
//! same BVH nodes — run back to back on one core.

use crate::Raster;
use rayon::prelude::*;

/// Tile side in pixels.
pub const TILE: usize = 8;

/// A `width × height` raster with `pixel(x, y, band_state)` evaluated for every pixel;
/// `band_state(band)` makes per-band state (e.g. a seeded noise generator) so the output
/// does not depend on how bands are scheduled.
pub(crate) fn render_pixels<T, S>(
    width: usize,
    height: usize,
    band_state: impl Fn(usize) -> S + Sync,
    pixel: impl Fn(usize, usize, &mut S) -> T + Sync,
) -> Raster<T>
where
    T: Send + Clone + Default,
{
    let mut out = Raster::filled(width, height, T::default());
    if width == 0 {
        return out;
    }
    out.data.par_chunks_mut(TILE * width).enumerate().for_each(|(band, rows)| {
        let mut state = band_state(band);
        let y0 = band * TILE;
        let band_rows = rows.len() / width;
        for tx in (0..width).step_by(TILE) {
            for dy in 0..band_rows {
                for x in tx..(tx + TILE).min(width) {
                    rows[dy * width + x] = pixel(x, y0 + dy, &mut state);
                }
            }
        }
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_pixel_is_visited_once_with_its_band() {
        let r = render_pixels(21, 19, |band| band, |x, y, band: &mut usize| (x, y, *band));
        for y in 0..19 {
            for x in 0..21 {
                assert_eq!(*r.get(x, y), (x, y, y / TILE));
            }
        }
    }
}
