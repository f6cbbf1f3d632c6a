//! The NoC (number of clicks) protocol of interactive segmentation, with the operator
//! simulated as the RITM clicker does, over plain masks and a caller's predictor, so any
//! model can be scored.
//!
//! Each graspable GT instance is one sample ([`run_sample`]):
//! - the first click is positive, at the most interior GT pixel ([`first_click`]: the
//!   maximum of the exact Euclidean distance transform of the GT zero-padded by one pixel,
//!   so the image border counts as outside; the first maximum in raster order);
//! - after each prediction, the IoU with the GT is recorded; the sample stops once it is at
//!   least the target IoU, or after `max_clicks` clicks;
//! - otherwise the next click goes to the deepest pixel of the larger error region
//!   ([`next_click`]): positive in the false negatives, negative in the false positives, a
//!   tie negative, pixels already clicked skipped; when no error pixel can be clicked, the
//!   sample stops and its last mask stands for the remaining clicks.
//!
//! A `clickable` mask (pixels with valid depth: the segmenter refuses a click on a hole,
//! and so would an operator's) restricts where clicks go, never the regions' depths. A GT
//! without a clickable pixel is skipped and counted apart. With `jitter_px > 0` (the
//! realistic variant) every click is displaced by a uniform integer offset within that
//! radius, redrawn until it lands in the region it was aimed at, clickable and not yet
//! clicked (else undisplaced), from a generator seeded by the options' seed and the
//! sample's index: the same bytes whatever order the samples run in.
//!
//! [`summarize`] turns the traces into the report (`"noc"` of `eval model --protocol noc`):
//! NoC@t is the 1-based index of the first click with IoU ≥ t (`max_clicks` if none),
//! averaged over the samples; NoF@t counts the samples that never reach t; `miou_at` is
//! the mean IoU after k clicks, a stopped sample's last IoU carried on. A sample stops at
//! the target, so a threshold above the target counts as reached only if a click made
//! before stopping reached it (the stopping click may well have).

mod clicker;
mod edt;
mod summary;

pub use clicker::{first_click, next_click, JITTER_DRAWS};
pub use edt::squared_edt;
pub use summary::{summarize, MiouAt, NocSummary, MIOU_CLICKS};

use crate::data::mix_seed;
use crate::{Click, Error, Raster, Result};
use rand::rngs::StdRng;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The settings of the protocol.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NocOptions {
    /// Clicks at most per sample, in `1..=100` (default 20).
    pub max_clicks: usize,
    /// A sample stops once its IoU is at least this, in `(0, 1]` (default 0.90).
    pub target_iou: f64,
    /// Radius in pixels of the random displacement of every click (0, the default: the
    /// clicks go exactly where the clicker puts them).
    pub jitter_px: f64,
    /// Seed of the displacements.
    pub seed: u64,
}

impl Default for NocOptions {
    fn default() -> Self {
        NocOptions { max_clicks: 20, target_iou: 0.90, jitter_px: 0.0, seed: 0 }
    }
}

impl NocOptions {
    /// Errors unless every setting is in its range.
    pub fn validate(&self) -> Result<()> {
        if !(1..=100).contains(&self.max_clicks) {
            return Err(Error::invalid("max_clicks", format!("{} is not in 1..=100", self.max_clicks)));
        }
        if !(self.target_iou > 0.0 && self.target_iou <= 1.0) {
            return Err(Error::invalid("target_iou", format!("{} is not in (0, 1]", self.target_iou)));
        }
        if !(self.jitter_px.is_finite() && self.jitter_px >= 0.0) {
            return Err(Error::invalid(
                "jitter_px",
                format!("{} is not a finite radius >= 0", self.jitter_px),
            ));
        }
        Ok(())
    }
}

/// Why a sample stopped clicking.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// No GT pixel is clickable: no click was made and the sample does not count.
    Skipped,
    /// The last IoU reached the target.
    Target,
    /// `max_clicks` clicks were made.
    MaxClicks,
    /// No error pixel could be clicked (all of them unclickable or clicked already).
    NoClick,
}

/// One sample's run: the clicks in order, the IoU of the prediction after each, and the
/// time spent predicting.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleTrace {
    /// The clicks made, in order.
    pub clicks: Vec<Click>,
    /// `ious[k]`: IoU with the GT of the prediction given clicks `0..=k`.
    pub ious: Vec<f64>,
    /// Wall-clock seconds spent in the predictor, all clicks together.
    pub predict_seconds: f64,
    /// Why the clicks stopped.
    pub stop: StopReason,
}

impl SampleTrace {
    /// Whether the sample was skipped (no click made): [`summarize`] counts it apart.
    pub fn skipped(&self) -> bool {
        self.ious.is_empty()
    }
}

/// IoU |a ∩ b| / |a ∪ b| of two binary masks (nonzero = inside); 1 for two empty masks
/// (they agree everywhere). Errors unless they have the same size.
pub fn mask_iou(a: &Raster<u8>, b: &Raster<u8>) -> Result<f64> {
    clicker::check_size("mask", b, a.size())?;
    let (mut inter, mut union) = (0u64, 0u64);
    for (&p, &q) in a.data.iter().zip(&b.data) {
        inter += u64::from(p != 0 && q != 0);
        union += u64::from(p != 0 || q != 0);
    }
    Ok(if union == 0 { 1.0 } else { inter as f64 / union as f64 })
}

/// Runs the protocol on one sample: GT mask `gt` (nonzero = inside), optional `clickable`
/// mask of its size, sample index `sample_index` (seeds the displacements of the
/// realistic variant, so each sample draws the same clicks in any order).
///
/// `predict` receives every click so far, in order, and returns the predicted mask
/// (nonzero = inside, the size of `gt`); it keeps whatever state it needs (a previous
/// mask, a cache) itself. Only the time it takes is counted. Errors on invalid options,
/// masks of the wrong size, or an error of `predict`.
pub fn run_sample(
    gt: &Raster<u8>,
    clickable: Option<&Raster<u8>>,
    options: &NocOptions,
    sample_index: u64,
    mut predict: impl FnMut(&[Click]) -> Result<Raster<u8>>,
) -> Result<SampleTrace> {
    options.validate()?;
    let size = gt.size();
    let mut rng = StdRng::seed_from_u64(mix_seed(options.seed, sample_index));
    let mut trace =
        SampleTrace { clicks: Vec::new(), ious: Vec::new(), predict_seconds: 0.0, stop: StopReason::Skipped };
    let Some(first) = first_click(gt, clickable)? else { return Ok(trace) };
    let allowed = |i| clicker::admissible(first, gt, None, clickable, &[], i);
    trace.clicks.push(clicker::displace(first, options.jitter_px, size, allowed, &mut rng));
    loop {
        let start = Instant::now();
        let pred = predict(&trace.clicks)?;
        trace.predict_seconds += start.elapsed().as_secs_f64();
        clicker::check_size("prediction", &pred, size)?;
        let iou = mask_iou(gt, &pred)?;
        trace.ious.push(iou);
        if iou >= options.target_iou {
            trace.stop = StopReason::Target;
            break;
        }
        if trace.clicks.len() >= options.max_clicks {
            trace.stop = StopReason::MaxClicks;
            break;
        }
        let Some(next) = next_click(gt, &pred, clickable, &trace.clicks)? else {
            trace.stop = StopReason::NoClick;
            break;
        };
        let allowed = |i| clicker::admissible(next, gt, Some(&pred), clickable, &trace.clicks, i);
        let next = clicker::displace(next, options.jitter_px, size, allowed, &mut rng);
        trace.clicks.push(next);
    }
    Ok(trace)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_outside_their_ranges_are_refused_with_their_name() {
        assert!(NocOptions::default().validate().is_ok());
        let bad = [
            (NocOptions { max_clicks: 0, ..Default::default() }, "max_clicks"),
            (NocOptions { max_clicks: 101, ..Default::default() }, "max_clicks"),
            (NocOptions { target_iou: 0.0, ..Default::default() }, "target_iou"),
            (NocOptions { target_iou: 1.01, ..Default::default() }, "target_iou"),
            (NocOptions { target_iou: f64::NAN, ..Default::default() }, "target_iou"),
            (NocOptions { jitter_px: -1.0, ..Default::default() }, "jitter_px"),
            (NocOptions { jitter_px: f64::INFINITY, ..Default::default() }, "jitter_px"),
        ];
        for (options, name) in bad {
            let e = options.validate().unwrap_err().to_string();
            assert!(e.starts_with(&format!("invalid {name}: ")), "{e}");
        }
        let edge = NocOptions { max_clicks: 100, target_iou: 1.0, jitter_px: 0.0, seed: 9 };
        assert!(edge.validate().is_ok());
    }

    #[test]
    fn iou_counts_overlap_over_union_and_two_empty_masks_agree() {
        let a = Raster::from_vec(4, 1, vec![1, 1, 0, 0]).unwrap();
        let b = Raster::from_vec(4, 1, vec![0, 7, 1, 0]).unwrap();
        assert_eq!(mask_iou(&a, &b).unwrap(), 1.0 / 3.0);
        assert_eq!(mask_iou(&a, &a).unwrap(), 1.0);
        assert_eq!(mask_iou(&Raster::filled(3, 3, 0), &Raster::filled(3, 3, 0)).unwrap(), 1.0);
        assert!(mask_iou(&a, &Raster::filled(3, 1, 0)).is_err());
    }
}
