//! Sub-pixel phases: how a [`super::Segmenter`] uses the pixels of an input larger than
//! the model's working resolution.
//!
//! The input is resized to the working size by nearest neighbour, so a 640×480 map read at
//! 320×256 contributes one pixel in about four. With four phases the segmenter samples the
//! input four times, with the working grid shifted by `(±¼, ±¼)` working pixels (at a 2×
//! ratio: every source pixel exactly once), runs the four as one batch, resamples each
//! output back with its own shift and averages them. The masks' boundaries then fall
//! between working pixels: on the 640×480 held-out sets (`pileseg generate` defaults) this raised the average
//! best IoU by 0.007 (multi-object) and 0.008 (mono-object) for the same weights
//! (`docs/research-log.md`, finding 18). At a smaller ratio the shifted grids read the same
//! pixels, so [`Phases::Auto`] samples once there.
//!
//! Shifts are in quarters of a working pixel, so the sampling is exact integer arithmetic,
//! and phase `(0, 0)` is [`super::encode::resize_nearest`] exactly.

use crate::{Error, Raster};
use std::str::FromStr;

/// How many phases to sample (module documentation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Phases {
    /// Four when the input is at least 1.5× the working size along both axes, else one.
    #[default]
    Auto,
    /// One phase: the plain nearest-neighbour resize.
    One,
    /// Four phases, shifted by `(±¼, ±¼)` working pixels.
    Four,
}

/// The shifts, in quarters of a working pixel, of one phase and of four.
const ONE: [(i64, i64); 1] = [(0, 0)];
const FOUR: [(i64, i64); 4] = [(-1, -1), (1, -1), (-1, 1), (1, 1)];

impl Phases {
    /// The shifts (quarter working pixels) used for an `input`-sized map at `working` size.
    pub fn shifts(self, input: (usize, usize), working: (usize, usize)) -> &'static [(i64, i64)] {
        let large = 2 * input.0 >= 3 * working.0 && 2 * input.1 >= 3 * working.1;
        match self {
            Phases::One => &ONE,
            Phases::Four => &FOUR,
            Phases::Auto if large => &FOUR,
            Phases::Auto => &ONE,
        }
    }
}

impl Phases {
    /// The shifts for a metric window of `scale` input pixels per working pixel: four
    /// under [`Phases::Auto`] when the scale is at least 1.5.
    pub fn shifts_at_scale(self, scale: f64) -> &'static [(i64, i64)] {
        match self {
            Phases::One => &ONE,
            Phases::Four => &FOUR,
            Phases::Auto if scale >= 1.5 => &FOUR,
            Phases::Auto => &ONE,
        }
    }
}

impl FromStr for Phases {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self, Error> {
        match s {
            "auto" => Ok(Phases::Auto),
            "1" => Ok(Phases::One),
            "4" => Ok(Phases::Four),
            _ => Err(Error::invalid("phases", format!("`{s}`: use auto, 1 or 4"))),
        }
    }
}

/// The source index read by working index `x` of `n` over a source of `len`, with the grid
/// shifted by `q` quarter working pixels: `⌊(x + ½ + q/4) · len / n⌋`, clamped.
#[inline]
fn source_index(x: usize, n: usize, len: usize, q: i64) -> usize {
    let num = (4 * x as i64 + 2 + q).max(0) as usize * len;
    (num / (4 * n)).min(len - 1)
}

/// Nearest-neighbour resampling of `src` to `width × height` with the grid shifted by
/// `shift` quarter working pixels, into `out`.
pub fn sample_phase<T: Copy>(
    src: &Raster<T>,
    (width, height): (usize, usize),
    shift: (i64, i64),
    out: &mut Vec<T>,
) {
    out.clear();
    for y in 0..height {
        let row = src.row(source_index(y, height, src.height, shift.1));
        out.extend((0..width).map(|x| row[source_index(x, width, src.width, shift.0)]));
    }
}

/// The working coordinate (continuous, pixel centres at integers) of source coordinate
/// `p` along an axis of `len` source and `n` working pixels, for a grid shifted by `q`.
#[inline]
fn working_coord(p: f32, len: usize, n: usize, q: i64) -> f32 {
    (p + 0.5) * n as f32 / len as f32 - 0.5 - q as f32 / 4.0
}

/// The working pixel of the phase `shift` nearest to the input pixel `click` of an
/// `input`-sized map.
pub fn click_in_phase(
    click: (usize, usize),
    input: (usize, usize),
    working: (usize, usize),
    shift: (i64, i64),
) -> (usize, usize) {
    let axis = |p: usize, len: usize, n: usize, q: i64| {
        (working_coord(p as f32, len, n, q).round().max(0.0) as usize).min(n - 1)
    };
    (axis(click.0, input.0, working.0, shift.0), axis(click.1, input.1, working.1, shift.1))
}

/// Adds `weight ×` the bilinear resampling of the plane `src` (`sw × sh`, sampled with
/// the grid shifted by `shift`) to `dst` (the input's size), edges clamped.
pub fn add_resampled(
    src: &[f32],
    (sw, sh): (usize, usize),
    shift: (i64, i64),
    weight: f32,
    dst: &mut Raster<f32>,
) {
    let (dw, dh) = (dst.width, dst.height);
    // The two neighbours and the weight of the second, along an axis (no allocation: the
    // segmenter calls this on every click).
    let taps = |p: usize, len: usize, n: usize, q: i64| {
        let u = working_coord(p as f32, len, n, q).clamp(0.0, (n - 1) as f32);
        (u as usize, (u as usize + 1).min(n - 1), u.fract())
    };
    for y in 0..dh {
        let (y0, y1, ty) = taps(y, dh, sh, shift.1);
        let (r0, r1) = (&src[y0 * sw..(y0 + 1) * sw], &src[y1 * sw..(y1 + 1) * sw]);
        let row = &mut dst.data[y * dw..(y + 1) * dw];
        for (x, o) in row.iter_mut().enumerate() {
            let (x0, x1, tx) = taps(x, dw, sw, shift.0);
            let top = r0[x0] + (r0[x1] - r0[x0]) * tx;
            let bottom = r1[x0] + (r1[x1] - r1[x0]) * tx;
            *o += weight * (top + (bottom - top) * ty);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::encode::{resize_bilinear, resize_nearest};

    #[test]
    fn phase_zero_is_the_plain_resize() {
        for (w, h) in [(640, 480), (320, 240), (97, 61), (16, 9)] {
            let src = Raster::from_vec(w, h, (0..w * h).map(|v| v as u32).collect()).unwrap();
            for (ow, oh) in [(320, 256), (160, 128), (37, 23)] {
                let (mut a, mut b) = (Vec::new(), Vec::new());
                resize_nearest(&src, ow, oh, &mut a);
                sample_phase(&src, (ow, oh), (0, 0), &mut b);
                assert_eq!(a, b, "{w}x{h} -> {ow}x{oh}");
            }
        }
        let plane: Vec<f32> = (0..12).map(|v| (v * v) as f32).collect();
        let (mut a, mut b) = (Raster::filled(9, 7, 0.0), Raster::filled(9, 7, 0.0));
        resize_bilinear(&plane, (4, 3), &mut a);
        add_resampled(&plane, (4, 3), (0, 0), 1.0, &mut b);
        for (x, y) in a.data.iter().zip(&b.data) {
            assert!((x - y).abs() < 1e-4, "{x} {y}");
        }
    }

    #[test]
    fn four_phases_at_twice_the_size_read_every_pixel_once() {
        let (w, h) = (12, 8);
        let src = Raster::from_vec(w, h, (0..w * h).collect::<Vec<usize>>()).unwrap();
        let mut seen = vec![0; w * h];
        let mut out = Vec::new();
        for &shift in Phases::Four.shifts((w, h), (6, 4)) {
            sample_phase(&src, (6, 4), shift, &mut out);
            out.iter().for_each(|&i| seen[i] += 1);
        }
        assert!(seen.iter().all(|&n| n == 1), "{seen:?}");
    }

    #[test]
    fn a_phase_resampled_back_lands_on_the_pixels_it_read() {
        // A working plane that is 1 at one pixel: resampled back, its weight peaks at the
        // source pixel that working pixel read, for every phase.
        let (w, h, sw, sh) = (16, 12, 8, 6);
        let src = Raster::from_vec(w, h, (0..w * h).collect::<Vec<usize>>()).unwrap();
        for &shift in &FOUR {
            let mut read = Vec::new();
            sample_phase(&src, (sw, sh), shift, &mut read);
            let mut plane = vec![0.0; sw * sh];
            plane[3 * sw + 4] = 1.0;
            let mut back = Raster::filled(w, h, 0.0);
            add_resampled(&plane, (sw, sh), shift, 1.0, &mut back);
            assert_eq!(back.data[read[3 * sw + 4]], 1.0, "shift {shift:?}");
            assert_eq!(
                click_in_phase((read[3 * sw + 4] % w, read[3 * sw + 4] / w), (w, h), (sw, sh), shift),
                (4, 3)
            );
        }
    }

    #[test]
    fn auto_uses_four_phases_only_on_large_inputs() {
        assert_eq!(Phases::Auto.shifts((640, 480), (320, 256)).len(), 4);
        assert_eq!(Phases::Auto.shifts((320, 240), (320, 256)).len(), 1);
        assert_eq!(Phases::Auto.shifts((640, 300), (320, 256)).len(), 1);
        assert_eq!(Phases::One.shifts((640, 480), (320, 256)).len(), 1);
        assert_eq!(Phases::Four.shifts((320, 240), (320, 256)).len(), 4);
        assert_eq!("auto".parse::<Phases>().unwrap(), Phases::Auto);
        assert!("2".parse::<Phases>().is_err());
    }
}
