//! Scoring a model over scenes, as `pileseg eval model` reports it: contour P/R/F (BSDS
//! protocol, GT contours from the labels by the 3×3 rule, thinned) of the contour map,
//! average best IoU and boundary precision of the click proposals against the graspable
//! GT instances, and seconds per click.
//!
//! Clicks: [`SeedProtocol::Centroid`] clicks every graspable instance once at its most
//! interior pixel with valid depth (how an operator clicks); [`SeedProtocol::Grid`] clicks
//! every valid pixel of a regular grid (the paper's protocol), each click one proposal.
//! The contour map of a scene is the one computed with its first click.

use super::{Segmenter, TrainScene};
use crate::eval::{
    contour_counts, gt_contours, score_instances, summarize_contours, summarize_instances, ContourOptions,
    ImageInstances, InstanceSummary, Ods, Prf,
};
use crate::model::encode::is_valid_depth;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Where the clicks go.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeedProtocol {
    /// One click per graspable instance at its most interior pixel.
    Centroid,
    /// A click every `step` pixels in x and y (offset `step / 2`), on valid depth.
    Grid(usize),
}

impl std::str::FromStr for SeedProtocol {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        if s == "centroid" {
            return Ok(SeedProtocol::Centroid);
        }
        match s.strip_prefix("grid:").and_then(|n| n.parse::<usize>().ok()) {
            Some(step) if step > 0 => Ok(SeedProtocol::Grid(step)),
            _ => Err(Error::invalid("--seeds", format!("`{s}` is not centroid or grid:STEP (STEP ≥ 1)"))),
        }
    }
}

/// The contour part of the report.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContourScores {
    /// Optimal dataset scale.
    pub ods: Ods,
    /// Optimal image scale.
    pub ois: Prf,
    /// Average precision.
    pub ap: f64,
}

/// The JSON of `pileseg eval model`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelReport {
    /// Contour benchmark of the contour maps.
    pub contours: ContourScores,
    /// Instance metrics of the proposals.
    pub instances: InstanceSummary,
    /// Mean wall-clock seconds of one click (segmenter run, at the scene's size).
    pub seconds_per_click: f64,
}

/// Accumulates per-scene scores; [`Evaluation::finish`] gives the report.
#[derive(Debug, Default)]
pub struct Evaluation {
    contours: ContourEvaluation,
    instances: Vec<ImageInstances>,
    click_seconds: f64,
    clicks: usize,
}

impl Evaluation {
    /// Scores one scene at full resolution (`scene.depth` and `labels` at the input size).
    pub fn add_scene(&mut self, seg: &mut Segmenter, scene: &TrainScene, seeds: SeedProtocol) -> Result<()> {
        let clicks: Vec<(usize, usize)> = match seeds {
            SeedProtocol::Centroid => scene.interior_clicks().into_iter().map(|(_, c)| c).collect(),
            SeedProtocol::Grid(step) => {
                let (w, h) = scene.depth.size();
                (step / 2..h)
                    .step_by(step)
                    .flat_map(|y| (step / 2..w).step_by(step).map(move |x| (x, y)))
                    .filter(|&(x, y)| is_valid_depth(*scene.depth.get(x, y)))
                    .collect()
            }
        };
        seg.set_camera(scene.intrinsics)?;
        let mut proposals = Vec::with_capacity(clicks.len());
        let mut mask = crate::Raster::filled(0, 0, 0u8);
        for (k, &click) in clicks.iter().enumerate() {
            let start = Instant::now();
            seg.segment_into(&scene.depth, click, &mut mask)?;
            self.click_seconds += start.elapsed().as_secs_f64();
            self.clicks += 1;
            proposals.push(mask.clone());
            if k == 0 {
                self.contours.push(seg.contour_probability(), &scene.labels)?;
            }
        }
        let max_dist = ContourOptions::default().max_dist;
        self.instances.push(score_instances(&scene.labels, &scene.graspable, &proposals, max_dist)?);
        Ok(())
    }

    /// The report over every scene added.
    pub fn finish(&self) -> Result<ModelReport> {
        if self.contours.counts.is_empty() {
            return Err(Error::invalid("evaluation", "no scene had a click to score"));
        }
        Ok(ModelReport {
            contours: self.contours.scores()?,
            instances: summarize_instances(&self.instances),
            seconds_per_click: self.click_seconds / self.clicks.max(1) as f64,
        })
    }
}

/// The report of a contour detector alone (`pileseg eval model` on a forest).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContourReport {
    /// Contour benchmark of the contour maps.
    pub contours: ContourScores,
    /// Mean wall-clock seconds of one contour map.
    pub seconds_per_image: f64,
}

/// Accumulates the contour scores of any detector over scenes, as [`Evaluation`] scores
/// a network's contour head.
#[derive(Debug, Default)]
pub struct ContourEvaluation {
    counts: Vec<crate::eval::ImageCounts>,
    seconds: f64,
}

impl ContourEvaluation {
    /// Scores the map `detect` gives (timed) against the contours of `labels`.
    pub fn add(
        &mut self,
        labels: &crate::Raster<u16>,
        detect: impl FnOnce() -> Result<crate::Raster<f32>>,
    ) -> Result<()> {
        let start = Instant::now();
        let map = detect()?;
        self.seconds += start.elapsed().as_secs_f64();
        self.push(&map, labels)
    }

    /// Scores `map` against the contours of `labels` (same size).
    fn push(&mut self, map: &crate::Raster<f32>, labels: &crate::Raster<u16>) -> Result<()> {
        if map.size() != labels.size() {
            return Err(Error::invalid(
                "contour map",
                format!("{:?}, the labels are {:?}", map.size(), labels.size()),
            ));
        }
        self.counts.push(contour_counts(map, &[gt_contours(labels)], &ContourOptions::default())?);
        Ok(())
    }

    /// The benchmark over every map added.
    fn scores(&self) -> Result<ContourScores> {
        let c = summarize_contours(&self.counts)?;
        Ok(ContourScores { ods: c.ods, ois: c.ois, ap: c.ap })
    }

    /// The report over every map added.
    pub fn finish(&self) -> Result<ContourReport> {
        if self.counts.is_empty() {
            return Err(Error::invalid("evaluation", "no contour map to score"));
        }
        Ok(ContourReport {
            contours: self.scores()?,
            seconds_per_image: self.seconds / self.counts.len() as f64,
        })
    }
}
