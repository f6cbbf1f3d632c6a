//! Feature indexing: a patch of `patch / shrink` cells square in each channel gives
//! `cells² × channels` pixel features (channel-major, then row, then column) followed by
//! the self-similarity features: for each channel, the difference between the smoothed
//! channel at two of `grid × grid` sample points, for every pair of points (first point
//! before second, in row-major order).

use super::channels::Channels;

/// Where each feature of a patch reads, as offsets into a channel stack of a given plane
/// width and height (offsets relative to the patch's top-left cell).
#[derive(Clone, Debug)]
pub struct FeatureLayout {
    /// Number of pixel features (the first indices).
    pub pixel: usize,
    /// Offsets of the pixel features into `Channels::reg`.
    pixel_offsets: Vec<u32>,
    /// Offset pairs of the self-similarity features into `Channels::sim`.
    sim_offsets: Vec<(u32, u32)>,
}

/// The grid sample positions (cells from the patch's first) of `grid` points over a patch
/// of `cells` cells, as the original computes them.
pub fn grid_positions(cells: usize, grid: usize) -> Vec<usize> {
    let s = (cells as f64 / grid as f64 / 2.0 + 0.5) as usize;
    (0..grid)
        .map(|i| ((i + 1) as f64 * (cells + 2 * s - 1) as f64 / (grid + 1) as f64 - s as f64 + 0.5) as usize)
        .collect()
}

impl FeatureLayout {
    /// The layout for patches of `cells × cells` of `channels` planes of width
    /// `plane_width` and height `plane_height`, with a `grid × grid` self-similarity grid.
    pub fn new(cells: usize, grid: usize, channels: usize, plane_width: usize, plane_height: usize) -> Self {
        let plane = plane_width * plane_height;
        let mut pixel_offsets = Vec::with_capacity(cells * cells * channels);
        for c in 0..channels {
            for y in 0..cells {
                for x in 0..cells {
                    pixel_offsets.push((c * plane + y * plane_width + x) as u32);
                }
            }
        }
        let locs = grid_positions(cells, grid);
        let points: Vec<usize> =
            (0..grid * grid).map(|i| locs[i / grid] * plane_width + locs[i % grid]).collect();
        let mut sim_offsets = Vec::new();
        for c in 0..channels {
            for i in 0..points.len() {
                for j in i + 1..points.len() {
                    sim_offsets.push(((c * plane + points[i]) as u32, (c * plane + points[j]) as u32));
                }
            }
        }
        FeatureLayout { pixel: pixel_offsets.len(), pixel_offsets, sim_offsets }
    }

    /// Total number of features.
    pub fn len(&self) -> usize {
        self.pixel + self.sim_offsets.len()
    }

    /// Whether there are no features (never, for a valid geometry).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Feature `f` of the patch whose top-left cell is at `origin` (an index into a plane).
    #[inline]
    pub fn get(&self, chns: &Channels, origin: usize, f: usize) -> f32 {
        if f < self.pixel {
            chns.reg[origin + self.pixel_offsets[f] as usize]
        } else {
            let (a, b) = self.sim_offsets[f - self.pixel];
            chns.sim[origin + a as usize] - chns.sim[origin + b as usize]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_geometry_has_6116_features_on_the_original_grid() {
        let l = FeatureLayout::new(16, 5, 11, 40, 30);
        assert_eq!((l.pixel, l.len()), (2816, 6116));
        assert_eq!(grid_positions(16, 5), vec![1, 4, 8, 11, 14]);
    }

    #[test]
    fn features_read_the_named_cells() {
        let (w, h) = (6, 5);
        let plane = w * h;
        let chns = Channels {
            width: w,
            height: h,
            count: 2,
            reg: (0..2 * plane).map(|i| i as f32).collect(),
            sim: (0..2 * plane).map(|i| (i * i) as f32).collect(),
        };
        let l = FeatureLayout::new(3, 2, 2, w, h);
        let origin = w + 2; // cell (2, 1)
                            // Pixel feature of channel 1, row 2, column 1 of the patch: cell (3, 3).
        assert_eq!(l.get(&chns, origin, 9 + 2 * 3 + 1), (plane + 3 * w + 3) as f32);
        // grid 2 over 3 cells: points at 0 and 1 (rounded); first pair, channel 0:
        // (0, 0) - (0, 1) of the patch.
        let p = grid_positions(3, 2);
        let a = origin + p[0] * w + p[0];
        let b = origin + p[0] * w + p[1];
        assert_eq!(l.get(&chns, origin, 18), (a * a) as f32 - (b * b) as f32);
    }
}
