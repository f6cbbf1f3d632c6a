//! [`DotPattern`]: the projector's seeded pseudo-random dot image.

use crate::stereo::camera::Projector;
use crate::{Raster, Result};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// The projected pattern: transmittance in [0, 1] over the projector's pattern pixels
/// (1 inside a dot, 0 between dots, anti-aliased edges).
#[derive(Clone, Debug)]
pub struct DotPattern {
    /// The rasterised pattern, `pattern_width × pattern_height`.
    pub image: Raster<f32>,
}

impl DotPattern {
    /// Draws `round(dot_density · width · height)` dots of radius `dot_radius_px` at
    /// uniform random positions from `projector.seed`; overlapping dots saturate at 1.
    pub fn new(projector: &Projector) -> Result<DotPattern> {
        projector.validate()?;
        let (w, h) = (projector.pattern_width, projector.pattern_height);
        let mut image = Raster::filled(w, h, 0.0f32);
        let mut rng = StdRng::seed_from_u64(projector.seed);
        let dots = (projector.dot_density * (w * h) as f64).round() as usize;
        let r = projector.dot_radius_px;
        for _ in 0..dots {
            let (cx, cy) = (rng.random::<f64>() * w as f64 - 0.5, rng.random::<f64>() * h as f64 - 0.5);
            let (x0, x1) =
                ((cx - r - 1.0).floor().max(0.0) as usize, ((cx + r + 1.0).ceil() as usize).min(w - 1));
            let (y0, y1) =
                ((cy - r - 1.0).floor().max(0.0) as usize, ((cy + r + 1.0).ceil() as usize).min(h - 1));
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let d = ((x as f64 - cx).powi(2) + (y as f64 - cy).powi(2)).sqrt();
                    // Coverage of a unit pixel by the disc edge, linear over one pixel.
                    let cover = (r + 0.5 - d).clamp(0.0, 1.0) as f32;
                    let p = image.get_mut(x, y);
                    *p = (*p + cover).min(1.0);
                }
            }
        }
        Ok(DotPattern { image })
    }

    /// Bilinear transmittance at pattern coordinates `(u, v)` (pixel centres at integers);
    /// 0 outside the pattern.
    #[inline]
    pub fn sample(&self, u: f32, v: f32) -> f32 {
        let (w, h) = (self.image.width, self.image.height);
        if !(u >= 0.0 && v >= 0.0 && u <= (w - 1) as f32 && v <= (h - 1) as f32) {
            return 0.0;
        }
        let (x0, y0) = (u as usize, v as usize);
        let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
        let (fx, fy) = (u - x0 as f32, v - y0 as f32);
        let d = &self.image.data;
        let top = d[y0 * w + x0] * (1.0 - fx) + d[y0 * w + x1] * fx;
        let bottom = d[y1 * w + x0] * (1.0 - fx) + d[y1 * w + x1] * fx;
        top * (1.0 - fy) + bottom * fy
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stereo::StereoRig;

    #[test]
    fn density_seed_and_sampling() {
        let mut p = StereoRig::default().projector;
        (p.pattern_width, p.pattern_height, p.dot_density, p.dot_radius_px) = (200, 100, 0.01, 1.5);
        let a = DotPattern::new(&p).unwrap();
        assert_eq!(a.image.data, DotPattern::new(&p).unwrap().image.data);
        // Mean coverage ≈ dots × disc area / pattern area (few overlaps at this density).
        let mean: f32 = a.image.data.iter().sum::<f32>() / (200.0 * 100.0);
        let expected = 0.01 * std::f32::consts::PI * 1.5 * 1.5;
        assert!((mean / expected - 1.0).abs() < 0.15, "{mean} vs {expected}");
        assert_eq!(a.sample(-1.0, 5.0), 0.0);
        let (x, y) = (7, 9);
        assert_eq!(a.sample(x as f32, y as f32), *a.image.get(x, y));
        let mid = 0.5 * (a.image.get(x, y) + a.image.get(x + 1, y));
        assert!((a.sample(x as f32 + 0.5, y as f32) - mid).abs() < 1e-6);
        p.seed = 1;
        assert_ne!(a.image.data, DotPattern::new(&p).unwrap().image.data);
    }
}
