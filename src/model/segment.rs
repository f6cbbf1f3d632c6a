//! Inference: a click on a depth map → the clicked object's mask, with no tape and no
//! allocation after the first call at a given input size ([`Segmenter`]; with
//! [`Segmenter::segment_into`], `tests/model_alloc.rs` counts zero allocations a click on
//! a pool worker, and at most one per 63 clicks from another thread).
//!
//! The depth map (any size, metres or any other unit: the normalisation is scale-free;
//! invalid = non-finite or ≤ 0) is resized to the model's working resolution, encoded
//! ([`super::encode`]), run through the network, and the sigmoid of both outputs is
//! resampled bilinearly back to the input size. For the translated encoding the mask is
//! first shifted back from the click-centred frame.
//!
//! The mask is cut at the threshold *at the working resolution*, where the network's
//! output lives (the paper binarizes its network's output at 0.8), and the binary mask is
//! then resampled bilinearly and cut at ½. Cutting the upsampled probability at 0.8
//! instead erodes every boundary: even a perfect 160×120 prediction would then average
//! IoU 0.884 on the held-out multi-object scenes, against 0.924 this way
//! (`examples/oracle_iou`).

use super::encode::{centre_shift, encode_input, is_valid_depth, resize_bilinear, to_working, translate};
use super::net::NetworkBuffers;
use super::phases::{add_resampled, click_in_phase, sample_phase, Phases};
use super::{ClickEncoding, FcnDol};
use crate::nn::ops::sigmoid_f32;
use crate::tensor::Tensor;
use crate::{Error, Raster, Result};

/// Runs `f` on a worker of the rayon pool (in place if this thread is one). The parallel
/// loops inside `f` then queue their tasks on that worker's own deque, which stops
/// allocating once grown, rather than on the pool's shared queue, which takes a new block
/// of memory every 63 tasks queued from outside: a click queues about 60.
fn on_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    if rayon::current_thread_index().is_some() {
        f()
    } else {
        rayon::join(f, || ()).0
    }
}

/// The default mask threshold on the probability map (the paper's 0.8).
pub const DEFAULT_THRESHOLD: f32 = 0.8;

/// The mirror images a [`Segmenter`] can average over: `(mirror x, mirror y)`. All keep the
/// working size, so every view runs in the same batch; the model was trained on all 8
/// symmetries of the square (`samples::Augment`).
const VIEWS: [(bool, bool); 4] = [(false, false), (true, false), (false, true), (true, true)];

/// A model with every buffer inference needs. [`Segmenter::run`] runs on a worker of the
/// rayon pool (the calling thread if it is one).
#[derive(Debug)]
pub struct Segmenter {
    model: FcnDol,
    /// Probability above which a pixel is in the mask.
    pub threshold: f32,
    views: usize,
    view_depth: Vec<f32>,
    view_mask: Vec<f32>,
    buffers: NetworkBuffers,
    work_depth: Vec<f32>,
    scratch: Vec<f32>,
    input: Tensor,
    work_mask: Vec<f32>,
    work_contour: Vec<f32>,
    mask_prob: Raster<f32>,
    contour_prob: Raster<f32>,
    work_cut: Vec<f32>,
    cut_up: Raster<f32>,
    phases: Phases,
    /// The phase shifts of the last run.
    shifts: &'static [(i64, i64)],
    /// The working-resolution click of each phase of the last run.
    work_clicks: [(usize, usize); 4],
}

impl Segmenter {
    /// A segmenter with the [`DEFAULT_THRESHOLD`].
    pub fn new(model: FcnDol) -> Self {
        let c = model.config();
        let hw = c.width * c.height;
        let input = Tensor::zeros(&[1, c.in_channels(), c.height, c.width]);
        Segmenter {
            model,
            threshold: DEFAULT_THRESHOLD,
            views: 1,
            view_depth: Vec::with_capacity(hw),
            view_mask: vec![0.0; hw],
            buffers: NetworkBuffers::default(),
            work_depth: Vec::with_capacity(hw),
            scratch: Vec::with_capacity(hw),
            input,
            work_mask: vec![0.0; hw],
            work_contour: vec![0.0; hw],
            mask_prob: Raster::filled(0, 0, 0.0),
            contour_prob: Raster::filled(0, 0, 0.0),
            work_cut: vec![0.0; hw],
            cut_up: Raster::filled(0, 0, 0.0),
            phases: Phases::Auto,
            shifts: &[(0, 0)],
            work_clicks: [(0, 0); 4],
        }
    }

    /// The model.
    pub fn model(&self) -> &FcnDol {
        &self.model
    }

    /// Test-time augmentation: average the probabilities over `views` mirror images of the
    /// input (1: none, the default; 2: and left-right; 4: and up-down, and both). All views
    /// run as one batch, so the latency grows by less than the factor. Errors unless
    /// `views` is 1, 2 or 4.
    pub fn set_views(&mut self, views: usize) -> Result<()> {
        if ![1, 2, 4].contains(&views) {
            return Err(Error::invalid("views", format!("{views} views: use 1, 2 or 4")));
        }
        self.views = views;
        Ok(())
    }

    /// The number of views averaged ([`Segmenter::set_views`]).
    pub fn views(&self) -> usize {
        self.views
    }

    /// How inputs larger than the working size are sampled ([`Phases`]; default
    /// [`Phases::Auto`]). The batch is phases × views.
    pub fn set_phases(&mut self, phases: Phases) {
        self.phases = phases;
    }

    /// The phase setting ([`Segmenter::set_phases`]).
    pub fn phases(&self) -> Phases {
        self.phases
    }

    /// Runs the network for a click at pixel `(x, y)` of `depth`; afterwards
    /// [`Segmenter::mask_probability`] and [`Segmenter::contour_probability`] hold the maps
    /// at the input's size. Errors if the click is outside the map or on invalid depth.
    pub fn run(&mut self, depth: &Raster<f32>, click: (usize, usize)) -> Result<()> {
        on_pool(|| self.run_here(depth, click))
    }

    /// [`Segmenter::run`] on the calling thread.
    fn run_here(&mut self, depth: &Raster<f32>, click: (usize, usize)) -> Result<()> {
        let (w, h) = (depth.width, depth.height);
        if click.0 >= w || click.1 >= h {
            return Err(Error::invalid(
                "click",
                format!("({}, {}) is outside the {w}x{h} depth map", click.0, click.1),
            ));
        }
        let d = *depth.get(click.0, click.1);
        if !is_valid_depth(d) {
            return Err(Error::invalid(
                "click",
                format!("({}, {}) is on invalid depth ({d}): click on a measured pixel", click.0, click.1),
            ));
        }
        let config = self.model.config();
        let (cw, ch, encoding) = (config.width, config.height, config.click);
        let shifts = self.phases.shifts((w, h), (cw, ch));
        let (hw, cin, views, phases) = (cw * ch, encoding.channels(), self.views, shifts.len());
        let batch = phases * views;
        if self.input.shape() != [batch, cin, ch, cw] {
            self.input = Tensor::zeros(&[batch, cin, ch, cw]);
        }
        self.shifts = shifts;
        for (p, &shift) in shifts.iter().enumerate() {
            // Phase (0, 0) samples as `resize_nearest` does; its click keeps `to_working`.
            sample_phase(depth, (cw, ch), shift, &mut self.work_depth);
            let wc = if shift == (0, 0) {
                to_working(click, (w, h), (cw, ch))
            } else {
                click_in_phase(click, (w, h), (cw, ch), shift)
            };
            if !is_valid_depth(self.work_depth[wc.1 * cw + wc.0]) {
                // The nearest working pixel fell on a hole: use the click's own depth there.
                self.work_depth[wc.1 * cw + wc.0] = d;
            }
            self.work_clicks[p] = wc;
            for (v, &flip) in VIEWS[..views].iter().enumerate() {
                mirror(&self.work_depth, (cw, ch), flip, &mut self.view_depth);
                let click = mirror_pixel(wc, (cw, ch), flip);
                let b = p * views + v;
                let out = &mut self.input.data_mut()[b * cin * hw..(b + 1) * cin * hw];
                encode_input(&self.view_depth, (cw, ch), click, encoding, &mut self.scratch, out);
            }
        }
        let logits = self.model.infer(&self.input, &mut self.buffers)?.data();
        self.work_contour.clear();
        self.work_contour.resize(phases * hw, 0.0);
        self.work_mask.clear();
        self.work_mask.resize(phases * hw, 0.0);
        let weight = 1.0 / views as f32;
        for p in 0..phases {
            let work_contour = &mut self.work_contour[p * hw..(p + 1) * hw];
            let work_mask = &mut self.work_mask[p * hw..(p + 1) * hw];
            for (v, &flip) in VIEWS[..views].iter().enumerate() {
                let b = p * views + v;
                let contour = &logits[2 * b * hw..(2 * b + 1) * hw];
                let mask_logits = &logits[(2 * b + 1) * hw..(2 * b + 2) * hw];
                let click = mirror_pixel(self.work_clicks[p], (cw, ch), flip);
                match encoding {
                    ClickEncoding::Translated => {
                        let (dx, dy) = centre_shift(click, cw, ch);
                        translate(mask_logits, cw, ch, (-dx, -dy), f32::NEG_INFINITY, &mut self.view_mask);
                    }
                    ClickEncoding::Disk => self.view_mask.copy_from_slice(mask_logits),
                }
                for y in 0..ch {
                    for x in 0..cw {
                        let (sx, sy) = mirror_pixel((x, y), (cw, ch), flip);
                        let i = y * cw + x;
                        let j = sy * cw + sx;
                        work_contour[i] += weight * sigmoid_f32(contour[j]);
                        work_mask[i] += weight * sigmoid_f32(self.view_mask[j]);
                    }
                }
            }
        }
        for r in [&mut self.mask_prob, &mut self.contour_prob] {
            if r.size() != (w, h) {
                *r = Raster::filled(w, h, 0.0);
            }
        }
        resample(&self.work_mask, (cw, ch), shifts, &mut self.mask_prob);
        resample(&self.work_contour, (cw, ch), shifts, &mut self.contour_prob);
        Ok(())
    }

    /// [`Segmenter::run`], then [`Segmenter::cut`] at the threshold into `mask`.
    pub fn segment_into(
        &mut self,
        depth: &Raster<f32>,
        click: (usize, usize),
        mask: &mut Raster<u8>,
    ) -> Result<()> {
        self.run(depth, click)?;
        self.cut(self.threshold, mask);
        Ok(())
    }

    /// The mask of the last [`Segmenter::run`] at `threshold`, into `mask` (resized to the
    /// input if needed), without running the network again: the working-resolution
    /// probability cut at `threshold`, resampled to the input size and cut at ½ (the module
    /// documentation says why). Before any run the mask is empty.
    pub fn cut(&mut self, threshold: f32, mask: &mut Raster<u8>) {
        let size = self.mask_prob.size();
        if mask.size() != size {
            *mask = Raster::filled(size.0, size.1, 0);
        }
        self.work_cut.clear();
        self.work_cut.extend(self.work_mask.iter().map(|&p| if p >= threshold { 1.0 } else { 0.0 }));
        if self.cut_up.size() != size {
            self.cut_up = Raster::filled(size.0, size.1, 0.0);
        }
        let c = self.model.config();
        resample(&self.work_cut, (c.width, c.height), self.shifts, &mut self.cut_up);
        mask.data.iter_mut().zip(&self.cut_up.data).for_each(|(m, &v)| *m = u8::from(v >= 0.5));
    }

    /// The resampled 0/1 map of the last [`Segmenter::cut`] (before its cut at ½).
    pub fn cut_resampled(&self) -> &Raster<f32> {
        &self.cut_up
    }

    /// The mask (0/1, the input's size) of the object clicked at `click`.
    pub fn segment(&mut self, depth: &Raster<f32>, click: (usize, usize)) -> Result<Raster<u8>> {
        let mut mask = Raster::filled(depth.width, depth.height, 0);
        self.segment_into(depth, click, &mut mask)?;
        Ok(mask)
    }

    /// The mask probability of the last run, at the input's size.
    pub fn mask_probability(&self) -> &Raster<f32> {
        &self.mask_prob
    }

    /// The contour probability of the last run, at the input's size.
    pub fn contour_probability(&self) -> &Raster<f32> {
        &self.contour_prob
    }
}

/// The average over the phases `shifts` of the planes `src` (one `w × h` plane per
/// phase) resampled to `dst`'s size; one phase is [`resize_bilinear`] exactly.
fn resample(src: &[f32], (w, h): (usize, usize), shifts: &[(i64, i64)], dst: &mut Raster<f32>) {
    if let [(0, 0)] = shifts {
        return resize_bilinear(&src[..w * h], (w, h), dst);
    }
    dst.data.fill(0.0);
    let weight = 1.0 / shifts.len() as f32;
    for (plane, &shift) in src.chunks_exact(w * h).zip(shifts) {
        add_resampled(plane, (w, h), shift, weight, dst);
    }
}

/// The pixel `p` of a `w × h` image under the mirrors `(x, y)` (each is its own inverse).
fn mirror_pixel(p: (usize, usize), (w, h): (usize, usize), (mx, my): (bool, bool)) -> (usize, usize) {
    (if mx { w - 1 - p.0 } else { p.0 }, if my { h - 1 - p.1 } else { p.1 })
}

/// `src` (`w × h`) under the mirrors `flip`, into `out`.
fn mirror(src: &[f32], (w, h): (usize, usize), flip: (bool, bool), out: &mut Vec<f32>) {
    out.clear();
    out.extend((0..w * h).map(|i| {
        let (sx, sy) = mirror_pixel((i % w, i / w), (w, h), flip);
        src[sy * w + sx]
    }));
}

/// One-shot [`Segmenter::segment`] with the default threshold (builds the buffers each
/// call; keep a [`Segmenter`] for repeated clicks).
pub fn segment(model: &FcnDol, depth: &Raster<f32>, click: (usize, usize)) -> Result<Raster<u8>> {
    Segmenter::new(model.clone()).segment(depth, click)
}

/// A depth map from 16-bit codes (0 = invalid) as [`Segmenter`] takes it (units do not
/// matter to the model).
pub fn depth_from_codes(codes: &Raster<u16>) -> Raster<f32> {
    codes.map(|&c| if c == 0 { f32::INFINITY } else { c as f32 })
}
