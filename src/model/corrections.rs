//! Training samples of a corrective-click model ([`ClickEncoding::Clicks`]), after RITM
//! (Sofiiuk et al., 2022):
//!
//! - the scene is sampled on the model's window ([`super::window`]: a metric model sees
//!   the object at the pixel size it learnt, with the scale drawn within ±[`ZOOM_RANGE`]
//!   in log around it, and a random quarter-pixel phase);
//! - the first click is a random interior pixel of the object; with probability
//!   [`MULTI_POINT_P`] one or two more positive clicks and up to two negative ones are
//!   drawn (negatives on the neighbouring objects and the floor around the object);
//! - with probability [`EXCLUDE_P`] some neighbours are "accepted objects": the exclusion
//!   channel marks them (the mask target is 0 there anyway);
//! - then 0 to [`MAX_EXTRA_CLICKS`] corrections are simulated with the model itself, no
//!   gradient: each takes the model's mask, the larger error region (by its largest
//!   distance to the region's outside), and a random pixel of that region farther than
//!   half that distance (a positive click for missed pixels, a negative one for wrong
//!   ones); the mask becomes the previous mask of the next step.

use super::encode::{encode_clicks, is_valid_depth};
use super::samples::{random_click, Augment, TrainScene};
use super::window::{depth_near, Window};
use super::{ClickEncoding, FcnDolConfig};
use crate::data::edge_map;
use crate::data::seeds::{distance_transform, random_interior_pixel};
use crate::{Click, Raster};
use rand::Rng;

/// Most corrections simulated before a training step.
pub const MAX_EXTRA_CLICKS: usize = 3;
/// Probability of the multi-point initial sampler.
pub const MULTI_POINT_P: f64 = 0.3;
/// Probability that a sample has accepted neighbours excluded.
pub const EXCLUDE_P: f64 = 0.3;
/// Half-width of the log-uniform draw of a metric window's scale (±0.2: ×0.82 to ×1.22).
pub const ZOOM_RANGE: f64 = 0.2;
/// Width (working pixels) of the band around an object where negative clicks and
/// excluded neighbours are drawn.
const BAND_PX: usize = 8;
/// The mask threshold of the simulated operator (the segmenter's default).
const CUT: f32 = 0.8;

/// One training sample at the working size, augmented.
#[derive(Clone, Debug)]
pub struct Draft {
    /// Size (after augmentation).
    pub size: (usize, usize),
    /// Depth, invalid outside the input.
    pub depth: Vec<f32>,
    /// Labels, 0 outside the input.
    pub labels: Vec<u16>,
    /// The object's label.
    pub id: u16,
    /// Clicks so far, in order (working pixels).
    pub clicks: Vec<Click>,
    /// The previous mask (empty: none).
    pub prev: Vec<u8>,
    /// The exclusion mask (empty: none).
    pub exclude: Vec<u8>,
}

/// The draft of object `id` of `scene` under `aug` (`None` if the object has no clickable
/// pixel or vanishes at the working size).
pub fn draft(
    scene: &TrainScene,
    id: u16,
    config: &FcnDolConfig,
    aug: Augment,
    rng: &mut impl Rng,
) -> Option<Draft> {
    let working = (config.width, config.height);
    let click = random_click(scene, id, rng)?;
    let input = scene.depth.size();
    let window = match (&scene.intrinsics, config.pixel_mm > 0.0) {
        (Some(k), true) => {
            let z = depth_near(&scene.depth, click, &mut Vec::new())?;
            let zoom = rng.random_range(-ZOOM_RANGE..=ZOOM_RANGE).exp();
            Window::metric(k, input, working, click, z, config.pixel_mm, zoom).ok()?
        }
        _ => {
            let scale = (input.0 as f64 / working.0 as f64, input.1 as f64 / working.1 as f64);
            if scale != (1.0, 1.0) {
                return None;
            }
            Window { scale: 1.0, origin: (0.0, 0.0), working, input }
        }
    };
    let shift =
        if window.scale > 1.0 { (rng.random_range(-2..=2), rng.random_range(-2..=2)) } else { (0, 0) };
    let (mut depth, mut labels) = (Vec::new(), Vec::new());
    window.sample(&scene.depth, shift, f32::INFINITY, &mut depth);
    window.sample(&scene.labels, shift, 0, &mut labels);
    let at = window.to_working(click, shift)?;
    let d0 = *scene.depth.get(click.0, click.1);
    let depth = aug.apply(&Raster { width: working.0, height: working.1, data: depth });
    let labels = aug.apply(&Raster { width: working.0, height: working.1, data: labels });
    let (x, y) = aug.apply_pixel(at, working);
    let size = depth.size();
    let mut depth = depth.data;
    if labels.data[y * size.0 + x] != id {
        return None;
    }
    if !is_valid_depth(depth[y * size.0 + x]) {
        depth[y * size.0 + x] = d0;
    }
    let mut d = Draft {
        size,
        depth,
        labels: labels.data,
        id,
        clicks: vec![Click::positive(x, y)],
        prev: Vec::new(),
        exclude: Vec::new(),
    };
    // The band is drawn from by both options; each option's draw keeps its place in the
    // random stream.
    let mut band = None;
    if rng.random_bool(MULTI_POINT_P) {
        let band = band.get_or_insert_with(|| d.band());
        d.add_initial_points(band, rng);
    }
    if rng.random_bool(EXCLUDE_P) {
        let band = band.get_or_insert_with(|| d.band());
        d.exclude_neighbours(band, rng);
    }
    Some(d)
}

impl Draft {
    fn raster<T: Copy>(&self, data: Vec<T>) -> Raster<T> {
        Raster { width: self.size.0, height: self.size.1, data }
    }

    /// The object's mask (0/1).
    pub fn mask(&self) -> Vec<u8> {
        self.labels.iter().map(|&l| u8::from(l == self.id)).collect()
    }

    /// The pixels within [`BAND_PX`] of the object, outside it.
    fn band(&self) -> Vec<bool> {
        let outside = self.raster(self.labels.iter().map(|&l| u8::from(l != self.id)).collect());
        let dt = distance_transform(&outside);
        dt.data.iter().map(|&d| d > 0.0 && d <= BAND_PX as f32).collect()
    }

    /// One or two more positive clicks inside the object and up to two negative ones in
    /// the band around it, on valid depth.
    fn add_initial_points(&mut self, band: &[bool], rng: &mut impl Rng) {
        let clickable: Vec<u8> = self
            .labels
            .iter()
            .zip(&self.depth)
            .map(|(&l, &d)| u8::from(l == self.id && is_valid_depth(d)))
            .collect();
        let clickable = self.raster(clickable);
        for _ in 0..rng.random_range(1..=2) {
            if let Some((x, y)) = random_interior_pixel(&clickable, 3.0, rng) {
                self.clicks.push(Click::positive(x, y));
            }
        }
        let candidates: Vec<usize> =
            (0..band.len()).filter(|&i| band[i] && is_valid_depth(self.depth[i])).collect();
        for _ in 0..rng.random_range(0..=2) {
            if candidates.is_empty() {
                break;
            }
            let i = candidates[rng.random_range(0..candidates.len())];
            self.clicks.push(Click::negative(i % self.size.0, i / self.size.0));
        }
    }

    /// Marks each neighbouring object (one with pixels in the band) as accepted with
    /// probability ½.
    fn exclude_neighbours(&mut self, band: &[bool], rng: &mut impl Rng) {
        let mut neighbours: Vec<u16> = band
            .iter()
            .zip(&self.labels)
            .filter(|&(&b, &l)| b && l != 0 && l != self.id)
            .map(|(_, &l)| l)
            .collect();
        neighbours.sort_unstable();
        neighbours.dedup();
        let taken: Vec<u16> = neighbours.into_iter().filter(|_| rng.random_bool(0.5)).collect();
        if taken.is_empty() {
            return;
        }
        self.exclude = self.labels.iter().map(|l| u8::from(taken.contains(l))).collect();
    }

    /// Writes the network input (`7·H·W`) into `out`.
    pub fn encode(&self, scratch: &mut Vec<f32>, out: &mut [f32]) {
        fn opt(v: &[u8]) -> Option<&[u8]> {
            (!v.is_empty()).then_some(v)
        }
        encode_clicks(
            &self.depth,
            self.size,
            &self.clicks,
            opt(&self.prev),
            opt(&self.exclude),
            scratch,
            out,
        );
    }

    /// The targets `[2, H, W]` (contours of the labels, the object's mask) appended to
    /// `targets`.
    pub fn targets(&self, targets: &mut Vec<f32>) {
        let edges = edge_map(&self.raster(self.labels.clone()));
        targets.extend(edges.data.iter().map(|&e| f32::from(e)));
        targets.extend(self.labels.iter().map(|&l| f32::from(u8::from(l == self.id))));
    }

    /// One simulated correction from the model's mask probability `prob` (working size):
    /// the mask cut at the operator's threshold becomes the previous mask, and a click is
    /// added in the larger error region (module documentation). Returns whether a click
    /// was added.
    pub fn correct(&mut self, prob: &[f32], rng: &mut impl Rng) -> bool {
        let excluded = |i: usize| !self.exclude.is_empty() && self.exclude[i] != 0;
        let pred: Vec<u8> = (0..prob.len()).map(|i| u8::from(prob[i] >= CUT && !excluded(i))).collect();
        let gt = self.mask();
        let fn_region =
            self.raster(gt.iter().zip(&pred).map(|(&g, &p)| u8::from(g == 1 && p == 0)).collect());
        let fp_region =
            self.raster(gt.iter().zip(&pred).map(|(&g, &p)| u8::from(g == 0 && p == 1)).collect());
        self.prev = pred;
        let (dt_fn, dt_fp) = (distance_transform(&fn_region), distance_transform(&fp_region));
        let max = |dt: &Raster<f32>| dt.data.iter().copied().fold(0.0f32, f32::max);
        let (m_fn, m_fp) = (max(&dt_fn), max(&dt_fp));
        if m_fn == 0.0 && m_fp == 0.0 {
            return false;
        }
        let (positive, dt, m) = if m_fn > m_fp { (true, dt_fn, m_fn) } else { (false, dt_fp, m_fp) };
        let candidates: Vec<usize> = (0..dt.data.len())
            .filter(|&i| dt.data[i] > m / 2.0 && (!positive || is_valid_depth(self.depth[i])))
            .collect();
        if candidates.is_empty() {
            return false;
        }
        let i = candidates[rng.random_range(0..candidates.len())];
        self.clicks.push(Click { x: i % self.size.0, y: i / self.size.0, positive });
        true
    }
}

/// Whether `encoding` trains on [`Draft`]s.
pub fn uses_drafts(encoding: ClickEncoding) -> bool {
    encoding == ClickEncoding::Clicks
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn square_scene() -> TrainScene {
        // 32×24: object 1 a 10×10 square at (4, 4), object 2 beside it, floor elsewhere.
        let (w, h) = (32, 24);
        let labels: Vec<u16> = (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                if (4..14).contains(&x) && (4..14).contains(&y) {
                    1
                } else if (14..22).contains(&x) && (4..14).contains(&y) {
                    2
                } else {
                    0
                }
            })
            .collect();
        let depth = labels.iter().map(|&l| if l == 0 { 1.0 } else { 0.9 }).collect();
        TrainScene {
            depth: Raster { width: w, height: h, data: depth },
            labels: Raster { width: w, height: h, data: labels },
            graspable: vec![1, 2],
            intrinsics: None,
        }
    }

    #[test]
    fn drafts_click_their_object_and_exclude_only_neighbours() {
        let scene = square_scene();
        let config = FcnDolConfig { width: 32, height: 24, ..FcnDolConfig::tiny() };
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let mut excluded = 0;
        for k in 0..64 {
            let aug = Augment { mirror: k % 2 == 1, rotation: (k / 2 % 4) as u8 };
            let d = draft(&scene, 1, &config, aug, &mut rng).expect("the square is clickable");
            let first = d.clicks[0];
            assert!(first.positive);
            assert_eq!(d.labels[first.y * d.size.0 + first.x], 1);
            for c in &d.clicks[1..] {
                let l = d.labels[c.y * d.size.0 + c.x];
                assert_eq!(c.positive, l == 1, "{c:?} on label {l}");
            }
            if !d.exclude.is_empty() {
                excluded += 1;
                for (i, &e) in d.exclude.iter().enumerate() {
                    assert_eq!(e == 1, d.labels[i] == 2, "pixel {i}");
                }
            }
        }
        assert!(excluded > 0);
    }

    #[test]
    fn corrections_click_the_larger_error() {
        let scene = square_scene();
        let config = FcnDolConfig { width: 32, height: 24, ..FcnDolConfig::tiny() };
        let mut rng = rand::rngs::StdRng::seed_from_u64(5);
        let aug = Augment { mirror: false, rotation: 0 };
        let mut d = loop {
            let d = draft(&scene, 1, &config, aug, &mut rng).unwrap();
            if d.clicks.len() == 1 && d.exclude.is_empty() {
                break d;
            }
        };
        // A prediction that covers both objects: the error is object 2, a negative click.
        let prob: Vec<f32> = d.labels.iter().map(|&l| if l != 0 { 0.9 } else { 0.1 }).collect();
        assert!(d.correct(&prob, &mut rng));
        let c = *d.clicks.last().unwrap();
        assert!(!c.positive && d.labels[c.y * 32 + c.x] == 2, "{c:?}");
        assert_eq!(d.prev.iter().filter(|&&p| p == 1).count(), 180);
        // A prediction missing the object's left half: a positive click there.
        let prob: Vec<f32> = d
            .labels
            .iter()
            .enumerate()
            .map(|(i, &l)| if l == 1 && i % 32 >= 9 { 0.9 } else { 0.0 })
            .collect();
        assert!(d.correct(&prob, &mut rng));
        let c = *d.clicks.last().unwrap();
        assert!(c.positive && (4..9).contains(&c.x), "{c:?}");
        // A perfect prediction: no click.
        let prob: Vec<f32> = d.labels.iter().map(|&l| if l == 1 { 1.0 } else { 0.0 }).collect();
        assert!(!d.correct(&prob, &mut rng));
    }
}
