//! Pinhole cameras, the rectified stereo rig and its dot projector, and the one place
//! where disparity and depth are converted.
//!
//! Camera frame (OpenCV): x right, y down, z forward along the optical axis. Pixel
//! `(x, y)` of a raster has its centre at image coordinates `(x, y)`, so a centred
//! principal point is `cx = (width − 1) / 2`. Depth is the z coordinate in the camera
//! frame (metres along the optical axis), not the length of the ray.

use crate::geom::{Quat, Transform, Vec3};
use crate::{Error, Raster, Result};
use serde::{Deserialize, Serialize};

/// Pinhole intrinsics in pixels (no distortion: images are rectified).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point x, pixels (pixel centres at integers).
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
    /// Image width, pixels.
    pub width: usize,
    /// Image height, pixels.
    pub height: usize,
}

impl Intrinsics {
    /// Square pixels, a centred principal point, and the horizontal field of view
    /// `hfov_deg` (degrees, in (0, 180)).
    pub fn from_hfov(width: usize, height: usize, hfov_deg: f64) -> Result<Intrinsics> {
        if !(hfov_deg > 0.0 && hfov_deg < 180.0) {
            return Err(Error::invalid(
                "horizontal field of view",
                format!("{hfov_deg}° is not in (0, 180)"),
            ));
        }
        let fx = width as f64 / 2.0 / (hfov_deg.to_radians() / 2.0).tan();
        let k = Intrinsics::centred(width, height, fx);
        k.validate()?;
        Ok(k)
    }

    /// Square pixels of focal length `f` pixels and a centred principal point.
    pub fn centred(width: usize, height: usize, f: f64) -> Intrinsics {
        Intrinsics {
            fx: f,
            fy: f,
            cx: (width as f64 - 1.0) / 2.0,
            cy: (height as f64 - 1.0) / 2.0,
            width,
            height,
        }
    }

    /// Errors unless the size is non-zero and the focal lengths positive and finite.
    pub fn validate(&self) -> Result<()> {
        let ok = self.width > 0
            && self.height > 0
            && self.fx.is_finite()
            && self.fy.is_finite()
            && self.fx > 0.0
            && self.fy > 0.0
            && self.cx.is_finite()
            && self.cy.is_finite();
        if ok {
            Ok(())
        } else {
            Err(Error::invalid(
                "intrinsics",
                format!("{self:?}: need width, height > 0 and finite fx, fy > 0"),
            ))
        }
    }

    /// The camera-frame direction through image point `(u, v)`, with z = 1 (not unit).
    #[inline]
    pub fn direction(&self, u: f64, v: f64) -> Vec3 {
        Vec3::new((u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0)
    }

    /// The image point of a camera-frame point, or `None` behind the camera (z ≤ 0).
    #[inline]
    pub fn project(&self, p: Vec3) -> Option<(f64, f64)> {
        (p.z > 0.0).then(|| (self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy))
    }

    /// Horizontal field of view in degrees.
    pub fn hfov_deg(&self) -> f64 {
        2.0 * (self.width as f64 / 2.0 / self.fx).atan().to_degrees()
    }

    /// The intrinsics of the whole image resized to `width × height` (the image edges map
    /// to the new edges, as an area resize or pixel binning does; the factors along x and y
    /// may differ). With pixel centres at integers a point at `u` moves to
    /// `(u + ½)·s − ½`, so `cx' = (cx + ½)·sx − ½` and `fx' = fx·sx`. Errors for a zero
    /// size.
    pub fn scaled_to(&self, width: usize, height: usize) -> Result<Intrinsics> {
        if width == 0 || height == 0 || self.width == 0 || self.height == 0 {
            return Err(Error::invalid(
                "image size",
                format!("cannot scale {}x{} intrinsics to {width}x{height}", self.width, self.height),
            ));
        }
        let sx = width as f64 / self.width as f64;
        let sy = height as f64 / self.height as f64;
        Ok(Intrinsics {
            fx: self.fx * sx,
            fy: self.fy * sy,
            cx: (self.cx + 0.5) * sx - 0.5,
            cy: (self.cy + 0.5) * sy - 0.5,
            width,
            height,
        })
    }
}

/// A posed pinhole camera: `pose` maps the camera frame to the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Intrinsics.
    pub intrinsics: Intrinsics,
    /// Camera frame → world.
    pub pose: Transform,
}

impl Camera {
    /// World origin and unit direction of the ray through image point `(u, v)`.
    #[inline]
    pub fn ray(&self, u: f64, v: f64) -> (Vec3, Vec3) {
        (self.pose.translation, self.pose.apply_vector(self.intrinsics.direction(u, v)).normalized())
    }

    /// A world point in the camera frame.
    #[inline]
    pub fn to_camera(&self, world: Vec3) -> Vec3 {
        self.pose.inverse_apply_point(world)
    }

    /// Depth (metres along the optical axis) of a world point.
    #[inline]
    pub fn depth_of(&self, world: Vec3) -> f64 {
        self.to_camera(world).z
    }

    /// The image point of a world point, or `None` behind the camera.
    pub fn project(&self, world: Vec3) -> Option<(f64, f64)> {
        self.intrinsics.project(self.to_camera(world))
    }
}

/// The dot-pattern projector: a pinhole that casts a seeded pseudo-random pattern of
/// round dots, mounted between the cameras, optical axis parallel to theirs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Projector {
    /// Position in the left camera frame, metres (default: half the baseline along x).
    pub offset_m: [f64; 3],
    /// Horizontal field of view of the pattern, degrees (square pattern pixels).
    pub hfov_deg: f64,
    /// Pattern width in pattern pixels.
    pub pattern_width: usize,
    /// Pattern height in pattern pixels.
    pub pattern_height: usize,
    /// Mean number of dots per pattern pixel (dots are placed uniformly at random).
    pub dot_density: f64,
    /// Dot radius in pattern pixels.
    pub dot_radius_px: f64,
    /// Seed of the dot positions.
    pub seed: u64,
    /// Irradiance of a lit dot on a surface facing the projector at 1 m (inverse-square
    /// falloff), in the renderer's radiance units (1 = full scale at exposure 1).
    pub power: f64,
}

impl Projector {
    /// The projector's intrinsics over its pattern raster.
    pub fn intrinsics(&self) -> Result<Intrinsics> {
        Intrinsics::from_hfov(self.pattern_width, self.pattern_height, self.hfov_deg)
    }

    /// Errors for non-positive sizes, density or radius, or a non-finite power or offset.
    pub fn validate(&self) -> Result<()> {
        self.intrinsics()?;
        let bad = |what: &str, v: f64| {
            Error::invalid(format!("projector {what}"), format!("{v} must be finite and > 0"))
        };
        for (what, v) in
            [("dot density", self.dot_density), ("dot radius", self.dot_radius_px), ("power", self.power)]
        {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(what, v));
            }
        }
        if !self.offset_m.iter().all(|v| v.is_finite()) {
            return Err(Error::invalid("projector offset", format!("{:?} is not finite", self.offset_m)));
        }
        Ok(())
    }
}

/// A rectified stereo rig: the left (reference) camera at `pose`, the right camera
/// `baseline_m` further along the left camera's x axis with the same orientation and
/// intrinsics, and the projector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoRig {
    /// Intrinsics shared by both cameras.
    pub intrinsics: Intrinsics,
    /// Distance between the optical centres, metres (> 0).
    pub baseline_m: f64,
    /// Left camera frame → world.
    pub pose: Transform,
    /// The dot projector (its offset is in the left camera frame).
    pub projector: Projector,
}

/// The orientation of a camera looking straight down (−z world) with image x along
/// world +x and image y along world −y.
pub fn looking_down() -> Quat {
    Quat::from_axis_angle(Vec3::X, std::f64::consts::PI)
}

impl Default for StereoRig {
    /// An industrial active stereo sensor 1 m above the floor centre, looking down: 640×480,
    /// 45° horizontal field of view, 10 cm baseline, the projector midway.
    fn default() -> Self {
        StereoRig::looking_down_at(
            Intrinsics::from_hfov(640, 480, 45.0).expect("valid constants"),
            0.1,
            Vec3::new(0.0, 0.0, 1.0),
        )
    }
}

impl StereoRig {
    /// A rig whose left camera sits at `left_position` looking straight down, the projector
    /// midway along the baseline with the default pattern (55° wide, 1280×960 pattern
    /// pixels, 0.025 dots per pattern pixel of radius 1.6, power 1, seed 0).
    pub fn looking_down_at(intrinsics: Intrinsics, baseline_m: f64, left_position: Vec3) -> StereoRig {
        StereoRig {
            intrinsics,
            baseline_m,
            pose: Transform::new(looking_down(), left_position),
            projector: Projector {
                offset_m: [baseline_m / 2.0, 0.0, 0.0],
                hfov_deg: 55.0,
                pattern_width: 1280,
                pattern_height: 960,
                dot_density: 0.025,
                dot_radius_px: 1.6,
                seed: 0,
                power: 1.0,
            },
        }
    }

    /// Errors for bad intrinsics, a non-positive baseline or a bad projector.
    pub fn validate(&self) -> Result<()> {
        self.intrinsics.validate()?;
        if !(self.baseline_m.is_finite() && self.baseline_m > 0.0) {
            return Err(Error::invalid("baseline", format!("{} m must be finite and > 0", self.baseline_m)));
        }
        self.projector.validate()
    }

    /// The left (reference) camera.
    pub fn left(&self) -> Camera {
        Camera { intrinsics: self.intrinsics, pose: self.pose }
    }

    /// The right camera, `baseline_m` along the left camera's +x.
    pub fn right(&self) -> Camera {
        let shift = Transform::from_translation(Vec3::new(self.baseline_m, 0.0, 0.0));
        Camera { intrinsics: self.intrinsics, pose: self.pose * shift }
    }

    /// The projector as a posed pinhole over its pattern raster.
    pub fn projector_camera(&self) -> Result<Camera> {
        let shift = Transform::from_translation(Vec3::from_array(self.projector.offset_m));
        Ok(Camera { intrinsics: self.projector.intrinsics()?, pose: self.pose * shift })
    }

    /// Disparity in pixels of a point at depth `depth_m`: `d = fx · B / Z`.
    #[inline]
    pub fn disparity_from_depth(&self, depth_m: f64) -> f64 {
        disparity_from_depth(self.intrinsics.fx, self.baseline_m, depth_m)
    }

    /// Depth in metres of a disparity in pixels: `Z = fx · B / d`.
    #[inline]
    pub fn depth_from_disparity(&self, disparity_px: f64) -> f64 {
        depth_from_disparity(self.intrinsics.fx, self.baseline_m, disparity_px)
    }

    /// A disparity raster (pixels; non-finite or ≤ 0 = invalid) as a depth raster (metres
    /// along the optical axis; invalid stays invalid as `+inf`). Errors if the raster is
    /// not the rig's image size.
    pub fn depth_raster_from_disparity(&self, disparity_px: &Raster<f32>) -> Result<Raster<f32>> {
        let (w, h) = (self.intrinsics.width, self.intrinsics.height);
        if disparity_px.size() != (w, h) {
            return Err(Error::shape(
                "depth from disparity",
                format!("disparity {}x{} vs camera {w}x{h}", disparity_px.width, disparity_px.height),
            ));
        }
        Ok(disparity_px.map(|&d| self.depth_from_disparity(f64::from(d)) as f32))
    }
}

/// `d = fx · B / Z` (pixels from pixels, metres, metres); a non-finite or non-positive
/// depth is invalid and gives `f64::INFINITY` (invalid disparity).
#[inline]
pub fn disparity_from_depth(fx: f64, baseline_m: f64, depth_m: f64) -> f64 {
    if depth_m.is_finite() && depth_m > 0.0 {
        fx * baseline_m / depth_m
    } else {
        f64::INFINITY
    }
}

/// `Z = fx · B / d` (metres from pixels, metres, pixels); a non-finite or non-positive
/// disparity is invalid and gives `f64::INFINITY` (invalid depth).
#[inline]
pub fn depth_from_disparity(fx: f64, baseline_m: f64, disparity_px: f64) -> f64 {
    if disparity_px.is_finite() && disparity_px > 0.0 {
        fx * baseline_m / disparity_px
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_rig_matches_the_sensor_and_projects_consistently() {
        let rig = StereoRig::default();
        rig.validate().unwrap();
        assert!((rig.intrinsics.hfov_deg() - 45.0).abs() < 1e-9);
        let (left, right) = (rig.left(), rig.right());
        assert!((right.pose.translation - Vec3::new(0.1, 0.0, 1.0)).length() < 1e-12);
        // A floor point: depth 1 m in both cameras, disparity fx·B/Z between them.
        let p = Vec3::new(0.12, -0.07, 0.0);
        assert!((left.depth_of(p) - 1.0).abs() < 1e-12);
        let (ul, vl) = left.project(p).unwrap();
        let (ur, vr) = right.project(p).unwrap();
        assert!((vl - vr).abs() < 1e-9);
        assert!((ul - ur - rig.disparity_from_depth(1.0)).abs() < 1e-9);
        // Image x grows with world x, image y with world −y.
        assert!(ul > rig.intrinsics.cx && vl > rig.intrinsics.cy);
        let (o, d) = left.ray(ul, vl);
        let t = -o.z / d.z;
        assert!((o + d * t - p).length() < 1e-12);
        let proj = rig.projector_camera().unwrap();
        assert!((proj.pose.translation - Vec3::new(0.05, 0.0, 1.0)).length() < 1e-12);
    }

    #[test]
    fn disparity_and_depth_round_trip_and_invalid_stays_invalid() {
        let rig = StereoRig::default();
        for z in [0.3, 0.85, 1.0, 2.5] {
            assert!((rig.depth_from_disparity(rig.disparity_from_depth(z)) - z).abs() < 1e-12);
        }
        let disp = Raster::from_vec(2, 1, vec![77.25f32, f32::INFINITY]).unwrap();
        assert!(rig.depth_raster_from_disparity(&disp).is_err());
        let mut disp = Raster::filled(640, 480, f32::NAN);
        *disp.get_mut(1, 0) = 77.25;
        *disp.get_mut(2, 0) = f32::INFINITY;
        *disp.get_mut(3, 0) = 0.0;
        let depth = rig.depth_raster_from_disparity(&disp).unwrap();
        let expected = rig.intrinsics.fx * 0.1 / 77.25;
        assert!((f64::from(*depth.get(1, 0)) - expected).abs() < 1e-6);
        for x in [0, 2, 3] {
            assert!(!depth.get(x, 0).is_finite());
        }
    }

    #[test]
    fn bad_parameters_are_errors() {
        assert!(Intrinsics::from_hfov(640, 480, 180.0).is_err());
        assert!(Intrinsics::from_hfov(0, 480, 45.0).is_err());
        assert!(StereoRig { baseline_m: 0.0, ..StereoRig::default() }.validate().is_err());
        let mut rig = StereoRig::default();
        rig.projector.dot_density = -1.0;
        assert!(rig.validate().is_err());
        let k = Intrinsics::centred(640, 480, 500.0);
        let json = serde_json::to_string(&k).unwrap();
        assert_eq!(serde_json::from_str::<Intrinsics>(&json).unwrap(), k);
    }

    #[test]
    fn scaled_intrinsics_keep_the_image_edges_and_binned_pixel_centres() {
        let k = Intrinsics { fx: 612.5, fy: 608.25, cx: 321.7, cy: 236.9, width: 640, height: 480 };
        for (w, h) in [(320, 240), (160, 120), (1280, 960), (424, 240)] {
            let s = k.scaled_to(w, h).unwrap();
            // The rays through the image corners (pixel edges) are unchanged by a resize.
            let corners = |k: &Intrinsics| {
                let (r, b) = (k.width as f64 - 0.5, k.height as f64 - 0.5);
                [(-0.5, -0.5), (r, -0.5), (-0.5, b), (r, b)].map(|(u, v)| k.direction(u, v))
            };
            for (a, b) in corners(&k).iter().zip(corners(&s)) {
                assert!((*a - b).length() < 1e-12, "{w}x{h}: {a:?} vs {b:?}");
            }
        }
        // 2x2 binning: new pixel (i, j) covers old pixels 2i..2i+1, so its centre is the old
        // image point (2i + ½, 2j + ½).
        let half = k.scaled_to(320, 240).unwrap();
        for (i, j) in [(0.0, 0.0), (10.0, 7.0), (319.0, 239.0)] {
            let old = k.direction(2.0 * i + 0.5, 2.0 * j + 0.5);
            assert!((half.direction(i, j) - old).length() < 1e-12);
        }
        assert!(k.scaled_to(0, 240).is_err());
        assert_eq!(k.scaled_to(640, 480).unwrap(), k);
    }
}
