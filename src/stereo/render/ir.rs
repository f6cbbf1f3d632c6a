//! The active-stereo IR renderer: per camera, ambient light plus the projector's dots
//! (Lambertian, inverse-square falloff, shadow rays toward the projector), per-object
//! albedo, stratified supersampling, then the sensor model. The left camera also yields
//! exact depth and labels.

use super::pattern::DotPattern;
use super::primary::{depth_of, pixel_ray};
use super::sensor::read_pixel;
use super::settings::RenderSettings;
use super::tiles::render_pixels;
use crate::stereo::bvh::{Bvh, Hit, Ray, Vec3f};
use crate::stereo::camera::{Camera, StereoRig};
use crate::stereo::scene::Scene;
use crate::{Raster, Result};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Shadow rays start this far off the surface (metres), along its normal.
const SHADOW_OFFSET_M: f32 = 2e-5;

/// Exact depth (metres along the optical axis, `+inf` = no surface) and instance labels.
pub type DepthLabels = (Raster<f32>, Raster<u16>);

/// Everything rendered for one scene.
#[derive(Clone, Debug)]
pub struct StereoRender {
    /// Left (reference) IR image.
    pub left: Raster<u8>,
    /// Right IR image.
    pub right: Raster<u8>,
    /// Exact depth of the left camera, metres along its optical axis; `+inf` = no surface.
    pub depth_m: Raster<f32>,
    /// Instance labels of the left camera (0 = bin, floor or nothing).
    pub labels: Raster<u16>,
}

/// A scene ready to render: its BVH, the rig, the projector's pattern and the settings.
#[derive(Clone, Debug)]
pub struct Renderer {
    /// The scene's ray-tracing hierarchy.
    pub bvh: Bvh,
    rig: StereoRig,
    projector: Camera,
    pattern: DotPattern,
    settings: RenderSettings,
    albedo: Vec<f32>,
    labels: Vec<u16>,
}

impl Renderer {
    /// Validates everything, builds the scene's BVH and draws the projector's pattern.
    pub fn new(scene: &Scene, rig: &StereoRig, settings: &RenderSettings) -> Result<Renderer> {
        let pattern = DotPattern::new(&rig.projector)?;
        Renderer::with_pattern(scene, rig, settings, pattern)
    }

    /// As [`Renderer::new`] with a pattern already drawn (the pattern only depends on the
    /// projector, so a dataset draws it once).
    pub fn with_pattern(
        scene: &Scene,
        rig: &StereoRig,
        settings: &RenderSettings,
        pattern: DotPattern,
    ) -> Result<Renderer> {
        rig.validate()?;
        settings.validate()?;
        Ok(Renderer {
            bvh: scene.build_bvh()?,
            rig: *rig,
            projector: rig.projector_camera()?,
            pattern,
            settings: *settings,
            albedo: scene.albedos(),
            labels: scene.labels(),
        })
    }

    /// Both IR images, the left depth and the left labels.
    pub fn render_stereo(&self) -> StereoRender {
        let (left, depth_labels) = self.render_camera(&self.rig.left(), 0, true);
        let (right, _) = self.render_camera(&self.rig.right(), 1, false);
        let (depth_m, labels) = depth_labels.expect("asked for depth and labels");
        StereoRender { left, right, depth_m, labels }
    }

    /// The IR image of `camera` (`camera_tag` decorrelates its noise from other cameras);
    /// with `with_truth`, also exact depth and labels at pixel centres.
    pub fn render_camera(
        &self,
        camera: &Camera,
        camera_tag: u64,
        with_truth: bool,
    ) -> (Raster<u8>, Option<DepthLabels>) {
        let k = camera.intrinsics;
        let s = &self.settings;
        let spp = s.samples_per_pixel as usize;
        let strata_x = (spp as f64).sqrt().ceil() as usize;
        let strata_y = spp.div_ceil(strata_x);
        let seed = mix(s.seed, camera_tag);
        let pixels = render_pixels(
            k.width,
            k.height,
            |band| StdRng::seed_from_u64(mix(seed, band as u64)),
            |x, y, rng| {
                let (u, v) = (x as f64, y as f64);
                let mut truth = (f32::INFINITY, 0u16);
                let mut radiance = 0.0f32;
                if spp == 1 {
                    let (ray, cos) = pixel_ray(camera, u, v);
                    let hit = self.bvh.intersect(&ray);
                    truth = (depth_of(hit.as_ref(), cos), self.label(hit.as_ref()));
                    radiance = self.shade(&ray, hit.as_ref());
                } else {
                    if with_truth {
                        let (ray, cos) = pixel_ray(camera, u, v);
                        let hit = self.bvh.intersect(&ray);
                        truth = (depth_of(hit.as_ref(), cos), self.label(hit.as_ref()));
                    }
                    for i in 0..spp {
                        let du = ((i % strata_x) as f64 + rng.random::<f64>()) / strata_x as f64 - 0.5;
                        let dv = ((i / strata_x) as f64 + rng.random::<f64>()) / strata_y as f64 - 0.5;
                        let (ray, _) = pixel_ray(camera, u + du, v + dv);
                        radiance += self.shade(&ray, self.bvh.intersect(&ray).as_ref());
                    }
                    radiance /= spp as f32;
                }
                (read_pixel(radiance, s, rng), truth.0, truth.1)
            },
        );
        let image = pixels.map(|p| p.0);
        let truth = with_truth.then(|| (pixels.map(|p| p.1), pixels.map(|p| p.2)));
        (image, truth)
    }

    #[inline]
    fn label(&self, hit: Option<&Hit>) -> u16 {
        hit.map_or(0, |h| self.labels[h.instance as usize])
    }

    /// Radiance along `ray` given its closest hit: albedo × (ambient + projector
    /// irradiance), the projector term zero when the point faces away, lies outside the
    /// pattern, falls between dots, or is shadowed.
    #[inline]
    fn shade(&self, ray: &Ray, hit: Option<&Hit>) -> f32 {
        let Some(hit) = hit else { return 0.0 };
        let albedo = self.albedo[hit.instance as usize];
        let p = ray.at(hit.t);
        let irradiance =
            self.settings.ambient + self.projector_irradiance(p, self.bvh.normal(hit, ray.direction));
        albedo * irradiance
    }

    /// Irradiance from the projector at surface point `p` with normal `n` facing the
    /// viewer.
    #[inline]
    pub(crate) fn projector_irradiance(&self, p: Vec3f, n: Vec3f) -> f32 {
        let origin = Vec3f::from_f64(self.projector.pose.translation);
        let to_projector = origin - p;
        let dist2 = to_projector.dot(to_projector);
        let dist = dist2.sqrt();
        let cos = n.dot(to_projector) / dist;
        if cos <= 0.0 {
            return 0.0;
        }
        let Some((pu, pv)) = self.projector.project(p.to_f64()) else { return 0.0 };
        let dots = self.pattern.sample(pu as f32, pv as f32);
        if dots <= 0.0 {
            return 0.0;
        }
        if self.settings.shadows {
            let start = p + n * SHADOW_OFFSET_M;
            let to = origin - start;
            let shadow = Ray { origin: start, direction: to, t_max: 1.0 - 1e-4 };
            if self.bvh.occluded(&shadow) {
                return 0.0;
            }
        }
        self.rig.projector.power as f32 * dots * cos / dist2
    }
}

/// A seed derived from two numbers (splitmix64 finaliser), for per-band streams.
fn mix(a: u64, b: u64) -> u64 {
    let mut z = a ^ b.wrapping_add(0x9E37_79B9_7F4A_7C15).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
