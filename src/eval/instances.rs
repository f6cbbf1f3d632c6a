//! Instance metrics of the paper: average best IoU and boundary precision of proposals
//! against a GT instance label map.

use crate::eval::labels::mask_boundary;
use crate::eval::matching::{correspond_with, tolerance_px, Neighbourhood};
use crate::raster::MaskPixel;
use crate::{Error, Raster, Result};

/// A GT instance counts as found when its best IoU is above this.
pub const MATCH_IOU: f64 = 0.5;

/// The score of one GT instance.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InstanceScore {
    /// The instance's label in the GT map.
    pub label: u16,
    /// Index of its best proposal (the lowest among equal IoUs); `None` with no proposal.
    pub best_proposal: Option<usize>,
    /// IoU with that proposal (0 with no proposal).
    pub best_iou: f64,
    /// Whether `best_iou` > 0.5.
    pub matched: bool,
    /// For a matched instance: matched / all boundary pixels of the proposal.
    pub boundary_precision: Option<f64>,
}

/// The instance scores of one image, in the order of the requested labels.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImageInstances {
    /// One entry per scored GT instance.
    pub instances: Vec<InstanceScore>,
}

/// The dataset instance scores.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InstanceSummary {
    /// Mean best IoU over the matched instances of all images (0 if none).
    pub avg_best_iou: f64,
    /// Mean boundary precision over the matched pairs of all images (0 if none).
    pub boundary_precision: f64,
    /// Number of matched GT instances.
    pub matched: usize,
    /// Number of scored GT instances.
    pub gt_instances: usize,
    /// Mean best IoU over every GT instance, matched or not (0 if none): read with
    /// `avg_best_iou`, which only averages the matched ones. Not in DESIGN.md's keys.
    #[serde(default)]
    pub avg_best_iou_all: f64,
}

/// The nonzero labels present in a label map, increasing.
pub fn instance_labels(labels: &Raster<u16>) -> Vec<u16> {
    let mut present = vec![false; 65536];
    for &l in &labels.data {
        present[l as usize] = true;
    }
    (1..=u16::MAX).filter(|&l| present[l as usize]).collect()
}

/// Scores `proposals` (binary masks, `true` inside) against the GT instances `labels` of
/// the label map `gt` (distinct and nonzero: label 0 is no instance; use
/// [`instance_labels`] for all of them).
/// Each instance takes the proposal of highest IoU = |g ∩ p| / |g ∪ p| (lowest index among
/// ties) and is matched if that IoU is above 0.5; a matched pair's boundary precision
/// matches the 3×3-rule boundary of the proposal to the instance's one-to-one within
/// `max_dist` × the image diagonal, as the contour benchmark does.
///
/// ```
/// use pileseg::{eval::{score_instances, summarize_instances}, Raster};
/// let mut gt = Raster::filled(20, 20, 0u16);
/// for y in 5..15 { for x in 5..15 { *gt.get_mut(x, y) = 1; } }
/// let proposal = gt.map(|&l| l == 1);
/// let image = score_instances(&gt, &[1], &[proposal], 0.0075)?;
/// let s = summarize_instances(&[image]);
/// assert_eq!((s.avg_best_iou, s.boundary_precision, s.matched, s.gt_instances), (1.0, 1.0, 1, 1));
/// # Ok::<(), pileseg::Error>(())
/// ```
pub fn score_instances<P: MaskPixel>(
    gt: &Raster<u16>,
    labels: &[u16],
    proposals: &[Raster<P>],
    max_dist: f64,
) -> Result<ImageInstances> {
    if let Some((k, p)) = proposals.iter().enumerate().find(|(_, p)| p.size() != gt.size()) {
        return Err(Error::shape(
            "score_instances",
            format!("proposal {k} is {}x{}, the label map {}x{}", p.width, p.height, gt.width, gt.height),
        ));
    }
    let neighbourhood = Neighbourhood::new(tolerance_px(gt.width, gt.height, max_dist))?;
    let mut slot = vec![usize::MAX; 65536];
    for (k, &l) in labels.iter().enumerate() {
        if l == 0 || slot[l as usize] != usize::MAX {
            let why = if l == 0 { "label 0 is no instance" } else { "listed twice" };
            return Err(Error::invalid("instance labels", format!("label {l}: {why}")));
        }
        slot[l as usize] = k;
    }
    let mut gt_area = vec![0u64; labels.len()];
    for &l in &gt.data {
        if slot[l as usize] != usize::MAX {
            gt_area[slot[l as usize]] += 1;
        }
    }
    let mut best: Vec<(Option<usize>, f64)> = vec![(None, 0.0); labels.len()];
    let mut overlap = vec![0u64; labels.len()];
    for (index, proposal) in proposals.iter().enumerate() {
        overlap.iter_mut().for_each(|o| *o = 0);
        let mut area = 0u64;
        for (&inside, &l) in proposal.data.iter().zip(&gt.data) {
            if inside.inside() {
                area += 1;
                if slot[l as usize] != usize::MAX {
                    overlap[slot[l as usize]] += 1;
                }
            }
        }
        for k in 0..labels.len() {
            let union = gt_area[k] + area - overlap[k];
            let iou = if union == 0 { 0.0 } else { overlap[k] as f64 / union as f64 };
            if best[k].0.is_none() || iou > best[k].1 {
                best[k] = (Some(index), iou);
            }
        }
    }
    let mut instances = Vec::with_capacity(labels.len());
    for (k, &label) in labels.iter().enumerate() {
        let (best_proposal, best_iou) = best[k];
        let matched = best_iou > MATCH_IOU;
        let boundary_precision = match best_proposal {
            Some(p) if matched => Some(boundary_precision(&proposals[p], gt, label, &neighbourhood)?),
            _ => None,
        };
        instances.push(InstanceScore { label, best_proposal, best_iou, matched, boundary_precision });
    }
    Ok(ImageInstances { instances })
}

/// Matched / all boundary pixels of the proposal (0 if it has no boundary).
fn boundary_precision<P: MaskPixel>(
    proposal: &Raster<P>,
    gt: &Raster<u16>,
    label: u16,
    neighbourhood: &Neighbourhood,
) -> Result<f64> {
    let proposal_boundary = mask_boundary(&proposal.map(|&v| v.inside()));
    let instance_boundary = mask_boundary(&gt.map(|&l| l == label));
    let c = correspond_with(&proposal_boundary, &instance_boundary, neighbourhood)?;
    Ok(if c.pred_total == 0 { 0.0 } else { c.matched as f64 / c.pred_total as f64 })
}

/// Pools the images: mean best IoU over matched instances, mean boundary precision over
/// matched pairs, and the counts.
pub fn summarize_instances(images: &[ImageInstances]) -> InstanceSummary {
    let matched: Vec<&InstanceScore> =
        images.iter().flat_map(|im| &im.instances).filter(|s| s.matched).collect();
    let gt_instances = images.iter().map(|im| im.instances.len()).sum();
    let mean = |values: Vec<f64>| {
        if values.is_empty() {
            0.0
        } else {
            values.iter().sum::<f64>() / values.len() as f64
        }
    };
    InstanceSummary {
        avg_best_iou: mean(matched.iter().map(|s| s.best_iou).collect()),
        boundary_precision: mean(matched.iter().map(|s| s.boundary_precision.unwrap_or(0.0)).collect()),
        matched: matched.len(),
        gt_instances,
        avg_best_iou_all: mean(images.iter().flat_map(|im| &im.instances).map(|s| s.best_iou).collect()),
    }
}
