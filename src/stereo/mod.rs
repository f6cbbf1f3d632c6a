//! Stereo: semi-global matching of rectified pairs and PFM disparity files.

pub mod pfm;
pub mod sgm;
