//! Evaluation: the BSDS boundary benchmark (thinning, tolerance matching, P/R/F, ODS,
//! OIS, AP) and the paper's instance metrics (average best IoU, boundary precision).
//!
//! In memory: [`contour_counts`] scores one contour map against its annotators' boundary
//! maps (from a label map: [`gt_contours`]), [`summarize_contours`] turns the images'
//! counts into ODS/OIS/AP;
//! [`score_instances`] scores proposals against a label map, [`summarize_instances`]
//! pools the images. [`evaluate_contour_dirs`] and [`evaluate_instance_dirs`] do the same
//! over folders of PNG files, as the CLI does.

mod assignment;
mod cardinality;
mod contours;
mod files;
mod hungarian;
mod instances;
mod labels;
mod matching;
pub mod noc;
mod report;
mod summary;
mod thinning;

pub use assignment::{min_cost_max_matching, Assignment, SparseBipartite, UNMATCHED};
pub use contours::{contour_counts, threshold_counts, thresholds, ContourOptions, Counts, ImageCounts};
pub use files::{
    evaluate_contour_dirs, evaluate_instance_dirs, list_pngs, read_binary, read_contour_map,
    ContourEvaluation, InstanceEvaluation, InstanceImage,
};
pub use instances::{
    instance_labels, score_instances, summarize_instances, ImageInstances, InstanceScore, InstanceSummary,
    MATCH_IOU,
};
pub use labels::{boundaries, contours_from_labels, gt_contours, mask_boundary};
pub use matching::{correspond_pixels, correspond_with, tolerance_px, Correspondence, Neighbourhood};
pub use noc::{
    first_click, next_click, run_sample, summarize as summarize_noc, NocOptions, NocSummary, SampleTrace,
    StopReason,
};
pub use report::{write_json, ContourImageReport, ContourReport, InstanceImageReport, InstanceReport};
pub use summary::{f_measure, summarize_contours, ContourSummary, Ods, Prf};
pub use thinning::thin;
