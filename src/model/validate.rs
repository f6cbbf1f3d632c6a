//! Validation scores computed during training, at the working resolution: the average
//! IoU of one most-interior click per graspable instance (mask threshold 0.8), and a fast
//! contour F at probability 0.5 where a predicted (ground-truth) contour pixel counts as
//! matched if a ground-truth (predicted) one lies in its 3×3 neighbourhood. The full BSDS
//! protocol is `pileseg eval model`'s.

use super::samples::TrainScene;
use super::{FcnDol, Segmenter};
use crate::data::contours_from_labels;
use crate::{Raster, Result};
use serde::{Deserialize, Serialize};

/// Validation scores of one epoch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Validation {
    /// Average IoU over the clicks.
    pub avg_iou: f64,
    /// Contour F (3×3 tolerance, threshold 0.5).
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

fn near(map: &Raster<u8>, x: usize, y: usize) -> bool {
    let (w, h) = map.size();
    (y.saturating_sub(1)..(y + 2).min(h))
        .any(|yy| (x.saturating_sub(1)..(x + 2).min(w)).any(|xx| *map.get(xx, yy) != 0))
}

/// `[matched predicted, predicted, matched ground truth, ground truth]` contour pixels.
pub fn contour_counts(pred: &Raster<u8>, gt: &Raster<u8>) -> [usize; 4] {
    let mut c = [0usize; 4];
    for y in 0..pred.height {
        for x in 0..pred.width {
            if *pred.get(x, y) != 0 {
                c[1] += 1;
                c[0] += usize::from(near(gt, x, y));
            }
            if *gt.get(x, y) != 0 {
                c[3] += 1;
                c[2] += usize::from(near(pred, x, y));
            }
        }
    }
    c
}

/// F of summed [`contour_counts`].
pub fn f_measure(c: [usize; 4]) -> f64 {
    let p = if c[1] == 0 { 0.0 } else { c[0] as f64 / c[1] as f64 };
    let r = if c[3] == 0 { 0.0 } else { c[2] as f64 / c[3] as f64 };
    if p + r == 0.0 {
        0.0
    } else {
        2.0 * p * r / (p + r)
    }
}

/// Scores `model` on `scenes` (see the module doc).
pub fn validate(model: &FcnDol, scenes: &[TrainScene]) -> Result<Validation> {
    let mut seg = Segmenter::new(model.clone());
    let (mut iou_sum, mut clicks, mut counts) = (0.0, 0usize, [0usize; 4]);
    for scene in scenes {
        let gt_edges = contours_from_labels(&scene.labels);
        let mut scored_contours = false;
        for (id, click) in scene.interior_clicks() {
            let mask = seg.segment(&scene.depth, click)?;
            iou_sum += iou(&mask, &scene.mask(id));
            clicks += 1;
            if !scored_contours {
                let pred = seg.contour_probability().map(|&p| u8::from(p >= 0.5));
                let c = contour_counts(&pred, &gt_edges);
                counts.iter_mut().zip(c).for_each(|(a, b)| *a += b);
                scored_contours = true;
            }
        }
    }
    Ok(Validation { avg_iou: iou_sum / clicks.max(1) as f64, contour_f: f_measure(counts), clicks })
}
