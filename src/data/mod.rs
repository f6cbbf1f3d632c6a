//! Synthetic dataset generation and reading: the object catalogue, one scene (drop →
//! stereo render → SGM → labels, contours and per-instance visibility), scene folders on
//! disk, the dataset root, COCO export, preview sheets and click-seed sampling.

pub mod catalogue;
mod contours;

pub use catalogue::{Catalogue, ObjectInstance, ObjectType};
pub use contours::contours_from_labels;
