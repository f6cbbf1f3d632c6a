//! Inference: a click on a depth map → the clicked object's mask, with no tape and no
//! allocation after the first call at a given input size ([`Segmenter`]).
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

use super::encode::{
    centre_shift, encode_input, is_valid_depth, resize_bilinear, resize_nearest, to_working, translate,
};
use super::net::NetworkBuffers;
use super::{ClickEncoding, FcnDol};
use crate::nn::ops::sigmoid_f32;
use crate::tensor::Tensor;
use crate::{Error, Raster, Result};

/// The default mask threshold on the probability map (the paper's 0.8).
pub const DEFAULT_THRESHOLD: f32 = 0.8;

/// A model with every buffer inference needs.
#[derive(Debug)]
pub struct Segmenter {
    model: FcnDol,
    /// Probability above which a pixel is in the mask.
    pub threshold: f32,
    buffers: NetworkBuffers,
    work_depth: Vec<f32>,
    scratch: Vec<f32>,
    input: Tensor,
    work_mask: Vec<f32>,
    work_contour: Vec<f32>,
    mask_prob: Raster<f32>,
    contour_prob: Raster<f32>,
    work_cut: Vec<f32>,
    cut: Raster<f32>,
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
            buffers: NetworkBuffers::default(),
            work_depth: Vec::with_capacity(hw),
            scratch: Vec::with_capacity(hw),
            input,
            work_mask: vec![0.0; hw],
            work_contour: vec![0.0; hw],
            mask_prob: Raster::filled(0, 0, 0.0),
            contour_prob: Raster::filled(0, 0, 0.0),
            work_cut: vec![0.0; hw],
            cut: Raster::filled(0, 0, 0.0),
        }
    }

    /// The model.
    pub fn model(&self) -> &FcnDol {
        &self.model
    }

    /// Runs the network for a click at pixel `(x, y)` of `depth`; afterwards
    /// [`Segmenter::mask_probability`] and [`Segmenter::contour_probability`] hold the maps
    /// at the input's size. Errors if the click is outside the map or on invalid depth.
    pub fn run(&mut self, depth: &Raster<f32>, click: (usize, usize)) -> Result<()> {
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
        resize_nearest(depth, cw, ch, &mut self.work_depth);
        let wc = to_working(click, (w, h), (cw, ch));
        if !is_valid_depth(self.work_depth[wc.1 * cw + wc.0]) {
            // The nearest working pixel fell on a hole: use the click's own depth there.
            self.work_depth[wc.1 * cw + wc.0] = d;
        }
        encode_input(&self.work_depth, (cw, ch), wc, encoding, &mut self.scratch, self.input.data_mut());
        let logits = self.model.infer(&self.input, &mut self.buffers)?;
        let hw = cw * ch;
        for (o, &l) in self.work_contour.iter_mut().zip(&logits.data()[..hw]) {
            *o = sigmoid_f32(l);
        }
        let mask_logits = &logits.data()[hw..2 * hw];
        match encoding {
            ClickEncoding::Translated => {
                let (dx, dy) = centre_shift(wc, cw, ch);
                translate(mask_logits, cw, ch, (-dx, -dy), f32::NEG_INFINITY, &mut self.work_mask);
                self.work_mask.iter_mut().for_each(|v| *v = sigmoid_f32(*v));
            }
            ClickEncoding::Disk => {
                for (o, &l) in self.work_mask.iter_mut().zip(mask_logits) {
                    *o = sigmoid_f32(l);
                }
            }
        }
        for r in [&mut self.mask_prob, &mut self.contour_prob] {
            if r.size() != (w, h) {
                *r = Raster::filled(w, h, 0.0);
            }
        }
        resize_bilinear(&self.work_mask, (cw, ch), &mut self.mask_prob);
        resize_bilinear(&self.work_contour, (cw, ch), &mut self.contour_prob);
        Ok(())
    }

    /// [`Segmenter::run`], then the mask into `mask` (resized to the input if needed): the
    /// working-resolution probability cut at the threshold, resampled to the input size
    /// and cut at ½ (the module documentation says why).
    pub fn segment_into(
        &mut self,
        depth: &Raster<f32>,
        click: (usize, usize),
        mask: &mut Raster<u8>,
    ) -> Result<()> {
        self.run(depth, click)?;
        if mask.size() != self.mask_prob.size() {
            *mask = Raster::filled(depth.width, depth.height, 0);
        }
        let t = self.threshold;
        self.work_cut.iter_mut().zip(&self.work_mask).for_each(|(c, &p)| *c = if p >= t { 1.0 } else { 0.0 });
        if self.cut.size() != mask.size() {
            self.cut = Raster::filled(mask.width, mask.height, 0.0);
        }
        let c = self.model.config();
        resize_bilinear(&self.work_cut, (c.width, c.height), &mut self.cut);
        mask.data.iter_mut().zip(&self.cut.data).for_each(|(m, &v)| *m = u8::from(v >= 0.5));
        Ok(())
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
