//! The JSON reports of `pileseg eval contours` and `pileseg eval instances` (keys as in
//! the project's DESIGN.md).

use crate::eval::files::{ContourEvaluation, InstanceEvaluation};
use crate::eval::instances::InstanceScore;
use crate::eval::summary::{Ods, Prf};
use crate::io::write_atomic;
use crate::Result;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// `{"ods": {…}, "ois": {…}, "ap", "per_image": {NAME: {"thresholds", "counts"}}}`.
#[derive(Serialize)]
pub struct ContourReport {
    /// Optimal dataset scale.
    pub ods: Ods,
    /// Optimal image scale.
    pub ois: Prf,
    /// Average precision.
    pub ap: f64,
    /// Per image.
    pub per_image: BTreeMap<String, ContourImageReport>,
}

/// One image of a [`ContourReport`].
#[derive(Serialize)]
pub struct ContourImageReport {
    /// The thresholds.
    pub thresholds: Vec<f64>,
    /// `[matched_pred, total_pred, matched_gt, total_gt]` at each threshold.
    pub counts: Vec<[u64; 4]>,
}

impl From<&ContourEvaluation> for ContourReport {
    fn from(e: &ContourEvaluation) -> Self {
        let per_image = e
            .per_image
            .iter()
            .map(|(name, c)| {
                let counts = c.counts.iter().map(|c| c.to_array()).collect();
                (name.clone(), ContourImageReport { thresholds: c.thresholds.clone(), counts })
            })
            .collect();
        ContourReport { ods: e.summary.ods, ois: e.summary.ois, ap: e.summary.ap, per_image }
    }
}

/// `{"avg_best_iou", "boundary_precision", "matched", "gt_instances", "per_image": {…}}`.
#[derive(Serialize)]
pub struct InstanceReport {
    /// Mean best IoU over matched instances.
    pub avg_best_iou: f64,
    /// Mean boundary precision over matched pairs.
    pub boundary_precision: f64,
    /// Matched GT instances.
    pub matched: usize,
    /// GT instances.
    pub gt_instances: usize,
    /// Mean best IoU over all GT instances, matched or not (an extra key).
    pub avg_best_iou_all: f64,
    /// Per image: its proposals (file names) and each GT instance's score.
    pub per_image: BTreeMap<String, InstanceImageReport>,
}

/// One image of an [`InstanceReport`].
#[derive(Serialize)]
pub struct InstanceImageReport {
    /// Matched GT instances of the image.
    pub matched: usize,
    /// GT instances of the image.
    pub gt_instances: usize,
    /// Proposal file names; `best_proposal` indexes this list.
    pub proposals: Vec<String>,
    /// Per GT instance: `label`, `best_proposal`, `best_iou`, `matched`, `boundary_precision`.
    pub instances: Vec<InstanceScore>,
}

impl From<&InstanceEvaluation> for InstanceReport {
    fn from(e: &InstanceEvaluation) -> Self {
        let per_image = e
            .per_image
            .iter()
            .map(|im| {
                let report = InstanceImageReport {
                    matched: im.scores.instances.iter().filter(|s| s.matched).count(),
                    gt_instances: im.scores.instances.len(),
                    proposals: im.proposals.clone(),
                    instances: im.scores.instances.clone(),
                };
                (im.name.clone(), report)
            })
            .collect();
        let s = e.summary;
        InstanceReport {
            avg_best_iou: s.avg_best_iou,
            boundary_precision: s.boundary_precision,
            matched: s.matched,
            gt_instances: s.gt_instances,
            avg_best_iou_all: s.avg_best_iou_all,
            per_image,
        }
    }
}

/// Writes `report` as pretty JSON to `path`, atomically.
pub fn write_json<T: Serialize>(path: &Path, report: &T) -> Result<()> {
    let mut bytes = serde_json::to_vec_pretty(report)
        .map_err(|e| crate::Error::invalid("report", format!("cannot encode JSON: {e}")))?;
    bytes.push(b'\n');
    write_atomic(path, &bytes)
}
