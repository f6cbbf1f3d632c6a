//! Validation scores computed during training, at the working resolution: the average
//! IoU of one most-interior click per graspable instance (mask threshold 0.8), and the
//! contour ODS F of [`crate::eval`] (BSDS protocol, 25 thresholds to keep it quick; GT
//! contours from the labels, thinned) of the first click's contour map per scene.

use super::samples::TrainScene;
use super::{FcnDol, Segmenter};
use crate::eval::{contour_counts, gt_contours, summarize_contours, ContourOptions};
use crate::{Raster, Result};
use serde::{Deserialize, Serialize};

/// Validation scores of one epoch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Validation {
    /// Average IoU over the clicks.
    pub avg_iou: f64,
    /// Contour ODS F.
    pub contour_f: f64,
    /// Number of clicks scored.
    pub clicks: usize,
}

/// Intersection over union of two 0/1 masks of one size (1 if both are empty).
pub fn iou(a: &Raster<u8>, b: &Raster<u8>) -> f64 {
    let (mut inter, mut union) = (0usize, 0usize);
    for (&x, &y) in a.data.iter().zip(&b.data) {
        inter += usize::from(x != 0 && y != 0);
        union += usize::from(x != 0 || y != 0);
    }
    if union == 0 {
        1.0
    } else {
        inter as f64 / union as f64
    }
}

/// Scores `model` on `scenes` (see the module doc).
pub fn validate(model: &FcnDol, scenes: &[TrainScene]) -> Result<Validation> {
    let mut seg = Segmenter::new(model.clone());
    let (mut iou_sum, mut clicks, mut counts) = (0.0, 0usize, Vec::new());
    let options = ContourOptions { thresholds: 25, ..ContourOptions::default() };
    for scene in scenes {
        seg.set_camera(scene.intrinsics)?;
        let gt_edges = gt_contours(&scene.labels);
        let mut scored_contours = false;
        for (id, click) in scene.interior_clicks() {
            let mask = seg.segment(&scene.depth, click)?;
            iou_sum += iou(&mask, &scene.mask(id));
            clicks += 1;
            if !scored_contours {
                counts.push(contour_counts(
                    seg.contour_probability(),
                    std::slice::from_ref(&gt_edges),
                    &options,
                )?);
                scored_contours = true;
            }
        }
    }
    let contour_f = if counts.is_empty() { 0.0 } else { summarize_contours(&counts)?.ods.f };
    Ok(Validation { avg_iou: iou_sum / clicks.max(1) as f64, contour_f, clicks })
}
