//! Training: phase `contours` (the contour detector alone), phase `dual` (the dual
//! objective `l(λe, E, Ê) + Σ_s l(λm, M_s, M̂_s)`, initialised from phase one) and, for the
//! ablation, phase `mask` (the mask term alone).
//!
//! An epoch visits every graspable instance of every training scene
//! [`TrainOptions::seeds_per_instance`] times, each with a fresh random interior click, in
//! an order shuffled from `(seed, epoch)`; each batch gets one random augmentation (4
//! rotations × mirror, so every sample of a batch has the same size) from
//! `(seed, epoch, batch)`. So the same seed gives the same weights, and a run resumed from
//! a checkpoint continues exactly where it stopped. Validation after every epoch: average
//! IoU of one most-interior click per graspable instance (threshold 0.8) and contour F.

use super::checkpoint::{load_checkpoint, save_checkpoint};
use super::corrections::{draft, uses_drafts, Draft, MAX_EXTRA_CLICKS};
use super::net::NetworkBuffers;
use super::samples::{boundary_weights, encode_sample, random_click, Augment, TrainScene};
use super::validate::{validate, Validation};
use super::FcnDol;
use crate::data::edge_map;
use crate::nn::ops::{sigmoid_f32, weighted_logistic_channels};
use crate::nn::optim::{clip_grad_norm, Adam, AdamConfig, CosineLr, LrSchedule, Optimizer};
use crate::nn::Tape;
use crate::tensor::Tensor;
use crate::{Error, Raster, Result};
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Instant;

/// Which loss terms are trained.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Contour term only (λe on channel 0).
    Contours,
    /// Both terms: the dual objective.
    Dual,
    /// Mask term only (the λe = 0 ablation).
    Mask,
}

impl std::str::FromStr for Phase {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "contours" => Ok(Phase::Contours),
            "dual" => Ok(Phase::Dual),
            "mask" => Ok(Phase::Mask),
            other => Err(Error::invalid("phase", format!("`{other}` is not contours, dual or mask"))),
        }
    }
}

/// Options of a training run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainOptions {
    /// Loss terms.
    pub phase: Phase,
    /// Epochs in total (a resumed run continues up to this).
    pub epochs: usize,
    /// Adam learning rate.
    pub lr: f32,
    /// Samples per step.
    pub batch: usize,
    /// Seed of every random choice.
    pub seed: u64,
    /// λe (paper: 10).
    pub lambda_contour: f32,
    /// λm (paper: 1).
    pub lambda_mask: f32,
    /// Clicks per graspable instance per epoch (paper: 2).
    pub seeds_per_instance: usize,
    /// Checkpoint every this many steps (and at every epoch end); 0 = only at epoch ends.
    pub checkpoint_every: usize,
    /// Where checkpoints go (none if `None`).
    pub checkpoint: Option<PathBuf>,
    /// How the learning rate changes over the run (absent in older checkpoints: constant).
    #[serde(default)]
    pub lr_schedule: LrScheduleKind,
    /// `w0` of the border weights of the mask term ([`boundary_weights`]): mask pixels
    /// near the true boundary count up to `1 + w0` times. 0 (the paper's loss, and older
    /// checkpoints) weighs every pixel the same.
    #[serde(default)]
    pub boundary_weight: f32,
}

/// The learning-rate schedule of a run, a function of the step within the whole run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LrScheduleKind {
    /// `lr` throughout.
    #[default]
    Constant,
    /// Cosine annealing from `lr` to `lr / 100` over all `epochs` (extending `epochs` on
    /// resume stretches the rest of the curve).
    Cosine,
}

impl std::str::FromStr for LrScheduleKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "constant" => Ok(LrScheduleKind::Constant),
            "cosine" => Ok(LrScheduleKind::Cosine),
            other => Err(Error::invalid("lr schedule", format!("`{other}` is not constant or cosine"))),
        }
    }
}

impl TrainOptions {
    /// The learning rate of batch `batch` of epoch `epoch`, epochs having `batches` batches.
    pub fn lr_at(&self, epoch: usize, batch: usize, batches: usize) -> f32 {
        match self.lr_schedule {
            LrScheduleKind::Constant => self.lr,
            LrScheduleKind::Cosine => {
                let schedule = CosineLr { base: self.lr, min: self.lr / 100.0, steps: self.epochs * batches };
                schedule.lr_at(epoch * batches + batch)
            }
        }
    }
}

impl Default for TrainOptions {
    fn default() -> Self {
        TrainOptions {
            phase: Phase::Dual,
            epochs: 10,
            lr: 1e-3,
            batch: 4,
            seed: 0,
            lambda_contour: 10.0,
            lambda_mask: 1.0,
            seeds_per_instance: 2,
            checkpoint_every: 50,
            checkpoint: None,
            lr_schedule: LrScheduleKind::Constant,
            boundary_weight: 0.0,
        }
    }
}

/// Scores of one finished epoch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpochReport {
    /// 1-based epoch.
    pub epoch: usize,
    /// Mean training loss per sample.
    pub train_loss: f32,
    /// Validation scores (`None` without validation scenes).
    pub validation: Option<Validation>,
    /// Wall-clock seconds of the epoch.
    pub seconds: f64,
}

/// Where a run is, saved in checkpoints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainState {
    /// The run's options.
    pub options: TrainOptions,
    /// Epochs fully done.
    pub epoch: usize,
    /// Batches done in the current epoch.
    pub batch: usize,
    /// Optimizer steps done.
    pub step: usize,
    /// Loss summed over the current epoch so far, and its sample count.
    pub epoch_loss: (f64, usize),
    /// One report per finished epoch.
    pub history: Vec<EpochReport>,
    /// Adam's per-parameter step counts (filled when saving).
    pub adam_steps: Vec<u64>,
}

/// Something to show while training.
#[derive(Clone, Debug)]
pub enum TrainEvent<'a> {
    /// After each step.
    Step {
        /// 0-based epoch, epochs in total.
        epoch: (usize, usize),
        /// Batches done in this epoch, batches per epoch.
        batch: (usize, usize),
        /// Mean loss per sample of this step.
        loss: f32,
        /// Samples per second since the (re)start.
        samples_per_s: f64,
        /// Estimated seconds to the end of the run.
        eta_s: f64,
    },
    /// After each epoch.
    Epoch(&'a EpochReport),
    /// A checkpoint was written.
    Checkpoint(&'a std::path::Path),
}

/// A training run: the model, its optimizer and its state.
#[derive(Debug)]
pub struct Trainer {
    /// The model being trained.
    pub model: FcnDol,
    opt: Adam,
    /// The run's state.
    pub state: TrainState,
    /// Stop once this many epochs are done, short of `options.epochs` (whose count the
    /// learning-rate schedule still spans); `None` runs them all. Not saved: a run
    /// resumed without it goes on to the end.
    pub stop_after: Option<usize>,
    /// Inference buffers of the simulated corrections.
    buffers: NetworkBuffers,
}

fn mix(seed: u64, a: u64, b: u64) -> u64 {
    // SplitMix64-style mixing of the indices into the seed.
    let mut z = seed ^ a.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ b.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Trainer {
    /// A new run from `model` (fresh or loaded with `--init`); errors unless the options are
    /// valid ([`TrainOptions::validate`]).
    pub fn new(model: FcnDol, options: TrainOptions) -> Result<Self> {
        options.validate()?;
        let opt = Adam::new(AdamConfig::adam(options.lr));
        let state = TrainState {
            options,
            epoch: 0,
            batch: 0,
            step: 0,
            epoch_loss: (0.0, 0),
            history: Vec::new(),
            adam_steps: Vec::new(),
        };
        Ok(Trainer { model, opt, state, stop_after: None, buffers: NetworkBuffers::default() })
    }

    /// Resumes the run saved at `path` (every option and counter of the checkpoint checked,
    /// [`load_checkpoint`]); `epochs` (if given) replaces the total, within
    /// 1..=[`MAX_EPOCHS`](super::MAX_EPOCHS).
    pub fn resume(path: &std::path::Path, epochs: Option<usize>) -> Result<Self> {
        let (model, adam, mut state) = load_checkpoint(path)?;
        if let Some(e) = epochs {
            state.options.epochs = e;
            state.options.validate()?;
        }
        let mut opt = Adam::new(AdamConfig::adam(state.options.lr));
        opt.set_state(adam.first, adam.second, adam.steps);
        state.options.checkpoint = Some(path.to_path_buf());
        Ok(Trainer { model, opt, state, stop_after: None, buffers: NetworkBuffers::default() })
    }

    /// The epoch's samples `(scene, instance)` in their shuffled order.
    fn epoch_order(&self, scenes: &[TrainScene], epoch: usize) -> Vec<(usize, u16)> {
        let o = &self.state.options;
        let mut order: Vec<(usize, u16)> = scenes
            .iter()
            .enumerate()
            .flat_map(|(i, s)| {
                s.graspable.iter().flat_map(move |&id| std::iter::repeat_n((i, id), o.seeds_per_instance))
            })
            .collect();
        order.shuffle(&mut StdRng::seed_from_u64(mix(o.seed, epoch as u64, u64::MAX)));
        order
    }

    /// One optimizer step on `items`; returns the mean loss per sample (`None` if no item
    /// had a visible instance after augmentation).
    fn step(
        &mut self,
        scenes: &[TrainScene],
        edges: &[Raster<u8>],
        items: &[(usize, u16)],
        rng: &mut StdRng,
    ) -> Result<Option<f32>> {
        let o = self.state.options.clone();
        let config = self.model.config().clone();
        let aug = Augment::random(rng);
        let (mut inputs, mut targets, mut n, mut size) = (Vec::new(), Vec::new(), 0usize, (0, 0));
        if uses_drafts(config.click) {
            let mut drafts: Vec<Draft> =
                items.iter().filter_map(|&(si, id)| draft(&scenes[si], id, &config, aug, rng)).collect();
            if drafts.is_empty() {
                return Ok(None);
            }
            self.simulate_corrections(&mut drafts, rng)?;
            let (cin, hw) = (config.in_channels(), drafts[0].size.0 * drafts[0].size.1);
            inputs.resize(drafts.len() * cin * hw, 0.0);
            let mut scratch = Vec::new();
            for (d, out) in drafts.iter().zip(inputs.chunks_exact_mut(cin * hw)) {
                d.encode(&mut scratch, out);
                d.targets(&mut targets);
            }
            n = drafts.len();
            size = drafts[0].size;
        } else {
            for &(si, id) in items {
                let scene = &scenes[si];
                let view = TrainScene {
                    depth: aug.apply(&scene.depth),
                    labels: aug.apply(&scene.labels),
                    graspable: scene.graspable.clone(),
                    intrinsics: None,
                };
                let Some(click) = random_click(&view, id, rng) else { continue };
                encode_sample(
                    &view,
                    &aug.apply(&edges[si]),
                    id,
                    click,
                    config.click,
                    &mut inputs,
                    &mut targets,
                );
                size = view.depth.size();
                n += 1;
            }
        }
        if n == 0 {
            return Ok(None);
        }
        let (w, h) = size;
        let input = Tensor::from_vec(&[n, config.in_channels(), h, w], inputs)?;
        let targets = Tensor::from_vec(&[n, 2, h, w], targets)?;
        let (contour_on, mask_on) = match o.phase {
            Phase::Contours => (1.0, 0.0),
            Phase::Dual => (1.0, 1.0),
            Phase::Mask => (0.0, 1.0),
        };
        let mut valid = vec![contour_on; 2 * n * w * h];
        for s in 0..n {
            let plane = (2 * s + 1) * w * h..(2 * s + 2) * w * h;
            if o.boundary_weight > 0.0 {
                let mask = &targets.data()[plane.clone()];
                boundary_weights(mask, (w, h), o.boundary_weight, &mut valid[plane.clone()]);
                valid[plane].iter_mut().for_each(|v| *v *= mask_on);
            } else {
                valid[plane].fill(mask_on);
            }
        }
        let valid = Tensor::from_vec(&[n, 2, h, w], valid)?;
        let (loss, mut grads) = {
            let mut tape = Tape::new(&self.model.store);
            let x = tape.input_ref(&input);
            let logits = self.model.forward(&mut tape, x)?;
            let lambdas = [o.lambda_contour, o.lambda_mask];
            let loss = weighted_logistic_channels(&mut tape, logits, &targets, &lambdas, Some(&valid))?;
            let value = tape.value(loss).data()[0];
            (value, tape.backward(loss)?)
        };
        if !loss.is_finite() {
            return Err(Error::invalid(
                "training",
                format!("loss became {loss} at step {}", self.state.step),
            ));
        }
        // The loss sums over pixels; clip against rare huge steps.
        clip_grad_norm(&mut grads, 1e4)?;
        self.opt.step(&mut self.model.store, &grads)?;
        Ok(Some(loss))
    }

    /// 0 to [`MAX_EXTRA_CLICKS`] corrections of every draft with the model (no tape).
    fn simulate_corrections(&mut self, drafts: &mut [Draft], rng: &mut StdRng) -> Result<()> {
        let rounds = rng.random_range(0..=MAX_EXTRA_CLICKS);
        let config = self.model.config().clone();
        let (w, h) = drafts[0].size;
        let (cin, hw) = (config.in_channels(), w * h);
        let mut scratch = Vec::new();
        for _ in 0..rounds {
            let mut input = Tensor::zeros(&[drafts.len(), cin, h, w]);
            for (d, out) in drafts.iter().zip(input.data_mut().chunks_exact_mut(cin * hw)) {
                d.encode(&mut scratch, out);
            }
            let logits = self.model.infer(&input, &mut self.buffers)?.data();
            for (b, d) in drafts.iter_mut().enumerate() {
                let prob: Vec<f32> =
                    logits[(2 * b + 1) * hw..(2 * b + 2) * hw].iter().map(|&l| sigmoid_f32(l)).collect();
                d.correct(&prob, rng);
            }
        }
        Ok(())
    }

    fn checkpoint(&self, on_event: &mut dyn FnMut(TrainEvent<'_>)) -> Result<()> {
        if let Some(path) = &self.state.options.checkpoint {
            save_checkpoint(path, &self.model, &self.opt, &self.state)?;
            on_event(TrainEvent::Checkpoint(path));
        }
        Ok(())
    }

    /// Trains up to `options.epochs` on `train`, validating on `val` after every epoch.
    pub fn run(
        &mut self,
        train: &[TrainScene],
        val: &[TrainScene],
        on_event: &mut dyn FnMut(TrainEvent<'_>),
    ) -> Result<()> {
        if train.iter().all(|s| s.graspable.is_empty()) {
            return Err(Error::invalid("training data", "no graspable instance in the training scenes"));
        }
        // The contour targets, once per scene (they commute with the augmentations); drafts
        // make theirs on the window they sample.
        let edges: Vec<Raster<u8>> = if uses_drafts(self.model.config().click) {
            Vec::new()
        } else {
            train.par_iter().map(|s| edge_map(&s.labels)).collect()
        };
        let started = Instant::now();
        let (mut samples_done, batch) = (0usize, self.state.options.batch);
        let epochs = self.state.options.epochs;
        while self.state.epoch < epochs.min(self.stop_after.unwrap_or(usize::MAX)) {
            let epoch = self.state.epoch;
            let order = self.epoch_order(train, epoch);
            let batches = order.len().div_ceil(batch);
            let epoch_start = Instant::now();
            while self.state.batch < batches {
                let b = self.state.batch;
                let mut rng = StdRng::seed_from_u64(mix(self.state.options.seed, epoch as u64, b as u64));
                let items = &order[b * batch..((b + 1) * batch).min(order.len())];
                self.opt.set_lr(self.state.options.lr_at(epoch, b, batches));
                if let Some(loss) = self.step(train, &edges, items, &mut rng)? {
                    self.state.epoch_loss.0 += loss as f64 * items.len() as f64;
                    self.state.epoch_loss.1 += items.len();
                    samples_done += items.len();
                    let rate = samples_done as f64 / started.elapsed().as_secs_f64().max(1e-9);
                    let left = samples_left(epochs, epoch, order.len(), batch, b + 1);
                    on_event(TrainEvent::Step {
                        epoch: (epoch, epochs),
                        batch: (b + 1, batches),
                        loss,
                        samples_per_s: rate,
                        eta_s: left as f64 / rate.max(1e-9),
                    });
                }
                self.state.batch += 1;
                self.state.step += 1;
                let every = self.state.options.checkpoint_every;
                if every > 0 && self.state.step % every == 0 && self.state.batch < batches {
                    self.checkpoint(on_event)?;
                }
            }
            let (sum, count) = self.state.epoch_loss;
            let validation = if val.is_empty() { None } else { Some(validate(&self.model, val)?) };
            let report = EpochReport {
                epoch: epoch + 1,
                train_loss: (sum / count.max(1) as f64) as f32,
                validation,
                seconds: epoch_start.elapsed().as_secs_f64(),
            };
            self.state.history.push(report);
            self.state.epoch += 1;
            self.state.batch = 0;
            self.state.epoch_loss = (0.0, 0);
            on_event(TrainEvent::Epoch(self.state.history.last().expect("just pushed")));
            self.checkpoint(on_event)?;
        }
        Ok(())
    }
}

/// Samples still to train in a run of `epochs` epochs of `len` samples each, in batches of
/// `batch`, once `batches_done` batches of epoch `epoch` are done (the last batch of an
/// epoch may be partial).
fn samples_left(epochs: usize, epoch: usize, len: usize, batch: usize, batches_done: usize) -> usize {
    let done = batches_done.saturating_mul(batch).min(len);
    epochs.saturating_sub(epoch + 1) * len + (len - done)
}

#[cfg(test)]
mod tests {
    #[test]
    fn samples_left_counts_a_partial_last_batch() {
        // 10 samples in batches of 4: batches of 4, 4 and 2.
        assert_eq!(super::samples_left(2, 0, 10, 4, 1), 16);
        assert_eq!(super::samples_left(2, 0, 10, 4, 3), 10);
        assert_eq!(super::samples_left(2, 1, 10, 4, 3), 0);
        // A batch larger than the epoch.
        assert_eq!(super::samples_left(1, 0, 3, 8, 1), 0);
    }

    use super::*;

    #[test]
    fn cosine_schedule_anneals_over_the_whole_run() {
        let o =
            TrainOptions { lr: 1e-2, epochs: 4, lr_schedule: LrScheduleKind::Cosine, ..Default::default() };
        assert_eq!(o.lr_at(0, 0, 10), 1e-2);
        // Half way through the run (epoch 2 of 4): the midpoint of lr and lr / 100.
        assert!((o.lr_at(2, 0, 10) - 0.5 * (1e-2 + 1e-4)).abs() < 1e-7);
        assert!(o.lr_at(3, 9, 10) < 2e-4 && o.lr_at(3, 9, 10) >= 1e-4);
        let constant = TrainOptions { lr_schedule: LrScheduleKind::Constant, ..o };
        assert_eq!(constant.lr_at(3, 9, 10), 1e-2);
        assert!("linear".parse::<LrScheduleKind>().is_err());
    }
}
