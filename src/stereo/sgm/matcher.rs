//! [`match_pair`]: the whole semi-global matcher, stage after stage.

use super::aggregate::aggregate_rows;
use super::census::window_range;
use super::check::left_right_check;
use super::cost::CostVolume;
use super::filter::{median3x3, remove_speckles};
use super::params::SgmParams;
use super::select::{select_row, RowDisparity, Selection};
use super::subpixel::refine_subpixel;
use crate::stereo::camera::StereoRig;
use crate::{Error, Raster, Result};

/// The left and right disparity maps straight out of selection (before any check or
/// filter), pixels, infinite = invalid.
#[derive(Clone, Debug, PartialEq)]
pub struct RawDisparities {
    /// Left (reference) disparities, sub-pixel if asked, after the texture and
    /// uniqueness tests.
    pub left: Raster<f32>,
    /// Right-image disparities from the same aggregated costs (integer).
    pub right: Raster<f32>,
}

fn check_inputs(left: &Raster<u8>, right: &Raster<u8>, params: &SgmParams) -> Result<()> {
    params.validate()?;
    if left.size() != right.size() {
        return Err(Error::shape(
            "sgm::match_pair",
            format!("left is {}x{}, right is {}x{}", left.width, left.height, right.width, right.height),
        ));
    }
    if left.width < 2 || left.height < 1 {
        return Err(Error::shape("sgm::match_pair", format!("{}x{} is too small", left.width, left.height)));
    }
    if left.width > MAX_STEREO_SIDE || left.height > MAX_STEREO_SIDE {
        return Err(Error::invalid(
            "stereo pair",
            format!(
                "{}x{} is larger than the {MAX_STEREO_SIDE}-pixel side limit: crop or downscale the pair",
                left.width, left.height
            ),
        ));
    }
    let band = 2 * BAND_MARGIN + MIN_BAND_ROWS;
    if left.width * params.num_disp * 2 * band > MAX_VOLUME_BYTES {
        return Err(Error::invalid(
            "stereo pair",
            format!(
                "{} disparities over {} columns need {:.1} GiB for a band of {band} rows, more than the {} GiB limit: search fewer disparities or crop the pair",
                params.num_disp,
                left.width,
                (left.width * params.num_disp * 2 * band) as f64 / f64::from(1u32 << 30),
                MAX_VOLUME_BYTES >> 30
            ),
        ));
    }
    Ok(())
}

/// The largest cost volume the matcher builds at once (width × rows × disparities × 2
/// bytes): 1 GiB. A larger pair is matched in bands of rows ([`match_raw`]), so a
/// 1920×1080 pair with 256 disparities (1 GiB) is one volume and a 4K pair with 256
/// disparities is four bands.
pub const MAX_VOLUME_BYTES: usize = 1 << 30;

/// The largest side of a stereo pair, pixels.
pub const MAX_STEREO_SIDE: usize = 8192;

/// Rows of context above and below each band, matched and then dropped: the vertical and
/// diagonal paths reach the kept rows with this much of their history (beyond ~40 rows
/// their weight is negligible; measured in the tests).
pub const BAND_MARGIN: usize = 64;

/// The fewest rows a band keeps.
const MIN_BAND_ROWS: usize = 32;

/// Census costs, path aggregation, selection (WTA, texture and uniqueness tests) and
/// sub-pixel refinement for a rectified pair of 8-bit grey images of the same size.
///
/// A pair whose cost volume is larger than [`MAX_VOLUME_BYTES`] is matched in bands of
/// rows, each with [`BAND_MARGIN`] rows of context on both sides; the result then
/// differs from one volume's only where the paths crossing a band edge would still
/// have carried information from beyond its margin.
pub fn match_raw(left: &Raster<u8>, right: &Raster<u8>, params: &SgmParams) -> Result<RawDisparities> {
    check_inputs(left, right, params)?;
    match_in_bands(left, right, params, MAX_VOLUME_BYTES)
}

/// [`match_raw`] with volumes of at most `band_bytes` (checked inputs).
pub(crate) fn match_in_bands(
    left: &Raster<u8>,
    right: &Raster<u8>,
    params: &SgmParams,
    band_bytes: usize,
) -> Result<RawDisparities> {
    let (w, h) = left.size();
    let row_bytes = w * params.num_disp * 2;
    let fit = band_bytes / row_bytes.max(1);
    if fit >= h {
        return match_volume(left, right, params);
    }
    let keep = fit.saturating_sub(2 * BAND_MARGIN).max(MIN_BAND_ROWS);
    let mut out = RawDisparities {
        left: Raster::filled(w, h, f32::INFINITY),
        right: Raster::filled(w, h, f32::INFINITY),
    };
    let rows = |img: &Raster<u8>, a: usize, b: usize| Raster {
        width: w,
        height: b - a,
        data: img.data[a * w..b * w].to_vec(),
    };
    for y0 in (0..h).step_by(keep) {
        let y1 = (y0 + keep).min(h);
        let (a, b) = (y0.saturating_sub(BAND_MARGIN), (y1 + BAND_MARGIN).min(h));
        let band = match_volume(&rows(left, a, b), &rows(right, a, b), params)?;
        let from = (y0 - a) * w..(y1 - a) * w;
        out.left.data[y0 * w..y1 * w].copy_from_slice(&band.left.data[from.clone()]);
        out.right.data[y0 * w..y1 * w].copy_from_slice(&band.right.data[from]);
    }
    Ok(out)
}

/// The matcher on one cost volume of the whole pair.
fn match_volume(left: &Raster<u8>, right: &Raster<u8>, params: &SgmParams) -> Result<RawDisparities> {
    let (w, h) = left.size();
    let volume = CostVolume::new(left, right, params);
    let sel = Selection {
        width: w,
        num_disp: params.num_disp,
        stride: volume.stride(),
        min_disp: params.min_disp,
        uniqueness_ratio: params.uniqueness_ratio,
        subpixel: params.subpixel && params.subpixel_window == 0,
        min_texture: params.min_texture,
    };
    let texture = window_range(left, params.census_width, params.census_height);
    let mut rows = vec![RowDisparity::default(); h];
    aggregate_rows(&volume, left, params, &mut rows, |y, s_row, out| {
        select_row(s_row, &sel, |x| volume.valid_range(x), texture.row(y), out)
    });
    let mut left_map = Raster::filled(w, h, f32::INFINITY);
    let mut right_map = left_map.clone();
    for (y, row) in rows.iter().enumerate() {
        left_map.data[y * w..(y + 1) * w].copy_from_slice(&row.left);
        right_map.data[y * w..(y + 1) * w].copy_from_slice(&row.right);
    }
    if params.subpixel && params.subpixel_window > 0 {
        refine_subpixel(left, right, &mut left_map, params.subpixel_window);
    }
    Ok(RawDisparities { left: left_map, right: right_map })
}

/// Semi-global matching of a rectified pair (Hirschmüller, PAMI 2008): census (+ BT)
/// costs, aggregation along 4, 8 or 16 paths, winner-takes-all with the uniqueness test,
/// parabola sub-pixel, left-right check, speckle filter and 3×3 median, as `params`
/// asks. The left image is the reference: pixel `(x, y)` of the result holds the
/// disparity `d` (pixels, in `[min_disp, min_disp + num_disp)`) such that it matches the
/// right pixel `(x - d, y)`; `f32::INFINITY` marks invalid pixels.
///
/// Errors if the images differ in size, are smaller than 2×1, or `params` is invalid.
///
/// ```
/// use pileseg::stereo::sgm::{match_pair, SgmParams};
/// use pileseg::Raster;
/// let left = Raster::filled(32, 8, 100u8);
/// let disparity = match_pair(&left, &left, &SgmParams::with_range(0, 8))?;
/// assert!(disparity.data.iter().all(|d| d.is_infinite())); // no texture, no match
/// # Ok::<(), pileseg::Error>(())
/// ```
pub fn match_pair(left: &Raster<u8>, right: &Raster<u8>, params: &SgmParams) -> Result<Raster<f32>> {
    let RawDisparities { left: mut disparity, right: right_disparity } = match_raw(left, right, params)?;
    if let Some(max_diff) = params.lr_max_diff {
        left_right_check(&mut disparity, &right_disparity, max_diff);
    }
    remove_speckles(&mut disparity, params.speckle_size, params.speckle_range);
    if params.median {
        disparity = median3x3(&disparity);
    }
    Ok(disparity)
}

/// [`match_pair`] on a pair from `rig`, and the depth it gives: returns `(disparity,
/// depth)`, disparity in pixels and depth in metres along the left camera's optical axis
/// (`Z = fx · B / d`, through the rig). Invalid pixels (and disparities ≤ 0) are
/// `f32::INFINITY` in both, never 0 or NaN. Errors if the images are not the rig's size.
pub fn match_depth(
    left: &Raster<u8>,
    right: &Raster<u8>,
    rig: &StereoRig,
    params: &SgmParams,
) -> Result<(Raster<f32>, Raster<f32>)> {
    let (w, h) = (rig.intrinsics.width, rig.intrinsics.height);
    if left.size() != (w, h) {
        return Err(Error::shape(
            "sgm::match_depth",
            format!("images are {}x{}, the rig's cameras {w}x{h}", left.width, left.height),
        ));
    }
    let disparity = match_pair(left, right, params)?;
    let depth = rig.depth_raster_from_disparity(&disparity)?;
    Ok((disparity, depth))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random-dot pair `w × h`: the right image is noise, the left the right shifted by
    /// a disparity that is 6 on the left half, 11 on the right, 14 in a box.
    fn pair(w: usize, h: usize) -> (Raster<u8>, Raster<u8>) {
        let mut s = 12345u64;
        let right = Raster::from_vec(
            w,
            h,
            (0..w * h)
                .map(|_| {
                    s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    (s >> 56) as u8
                })
                .collect(),
        )
        .unwrap();
        let mut left = right.clone();
        for y in 0..h {
            for x in 0..w {
                let d = if (w / 3..w / 2).contains(&x) && (h / 3..2 * h / 3).contains(&y) {
                    14
                } else if x < w / 2 {
                    6
                } else {
                    11
                };
                *left.get_mut(x, y) = *right.get(x.saturating_sub(d), y);
            }
        }
        (left, right)
    }

    #[test]
    fn bands_give_the_single_volume_result() {
        let (w, h) = (120, 400);
        let (left, right) = pair(w, h);
        let params = SgmParams::with_range(0, 16);
        let whole = match_volume(&left, &right, &params).unwrap();
        // Bands of 200 rows, 72 kept: six bands.
        let banded = match_in_bands(&left, &right, &params, w * 16 * 2 * 200).unwrap();
        let same = |a: &Raster<f32>, b: &Raster<f32>| {
            a.data.iter().zip(&b.data).filter(|(&x, &y)| x == y || (x - y).abs() < 1e-4).count()
        };
        for (a, b) in [(&whole.left, &banded.left), (&whole.right, &banded.right)] {
            let agree = same(a, b) as f64 / (w * h) as f64;
            assert!(agree > 0.995, "{:.4} of the pixels agree", agree);
        }
        // One volume when it fits.
        assert_eq!(match_in_bands(&left, &right, &params, 1 << 30).unwrap(), whole);
    }

    #[test]
    fn limits_name_the_side_and_the_band() {
        let big =
            Raster { width: MAX_STEREO_SIDE + 1, height: 2, data: vec![0u8; (MAX_STEREO_SIDE + 1) * 2] };
        let e = match_raw(&big, &big, &SgmParams::with_range(0, 16)).unwrap_err().to_string();
        assert!(e.contains("side limit"), "{e}");
        let wide = Raster { width: 8192, height: 2, data: vec![0u8; 8192 * 2] };
        let e = match_raw(&wide, &wide, &SgmParams::with_range(0, 512)).unwrap_err().to_string();
        assert!(e.contains("band of"), "{e}");
    }
}
