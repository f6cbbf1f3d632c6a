//! Morphological thinning to one-pixel curves, as MATLAB's `bwmorph(b, 'thin', inf)`.
//!
//! The algorithm is the parallel thinning of Lam, Lee and Suen ("Thinning methodologies —
//! a comprehensive survey", PAMI 1992, p. 879), also implemented by scikit-image's
//! `skimage.morphology.thin`. Number the 8 neighbours of p counter-clockwise from the east:
//! x1 = E, x2 = NE, x3 = N, x4 = NW, x5 = W, x6 = SW, x7 = S, x8 = SE (x9 = x1); pixels outside
//! the image are background. One iteration is two sub-iterations; each deletes, in
//! parallel (decisions taken on the image as it was before the sub-iteration), every
//! foreground pixel satisfying
//!
//! - G1: X_H(p) = 1, where X_H(p) = Σ_{i=1..4} [x_{2i-1} = 0 ∧ (x_{2i} = 1 ∨ x_{2i+1} = 1)];
//! - G2: 2 ≤ min(n1, n2) ≤ 3, with n1 = Σ_{k=1..4} (x_{2k-1} ∨ x_{2k}) and
//!   n2 = Σ_{k=1..4} (x_{2k} ∨ x_{2k+1});
//! - G3 (first sub-iteration): (x2 ∨ x3 ∨ ¬x8) ∧ x1 = 0;
//!   G3' (second sub-iteration): (x6 ∨ x7 ∨ ¬x4) ∧ x5 = 0.
//!
//! Iterations repeat until one deletes nothing. A pixel's decision depends only on its 3×3
//! neighbourhood, so instead of rescanning the whole image each sub-iteration keeps a work
//! list: the pixels whose neighbourhood changed since that sub-iteration last looked at them.
//! The result is the same as the full rescan, at a cost proportional to the deletions.

use crate::Raster;

/// Bit of each neighbour in the 8-bit neighbourhood code (x1 = E is bit 0, …, x8 = SE is
/// bit 7), the same numbering as scikit-image's correlation mask.
const fn bit(code: u8, k: usize) -> bool {
    (code >> ((k - 1) % 8)) & 1 == 1
}

/// Deletion tables for the two sub-iterations, indexed by the neighbourhood code.
const fn deletion_tables() -> [[bool; 256]; 2] {
    let mut tables = [[false; 256]; 2];
    let mut c = 0;
    while c < 256 {
        let code = c as u8;
        let mut x_h = 0;
        let mut n1 = 0;
        let mut n2 = 0;
        let mut i = 1;
        while i <= 4 {
            if !bit(code, 2 * i - 1) && (bit(code, 2 * i) || bit(code, 2 * i + 1)) {
                x_h += 1;
            }
            if bit(code, 2 * i - 1) || bit(code, 2 * i) {
                n1 += 1;
            }
            if bit(code, 2 * i) || bit(code, 2 * i + 1) {
                n2 += 1;
            }
            i += 1;
        }
        let n_min = if n1 < n2 { n1 } else { n2 };
        let g12 = x_h == 1 && n_min >= 2 && n_min <= 3;
        let g3 = !((bit(code, 2) || bit(code, 3) || !bit(code, 8)) && bit(code, 1));
        let g3p = !((bit(code, 6) || bit(code, 7) || !bit(code, 4)) && bit(code, 5));
        tables[0][c] = g12 && g3;
        tables[1][c] = g12 && g3p;
        c += 1;
    }
    tables
}

static DELETE: [[bool; 256]; 2] = deletion_tables();

/// Thins the foreground of `mask` to curves one pixel wide, iterating until nothing
/// changes (MATLAB `bwmorph(mask, 'thin', inf)`). Preserves 8-connectivity and the Euler
/// number; the result is a subset of `mask`, and thinning it again changes nothing.
///
/// ```
/// use pileseg::{eval::thin, Raster};
/// // A 3-pixel-thick horizontal bar becomes a one-pixel line.
/// let mut bar = Raster::filled(9, 5, false);
/// for y in 1..4 { for x in 1..8 { *bar.get_mut(x, y) = true; } }
/// let line = thin(&bar);
/// assert!((1..8).all(|x| !*line.get(x, 1) && !*line.get(x, 3)));
/// assert!(line.data.iter().filter(|&&b| b).count() >= 5);
/// ```
pub fn thin(mask: &Raster<bool>) -> Raster<bool> {
    let mut image = PaddedImage::new(mask);
    image.thin();
    image.to_raster(mask.width, mask.height)
}

/// The mask with a one-pixel background frame, so every pixel of the image has all eight
/// neighbours in the buffer.
struct PaddedImage {
    stride: usize,
    pixels: Vec<u8>,
    /// Offsets of x1..x8 (E, NE, N, NW, W, SW, S, SE).
    neighbours: [isize; 8],
}

impl PaddedImage {
    fn new(mask: &Raster<bool>) -> Self {
        let stride = mask.width + 2;
        let mut pixels = vec![0u8; stride * (mask.height + 2)];
        for y in 0..mask.height {
            let row = mask.row(y);
            let start = (y + 1) * stride + 1;
            for (dst, &src) in pixels[start..start + mask.width].iter_mut().zip(row) {
                *dst = src as u8;
            }
        }
        let s = stride as isize;
        PaddedImage { stride, pixels, neighbours: [1, 1 - s, -s, -1 - s, -1, s - 1, s, s + 1] }
    }

    fn to_raster(&self, width: usize, height: usize) -> Raster<bool> {
        let mut out = Raster::filled(width, height, false);
        for y in 0..height {
            for x in 0..width {
                *out.get_mut(x, y) = self.pixels[self.index(x, y)] != 0;
            }
        }
        out
    }

    #[inline]
    fn index(&self, x: usize, y: usize) -> usize {
        (y + 1) * self.stride + x + 1
    }

    #[inline]
    fn neighbour(&self, p: usize, k: usize) -> usize {
        p.wrapping_add_signed(self.neighbours[k])
    }

    #[inline]
    fn code(&self, p: usize) -> u8 {
        let mut code = 0u8;
        for k in 0..8 {
            code |= self.pixels[self.neighbour(p, k)] << k;
        }
        code
    }

    /// Runs the sub-iterations until a whole iteration deletes nothing.
    fn thin(&mut self) {
        // queued[p] bit s: p is on the work list of sub-iteration s.
        let mut queued = vec![0u8; self.pixels.len()];
        let mut work: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
        for (p, queued) in queued.iter_mut().enumerate() {
            // G1 needs a background 4-neighbour; other pixels wait until a neighbour goes.
            if self.pixels[p] != 0 && (0..8).step_by(2).any(|k| self.pixels[self.neighbour(p, k)] == 0) {
                *queued = 0b11;
                work[0].push(p);
                work[1].push(p);
            }
        }
        let mut deleted = Vec::new();
        loop {
            let mut changed = false;
            for sub in 0..2 {
                let list = std::mem::take(&mut work[sub]);
                deleted.clear();
                for &p in &list {
                    queued[p] &= !(1 << sub);
                    if self.pixels[p] != 0 && DELETE[sub][self.code(p) as usize] {
                        deleted.push(p);
                    }
                }
                work[sub] = list;
                work[sub].clear();
                for &p in &deleted {
                    self.pixels[p] = 0;
                }
                for &p in &deleted {
                    for k in 0..8 {
                        let q = self.neighbour(p, k);
                        if self.pixels[q] != 0 {
                            for (s, list) in work.iter_mut().enumerate() {
                                if queued[q] & (1 << s) == 0 {
                                    queued[q] |= 1 << s;
                                    list.push(q);
                                }
                            }
                        }
                    }
                }
                changed |= !deleted.is_empty();
            }
            if !changed {
                break;
            }
        }
    }
}

/// The plain algorithm: rescans every pixel in every sub-iteration. Kept as the test
/// reference for the work-list version.
#[cfg(test)]
pub(crate) fn thin_by_rescan(mask: &Raster<bool>) -> Raster<bool> {
    let mut image = PaddedImage::new(mask);
    loop {
        let mut changed = false;
        for table in &DELETE {
            let doomed: Vec<usize> = (0..image.pixels.len())
                .filter(|&p| {
                    let (x, y) = (p % image.stride, p / image.stride);
                    x >= 1
                        && y >= 1
                        && x <= mask.width
                        && y <= mask.height
                        && image.pixels[p] != 0
                        && table[image.code(p) as usize]
                })
                .collect();
            for &p in &doomed {
                image.pixels[p] = 0;
            }
            changed |= !doomed.is_empty();
        }
        if !changed {
            break;
        }
    }
    image.to_raster(mask.width, mask.height)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raster(rows: &[&str]) -> Raster<bool> {
        let data = rows.iter().flat_map(|r| r.chars().map(|c| c == '#')).collect();
        Raster::from_vec(rows[0].len(), rows.len(), data).unwrap()
    }

    #[test]
    fn tables_match_hand_checked_codes() {
        // An isolated pixel (code 0) and an interior pixel (code 255) are never deleted.
        assert!(!DELETE[0][0] && !DELETE[1][0]);
        assert!(!DELETE[0][255] && !DELETE[1][255]);
        // The end of a horizontal line pointing west (only x1 = E set): X_H = 1 but
        // n1 = n2 = 1, so it stays.
        assert!(!DELETE[0][1] && !DELETE[1][1]);
        // A pixel on the south edge of a thick bar: W, NW, N, NE, E set (bits 4,3,2,1,0).
        let south_edge = 0b0001_1111;
        assert!(!DELETE[0][south_edge], "G3 protects pixels whose east neighbour is set");
        assert!(DELETE[1][south_edge], "G3' deletes south-edge pixels");
    }

    #[test]
    fn thick_bar_becomes_a_single_line() {
        let bar = raster(&["...........", ".#########.", ".#########.", ".#########.", "..........."]);
        let thin_bar = thin(&bar);
        assert_eq!(thin_bar, thin_by_rescan(&bar));
        for x in 0..11 {
            let column: usize = (0..5).filter(|&y| *thin_bar.get(x, y)).count();
            assert!(column <= 1, "column {x} is {column} pixels thick");
        }
        assert!(thin_bar.data.iter().filter(|&&b| b).count() >= 7);
    }

    #[test]
    fn one_pixel_curves_are_left_alone() {
        let curve = raster(&["#......", ".#.....", "..###..", ".....#.", "......#"]);
        assert_eq!(thin(&curve), curve);
    }

    proptest::proptest! {
        #[test]
        fn worklist_equals_full_rescan(w in 1usize..24, h in 1usize..20, density in 0.2f64..0.9, seed: u64) {
            use rand::{rngs::StdRng, Rng, SeedableRng};
            let mut rng = StdRng::seed_from_u64(seed);
            let mask = Raster::from_vec(w, h, (0..w * h).map(|_| rng.random::<f64>() < density).collect()).unwrap();
            proptest::prop_assert_eq!(thin(&mask), thin_by_rescan(&mask));
        }
    }

    #[test]
    fn worklist_equals_full_rescan_on_blobs() {
        let blob = raster(&[
            "..........####",
            ".######...####",
            ".######..#####",
            ".##..##.......",
            ".######...#...",
            "..........###.",
            "#.........###.",
        ]);
        assert_eq!(thin(&blob), thin_by_rescan(&blob));
    }
}
