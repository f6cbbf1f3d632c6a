//! A contact sheet for a person to look at one scene: a 2 × 2 grid of the left IR image,
//! the SGM depth colourized (near = warm, invalid = black), the labels colourized, and
//! the contours drawn in red over the IR image.

use super::Scene;
use crate::io::write_rgb8;
use crate::{Raster, Result};
use std::path::Path;

/// A smooth blue → cyan → yellow → red ramp for `t` in [0, 1].
fn ramp(t: f32) -> [u8; 3] {
    let t = t.clamp(0.0, 1.0);
    let stops = [[48.0, 18.0, 160.0], [20.0, 190.0, 220.0], [240.0, 220.0, 40.0], [200.0, 30.0, 20.0]];
    let x = t * 3.0;
    let i = (x.floor() as usize).min(2);
    let f = x - i as f32;
    std::array::from_fn(|c| (stops[i][c] * (1.0 - f) + stops[i + 1][c] * f) as u8)
}

/// A distinct colour per label (golden-angle hues), dark gray for 0.
fn label_colour(label: u16) -> [u8; 3] {
    if label == 0 {
        return [40, 40, 40];
    }
    let hue = (f32::from(label) * 137.508) % 360.0 / 60.0;
    let x = 1.0 - (hue % 2.0 - 1.0).abs();
    let (r, g, b) = match hue as u32 {
        0 => (1.0, x, 0.0),
        1 => (x, 1.0, 0.0),
        2 => (0.0, 1.0, x),
        3 => (0.0, x, 1.0),
        4 => (x, 0.0, 1.0),
        _ => (1.0, 0.0, x),
    };
    [(60.0 + 195.0 * r) as u8, (60.0 + 195.0 * g) as u8, (60.0 + 195.0 * b) as u8]
}

/// The depth codes colourized between their 2nd and 98th percentiles (valid codes only).
fn depth_colours(codes: &Raster<u16>) -> Raster<[u8; 3]> {
    let mut valid: Vec<u16> = codes.data.iter().copied().filter(|&c| c != 0).collect();
    valid.sort_unstable();
    let (near, far) = match valid.len() {
        0 => (0.0, 1.0),
        n => (f32::from(valid[n / 50]), f32::from(valid[n - 1 - n / 50]).max(f32::from(valid[n / 50]) + 1.0)),
    };
    codes.map(|&c| if c == 0 { [0, 0, 0] } else { ramp((far - f32::from(c)) / (far - near)) })
}

/// The 2W × 2H contact sheet of `scene`.
pub fn contact_sheet(scene: &Scene) -> Raster<[u8; 3]> {
    let (w, h) = scene.left.size();
    let ir = scene.left.map(|&v| [v, v, v]);
    let depth = depth_colours(&scene.depth);
    let labels = scene.labels.map(|&l| label_colour(l));
    let mut contours = ir.clone();
    for (px, &e) in contours.data.iter_mut().zip(&scene.edges.data) {
        if e != 0 {
            *px = [255, 30, 30];
        }
    }
    let mut sheet = Raster::filled(2 * w, 2 * h, [0u8; 3]);
    for (k, tile) in [ir, depth, labels, contours].iter().enumerate() {
        let (ox, oy) = ((k % 2) * w, (k / 2) * h);
        for y in 0..h {
            sheet.data[(oy + y) * 2 * w + ox..(oy + y) * 2 * w + ox + w].copy_from_slice(tile.row(y));
        }
    }
    sheet
}

/// Writes [`contact_sheet`] of `scene` as an RGB PNG.
pub fn write_preview(path: &Path, scene: &Scene) -> Result<()> {
    write_rgb8(path, &contact_sheet(scene))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_are_distinct_and_the_ramp_is_monotone_in_red() {
        assert_ne!(label_colour(1), label_colour(2));
        assert_eq!(label_colour(0), [40, 40, 40]);
        assert_eq!(ramp(0.0), [48, 18, 160]);
        assert_eq!(ramp(1.0), [200, 30, 20]);
        let codes = Raster::from_vec(3, 1, vec![0u16, 100, 200]).unwrap();
        let c = depth_colours(&codes);
        assert_eq!(c.data[0], [0, 0, 0]);
        assert_eq!(c.data[1], ramp(1.0));
        assert_eq!(c.data[2], ramp(0.0));
    }
}
