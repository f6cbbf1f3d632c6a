//! The active-stereo IR renderer: per camera, ambient light plus the projector's dots
//! (Lambertian, inverse-square falloff, shadow rays toward the projector), per-object
//! albedo, stratified supersampling, then the sensor model. The left camera also yields
//! exact depth and labels.

use super::pattern::DotPattern;
use super::primary::{block_rays, depth_of};
use super::sensor::read_pixel;
use super::settings::RenderSettings;
use super::tiles::render_blocks;
use crate::stereo::bvh::{Bvh, Hit, Ray, RayPacket, Vec3f, LANES};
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
///
/// ```
/// use pileseg::geom::{cuboid, Quat, Transform, Vec3};
/// use pileseg::stereo::render::unoccluded_pixel_count;
/// use pileseg::stereo::{BinGeometry, Intrinsics, RenderSettings, Renderer, Scene, StereoRig};
/// use std::sync::Arc;
///
/// let mut scene = Scene::new();
/// scene.add_bin(&BinGeometry::default())?;
/// let pose = Transform::new(Quat::IDENTITY, Vec3::new(0.0, 0.0, 0.03));
/// let object = scene.add(Arc::new(cuboid(Vec3::splat(0.03))?), pose, Vec3::splat(1.0), 1, 0.7);
/// let k = Intrinsics::from_hfov(80, 60, 45.0)?; // a small image keeps the doctest quick
/// let rig = StereoRig::looking_down_at(k, 0.1, Vec3::new(0.0, 0.0, 1.0));
/// let out = Renderer::new(&scene, &rig, &RenderSettings::default())?.render_stereo();
/// let visible = out.labels.data.iter().filter(|&&l| l == 1).count();
/// assert!(visible > 0 && visible == unoccluded_pixel_count(&scene, object, &rig.left())?);
/// assert!((out.depth_m.get(40, 30) - 0.94).abs() < 1e-5); // the cube's top, 6 cm high
/// # Ok::<(), pileseg::Error>(())
/// ```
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
        let pixels = render_blocks(
            k.width,
            k.height,
            |band| StdRng::seed_from_u64(mix(seed, band as u64)),
            |x0, y0, rng| {
                let mut radiance = [0.0f32; LANES];
                let mut truth = [(f32::INFINITY, 0u16); LANES];
                if spp == 1 || with_truth {
                    let (packet, cos) = block_rays(camera, x0, y0, |_| (0.0, 0.0));
                    let hits = self.bvh.intersect_packet(&packet);
                    truth = std::array::from_fn(|i| {
                        (depth_of(hits[i].as_ref(), cos[i]), self.label(hits[i].as_ref()))
                    });
                    if spp == 1 {
                        radiance = self.shade(&packet, &hits);
                    }
                }
                if spp > 1 {
                    for sample in 0..spp {
                        let (cell_x, cell_y) = ((sample % strata_x) as f64, (sample / strata_x) as f64);
                        let (packet, _) = block_rays(camera, x0, y0, |_| {
                            let du = (cell_x + rng.random::<f64>()) / strata_x as f64 - 0.5;
                            let dv = (cell_y + rng.random::<f64>()) / strata_y as f64 - 0.5;
                            (du, dv)
                        });
                        let shaded = self.shade(&packet, &self.bvh.intersect_packet(&packet));
                        for (r, v) in radiance.iter_mut().zip(shaded) {
                            *r += v / spp as f32;
                        }
                    }
                }
                std::array::from_fn(|i| (read_pixel(radiance[i], s, rng), truth[i].0, truth[i].1))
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

    /// Radiance along each lane's ray given its closest hit: albedo × (ambient + projector
    /// irradiance), the projector term zero when the point faces away, lies outside the
    /// pattern, falls between dots, or is shadowed (one shadow-ray packet per block).
    fn shade(&self, packet: &RayPacket, hits: &[Option<Hit>; LANES]) -> [f32; LANES] {
        let mut radiance = [0.0f32; LANES];
        let mut lit = [0.0f32; LANES];
        let mut shadow_rays = RayPacket::default();
        for (i, hit) in hits.iter().enumerate() {
            let Some(hit) = hit else { continue };
            let ray = packet.ray(i);
            let albedo = self.albedo[hit.instance as usize];
            radiance[i] = albedo * self.settings.ambient;
            if let Some((irradiance, shadow)) =
                self.projector_light(ray.at(hit.t), self.bvh.normal(hit, ray.direction))
            {
                lit[i] = albedo * irradiance;
                shadow_rays.set(i, &shadow);
            }
        }
        let blocked =
            if self.settings.shadows { self.bvh.occluded_packet(&shadow_rays) } else { [false; LANES] };
        for i in 0..LANES {
            if !blocked[i] {
                radiance[i] += lit[i];
            }
        }
        radiance
    }

    /// The projector's irradiance at surface point `p` with normal `n` (facing the viewer)
    /// if nothing were in the way, and the shadow ray that decides whether something is;
    /// `None` when the point faces away, lies outside the pattern or between dots.
    #[inline]
    fn projector_light(&self, p: Vec3f, n: Vec3f) -> Option<(f32, Ray)> {
        let origin = Vec3f::from_f64(self.projector.pose.translation);
        let to_projector = origin - p;
        let dist2 = to_projector.dot(to_projector);
        let cos = n.dot(to_projector) / dist2.sqrt();
        if cos <= 0.0 {
            return None;
        }
        let (pu, pv) = self.projector.project(p.to_f64())?;
        let dots = self.pattern.sample(pu as f32, pv as f32);
        if dots <= 0.0 {
            return None;
        }
        let start = p + n * SHADOW_OFFSET_M;
        let shadow = Ray { origin: start, direction: origin - start, t_max: 1.0 - 1e-4 };
        Some((self.rig.projector.power as f32 * dots * cos / dist2, shadow))
    }
}

/// A seed derived from two numbers (splitmix64 finaliser), for per-band streams.
fn mix(a: u64, b: u64) -> u64 {
    let mut z = a ^ b.wrapping_add(0x9E37_79B9_7F4A_7C15).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
