//! COCO export: every object of every scene as an instance annotation with an RLE mask,
//! so a dataset drops into the tools people already use (pycocotools, detectron2, …).
//!
//! RLE as pycocotools writes it: run lengths over the mask in column-major (Fortran)
//! order, starting with a run of zeros; either as a list of numbers ("uncompressed") or
//! as pycocotools' compressed string (LEB128-like, 5 bits per character, offset 48, each
//! count after the second stored as the difference to the count two before).

use super::folder::{read_meta, scene_dir};
use crate::io::{read_gray16, write_atomic};
use crate::{Error, Raster, Result};
use serde_json::{json, Value};
use std::path::Path;

/// Column-major run lengths of `mask` (nonzero = inside), starting with zeros.
pub fn rle_counts(mask: &Raster<u8>) -> Vec<u32> {
    let mut counts = Vec::new();
    let (mut current, mut run) = (false, 0u32);
    for x in 0..mask.width {
        for y in 0..mask.height {
            let inside = *mask.get(x, y) != 0;
            if inside != current {
                counts.push(run);
                current = inside;
                run = 0;
            }
            run += 1;
        }
    }
    counts.push(run);
    counts
}

/// The compressed-string form of `counts` (pycocotools' `rleToString`).
pub fn rle_to_string(counts: &[u32]) -> String {
    let mut out = String::new();
    for (i, &c) in counts.iter().enumerate() {
        let mut x = i64::from(c);
        if i > 2 {
            x -= i64::from(counts[i - 2]);
        }
        loop {
            let mut ch = x & 0x1f;
            x >>= 5;
            let more = if ch & 0x10 != 0 { x != -1 } else { x != 0 };
            if more {
                ch |= 0x20;
            }
            out.push((ch as u8 + 48) as char);
            if !more {
                break;
            }
        }
    }
    out
}

/// Decodes a compressed RLE string (pycocotools' `rleFrString`); `None` if malformed.
pub fn rle_from_string(s: &str) -> Option<Vec<u32>> {
    let bytes = s.as_bytes();
    let mut counts: Vec<u32> = Vec::new();
    let mut p = 0;
    while p < bytes.len() {
        let (mut x, mut k) = (0i64, 0);
        loop {
            let c = i64::from(bytes.get(p)?.checked_sub(48)?);
            x |= (c & 0x1f) << (5 * k);
            let more = c & 0x20 != 0;
            p += 1;
            k += 1;
            if !more {
                if c & 0x10 != 0 {
                    x |= -1i64 << (5 * k);
                }
                break;
            }
            if k > 12 {
                return None;
            }
        }
        let i = counts.len();
        if i > 2 {
            x += i64::from(counts[i - 2]);
        }
        counts.push(u32::try_from(x).ok()?);
    }
    Some(counts)
}

/// `[x, y, width, height]` of the mask's nonzero pixels (all zero for an empty mask).
pub fn mask_bbox(mask: &Raster<u8>) -> [f64; 4] {
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for y in 0..mask.height {
        for (x, &m) in mask.row(y).iter().enumerate() {
            if m != 0 {
                (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x + 1), y1.max(y + 1));
            }
        }
    }
    if x0 == usize::MAX {
        return [0.0; 4];
    }
    [x0 as f64, y0 as f64, (x1 - x0) as f64, (y1 - y0) as f64]
}

/// How masks are written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RleFormat {
    /// `"counts": [n0, n1, …]`.
    Uncompressed,
    /// `"counts": "<pycocotools string>"`.
    Compressed,
}

/// Writes `out` (usually `root/coco.json`) for the scenes `indices` of the dataset at
/// `root`: images are the left IR images (with `depth_file` naming `depth.png`),
/// categories are `categories` in order (ids from 1), one annotation per object with
/// a visible pixel, carrying `graspable` and `visible_fraction` as extra keys.
pub fn write_coco(
    root: &Path,
    indices: &[u64],
    categories: &[String],
    format: RleFormat,
    out: &Path,
) -> Result<()> {
    let mut images = Vec::new();
    let mut annotations = Vec::new();
    for &index in indices {
        let dir = scene_dir(root, index);
        let meta = read_meta(&dir)?;
        let labels = read_gray16(dir.join("labels.png"))?;
        let (w, h) = (meta.intrinsics.width, meta.intrinsics.height);
        if labels.size() != (w, h) {
            return Err(Error::format(dir.join("labels.png"), format!("is not {w}x{h}")));
        }
        let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let image_id = index + 1;
        images.push(json!({
            "id": image_id, "width": w, "height": h,
            "file_name": format!("{name}/left.png"), "depth_file": format!("{name}/depth.png"),
        }));
        for o in meta.objects.iter().filter(|o| o.visible_px > 0) {
            let category = categories.iter().position(|c| *c == o.name).ok_or_else(|| {
                Error::format(dir.join("scene.json"), format!("object type {:?} is not a category", o.name))
            })?;
            let mask = labels.map(|&l| u8::from(l == o.id));
            let counts = rle_counts(&mask);
            let counts: Value = match format {
                RleFormat::Uncompressed => json!(counts),
                RleFormat::Compressed => json!(rle_to_string(&counts)),
            };
            annotations.push(json!({
                "id": annotations.len() + 1, "image_id": image_id, "category_id": category + 1,
                "segmentation": {"size": [h, w], "counts": counts},
                "area": o.visible_px, "bbox": mask_bbox(&mask), "iscrowd": 0,
                "graspable": o.graspable, "visible_fraction": o.visible_fraction,
            }));
        }
    }
    let categories: Vec<Value> = categories
        .iter()
        .enumerate()
        .map(|(i, c)| json!({"id": i + 1, "name": c, "supercategory": "waste"}))
        .collect();
    let doc = json!({
        "info": {"description": "pileseg synthetic piles", "version": env!("CARGO_PKG_VERSION")},
        "images": images, "annotations": annotations, "categories": categories,
    });
    let bytes = serde_json::to_vec(&doc).map_err(|e| Error::format(out, format!("cannot encode: {e}")))?;
    write_atomic(out, &bytes)
}
