//! One synthetic scene, as the paper makes them: drop a random number of catalogue
//! objects into the bin, render the active stereo pair, match it with SGM as a sensor
//! would, and derive everything a training sample needs (exact depth, labels, contours by
//! the 3×3 rule, and per instance its visibility and whether it is graspable).

use super::catalogue::{Catalogue, ObjectInstance, RandomFamily, RandomShape, RANDOM_SHAPE_NAMES};
use super::{edge_map, encode_depth, GeneratorConfig, ObjectMeta, Scene, SceneKind, SceneMeta};
use crate::geom::Vec3;
use crate::sim::drop::BodyOutcome;
use crate::sim::{run_drop, BinSpec, DropObject, DropScenario};
use crate::stereo::render::{unoccluded_pixel_count, DotPattern, Renderer};
use crate::stereo::sgm::{match_pair, Paths, SgmParams};
use crate::stereo::{BinGeometry, Intrinsics, StereoRig};
use crate::{Error, Result};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::sync::Arc;
use std::time::Instant;

/// Seconds spent in each stage of one scene.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageTimes {
    /// Drawing the objects and the drop simulation to rest.
    pub drop_s: f64,
    /// BVH build and the stereo IR render with exact depth and labels.
    pub render_s: f64,
    /// Semi-global matching and depth conversion.
    pub sgm_s: f64,
    /// Unoccluded renders of each object, visibility and contours.
    pub labels_s: f64,
    /// Physics steps of the drop.
    pub drop_steps: u64,
    /// Simulated seconds of the drop.
    pub simulated_s: f64,
}

/// SplitMix64: a well-mixed 64-bit function, used to derive independent seeds.
pub fn mix_seed(a: u64, b: u64) -> u64 {
    let mut z = a ^ b.wrapping_mul(0x9e37_79b9_7f4a_7c15).wrapping_add(0x6a09_e667_f3bc_c909);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Everything that stays the same from scene to scene: the catalogue, the rig and its
/// pattern, the drop scenario and the matcher.
#[derive(Clone, Debug)]
pub struct SceneGenerator {
    /// The settings.
    pub config: GeneratorConfig,
    /// The object types.
    pub catalogue: Catalogue,
    /// The stereo rig looking down at the bin.
    pub rig: StereoRig,
    /// The drop scenario (bin, physics, rest criteria).
    pub scenario: DropScenario,
    /// The matcher's parameters (disparity range from the scene's depth range).
    pub sgm: SgmParams,
    bin: BinGeometry,
    pattern: Arc<DotPattern>,
}

impl SceneGenerator {
    /// Validates `config`, builds the catalogue (with user meshes) and the rig. With
    /// random objects, no user mesh may carry one of their names.
    pub fn new(config: &GeneratorConfig) -> Result<SceneGenerator> {
        config.validate()?;
        let catalogue = Catalogue::new(config.mesh_dir.as_deref())?;
        SceneGenerator::with_catalogue(config, catalogue)
    }

    /// Like [`SceneGenerator::new`] with a catalogue already built (from the same
    /// `mesh_dir`), for generating many scenes of different settings without reloading
    /// the meshes.
    pub fn with_catalogue(config: &GeneratorConfig, catalogue: Catalogue) -> Result<SceneGenerator> {
        if config.random_shapes > 0.0 {
            if let Some(t) = catalogue.types.iter().find(|t| RANDOM_SHAPE_NAMES.contains(&t.name.as_str())) {
                return Err(Error::invalid(
                    "mesh dir",
                    format!("type {:?} has the name of a random object family; rename its file", t.name),
                ));
            }
        }
        let Parts { rig, scenario, sgm, bin } = parts(config)?;
        let pattern = Arc::new(DotPattern::new(&rig.projector)?);
        Ok(SceneGenerator { config: config.clone(), catalogue, rig, scenario, sgm, bin, pattern })
    }

    /// Errors naming the first setting of `config` that a generator cannot be built from
    /// (out of its domain, or a rig, renderer or matcher it implies that is not valid),
    /// without building the catalogue or the dot pattern.
    pub fn check(config: &GeneratorConfig) -> Result<()> {
        config.render.validate()?;
        parts(config).map(|_| ())
    }

    /// The names objects of this generator's scenes can carry (the COCO categories): the
    /// catalogue's types, then [`RANDOM_SHAPE_NAMES`] when random objects are drawn.
    pub fn categories(&self) -> Vec<String> {
        let mut names = self.catalogue.names();
        if self.config.random_shapes > 0.0 {
            names.extend(RANDOM_SHAPE_NAMES.iter().map(|n| n.to_string()));
        }
        names
    }

    /// Draws the objects of the scene of `seed`: their count, types and instances. With
    /// `random_shapes` > 0, each drop of a multi scene (each mono scene) is a random object
    /// with that probability; at 0 no extra number is drawn, so scenes are as without it.
    pub fn draw_objects(&self, seed: u64) -> Result<Vec<ObjectInstance>> {
        let mut rng = StdRng::seed_from_u64(mix_seed(seed, 1));
        let [lo, hi] = self.config.objects;
        let count = rng.random_range(lo..=hi);
        let types = self.catalogue.types.len();
        let mono_type = rng.random_range(0..types);
        let p = self.config.random_shapes;
        let mono_random = match self.config.kind {
            SceneKind::Mono if p > 0.0 && rng.random::<f64>() < p => Some(RandomFamily::draw_any(&mut rng)?),
            _ => None,
        };
        (0..count)
            .map(|_| match (self.config.kind, &mono_random) {
                (SceneKind::Mono, Some(shape)) => self.instantiate_random(shape, &mut rng),
                (SceneKind::Mono, None) => self.catalogue.types[mono_type].instantiate(mono_type, &mut rng),
                (SceneKind::Multi, _) => {
                    if p > 0.0 && rng.random::<f64>() < p {
                        let shape = RandomFamily::draw_any(&mut rng)?;
                        self.instantiate_random(&shape, &mut rng)
                    } else {
                        let t = rng.random_range(0..types);
                        self.catalogue.types[t].instantiate(t, &mut rng)
                    }
                }
            })
            .collect()
    }

    /// An instance of a random object, its type index after the catalogue's types.
    fn instantiate_random(&self, shape: &RandomShape, rng: &mut StdRng) -> Result<ObjectInstance> {
        let name = shape.object.name.as_str();
        let k = RANDOM_SHAPE_NAMES.iter().position(|&n| n == name).ok_or_else(|| {
            Error::invalid("random object", format!("{name:?} is not a random family name"))
        })?;
        shape.object.instantiate(self.catalogue.types.len() + k, rng)
    }

    /// Generates the scene of `seed` (deterministic: the same seed gives the same scene).
    pub fn generate(&self, seed: u64) -> Result<(Scene, StageTimes)> {
        let clock = Instant::now();
        let objects = self.draw_objects(seed)?;
        let drops: Vec<DropObject> = objects
            .iter()
            .map(|o| DropObject {
                shape: o.shape.clone(),
                density: self.config.density_kg_m3,
                friction: self.config.friction,
                restitution: self.config.restitution,
            })
            .collect();
        let outcome = run_drop(&drops, &self.scenario, mix_seed(seed, 2))?;
        let drop_s = clock.elapsed().as_secs_f64();
        let (scene, times) = self.assemble(seed, &objects, &outcome.bodies)?;
        let (drop_steps, simulated_s) = (outcome.stats.steps, outcome.stats.simulated_seconds);
        Ok((scene, StageTimes { drop_s, drop_steps, simulated_s, ..times }))
    }

    /// Renders, matches and labels `objects` at the final `bodies` of a drop (one per
    /// object, in order): the part of [`SceneGenerator::generate`] after the physics, also
    /// usable on hand-placed objects. The drop time of the returned times is 0.
    pub fn assemble(
        &self,
        seed: u64,
        objects: &[ObjectInstance],
        bodies: &[BodyOutcome],
    ) -> Result<(Scene, StageTimes)> {
        if objects.len() != bodies.len() || objects.len() > usize::from(u16::MAX) {
            return Err(Error::invalid(
                "scene objects",
                format!("{} objects and {} poses (at most 65535)", objects.len(), bodies.len()),
            ));
        }
        let mut times = StageTimes::default();
        let clock = Instant::now();
        let mut world = crate::stereo::Scene::new();
        for (i, (o, body)) in objects.iter().zip(bodies).enumerate() {
            world.add(o.render_mesh.clone(), body.pose, o.scale, (i + 1) as u16, o.albedo as f32);
        }
        world.add_bin(&self.bin)?;
        let settings = crate::stereo::RenderSettings { seed: mix_seed(seed, 3), ..self.config.render };
        let renderer = Renderer::with_pattern(&world, &self.rig, &settings, self.pattern.clone())?;
        let render = renderer.render_stereo();
        times.render_s = clock.elapsed().as_secs_f64();

        let clock = Instant::now();
        let disparity = match_pair(&render.left, &render.right, &self.sgm)?;
        let depth_m = self.rig.depth_raster_from_disparity(&disparity)?;
        times.sgm_s = clock.elapsed().as_secs_f64();

        let clock = Instant::now();
        let camera = self.rig.left();
        let alone = (0..objects.len())
            .map(|i| unoccluded_pixel_count(&world, i, &camera).map(|n| n as u64))
            .collect::<Result<Vec<u64>>>()?;
        let visibility = super::visibility::visibility(&render.labels, &alone, &self.config.grasp);
        let edges = edge_map(&render.labels);
        times.labels_s = clock.elapsed().as_secs_f64();

        let scale_mm = self.config.depth_scale_mm;
        let meta = SceneMeta {
            intrinsics: self.rig.intrinsics,
            baseline_m: self.rig.baseline_m,
            projector: self.rig.projector,
            depth_scale_mm: scale_mm,
            seed,
            kind: self.config.kind,
            camera_pose: self.rig.pose.into(),
            objects: objects
                .iter()
                .zip(bodies)
                .zip(&visibility)
                .enumerate()
                .map(|(i, ((o, body), v))| ObjectMeta {
                    id: (i + 1) as u16,
                    name: o.name.clone(),
                    scale: o.scale.to_array(),
                    pose: body.pose.into(),
                    visible_px: v.visible_px,
                    visible_fraction: v.visible_fraction,
                    one_piece: v.one_piece,
                    graspable: v.graspable,
                    albedo: o.albedo,
                    at_rest: body.resting,
                    inside_bin: body.inside_bin,
                })
                .collect(),
            setup: None,
        };
        let scene = Scene {
            meta,
            left: render.left,
            right: render.right,
            depth: encode_depth(&depth_m, scale_mm),
            depth_gt: encode_depth(&render.depth_m, scale_mm),
            disparity,
            labels: render.labels,
            edges,
        };
        Ok((scene, times))
    }
}

/// What [`SceneGenerator`] derives from its settings besides the catalogue and the pattern.
struct Parts {
    rig: StereoRig,
    scenario: DropScenario,
    sgm: SgmParams,
    bin: BinGeometry,
}

/// Validates `config` and derives the rig, the drop scenario, the matcher and the bin.
fn parts(config: &GeneratorConfig) -> Result<Parts> {
    config.validate()?;
    let intrinsics = Intrinsics::from_hfov(config.width, config.height, config.hfov_deg)?;
    let mut rig = StereoRig::looking_down_at(
        intrinsics,
        config.baseline_m,
        Vec3::new(0.0, 0.0, config.camera_height_m),
    );
    rig.projector = config.projector;
    rig.validate()?;
    let bin_spec = BinSpec {
        inner_x: config.bin_inner_m[0],
        inner_y: config.bin_inner_m[1],
        wall_height: config.bin_wall_height_m,
        ..BinSpec::default()
    };
    let bin = BinGeometry {
        inner_size_m: config.bin_inner_m,
        wall_height_m: bin_spec.wall_height,
        wall_thickness_m: bin_spec.wall_thickness,
        floor_thickness_m: bin_spec.floor_thickness,
        ..BinGeometry::default()
    };
    let scenario = DropScenario {
        bin: bin_spec,
        release_interval: config.release_interval_s,
        settle_limit: config.settle_limit_s,
        ..DropScenario::default()
    };
    // Disparities from the ground under the bin (plus margin) up to 0.4 m above the floor.
    let far = config.camera_height_m + bin.floor_thickness_m + 0.1;
    let near = (config.camera_height_m - 0.4).max(0.1);
    let d_min = rig.disparity_from_depth(far).floor().max(0.0) as i32;
    let d_max = rig.disparity_from_depth(near).ceil() as usize;
    let num_disp = (d_max.saturating_sub(d_min as usize) + 1).div_ceil(16).max(1) * 16;
    let paths = match config.sgm_paths {
        4 => Paths::Four,
        16 => Paths::Sixteen,
        _ => Paths::Eight,
    };
    let sgm = SgmParams { paths, ..SgmParams::with_range(d_min, num_disp) };
    sgm.validate()?;
    Ok(Parts { rig, scenario, sgm, bin })
}
