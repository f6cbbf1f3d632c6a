//! [`SgmParams`]: every knob of the matcher in one struct, validated once at the entry
//! point, and the gradient-adapted `P2` table the path scan reads.

use crate::{Error, Result};

/// How many aggregation paths (directions) the cost is aggregated along.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Paths {
    /// Horizontal and vertical: (±1, 0), (0, ±1).
    Four,
    /// Four plus the diagonals (±1, ±1): the usual choice.
    Eight,
    /// Eight plus the knight moves (±1, ±2), (±2, ±1).
    Sixteen,
}

/// Parameters of semi-global matching (Hirschmüller, PAMI 2008). Costs are in census bits
/// (plus the weighted Birchfield–Tomasi term), penalties in the same units, disparities in
/// pixels. Disparities are searched in `[min_disp, min_disp + num_disp)`; the left image
/// is the reference and a left pixel `x` matches the right pixel `x - disparity`.
#[derive(Clone, Debug, PartialEq)]
pub struct SgmParams {
    /// Smallest disparity searched, pixels.
    pub min_disp: i32,
    /// Number of disparities searched (at least 2).
    pub num_disp: usize,
    /// Census window width, odd.
    pub census_width: usize,
    /// Census window height, odd; `census_width * census_height - 1 <= 64`.
    pub census_height: usize,
    /// Weight of the Birchfield–Tomasi intensity term, in sixteenths of a census bit per
    /// grey level (0 = census only). The BT term is capped at 64 grey levels first.
    pub bt_weight: u8,
    /// Aggregation paths.
    pub paths: Paths,
    /// Penalty for a disparity change of one pixel between path neighbours.
    pub p1: u16,
    /// Penalty for a larger disparity change; `p1 < p2` and `p2` plus the largest cost
    /// (census bits + `4 · bt_weight`, capped at 255) at most 255, so that aggregated path
    /// costs fit a byte.
    pub p2: u16,
    /// Intensity scale `g` of the P2 adaptation (grey levels; 0 = constant P2): across an
    /// intensity step `ΔI` the scan uses `P2' = max(P1 + 1, P2 · g / (g + |ΔI|))`, so jumps
    /// are cheaper on image edges, where depth edges usually are.
    pub p2_gradient_scale: u16,
    /// Uniqueness margin, percent: a pixel is kept only if every cost at least two
    /// disparities away from the best exceeds `best · 100 / (100 - ratio)`. Ties are
    /// always rejected (no texture gives no match), even with 0.
    pub uniqueness_ratio: u8,
    /// Left-right check tolerance, pixels (`None` = no check). The right disparity comes
    /// from the same aggregated volume.
    pub lr_max_diff: Option<u32>,
    /// Pixels whose census window spans fewer grey levels than this (max − min) have no
    /// texture to match and are invalid (0 = keep all).
    pub min_texture: u8,
    /// Parabola sub-pixel refinement.
    pub subpixel: bool,
    /// Radius `r` of the window the sub-pixel parabola is fitted on: the zero-mean SSD of
    /// the `(2r + 1)²` intensities around the pixel at the best disparity and its two
    /// neighbours. 0 fits the aggregated costs `S` instead, which the SGM penalties flatten
    /// near the minimum (errors of about 0.2 px on a fractional shift, against 0.05).
    pub subpixel_window: usize,
    /// Connected regions (4-neighbours within `speckle_range`) of at most this many
    /// pixels are invalidated (0 = off).
    pub speckle_size: usize,
    /// Largest disparity step inside one speckle region, pixels.
    pub speckle_range: f32,
    /// 3×3 median of the valid disparities around each valid pixel.
    pub median: bool,
}

impl Default for SgmParams {
    fn default() -> Self {
        SgmParams {
            min_disp: 0,
            num_disp: 64,
            census_width: 9,
            census_height: 7,
            bt_weight: 0,
            paths: Paths::Eight,
            p1: 8,
            p2: 96,
            p2_gradient_scale: 24,
            uniqueness_ratio: 5,
            lr_max_diff: Some(1),
            min_texture: 1,
            subpixel: true,
            subpixel_window: 2,
            speckle_size: 50,
            speckle_range: 2.0,
            median: true,
        }
    }
}

impl SgmParams {
    /// The defaults with the disparity range `[min_disp, min_disp + num_disp)`.
    pub fn with_range(min_disp: i32, num_disp: usize) -> Self {
        SgmParams { min_disp, num_disp, ..SgmParams::default() }
    }

    /// Checks every field; errors name the field and its allowed range.
    pub fn validate(&self) -> Result<()> {
        if self.num_disp < 2 || self.num_disp > 4096 {
            return Err(Error::invalid("num_disp", format!("{} is not in 2..=4096", self.num_disp)));
        }
        if self.min_disp.unsigned_abs() > 1 << 20 {
            return Err(Error::invalid("min_disp", format!("{} is too far from 0", self.min_disp)));
        }
        let (cw, ch) = (self.census_width, self.census_height);
        if cw % 2 == 0 || ch % 2 == 0 || cw * ch < 9 || cw * ch > 65 {
            return Err(Error::invalid(
                "census window",
                format!("{cw}x{ch}: sides must be odd, at least 3x3, with at most 64 neighbours"),
            ));
        }
        let max_p2 = 255 - self.max_cost() as u16;
        if self.p1 == 0 || self.p2 <= self.p1 || self.p2 > max_p2 {
            return Err(Error::invalid(
                "penalties",
                format!(
                    "P1 = {}, P2 = {}: need 0 < P1 < P2 <= 255 - largest cost {} = {max_p2}",
                    self.p1,
                    self.p2,
                    self.max_cost()
                ),
            ));
        }
        if self.uniqueness_ratio >= 100 {
            return Err(Error::invalid(
                "uniqueness_ratio",
                format!("{} is not below 100", self.uniqueness_ratio),
            ));
        }
        if self.subpixel_window > 8 {
            return Err(Error::invalid(
                "subpixel_window",
                format!("radius {} is not in 0..=8", self.subpixel_window),
            ));
        }
        if !(self.speckle_range >= 0.0 && self.speckle_range.is_finite()) {
            return Err(Error::invalid(
                "speckle_range",
                format!("{} is not a finite value >= 0", self.speckle_range),
            ));
        }
        Ok(())
    }

    /// Number of census bits, the largest Hamming cost.
    pub fn census_bits(&self) -> u32 {
        (self.census_width * self.census_height - 1) as u32
    }

    /// The largest matching cost: every census bit differs and the BT term is at its cap
    /// (64 grey levels · `bt_weight / 16`), at most 255. Also the cost of disparities that
    /// point outside the right image.
    pub fn max_cost(&self) -> u8 {
        (self.census_bits() + 4 * self.bt_weight as u32).min(255) as u8
    }

    /// `P2'` for every absolute intensity step 0..=255 along a path:
    /// `max(P1 + 1, round(P2 · g / (g + |ΔI|)))`, or `P2` everywhere when `g = 0`. Every
    /// entry is above `P1`, so a jump never costs less than a one-pixel step.
    pub fn p2_table(&self) -> [u16; 256] {
        let mut table = [self.p2; 256];
        if self.p2_gradient_scale > 0 {
            let g = self.p2_gradient_scale as u32;
            for (step, entry) in table.iter_mut().enumerate() {
                let adapted = (self.p2 as u32 * g + (g + step as u32) / 2) / (g + step as u32);
                *entry = adapted.max(self.p1 as u32 + 1) as u16;
            }
        }
        table
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_field() {
        assert!(SgmParams::default().validate().is_ok());
        let bad = SgmParams { p2: 8, ..SgmParams::default() };
        assert!(bad.validate().unwrap_err().to_string().contains("P2"));
        let bad = SgmParams { census_width: 8, ..SgmParams::default() };
        assert!(bad.validate().unwrap_err().to_string().contains("census"));
        let bad = SgmParams { census_width: 11, ..SgmParams::default() };
        assert!(bad.validate().is_err());
        let bad = SgmParams { num_disp: 1, ..SgmParams::default() };
        assert!(bad.validate().unwrap_err().to_string().contains("num_disp"));
        let bad = SgmParams { uniqueness_ratio: 100, ..SgmParams::default() };
        assert!(bad.validate().is_err());
        let bad = SgmParams { speckle_range: f32::NAN, ..SgmParams::default() };
        assert!(bad.validate().is_err());
    }

    #[test]
    fn p2_table_decreases_and_stays_above_p1() {
        let params = SgmParams { p1: 10, p2: 120, p2_gradient_scale: 20, ..SgmParams::default() };
        let table = params.p2_table();
        assert_eq!(table[0], 120);
        assert_eq!(table[20], 60);
        assert!(table.windows(2).all(|w| w[1] <= w[0]));
        assert_eq!(table[255], 11);
        let constant = SgmParams { p2_gradient_scale: 0, ..params };
        assert!(constant.p2_table().iter().all(|&p| p == 120));
    }
}
