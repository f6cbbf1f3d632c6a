//! Training samples: scenes at the working resolution, the paper's augmentation (4
//! rotations × mirror), and the encoding of one click into an input and its targets.

use super::encode::is_valid_depth;
use super::encode::{centre_shift, encode_input, resize_nearest, translate};
use super::{ClickEncoding, FcnDolConfig};
use crate::data::distance::{squared_distances_in, Window};
use crate::data::seeds::{distance_transform, random_interior_pixel};
use crate::stereo::Intrinsics;
use crate::{Error, Raster, Result};
use rand::Rng;

/// A scene resized to the working resolution: depth (invalid = non-finite or ≤ 0), labels
/// (0 = no object) and the graspable instance ids.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainScene {
    /// Depth, `width × height`.
    pub depth: Raster<f32>,
    /// Instance labels, same size.
    pub labels: Raster<u16>,
    /// The ids of the graspable instances (the only masks trained and scored).
    pub graspable: Vec<u16>,
    /// The camera, for a scene kept at its own size (metric models and evaluation);
    /// `None` for a scene resized to a working size.
    pub intrinsics: Option<Intrinsics>,
}

impl TrainScene {
    /// Resizes `depth` and `labels` (same size) to the working size of `config`.
    pub fn new(
        depth: &Raster<f32>,
        labels: &Raster<u16>,
        graspable: Vec<u16>,
        config: &FcnDolConfig,
    ) -> Result<Self> {
        if depth.size() != labels.size() || depth.width == 0 || depth.height == 0 {
            return Err(Error::shape(
                "train scene",
                format!(
                    "depth {:?} and labels {:?} must be the same non-empty size",
                    depth.size(),
                    labels.size()
                ),
            ));
        }
        let (w, h) = (config.width, config.height);
        let (mut d, mut l) = (Vec::new(), Vec::new());
        resize_nearest(depth, w, h, &mut d);
        resize_nearest(labels, w, h, &mut l);
        Ok(TrainScene {
            depth: Raster { width: w, height: h, data: d },
            labels: Raster { width: w, height: h, data: l },
            graspable,
            intrinsics: None,
        })
    }

    /// From a scene folder as [`crate::data::read_scene`] returns it (SGM depth, the
    /// graspable objects of `scene.json`): resized to the working size, or kept at its
    /// own size with its camera for a metric model.
    pub fn from_scene(scene: &crate::data::Scene, config: &FcnDolConfig) -> Result<Self> {
        if config.pixel_mm > 0.0 {
            return Ok(Self::at_input_size(scene));
        }
        let graspable = scene.meta.graspable().map(|o| o.id).collect();
        Self::new(&scene.depth_m(), &scene.labels, graspable, config)
    }

    /// A scene folder at its own size, with its camera (for evaluation and the demo).
    pub fn at_input_size(scene: &crate::data::Scene) -> Self {
        let graspable = scene.meta.graspable().map(|o| o.id).collect();
        TrainScene {
            depth: scene.depth_m(),
            labels: scene.labels.clone(),
            graspable,
            intrinsics: Some(scene.meta.intrinsics),
        }
    }

    /// The mask (0/1) of instance `id`.
    pub fn mask(&self, id: u16) -> Raster<u8> {
        self.labels.map(|&l| u8::from(l == id))
    }

    /// The pixels of instance `id` with valid depth (where a click is accepted).
    pub fn clickable(&self, id: u16) -> Raster<u8> {
        let data = self
            .labels
            .data
            .iter()
            .zip(&self.depth.data)
            .map(|(&l, &d)| u8::from(l == id && is_valid_depth(d)))
            .collect();
        Raster { width: self.labels.width, height: self.labels.height, data }
    }

    /// For every graspable instance still visible at this size, its most interior pixel
    /// (largest distance to the outside of its mask) among those with valid depth.
    pub fn interior_clicks(&self) -> Vec<(u16, (usize, usize))> {
        self.graspable
            .iter()
            .filter_map(|&id| {
                let dt = distance_transform(&self.mask(id));
                let clickable = self.clickable(id);
                let best = (0..dt.data.len())
                    .filter(|&i| clickable.data[i] != 0)
                    .max_by(|&a, &b| dt.data[a].total_cmp(&dt.data[b]).then(b.cmp(&a)))?;
                Some((id, (best % dt.width, best / dt.width)))
            })
            .collect()
    }
}

/// One of the 8 augmentations: `rotation` quarter turns (counter-clockwise) after an
/// optional horizontal mirror.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Augment {
    /// Mirror left-right first.
    pub mirror: bool,
    /// Quarter turns, 0..4.
    pub rotation: u8,
}

impl Augment {
    /// A uniformly random augmentation.
    pub fn random(rng: &mut impl Rng) -> Self {
        Augment { mirror: rng.random::<bool>(), rotation: rng.random_range(0..4u8) }
    }

    /// Where pixel `p` of a `size` raster lands in [`Augment::apply`]'s result.
    pub fn apply_pixel(self, p: (usize, usize), size: (usize, usize)) -> (usize, usize) {
        let (mut x, mut y) = p;
        let (mut w, mut h) = size;
        if self.mirror {
            x = w - 1 - x;
        }
        for _ in 0..self.rotation {
            // Counter-clockwise: old (x, y) goes to new (y, W − 1 − x); new size H × W.
            (x, y) = (y, w - 1 - x);
            (w, h) = (h, w);
        }
        (x, y)
    }

    /// The augmented raster (a quarter turn swaps width and height).
    pub fn apply<T: Copy>(self, src: &Raster<T>) -> Raster<T> {
        let (w, h) = src.size();
        let mut out = src.clone();
        if self.mirror {
            for y in 0..h {
                out.data[y * w..(y + 1) * w].reverse();
            }
        }
        for _ in 0..self.rotation {
            let (cw, chh) = out.size();
            // Counter-clockwise: new (x, y) = old (W − 1 − y, x); new size H × W.
            let data = (0..cw * chh).map(|i| out.data[(i % chh) * cw + (cw - 1 - i / chh)]).collect();
            out = Raster { width: chh, height: cw, data };
        }
        out
    }
}

/// The input `[C, H, W]` and targets `[2, H, W]` (contours, mask) of one click, appended to
/// `inputs` and `targets`; `edges` is the contour map of `scene.labels`
/// ([`crate::data::edge_map`], which commutes with every [`Augment`], so the trainer
/// computes it once per scene). For the translated encoding the mask target is
/// click-centred.
pub fn encode_sample(
    scene: &TrainScene,
    edges: &Raster<u8>,
    id: u16,
    click: (usize, usize),
    encoding: ClickEncoding,
    inputs: &mut Vec<f32>,
    targets: &mut Vec<f32>,
) {
    let (w, h) = scene.depth.size();
    let hw = w * h;
    let channels = encoding.channels();
    let start = inputs.len();
    inputs.resize(start + channels * hw, 0.0);
    encode_input(&scene.depth.data, (w, h), click, encoding, &mut Vec::new(), &mut inputs[start..]);
    debug_assert_eq!(edges.size(), (w, h));
    targets.extend(edges.data.iter().map(|&e| f32::from(e)));
    let mask: Vec<f32> = scene.labels.data.iter().map(|&l| f32::from(u8::from(l == id))).collect();
    match encoding {
        ClickEncoding::Translated => {
            let start = targets.len();
            targets.resize(start + hw, 0.0);
            translate(&mask, w, h, centre_shift(click, w, h), 0.0, &mut targets[start..]);
        }
        ClickEncoding::Disk | ClickEncoding::Clicks => targets.extend(mask),
    }
}

/// The spread, in pixels of the working resolution, of [`boundary_weights`].
pub const BOUNDARY_SIGMA: f32 = 2.0;

/// Border weights of a mask target (`w × h`, 1 inside): `1 + w0 · exp(−(d − 1)² / 2σ²)`
/// into `out`, `d` the distance from the pixel to the nearest pixel on the other side of
/// the boundary (1 next to it, on either side) and σ = [`BOUNDARY_SIGMA`]. The image border
/// is no boundary; a frame [`FRAME_PX`] outside it is, for every pixel (a leftover of the
/// first version, which padded the image that far; it moves weights near the border by
/// about 1e-6, and keeping it lets the shipped weights reproduce bit for bit). After the
/// border weights of U-Net (Ronneberger et al., 2015): most of a mask's wrong pixels lie
/// within 1.5 px of the true boundary (`docs/research-log.md`, finding 11). Weighting a pixel's
/// two terms alike leaves its calibrated probability where it was.
pub fn boundary_weights(mask: &[f32], (w, h): (usize, usize), w0: f32, out: &mut [f32]) {
    let inside = |i: usize| mask[i] > 0.5;
    let weight = |d2: f64| {
        let d = d2.sqrt() as f32;
        1.0 + w0 * (-(d - 1.0).powi(2) / (2.0 * BOUNDARY_SIGMA * BOUNDARY_SIGMA)).exp()
    };
    let frame = |i: usize| {
        let (x, y) = (i % w, i / w);
        x.min(w - 1 - x).min(y).min(h - 1 - y) + FRAME_PX
    };
    // Beyond `reach` from the other side the weight rounds to exactly 1 in f32.
    let reach = weight_reach(w0, (w, h));
    for (i, o) in out.iter_mut().enumerate() {
        let f = frame(i);
        *o = if f <= reach { weight((f * f) as f64) } else { 1.0 };
    }
    let Some(bbox) = Window::bounding(inside, (w, h)) else { return };
    // Inside pixels: the nearest outside pixel is within one pixel of the mask's box.
    // Outside pixels: the nearest inside pixel is in the box, and the others are farther
    // than `reach` from every inside pixel.
    for (side, window) in [(true, bbox.grown(1, (w, h))), (false, bbox.grown(reach, (w, h)))] {
        let d2 = squared_distances_in(window, w, |i| inside(i) != side, false);
        let ww = window.size().0;
        for (k, d2) in d2.into_iter().enumerate() {
            let i = (window.y0 + k / ww) * w + window.x0 + k % ww;
            if inside(i) == side {
                let f = frame(i);
                out[i] = weight(d2.unwrap_or(f64::INFINITY).min((f * f) as f64));
            }
        }
    }
}

/// How far outside the image [`boundary_weights`] puts its frame.
pub const FRAME_PX: usize = 12;

/// How far (pixels) from a mask the weights of [`boundary_weights`] can differ from 1 in
/// `f32`: beyond it `|w0| · exp(−(d − 1)² / 2σ²)` is below a quarter of 1's ulp. The whole
/// image for a weight that is not finite.
fn weight_reach(w0: f32, (w, h): (usize, usize)) -> usize {
    let tiny = (f32::EPSILON as f64) / 4.0;
    let w0 = w0.abs() as f64;
    if !w0.is_finite() {
        return w + h;
    }
    if w0 <= tiny {
        return 0;
    }
    let sigma = BOUNDARY_SIGMA as f64;
    (sigma * (2.0 * (w0 / tiny).ln()).sqrt()).ceil() as usize + 2
}

/// A random training click on instance `id`: an interior pixel at least 2 px from its
/// border when it has one, with valid depth (`None` if there is no such pixel at this size).
pub fn random_click(scene: &TrainScene, id: u16, rng: &mut impl Rng) -> Option<(usize, usize)> {
    random_interior_pixel(&scene.clickable(id), 2.0, rng)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::edge_map;
    use rand::SeedableRng;

    #[test]
    fn border_weights_peak_on_both_sides_of_the_boundary() {
        // A 4×4 square in a 12×12 image.
        let (w, h) = (12, 12);
        let mask: Vec<f32> = (0..w * h)
            .map(|i| f32::from(u8::from((4..8).contains(&(i % w)) && (4..8).contains(&(i / w)))))
            .collect();
        let mut out = vec![0.0; w * h];
        boundary_weights(&mask, (w, h), 5.0, &mut out);
        // Next to the boundary, inside (4, 5) and outside (3, 5): the full 1 + w0.
        assert_eq!(out[5 * w + 4], 6.0);
        assert_eq!(out[5 * w + 3], 6.0);
        // Two pixels out (1, 5): d = 3, so 1 + 5 e^(−4/8).
        assert!((out[5 * w + 1] - (1.0 + 5.0 * (-0.5f32).exp())).abs() < 1e-5);
        // The image corner: d = 4√2 to the square's corner (the transform is exact), the
        // image border being no boundary.
        let d = 4.0 * 2f32.sqrt();
        assert!((out[0] - (1.0 + 5.0 * (-(d - 1.0).powi(2) / 8.0).exp())).abs() < 1e-4, "{}", out[0]);
        // A mask running off the image: at (0, 6) it is 6 px from its only boundary.
        let half: Vec<f32> = (0..w * h).map(|i| f32::from(u8::from(i % w < 6))).collect();
        boundary_weights(&half, (w, h), 5.0, &mut out);
        assert!((out[6 * w] - (1.0 + 5.0 * (-25.0f32 / 8.0).exp())).abs() < 1e-5, "{}", out[6 * w]);
        assert_eq!((out[6 * w + 5], out[6 * w + 6]), (6.0, 6.0));
        // No weight: every pixel 1.
        boundary_weights(&mask, (w, h), 0.0, &mut out);
        assert!(out.iter().all(|&v| v == 1.0));
    }

    /// [`boundary_weights`] by its definition: every pixel's distance to every pixel of the
    /// other side and to the frame, scanned.
    fn brute_weights(mask: &[f32], (w, h): (usize, usize), w0: f32) -> Vec<f32> {
        (0..w * h)
            .map(|i| {
                let side = mask[i] > 0.5;
                let (x, y) = ((i % w) as f64, (i / w) as f64);
                // The frame's four sides, FRAME_PX outside the image.
                let f = FRAME_PX as f64;
                let frame = [x + f, w as f64 - 1.0 - x + f, y + f, h as f64 - 1.0 - y + f].map(|v| v * v);
                let d2 = (0..w * h)
                    .filter(|&j| (mask[j] > 0.5) != side)
                    .map(|j| ((j % w) as f64 - x).powi(2) + ((j / w) as f64 - y).powi(2))
                    .chain(frame)
                    .min_by(f64::total_cmp)
                    .expect("the frame is there");
                let d = d2.sqrt() as f32;
                1.0 + w0 * (-(d - 1.0).powi(2) / (2.0 * BOUNDARY_SIGMA * BOUNDARY_SIGMA)).exp()
            })
            .collect()
    }

    proptest::proptest! {
        #[test]
        fn border_weights_equal_their_definition_bit_for_bit(
            w in 1usize..48, h in 1usize..40, cx in 0usize..48, cy in 0usize..40,
            rx in 0usize..9, ry in 0usize..9, holes in proptest::collection::vec(0usize..1920, 0..6),
            w0 in proptest::sample::select(vec![0.0f32, 0.5, 5.0, 1e3, 1e6, -2.0]),
        ) {
            // A box (clipped to the image) with a few holes and specks.
            let mut mask: Vec<f32> = (0..w * h)
                .map(|i| f32::from(u8::from((i % w).abs_diff(cx) <= rx && (i / w).abs_diff(cy) <= ry)))
                .collect();
            for &k in &holes {
                mask[k % (w * h)] = 1.0 - mask[k % (w * h)];
            }
            let mut out = vec![0.0; w * h];
            boundary_weights(&mask, (w, h), w0, &mut out);
            let want = brute_weights(&mask, (w, h), w0);
            for i in 0..w * h {
                proptest::prop_assert_eq!(out[i].to_bits(), want[i].to_bits(), "pixel {} of {}x{}", i, w, h);
            }
        }
    }

    #[test]
    fn contours_commute_with_every_augmentation() {
        // Random labels with a few large regions and single-pixel specks, 9 × 6.
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let labels =
            Raster::from_vec(
                9,
                6,
                (0..54)
                    .map(|i| {
                        if rng.random::<f32>() < 0.15 {
                            rng.random_range(0..5u16)
                        } else {
                            (i % 9 / 3) as u16
                        }
                    })
                    .collect(),
            )
            .unwrap();
        let edges = edge_map(&labels);
        assert!(edges.data.contains(&0) && edges.data.contains(&1));
        for k in 0..8 {
            let aug = Augment { mirror: k >= 4, rotation: (k % 4) as u8 };
            assert_eq!(edge_map(&aug.apply(&labels)), aug.apply(&edges), "{aug:?}");
        }
    }

    #[test]
    fn augmentations_are_the_8_symmetries() {
        // 3 wide, 2 high: 0 1 2 / 3 4 5.
        let r = Raster::from_vec(3, 2, (0..6).collect::<Vec<u8>>()).unwrap();
        let quarter = Augment { mirror: false, rotation: 1 }.apply(&r);
        // Counter-clockwise: the right column becomes the top row.
        assert_eq!((quarter.width, quarter.height), (2, 3));
        assert_eq!(quarter.data, vec![2, 5, 1, 4, 0, 3]);
        assert_eq!(Augment { mirror: false, rotation: 2 }.apply(&r).data, vec![5, 4, 3, 2, 1, 0]);
        assert_eq!(Augment { mirror: true, rotation: 0 }.apply(&r).data, vec![2, 1, 0, 5, 4, 3]);
        let all: std::collections::HashSet<Vec<u8>> =
            (0..8).map(|k| Augment { mirror: k >= 4, rotation: (k % 4) as u8 }.apply(&r).data).collect();
        assert_eq!(all.len(), 8);
    }
}
