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
    render_blocks(width, height, band_state, |x0, y0, state| {
        std::array::from_fn(|i| {
            let (x, y) = (x0 + i % BLOCK, y0 + i / BLOCK);
            if x < width && y < height {
                pixel(x, y, state)
            } else {
                T::default()
            }
        })
    })
}

/// Side of the square pixel block traced as one ray packet.
pub const BLOCK: usize = 4;
const _: () = assert!(BLOCK * BLOCK == crate::stereo::bvh::LANES);

/// As [`render_pixels`], one `BLOCK × BLOCK` block at a time: `block(x0, y0, state)`
/// returns the values of pixels `(x0 + i % BLOCK, y0 + i / BLOCK)` for lanes `i`; lanes
/// outside the image are ignored.
pub(crate) fn render_blocks<T, S>(
    width: usize,
    height: usize,
    band_state: impl Fn(usize) -> S + Sync,
    block: impl Fn(usize, usize, &mut S) -> [T; BLOCK * BLOCK] + Sync,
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
            for by in (0..band_rows).step_by(BLOCK) {
                for bx in (tx..(tx + TILE).min(width)).step_by(BLOCK) {
                    let values = block(bx, y0 + by, &mut state);
                    for (i, v) in values.into_iter().enumerate() {
                        let (x, dy) = (bx + i % BLOCK, by + i / BLOCK);
                        if x < width && dy < band_rows {
                            rows[dy * width + x] = v;
                        }
                    }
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
