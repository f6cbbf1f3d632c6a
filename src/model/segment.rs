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

use super::encode::{
    centre_shift, encode_clicks, encode_input, is_valid_depth, resize_bilinear, to_working, translate,
};
use super::net::NetworkBuffers;
use super::phases::{add_resampled, click_in_phase, sample_phase, Phases};
use super::window::{depth_near, Window, SCALE_RANGE};
use super::{ClickEncoding, FcnDol, FcnDolConfig};
use crate::nn::ops::sigmoid_f32;
use crate::stereo::Intrinsics;
use crate::tensor::Tensor;
use crate::{Click, Error, Mask, Raster, Result};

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

/// The default largest zoom-in of a corrective query ([`Segmenter::set_zoom_in`]): on the
/// held-out multi-object scenes it took NoC@90 from 3.96 to 3.55 clicks and the instances
/// that never reach IoU 0.90 from 19 to 13 of 192, where 1.5 and 2 did less
/// (`docs/research-log.md`, 2026-12-22).
pub const DEFAULT_ZOOM_IN: f64 = 1.25;

/// The largest zoom-in a [`Segmenter`] accepts.
pub const MAX_ZOOM_IN: f64 = 4.0;

/// How much a zoomed window exceeds the box of the previous mask and the clicks (RITM's
/// expansion ratio).
pub const ZOOM_EXPANSION: f64 = 1.4;

/// The mirror images a [`Segmenter`] can average over: `(mirror x, mirror y)`. All keep the
/// working size, so every view runs in the same batch; the model was trained on all 8
/// symmetries of the square (`samples::Augment`).
const VIEWS: [(bool, bool); 4] = [(false, false), (true, false), (false, true), (true, true)];

/// The most images of one run: 4 views × 4 phases.
const MAX_BATCH_IMAGES: usize = VIEWS.len() * 4;

/// The working pixels of `config` and the floats of an input batch of `batch` images,
/// with checked arithmetic (an error names the sizes).
fn working_len(config: &FcnDolConfig, batch: usize) -> Result<(usize, usize)> {
    let hw = config.width.checked_mul(config.height);
    let floats = hw.and_then(|hw| hw.checked_mul(config.in_channels())?.checked_mul(batch));
    match (hw, floats) {
        (Some(hw), Some(floats)) => Ok((hw, floats)),
        _ => Err(Error::invalid(
            "fcn-dol config",
            format!(
                "a batch of {batch} at {}x{} with {} channels overflows",
                config.width,
                config.height,
                config.in_channels()
            ),
        )),
    }
}

/// Where the working grid lies on the input of the last run.
#[derive(Clone, Copy, Debug)]
enum Grid {
    /// The whole input resized to the working size ([`super::phases`]).
    Whole,
    /// A metric window ([`super::window`]).
    Metric(Window),
}

/// One segmentation request: the depth map, the clicks in order, and optionally the
/// previous mask and the objects already accepted.
#[derive(Clone, Copy, Debug)]
pub struct Query<'a> {
    /// Depth, metres for a metric model with a camera (any unit otherwise); invalid =
    /// non-finite or ≤ 0.
    pub depth: &'a Raster<f32>,
    /// The clicks in the order given: at least one positive; the first positive one
    /// anchors the object.
    pub clicks: &'a [Click],
    /// The previous mask (nonzero = inside), the depth's size.
    pub prev_mask: Option<&'a Raster<u8>>,
    /// The union of the objects already accepted (nonzero = taken), the depth's size:
    /// those pixels are never in the mask.
    pub exclude: Option<&'a Raster<u8>>,
}

impl<'a> Query<'a> {
    /// Clicks on a depth map, with no previous mask and nothing excluded.
    pub fn new(depth: &'a Raster<f32>, clicks: &'a [Click]) -> Self {
        Query { depth, clicks, prev_mask: None, exclude: None }
    }

    /// With the previous mask.
    pub fn with_prev_mask(self, mask: Option<&'a Raster<u8>>) -> Self {
        Query { prev_mask: mask, ..self }
    }

    /// With the accepted objects excluded.
    pub fn with_exclude(self, exclude: Option<&'a Raster<u8>>) -> Self {
        Query { exclude, ..self }
    }

    /// Errors unless the clicks, masks and depth fit together (module documentation).
    fn check(&self) -> Result<()> {
        let (w, h) = self.depth.size();
        if self.clicks.is_empty() {
            return Err(Error::invalid("clicks", "no click: give at least one positive click"));
        }
        if !self.clicks.iter().any(|c| c.positive) {
            return Err(Error::invalid("clicks", "only negative clicks: give at least one positive click"));
        }
        for c in self.clicks {
            if c.x >= w || c.y >= h {
                return Err(Error::invalid(
                    "click",
                    format!("({}, {}) is outside the {w}x{h} depth map", c.x, c.y),
                ));
            }
            let d = *self.depth.get(c.x, c.y);
            if c.positive && !is_valid_depth(d) {
                return Err(Error::invalid(
                    "click",
                    format!("({}, {}) is on invalid depth ({d}): click on a measured pixel", c.x, c.y),
                ));
            }
        }
        for (what, m) in [("previous mask", self.prev_mask), ("exclusion mask", self.exclude)] {
            if let Some(m) = m {
                if m.size() != (w, h) {
                    return Err(Error::invalid(
                        what,
                        format!("{}x{} but the depth map is {w}x{h}", m.width, m.height),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The result of [`Segmenter::segment_query`], borrowed from the segmenter's buffers.
#[derive(Clone, Copy, Debug)]
pub struct Segmentation<'s> {
    /// The mask (0/1), the input's size.
    pub mask: &'s Raster<u8>,
    /// The mask probability, the input's size.
    pub probability: &'s Raster<f32>,
    /// The contour probability, the input's size.
    pub contours: &'s Raster<f32>,
}

/// The settings of a [`Segmenter`], validated by [`SegmenterBuilder::build`].
#[derive(Clone, Debug)]
pub struct SegmenterBuilder {
    model: FcnDol,
    threshold: f32,
    views: usize,
    phases: Phases,
    camera: Option<Intrinsics>,
    zoom_in: f64,
}

impl SegmenterBuilder {
    /// The probability above which a pixel is in the mask, in (0, 1) (default
    /// [`DEFAULT_THRESHOLD`]).
    pub fn threshold(mut self, threshold: f32) -> Self {
        self.threshold = threshold;
        self
    }

    /// Test-time augmentation: average over `views` mirror images (1, the default; 2: and
    /// left-right; 4: and up-down, and both), one batch.
    pub fn views(mut self, views: usize) -> Self {
        self.views = views;
        self
    }

    /// How inputs larger than the working size are sampled ([`Phases`], default auto).
    pub fn phases(mut self, phases: Phases) -> Self {
        self.phases = phases;
        self
    }

    /// The camera's intrinsics, for a metric model ([`super::window`]); without them a
    /// metric model sees the whole image resized to its working size.
    pub fn camera(mut self, camera: Option<Intrinsics>) -> Self {
        self.camera = camera;
        self
    }

    /// The largest magnification of a corrective query's window ([`Segmenter::set_zoom_in`];
    /// default [`DEFAULT_ZOOM_IN`]), in [1, [`MAX_ZOOM_IN`]].
    pub fn zoom_in(mut self, zoom_in: f64) -> Self {
        self.zoom_in = zoom_in;
        self
    }

    /// The segmenter; errors on a threshold outside (0, 1), views other than 1, 2 or 4,
    /// invalid intrinsics, or buffers whose size overflows (checked arithmetic).
    pub fn build(self) -> Result<Segmenter> {
        if !(self.threshold > 0.0 && self.threshold < 1.0) {
            return Err(Error::invalid("threshold", format!("{} is not in (0, 1)", self.threshold)));
        }
        if ![1, 2, 4].contains(&self.views) {
            return Err(Error::invalid("views", format!("{} views: use 1, 2 or 4", self.views)));
        }
        if let Some(k) = &self.camera {
            k.validate()?;
        }
        working_len(self.model.config(), MAX_BATCH_IMAGES)?;
        let mut s = Segmenter::with_model(self.model);
        s.set_zoom_in(self.zoom_in)?;
        s.threshold = self.threshold;
        s.views = self.views;
        s.phases = self.phases;
        s.camera = self.camera;
        Ok(s)
    }
}

/// A model with every buffer inference needs. [`Segmenter::run`] runs on a worker of the
/// rayon pool (the calling thread if it is one).
#[derive(Debug)]
pub struct Segmenter {
    model: FcnDol,
    threshold: f32,
    views: usize,
    camera: Option<Intrinsics>,
    view_depth: Vec<f32>,
    view_mask: Vec<f32>,
    buffers: NetworkBuffers,
    work_depth: Vec<f32>,
    work_prev: Vec<u8>,
    work_exclude: Vec<u8>,
    view_prev: Vec<u8>,
    view_exclude: Vec<u8>,
    work_click_list: Vec<Click>,
    scratch: Vec<f32>,
    taps: Vec<Option<(u32, u32, f32)>>,
    input: Tensor,
    work_mask: Vec<f32>,
    work_contour: Vec<f32>,
    mask_prob: Raster<f32>,
    contour_prob: Raster<f32>,
    work_cut: Vec<f32>,
    cut_up: Raster<f32>,
    mask: Raster<u8>,
    exclude: Raster<u8>,
    has_exclude: bool,
    phases: Phases,
    zoom_in: f64,
    grid: Grid,
    /// The phase shifts of the last run.
    shifts: &'static [(i64, i64)],
    /// The working-resolution click of each phase of the last run.
    work_clicks: [(usize, usize); 4],
}

impl Segmenter {
    /// A segmenter with the default settings ([`Segmenter::builder`] sets others).
    pub fn new(model: FcnDol) -> Self {
        Self::with_model(model)
    }

    /// The settings of a segmenter of `model`, starting from the defaults.
    pub fn builder(model: FcnDol) -> SegmenterBuilder {
        SegmenterBuilder {
            model,
            threshold: DEFAULT_THRESHOLD,
            views: 1,
            phases: Phases::Auto,
            camera: None,
            zoom_in: DEFAULT_ZOOM_IN,
        }
    }

    /// The segmenter of `model` with its buffers sized for one view and phase. A model's
    /// configuration is validated ([`FcnDolConfig::validate`]), so [`working_len`] holds;
    /// were it not to, nothing is preallocated and [`Segmenter::run`] reports the error.
    fn with_model(model: FcnDol) -> Self {
        let c = model.config();
        let (hw, input) = match working_len(c, 1) {
            Ok((hw, _)) => (hw, Tensor::zeros(&[1, c.in_channels(), c.height, c.width])),
            Err(_) => (0, Tensor::default()),
        };
        Segmenter {
            model,
            threshold: DEFAULT_THRESHOLD,
            views: 1,
            camera: None,
            view_depth: Vec::with_capacity(hw),
            view_mask: vec![0.0; hw],
            buffers: NetworkBuffers::default(),
            work_depth: Vec::with_capacity(hw),
            work_prev: Vec::with_capacity(hw),
            work_exclude: Vec::with_capacity(hw),
            view_prev: Vec::with_capacity(hw),
            view_exclude: Vec::with_capacity(hw),
            work_click_list: Vec::with_capacity(64),
            scratch: Vec::with_capacity(hw),
            taps: Vec::new(),
            input,
            work_mask: vec![0.0; hw],
            work_contour: vec![0.0; hw],
            mask_prob: Raster::filled(0, 0, 0.0),
            contour_prob: Raster::filled(0, 0, 0.0),
            work_cut: vec![0.0; hw],
            cut_up: Raster::filled(0, 0, 0.0),
            mask: Raster::filled(0, 0, 0),
            exclude: Raster::filled(0, 0, 0),
            has_exclude: false,
            phases: Phases::Auto,
            zoom_in: DEFAULT_ZOOM_IN,
            grid: Grid::Whole,
            shifts: &[(0, 0)],
            work_clicks: [(0, 0); 4],
        }
    }

    /// The model.
    pub fn model(&self) -> &FcnDol {
        &self.model
    }

    /// The mask threshold.
    pub fn threshold(&self) -> f32 {
        self.threshold
    }

    /// Sets the mask threshold (in (0, 1), else an error).
    pub fn set_threshold(&mut self, threshold: f32) -> Result<()> {
        if !(threshold > 0.0 && threshold < 1.0) {
            return Err(Error::invalid("threshold", format!("{threshold} is not in (0, 1)")));
        }
        self.threshold = threshold;
        Ok(())
    }

    /// The camera's intrinsics, if set.
    pub fn camera(&self) -> Option<&Intrinsics> {
        self.camera.as_ref()
    }

    /// Sets (or clears) the camera's intrinsics ([`SegmenterBuilder::camera`]).
    pub fn set_camera(&mut self, camera: Option<Intrinsics>) -> Result<()> {
        if let Some(k) = &camera {
            k.validate()?;
        }
        self.camera = camera;
        Ok(())
    }

    /// Whether the last run used a metric window (a metric model with a camera).
    pub fn is_metric(&self) -> bool {
        self.model.config().pixel_mm > 0.0 && self.camera.is_some()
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

    /// Zoom-in for corrective queries of a metric model (after RITM's evaluation): a query
    /// with a previous mask and more than one click sees the window around the previous
    /// mask and the clicks, expanded by [`ZOOM_EXPANSION`], magnified until it fills the
    /// working grid but by at most `zoom_in` (1: always the metric window). Errors outside
    /// [1, [`MAX_ZOOM_IN`]].
    pub fn set_zoom_in(&mut self, zoom_in: f64) -> Result<()> {
        if !(1.0..=MAX_ZOOM_IN).contains(&zoom_in) {
            return Err(Error::invalid("zoom-in", format!("{zoom_in} is not in [1, {MAX_ZOOM_IN}]")));
        }
        self.zoom_in = zoom_in;
        Ok(())
    }

    /// The largest zoom-in ([`Segmenter::set_zoom_in`]).
    pub fn zoom_in(&self) -> f64 {
        self.zoom_in
    }

    /// The zoomed window of a corrective `query` on the metric window `win`
    /// ([`Segmenter::set_zoom_in`]), or `win` itself.
    fn zoomed(&self, query: &Query<'_>, win: Window) -> Window {
        let Some(prev) = query.prev_mask else { return win };
        if self.zoom_in <= 1.0 || query.clicks.len() < 2 {
            return win;
        }
        // An empty previous mask says nothing of the object's extent.
        let Some((mut x0, mut y0, mut x1, mut y1)) = bounding_box(prev) else { return win };
        for c in query.clicks.iter().filter(|c| c.positive) {
            (x0, y0, x1, y1) = (x0.min(c.x), y0.min(c.y), x1.max(c.x + 1), y1.max(c.y + 1));
        }
        let (bw, bh) = ((x1 - x0) as f64 * ZOOM_EXPANSION, (y1 - y0) as f64 * ZOOM_EXPANSION);
        let need = (bw / win.working.0 as f64).max(bh / win.working.1 as f64);
        let scale = need.clamp(win.scale / self.zoom_in, win.scale).max(SCALE_RANGE.0);
        let centre = (0.5 * (x0 + x1) as f64, 0.5 * (y0 + y1) as f64);
        let zoomed = Window::around(centre, scale, win.working, win.input);
        let anchor = query.clicks.iter().find(|c| c.positive).expect("checked").pixel();
        if zoomed.to_working(anchor, (0, 0)).is_some() {
            zoomed
        } else {
            win
        }
    }

    /// Segments the object of `query`: the mask (cut at the threshold), its probability
    /// and the contour probability, all the input's size. After the first call at a size
    /// it allocates nothing. Errors on an empty click list, no positive click, a click
    /// outside the map, a positive click on invalid depth, or masks of another size.
    pub fn segment_query(&mut self, query: &Query<'_>) -> Result<Segmentation<'_>> {
        query.check()?;
        on_pool(|| self.run_here(query))?;
        let mut mask = std::mem::replace(&mut self.mask, Raster::filled(0, 0, 0));
        self.cut(self.threshold, &mut mask);
        self.mask = mask;
        Ok(Segmentation { mask: &self.mask, probability: &self.mask_prob, contours: &self.contour_prob })
    }

    /// Runs the network for one positive click (a [`Click`] or a pixel `(x, y)`) on
    /// `depth`; afterwards [`Segmenter::mask_probability`] and
    /// [`Segmenter::contour_probability`] hold the maps at the input's size. Errors if the
    /// click is negative, outside the map or on invalid depth.
    pub fn run(&mut self, depth: &Raster<f32>, click: impl Into<Click>) -> Result<()> {
        let clicks = [click.into()];
        let query = Query::new(depth, &clicks);
        query.check()?;
        on_pool(|| self.run_here(&query))
    }

    /// [`Segmenter::run`] on the calling thread.
    fn run_here(&mut self, query: &Query<'_>) -> Result<()> {
        let depth = query.depth;
        let (w, h) = (depth.width, depth.height);
        let anchor = query.clicks.iter().find(|c| c.positive).expect("checked").pixel();
        let d = *depth.get(anchor.0, anchor.1);
        let config = self.model.config();
        let (cw, ch, encoding, pixel_mm) = (config.width, config.height, config.click, config.pixel_mm);
        self.grid = match (&self.camera, pixel_mm > 0.0) {
            (Some(camera), true) => {
                let z = depth_near(depth, anchor, &mut self.scratch).unwrap_or(d);
                let win = Window::metric(camera, (w, h), (cw, ch), anchor, z, pixel_mm, 1.0)?;
                Grid::Metric(self.zoomed(query, win))
            }
            _ => Grid::Whole,
        };
        let shifts = match self.grid {
            Grid::Whole => self.phases.shifts((w, h), (cw, ch)),
            Grid::Metric(win) => self.phases.shifts_at_scale(win.scale),
        };
        let (cin, views, phases) = (encoding.channels(), self.views, shifts.len());
        let batch = phases * views;
        let (hw, _) = working_len(config, batch)?;
        // In place: a zoomed query may run fewer phases than the one before it, and the
        // buffer keeps the capacity of the largest batch (every element is encoded below).
        self.input.resize_to(&[batch, cin, ch, cw]);
        self.shifts = shifts;
        self.has_exclude = query.exclude.is_some();
        if let Some(e) = query.exclude {
            if self.exclude.size() != e.size() {
                self.exclude = Raster::filled(w, h, 0);
            }
            self.exclude.data.copy_from_slice(&e.data);
        }
        for (p, &shift) in shifts.iter().enumerate() {
            let wc = match self.grid {
                Grid::Whole => {
                    // Phase (0, 0) samples as `resize_nearest` does; its click keeps `to_working`.
                    sample_phase(depth, (cw, ch), shift, &mut self.work_depth);
                    let at = |c: (usize, usize)| {
                        if shift == (0, 0) {
                            to_working(c, (w, h), (cw, ch))
                        } else {
                            click_in_phase(c, (w, h), (cw, ch), shift)
                        }
                    };
                    self.work_click_list.clear();
                    self.work_click_list.extend(query.clicks.iter().map(|c| {
                        let (x, y) = at(c.pixel());
                        Click { x, y, positive: c.positive }
                    }));
                    for (m, out) in
                        [(query.prev_mask, &mut self.work_prev), (query.exclude, &mut self.work_exclude)]
                    {
                        if let Some(m) = m {
                            sample_phase(m, (cw, ch), shift, out);
                        }
                    }
                    at(anchor)
                }
                Grid::Metric(win) => {
                    win.sample(depth, shift, f32::INFINITY, &mut self.work_depth);
                    self.work_click_list.clear();
                    self.work_click_list.extend(query.clicks.iter().filter_map(|c| {
                        let (x, y) = win.to_working_near(c.pixel(), shift)?;
                        Some(Click { x, y, positive: c.positive })
                    }));
                    for (m, out) in
                        [(query.prev_mask, &mut self.work_prev), (query.exclude, &mut self.work_exclude)]
                    {
                        if let Some(m) = m {
                            win.sample(m, shift, 0, out);
                        }
                    }
                    win.to_working_near(anchor, shift).ok_or_else(|| {
                        Error::invalid(
                            "click",
                            format!("({}, {}) is outside the model's window", anchor.0, anchor.1),
                        )
                    })?
                }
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
                if encoding == ClickEncoding::Clicks {
                    for c in self.work_click_list.iter_mut() {
                        let (x, y) = mirror_pixel(c.pixel(), (cw, ch), flip);
                        (c.x, c.y) = (x, y);
                    }
                    let prev = query.prev_mask.map(|_| {
                        mirror(&self.work_prev, (cw, ch), flip, &mut self.view_prev);
                        &self.view_prev[..]
                    });
                    let exclude = query.exclude.map(|_| {
                        mirror(&self.work_exclude, (cw, ch), flip, &mut self.view_exclude);
                        &self.view_exclude[..]
                    });
                    encode_clicks(
                        &self.view_depth,
                        (cw, ch),
                        &self.work_click_list,
                        prev,
                        exclude,
                        &mut self.scratch,
                        out,
                    );
                    // Back to the unmirrored clicks for the next view (each mirror is its own inverse).
                    for c in self.work_click_list.iter_mut() {
                        let (x, y) = mirror_pixel(c.pixel(), (cw, ch), flip);
                        (c.x, c.y) = (x, y);
                    }
                } else {
                    encode_input(&self.view_depth, (cw, ch), click, encoding, &mut self.scratch, out);
                }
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
                    ClickEncoding::Disk | ClickEncoding::Clicks => {
                        self.view_mask.copy_from_slice(mask_logits)
                    }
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
        resample(&self.work_mask, (cw, ch), self.grid, shifts, &mut self.mask_prob, &mut self.taps);
        resample(&self.work_contour, (cw, ch), self.grid, shifts, &mut self.contour_prob, &mut self.taps);
        if self.has_exclude {
            for (p, &e) in self.mask_prob.data.iter_mut().zip(&self.exclude.data) {
                if e != 0 {
                    *p = 0.0;
                }
            }
        }
        Ok(())
    }

    /// [`Segmenter::run`], then [`Segmenter::cut`] at the threshold into `mask`.
    pub fn segment_into(
        &mut self,
        depth: &Raster<f32>,
        click: impl Into<Click>,
        mask: &mut Raster<u8>,
    ) -> Result<()> {
        self.run(depth, click)?;
        self.cut(self.threshold, mask);
        Ok(())
    }

    /// The mask of the last run at `threshold`, into `mask` (resized to the input if
    /// needed), without running the network again: the working-resolution probability cut
    /// at `threshold`, resampled to the input size and cut at ½ (the module documentation
    /// says why); excluded pixels are never in it. Before any run the mask is empty.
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
        resample(
            &self.work_cut,
            (c.width, c.height),
            self.grid,
            self.shifts,
            &mut self.cut_up,
            &mut self.taps,
        );
        mask.data.iter_mut().zip(&self.cut_up.data).for_each(|(m, &v)| *m = u8::from(v >= 0.5));
        if self.has_exclude && self.exclude.size() == size {
            mask.data.iter_mut().zip(&self.exclude.data).for_each(|(m, &e)| *m &= u8::from(e == 0));
        }
    }

    /// The resampled 0/1 map of the last [`Segmenter::cut`] (before its cut at ½).
    pub fn cut_resampled(&self) -> &Raster<f32> {
        &self.cut_up
    }

    /// The mask (0/1, the input's size) of the object clicked at `click` (a positive
    /// [`Click`] or a pixel `(x, y)`).
    pub fn segment(&mut self, depth: &Raster<f32>, click: impl Into<Click>) -> Result<Mask> {
        let mut mask = Raster::filled(depth.width, depth.height, 0);
        self.segment_into(depth, click, &mut mask)?;
        Ok(mask)
    }

    /// The network input of the last run, `[phases × views, C, H, W]` (the working size):
    /// what an exported network ([`FcnDol::to_onnx`]) takes to reproduce it.
    pub fn network_input(&self) -> &Tensor {
        &self.input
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
fn resample(
    src: &[f32],
    (w, h): (usize, usize),
    grid: Grid,
    shifts: &[(i64, i64)],
    dst: &mut Raster<f32>,
    taps: &mut Vec<Option<(u32, u32, f32)>>,
) {
    if let Grid::Metric(win) = grid {
        dst.data.fill(0.0);
        let weight = 1.0 / shifts.len() as f32;
        for (plane, &shift) in src.chunks_exact(w * h).zip(shifts) {
            win.add_resampled(plane, shift, weight, dst, taps);
        }
        return;
    }
    if let [(0, 0)] = shifts {
        return resize_bilinear(&src[..w * h], (w, h), dst);
    }
    dst.data.fill(0.0);
    let weight = 1.0 / shifts.len() as f32;
    for (plane, &shift) in src.chunks_exact(w * h).zip(shifts) {
        add_resampled(plane, (w, h), shift, weight, dst);
    }
}

/// The box `(x0, y0, x1, y1)` (ends excluded) of the nonzero pixels of `mask`, if any.
fn bounding_box(mask: &Raster<u8>) -> Option<(usize, usize, usize, usize)> {
    let mut b: Option<(usize, usize, usize, usize)> = None;
    for (y, row) in mask.data.chunks_exact(mask.width.max(1)).enumerate() {
        if let (Some(a), Some(e)) = (row.iter().position(|&m| m != 0), row.iter().rposition(|&m| m != 0)) {
            let (x0, y0, x1, _) = b.unwrap_or((a, y, e + 1, y + 1));
            b = Some((x0.min(a), y0, x1.max(e + 1), y + 1));
        }
    }
    b
}

/// The pixel `p` of a `w × h` image under the mirrors `(x, y)` (each is its own inverse).
fn mirror_pixel(p: (usize, usize), (w, h): (usize, usize), (mx, my): (bool, bool)) -> (usize, usize) {
    (if mx { w - 1 - p.0 } else { p.0 }, if my { h - 1 - p.1 } else { p.1 })
}

/// `src` (`w × h`) under the mirrors `flip`, into `out`.
fn mirror<T: Copy>(src: &[T], (w, h): (usize, usize), flip: (bool, bool), out: &mut Vec<T>) {
    out.clear();
    out.extend((0..w * h).map(|i| {
        let (sx, sy) = mirror_pixel((i % w, i / w), (w, h), flip);
        src[sy * w + sx]
    }));
}

/// One-shot [`Segmenter::segment`] with the default threshold (builds the buffers each
/// call; keep a [`Segmenter`] for repeated clicks).
pub fn segment(model: &FcnDol, depth: &Raster<f32>, click: impl Into<Click>) -> Result<Mask> {
    Segmenter::new(model.clone()).segment(depth, click)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The window of the last run.
    fn window(seg: &Segmenter) -> Window {
        match seg.grid {
            Grid::Metric(w) => w,
            Grid::Whole => panic!("the shipped model with a camera runs on a metric window"),
        }
    }

    #[test]
    fn corrective_queries_zoom_in_around_the_previous_mask() {
        let (w, h) = (640, 480);
        let depth = Raster::filled(w, h, 1.0f32);
        let camera = Intrinsics::centred(w, h, 772.5);
        let mut prev = Raster::filled(w, h, 0u8);
        for y in 200..230 {
            for x in 300..340 {
                *prev.get_mut(x, y) = 1;
            }
        }
        let clicks = [Click::positive(320, 215), Click::negative(305, 205)];
        let mut seg =
            Segmenter::builder(FcnDol::shipped()).camera(Some(camera)).zoom_in(1.5).build().unwrap();
        // One click: the metric window (2.4 mm at 1 m with f = 772.5: 1.854 input pixels).
        seg.segment_query(&Query::new(&depth, &clicks[..1])).unwrap();
        let metric = window(&seg);
        assert!((metric.scale - 2.4e-3 * 772.5).abs() < 1e-6, "{}", metric.scale);
        // A correction with the previous mask: magnified by the most allowed (the box is
        // small), centred on the box, which it holds.
        seg.segment_query(&Query::new(&depth, &clicks).with_prev_mask(Some(&prev))).unwrap();
        let zoomed = window(&seg);
        assert!((zoomed.scale - metric.scale / 1.5).abs() < 1e-9, "{}", zoomed.scale);
        let extent = (320.0 * zoomed.scale, 256.0 * zoomed.scale);
        assert!((zoomed.origin.0 + extent.0 / 2.0 - 320.0).abs() < 1e-9, "{:?}", zoomed.origin);
        assert!((zoomed.origin.1 + extent.1 / 2.0 - 215.0).abs() < 1e-9, "{:?}", zoomed.origin);
        // Without a previous mask, or with zoom-in off, the window stays metric.
        seg.segment_query(&Query::new(&depth, &clicks)).unwrap();
        assert_eq!(window(&seg), metric);
        seg.set_zoom_in(1.0).unwrap();
        seg.segment_query(&Query::new(&depth, &clicks).with_prev_mask(Some(&prev))).unwrap();
        assert_eq!(window(&seg), metric);
        assert!(seg.set_zoom_in(0.5).is_err() && seg.set_zoom_in(MAX_ZOOM_IN + 1.0).is_err());
        // A previous mask as large as the image needs no magnification.
        seg.set_zoom_in(1.5).unwrap();
        let all = Raster::filled(w, h, 1u8);
        seg.segment_query(&Query::new(&depth, &clicks).with_prev_mask(Some(&all))).unwrap();
        assert_eq!(window(&seg).scale, metric.scale);
    }
}
