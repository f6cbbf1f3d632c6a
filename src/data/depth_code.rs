//! The 16-bit depth encoding of `depth.png` and `depth_gt.png`: value × `depth_scale_mm`
//! = millimetres along the optical axis, 0 = invalid.

use crate::Raster;

/// Encodes depths in metres (non-finite or ≤ 0 = invalid) as 16-bit codes, rounding to the
/// nearest code; depths beyond the largest code (65535 × scale) are invalid too.
pub fn encode_depth(depth_m: &Raster<f32>, depth_scale_mm: f64) -> Raster<u16> {
    depth_m.map(|&d| {
        let code = (f64::from(d) * 1000.0 / depth_scale_mm).round();
        if d.is_finite() && d > 0.0 && (1.0..=65535.0).contains(&code) {
            code as u16
        } else {
            0
        }
    })
}

/// Decodes 16-bit codes to metres; code 0 gives `f32::INFINITY` (invalid, as the stereo
/// module marks invalid depth).
pub fn decode_depth(codes: &Raster<u16>, depth_scale_mm: f64) -> Raster<f32> {
    codes.map(|&c| if c == 0 { f32::INFINITY } else { (f64::from(c) * depth_scale_mm / 1000.0) as f32 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_within_half_a_code_and_invalid_stays_invalid() {
        let depth =
            Raster::from_vec(6, 1, vec![1.0f32, 0.98766, f32::INFINITY, f32::NAN, -1.0, 7.0]).unwrap();
        let codes = encode_depth(&depth, 0.1);
        assert_eq!(codes.data, vec![10000, 9877, 0, 0, 0, 0]);
        let back = decode_depth(&codes, 0.1);
        assert!((back.data[1] - 0.98766).abs() < 0.5e-4 + 1e-7);
        assert!(back.data[2..].iter().all(|d| d.is_infinite()));
    }
}
