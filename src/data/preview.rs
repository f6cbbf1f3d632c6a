//! A contact sheet for a person to look at one scene: a 2 × 2 grid of the left IR image,
//! the SGM depth colourized (near = warm, invalid = black), the labels colourized, and
//! the contours drawn in red over the IR image.

use super::Scene;
use crate::colour::{depth_colours, label_colours};
use crate::io::write_rgb8;
use crate::{Raster, Result};
use std::path::Path;

/// The 2W × 2H contact sheet of `scene`.
pub fn contact_sheet(scene: &Scene) -> Raster<[u8; 3]> {
    let (w, h) = scene.left.size();
    let ir = scene.left.map(|&v| [v, v, v]);
    let depth = depth_colours(&scene.depth_m());
    let labels = label_colours(&scene.labels);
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
