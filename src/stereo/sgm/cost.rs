//! Pixel matching costs, one image row at a time: the Hamming distance between census
//! codes plus, optionally, the Birchfield–Tomasi intensity dissimilarity. Costs are `u8`;
//! a row of costs is `width × stride` values (`stride` = `num_disp` rounded up to the
//! aggregation's vector width), disparity index fastest.

use super::aggregate::disparity_stride;
use super::census::census_transform;
use super::params::SgmParams;
use crate::Raster;

/// Everything needed to compute the cost rows of one stereo pair.
pub struct CostVolume {
    width: usize,
    num_disp: usize,
    stride: usize,
    min_disp: i32,
    bt_weight: u16,
    invalid_cost: u8,
    left_codes: Raster<u64>,
    /// Right census codes, each row reversed (`x → width - 1 - x`), so that a left pixel
    /// reads its candidates at consecutive addresses as the disparity grows.
    right_codes_reversed: Raster<u64>,
    left_bt: Option<BtRows>,
    right_bt_reversed: Option<BtRows>,
}

/// Intensities at twice their value, and the minimum and maximum of the linearly
/// interpolated signal within half a pixel (Birchfield and Tomasi, 1998), same units.
struct BtRows {
    value: Raster<i16>,
    low: Raster<i16>,
    high: Raster<i16>,
}

impl BtRows {
    fn new(image: &Raster<u8>, reversed: bool) -> Self {
        let (w, h) = image.size();
        let mut value = Raster::filled(w, h, 0i16);
        let mut low = value.clone();
        let mut high = value.clone();
        for y in 0..h {
            let mut row: Vec<i16> = image.row(y).iter().map(|&v| v as i16).collect();
            if reversed {
                row.reverse();
            }
            for x in 0..w {
                let centre = 2 * row[x];
                let before = row[x] + row[x.saturating_sub(1)];
                let after = row[x] + row[(x + 1).min(w - 1)];
                *value.get_mut(x, y) = centre;
                *low.get_mut(x, y) = centre.min(before).min(after);
                *high.get_mut(x, y) = centre.max(before).max(after);
            }
        }
        BtRows { value, low, high }
    }
}

/// The largest BT dissimilarity that counts, grey levels.
const BT_CAP: u16 = 64;

impl CostVolume {
    /// Census-transforms both images and prepares the BT tables if `params.bt_weight > 0`.
    /// The images must have the same size and `params` must be valid (checked by the
    /// caller, `match_pair`).
    pub fn new(left: &Raster<u8>, right: &Raster<u8>, params: &SgmParams) -> Self {
        debug_assert_eq!(left.size(), right.size());
        let (w, h) = left.size();
        let (left_codes, mut right_codes_reversed) = rayon::join(
            || census_transform(left, params.census_width, params.census_height),
            || census_transform(right, params.census_width, params.census_height),
        );
        for y in 0..h {
            right_codes_reversed.data[y * w..(y + 1) * w].reverse();
        }
        let bt_weight = params.bt_weight as u16;
        let (left_bt, right_bt_reversed) = if bt_weight > 0 {
            (Some(BtRows::new(left, false)), Some(BtRows::new(right, true)))
        } else {
            (None, None)
        };
        let invalid_cost = params.max_cost();
        CostVolume {
            width: w,
            num_disp: params.num_disp,
            stride: disparity_stride(params.num_disp),
            min_disp: params.min_disp,
            bt_weight,
            invalid_cost,
            left_codes,
            right_codes_reversed,
            left_bt,
            right_bt_reversed,
        }
    }

    /// Image width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of disparities per pixel.
    pub fn num_disp(&self) -> usize {
        self.num_disp
    }

    /// Values per pixel in a cost row: `num_disp` rounded up; the padding holds
    /// [`Self::invalid_cost`].
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// The cost given to disparities that point outside the right image (the largest
    /// cost a real match can have).
    pub fn invalid_cost(&self) -> u8 {
        self.invalid_cost
    }

    /// The range of disparity indices `k` whose right pixel `x - min_disp - k` lies inside
    /// the image, for left pixel `x` (empty when none does).
    pub fn valid_range(&self, x: usize) -> std::ops::Range<usize> {
        let shift = x as i64 - self.min_disp as i64;
        let first = (shift - self.width as i64 + 1).clamp(0, self.num_disp as i64) as usize;
        let end = (shift + 1).clamp(0, self.num_disp as i64) as usize;
        first..end.max(first)
    }

    /// Writes the costs of image row `y` into `out` (`width × stride`, disparity index
    /// fastest): `out[x * stride + k]` is the cost of left pixel `x` at disparity
    /// `min_disp + k`.
    pub fn row(&self, y: usize, out: &mut [u8]) {
        let (w, stride) = (self.width, self.stride);
        debug_assert_eq!(out.len(), w * stride);
        let left = self.left_codes.row(y);
        let right = self.right_codes_reversed.row(y);
        for (x, costs) in out.chunks_exact_mut(stride).enumerate() {
            let valid = self.valid_range(x);
            costs.fill(self.invalid_cost);
            if valid.is_empty() {
                continue;
            }
            // Right pixel x - min_disp - k sits at reversed index w - 1 - x + min_disp + k.
            let start = (w as i64 - 1 - x as i64 + self.min_disp as i64 + valid.start as i64) as usize;
            let candidates = &right[start..start + valid.len()];
            let code = left[x];
            for (cost, &other) in costs[valid.clone()].iter_mut().zip(candidates) {
                *cost = (code ^ other).count_ones() as u8;
            }
            if let (Some(lb), Some(rb)) = (&self.left_bt, &self.right_bt_reversed) {
                self.add_bt(lb, rb, x, y, start, &mut costs[valid]);
            }
        }
    }

    /// Adds `bt_weight / 16 · min(BT, 64)` to the census costs of left pixel `x`, whose
    /// first valid candidate sits at reversed right index `start`.
    fn add_bt(&self, lb: &BtRows, rb: &BtRows, x: usize, y: usize, start: usize, costs: &mut [u8]) {
        let (lv, ll, lh) = (*lb.value.get(x, y), *lb.low.get(x, y), *lb.high.get(x, y));
        let n = costs.len();
        let rv = &rb.value.row(y)[start..start + n];
        let rl = &rb.low.row(y)[start..start + n];
        let rh = &rb.high.row(y)[start..start + n];
        for (i, cost) in costs.iter_mut().enumerate() {
            let left_to_right = (lv - rh[i]).max(rl[i] - lv).max(0);
            let right_to_left = (rv[i] - lh).max(ll - rv[i]).max(0);
            let bt = (left_to_right.min(right_to_left) as u16 / 2).min(BT_CAP);
            *cost = (*cost as u16 + bt * self.bt_weight / 16).min(255) as u8;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair() -> (Raster<u8>, Raster<u8>) {
        let left: Vec<u8> = (0..12 * 4).map(|i| ((i * 53 + 7) % 251) as u8).collect();
        let right: Vec<u8> = (0..12 * 4).map(|i| ((i * 31 + 3) % 241) as u8).collect();
        (Raster::from_vec(12, 4, left).unwrap(), Raster::from_vec(12, 4, right).unwrap())
    }

    #[test]
    fn census_costs_are_hamming_distances_of_the_right_pixels() {
        let (left, right) = pair();
        let params =
            SgmParams { min_disp: -2, num_disp: 6, census_width: 3, census_height: 3, ..Default::default() };
        let volume = CostVolume::new(&left, &right, &params);
        let (cl, cr) = (census_transform(&left, 3, 3), census_transform(&right, 3, 3));
        let stride = volume.stride();
        let mut out = vec![0u8; 12 * stride];
        for y in 0..4 {
            volume.row(y, &mut out);
            for x in 0..12 {
                for k in 0..6 {
                    let xr = x as i64 + 2 - k as i64;
                    let expected = if (0..12).contains(&xr) {
                        (cl.get(x, y) ^ cr.get(xr as usize, y)).count_ones() as u8
                    } else {
                        8
                    };
                    assert_eq!(out[x * stride + k], expected, "x {x} y {y} k {k}");
                }
            }
        }
    }

    #[test]
    fn bt_term_matches_its_definition() {
        let (left, right) = pair();
        let base =
            SgmParams { min_disp: 1, num_disp: 4, census_width: 3, census_height: 3, ..Default::default() };
        let with_bt = SgmParams { bt_weight: 8, ..base.clone() };
        let (plain, bt) = (CostVolume::new(&left, &right, &base), CostVolume::new(&left, &right, &with_bt));
        let stride = plain.stride();
        let (mut a, mut b) = (vec![0u8; 12 * stride], vec![0u8; 12 * stride]);
        let interval = |img: &Raster<u8>, x: usize, y: usize| {
            let at = |x: i64| *img.get(x.clamp(0, 11) as usize, y) as f64;
            let (c, m, p) = (
                at(x as i64),
                (at(x as i64) + at(x as i64 - 1)) / 2.0,
                (at(x as i64) + at(x as i64 + 1)) / 2.0,
            );
            (c, c.min(m).min(p), c.max(m).max(p))
        };
        for y in 0..4 {
            plain.row(y, &mut a);
            bt.row(y, &mut b);
            for x in 0..12 {
                for k in 0..4 {
                    let xr = x as i64 - 1 - k as i64;
                    if xr < 0 {
                        assert_eq!(b[x * stride + k] as u16, 8 + 64 * 8 / 16);
                        continue;
                    }
                    let (lv, ll, lh) = interval(&left, x, y);
                    let (rv, rl, rh) = interval(&right, xr as usize, y);
                    let d = (lv - rh).max(rl - lv).max(0.0).min((rv - lh).max(ll - rv).max(0.0));
                    let term = (d.floor() as u16).min(64) * 8 / 16;
                    assert_eq!(b[x * stride + k] as u16, a[x * stride + k] as u16 + term, "x {x} k {k}");
                }
            }
        }
    }
}
