//! [`Window`]: where the working grid of a metric model ([`super::FcnDolConfig::pixel_mm`])
//! lies on the input, so that the clicked object has the pixel size the model learnt
//! whatever the camera's height, field of view and resolution.
//!
//! One working pixel spans `scale` input pixels along both axes, with
//! `scale = pixel_mm · f / z`: `f` the focal length in pixels, `z` the depth at the click
//! (the median of the valid depths within [`DEPTH_PROBE_RADIUS`] pixels of it). Along each
//! axis the window is placed around the click and then moved to lie inside the image if
//! the image is longer than the window, or centred on the image if it is shorter (the
//! rest reads as invalid depth). A model trained on whole images of one camera sees those
//! images again in the default setup, and a bin seen from higher up is magnified back.
//!
//! Working pixel `(x, y)` has its centre at input coordinates
//! `origin + (x + ½, y + ½) · scale` (input pixel `i` spans `[i, i + 1)`); a phase shift of
//! `q` quarters moves the grid by `q · scale / 4`.

use super::encode::is_valid_depth;
use crate::stereo::Intrinsics;
use crate::{Error, Raster, Result};

/// Half-side (input pixels) of the square around the click whose median depth sets the
/// scale.
pub const DEPTH_PROBE_RADIUS: usize = 2;

/// The smallest and largest `scale` (input pixels per working pixel) a window takes.
pub const SCALE_RANGE: (f64, f64) = (0.125, 32.0);

/// The working grid's place on the input (module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Input pixels per working pixel, both axes.
    pub scale: f64,
    /// Input coordinates of the grid's top-left corner.
    pub origin: (f64, f64),
    /// The working size.
    pub working: (usize, usize),
    /// The input size.
    pub input: (usize, usize),
}

/// The median valid depth within [`DEPTH_PROBE_RADIUS`] of `at` (`None` if none).
pub fn depth_near(depth: &Raster<f32>, at: (usize, usize), scratch: &mut Vec<f32>) -> Option<f32> {
    let r = DEPTH_PROBE_RADIUS;
    scratch.clear();
    for y in at.1.saturating_sub(r)..(at.1 + r + 1).min(depth.height) {
        let row = depth.row(y);
        scratch.extend(
            row[at.0.saturating_sub(r)..(at.0 + r + 1).min(depth.width)]
                .iter()
                .filter(|&&d| is_valid_depth(d)),
        );
    }
    if scratch.is_empty() {
        return None;
    }
    let mid = scratch.len() / 2;
    Some(*scratch.select_nth_unstable_by(mid, f32::total_cmp).1)
}

/// The origin along one axis of a window of `extent` input pixels around `c` on an image
/// of `len` pixels.
fn place(c: f64, extent: f64, len: f64) -> f64 {
    if len >= extent {
        (c - extent / 2.0).clamp(0.0, len - extent)
    } else {
        (len - extent) / 2.0
    }
}

impl Window {
    /// The window of a click at input pixel `click` whose object is `depth_m` metres away,
    /// seen by a camera of `camera` intrinsics, for working pixels of `pixel_mm` mm.
    /// `zoom` multiplies the scale (1 at inference; training draws it around 1). Errors if
    /// the camera's size is not the input's, or on a non-positive depth.
    pub fn metric(
        camera: &Intrinsics,
        input: (usize, usize),
        working: (usize, usize),
        click: (usize, usize),
        depth_m: f32,
        pixel_mm: f32,
        zoom: f64,
    ) -> Result<Window> {
        if (camera.width, camera.height) != input {
            return Err(Error::invalid(
                "camera",
                format!(
                    "the intrinsics are for {}x{} images but the depth map is {}x{}",
                    camera.width, camera.height, input.0, input.1
                ),
            ));
        }
        if !(is_valid_depth(depth_m) && depth_m < 1e4) {
            return Err(Error::invalid("depth", format!("{depth_m} m at the click is not a depth")));
        }
        let focal = 0.5 * (camera.fx + camera.fy);
        let scale =
            (pixel_mm as f64 * 1e-3 * focal / depth_m as f64 * zoom).clamp(SCALE_RANGE.0, SCALE_RANGE.1);
        Ok(Window::around((click.0 as f64 + 0.5, click.1 as f64 + 0.5), scale, working, input))
    }

    /// The window of `scale` input pixels per working pixel centred on input point
    /// `centre`, moved inside the image as [`Window::metric`] does.
    pub fn around(centre: (f64, f64), scale: f64, working: (usize, usize), input: (usize, usize)) -> Window {
        let (ew, eh) = (working.0 as f64 * scale, working.1 as f64 * scale);
        let origin = (place(centre.0, ew, input.0 as f64), place(centre.1, eh, input.1 as f64));
        Window { scale, origin, working, input }
    }

    /// The input coordinate of working pixel `x`'s centre along axis `a` with `q` quarters
    /// of shift.
    #[inline]
    fn source(&self, x: usize, a: usize, q: i64) -> f64 {
        let o = if a == 0 { self.origin.0 } else { self.origin.1 };
        o + (x as f64 + 0.5 + q as f64 / 4.0) * self.scale
    }

    /// The input index read by working index `x` along axis `a` (`None` outside).
    #[inline]
    fn source_index(&self, x: usize, a: usize, q: i64) -> Option<usize> {
        let s = self.source(x, a, q).floor();
        let len = if a == 0 { self.input.0 } else { self.input.1 };
        (s >= 0.0 && s < len as f64).then_some(s as usize)
    }

    /// Nearest-neighbour sampling of `src` (the input's size) on the grid shifted by
    /// `shift` quarter working pixels, `fill` outside the input, into `out`.
    pub fn sample<T: Copy>(&self, src: &Raster<T>, shift: (i64, i64), fill: T, out: &mut Vec<T>) {
        let (w, h) = self.working;
        out.clear();
        for y in 0..h {
            match self.source_index(y, 1, shift.1) {
                None => out.extend(std::iter::repeat_n(fill, w)),
                Some(sy) => {
                    let row = src.row(sy);
                    out.extend((0..w).map(|x| self.source_index(x, 0, shift.0).map_or(fill, |sx| row[sx])));
                }
            }
        }
    }

    /// The working pixel holding input pixel `p` on the grid shifted by `shift` (`None`
    /// if `p` is outside the window).
    pub fn to_working(&self, p: (usize, usize), shift: (i64, i64)) -> Option<(usize, usize)> {
        self.working_pixel(p, shift, false)
    }

    /// The working pixel of `p` on the grid shifted by `shift`; with `near`, a pixel within
    /// one working pixel outside the grid is taken to the nearest one.
    fn working_pixel(&self, p: (usize, usize), shift: (i64, i64), near: bool) -> Option<(usize, usize)> {
        let w = |c: usize, o: f64, q: i64, n: usize| {
            let x = ((c as f64 + 0.5 - o) / self.scale - q as f64 / 4.0).floor();
            if x >= 0.0 && x < n as f64 {
                Some(x as usize)
            } else {
                (near && x >= -1.0 && x <= n as f64).then(|| x.clamp(0.0, (n - 1) as f64) as usize)
            }
        };
        Some((
            w(p.0, self.origin.0, shift.0, self.working.0)?,
            w(p.1, self.origin.1, shift.1, self.working.1)?,
        ))
    }

    /// [`Window::to_working`], but a pixel that a phase shift (a quarter working pixel at
    /// most) puts just outside the grid is taken to the nearest working pixel: every pixel
    /// inside the unshifted window has one on every phase.
    pub fn to_working_near(&self, p: (usize, usize), shift: (i64, i64)) -> Option<(usize, usize)> {
        self.working_pixel(p, shift, true)
    }

    /// Adds `weight ×` the working plane `plane` resampled bilinearly (on the grid shifted
    /// by `shift`) to every input pixel of `dst`; pixels more than half a working pixel
    /// outside the window get nothing. `taps` is scratch space (kept to avoid allocating).
    pub fn add_resampled(
        &self,
        plane: &[f32],
        shift: (i64, i64),
        weight: f32,
        dst: &mut Raster<f32>,
        taps: &mut Vec<Option<(u32, u32, f32)>>,
    ) {
        let (w, h) = self.working;
        // The working coordinate of input pixel c is `start + c × step`, once per axis.
        let inv = 1.0 / self.scale;
        let start = |o: f64, q: i64| (0.5 - o) * inv - 0.5 - q as f64 / 4.0;
        let tap = |x: f64, n: usize| -> Option<(u32, u32, f32)> {
            if !(-1.0..=n as f64).contains(&x) {
                return None;
            }
            let x = x.clamp(0.0, (n - 1) as f64);
            let x0 = x as usize;
            Some((x0 as u32, (x0 + 1).min(n - 1) as u32, (x - x0 as f64) as f32))
        };
        let (sx, sy) = (start(self.origin.0, shift.0), start(self.origin.1, shift.1));
        taps.clear();
        taps.extend((0..dst.width).map(|x| tap(sx + x as f64 * inv, w)));
        let row = |(y, out): (usize, &mut [f32])| {
            let Some((y0, y1, ty)) = tap(sy + y as f64 * inv, h) else { return };
            let (r0, r1) = (&plane[y0 as usize * w..][..w], &plane[y1 as usize * w..][..w]);
            for (o, t) in out.iter_mut().zip(taps.iter()) {
                let Some((x0, x1, tx)) = *t else { continue };
                let (x0, x1) = (x0 as usize, x1 as usize);
                let top = r0[x0] + (r0[x1] - r0[x0]) * tx;
                let bottom = r1[x0] + (r1[x1] - r1[x0]) * tx;
                *o += weight * (top + (bottom - top) * ty);
            }
        };
        dst.data.chunks_mut(self.input.0).enumerate().for_each(row);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(w: usize, h: usize, f: f64) -> Intrinsics {
        Intrinsics::centred(w, h, f)
    }

    #[test]
    fn the_default_camera_sees_its_whole_width() {
        // 640×480, 45° (f = 772.5), objects 0.9 m away, 2.33 mm pixels: scale 2.
        let f = 320.0 / (22.5f64.to_radians()).tan();
        let pixel = (2.0 * 0.9 / f * 1e3) as f32;
        let w = Window::metric(&camera(640, 480, f), (640, 480), (320, 256), (100, 200), 0.9, pixel, 1.0)
            .unwrap();
        assert!((w.scale - 2.0).abs() < 1e-6, "{}", w.scale);
        // The window (640 × 512) holds the width and is centred vertically.
        assert!(w.origin.0.abs() < 1e-3 && (w.origin.1 + 16.0).abs() < 1e-3, "{:?}", w.origin);
        assert_eq!(w.to_working((100, 200), (0, 0)), Some((50, 108)));
    }

    #[test]
    fn a_higher_camera_magnifies_and_the_window_stays_in_the_image() {
        // Twice as far: half the scale, a window of 320 × 256 input pixels in the image.
        let w = Window::metric(&camera(640, 480, 800.0), (640, 480), (320, 256), (630, 5), 1.6, 2.0, 1.0)
            .unwrap();
        assert!((w.scale - 1.0).abs() < 1e-6);
        assert!((w.origin.0 - 320.0).abs() < 1e-3 && w.origin.1 == 0.0, "{:?}", w.origin);
        assert_eq!(w.to_working((630, 5), (0, 0)), Some((310, 5)));
        assert_eq!(w.to_working((10, 5), (0, 0)), None);
    }

    #[test]
    fn sampling_and_resampling_round_trip_at_scale_one() {
        let (iw, ih) = (12, 9);
        let src = Raster::from_vec(iw, ih, (0..iw * ih).map(|i| i as f32).collect()).unwrap();
        let w = Window { scale: 1.0, origin: (2.0, -1.0), working: (8, 8), input: (iw, ih) };
        let mut out = Vec::new();
        w.sample(&src, (0, 0), -1.0, &mut out);
        // Working (0, 1) reads input (2, 0); row 0 is above the image.
        assert_eq!(out[8], 2.0);
        assert!(out[..8].iter().all(|&v| v == -1.0));
        let mut back = Raster::filled(iw, ih, 0.0f32);
        w.add_resampled(&out, (0, 0), 1.0, &mut back, &mut Vec::new());
        for y in 0..ih.min(7) {
            for x in 2..10 {
                assert_eq!(*back.get(x, y), *src.get(x, y), "({x}, {y})");
            }
        }
        // Input column 0 is more than half a working pixel left of the window.
        assert_eq!(*back.get(0, 3), 0.0);
    }

    #[test]
    fn bad_cameras_and_depths_are_errors() {
        let k = camera(640, 480, 500.0);
        assert!(Window::metric(&k, (320, 240), (320, 256), (0, 0), 1.0, 2.0, 1.0).is_err());
        assert!(Window::metric(&k, (640, 480), (320, 256), (0, 0), f32::NAN, 2.0, 1.0).is_err());
        let d = Raster::from_vec(3, 1, vec![0.0, 2.0, f32::INFINITY]).unwrap();
        assert_eq!(depth_near(&d, (0, 0), &mut Vec::new()), Some(2.0));
        assert_eq!(depth_near(&Raster::filled(2, 2, 0.0f32), (0, 0), &mut Vec::new()), None);
    }
}
