//! The successive-drop scenario (Grard et al. 2018; `benches/README.md`, "Drop scenario"):
//! a static open bin, objects released one by one above it at random positions and
//! uniformly random orientations, then simulated until every body rests or a time limit.

use super::body::{BodyDesc, BodyKind};
use super::params::SimParams;
use super::shape::Shape;
use super::world::World;
use crate::geom::{Quat, Transform, Vec3};
use crate::{Error, Result};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::sync::Arc;

/// An open box of static slabs: the interior floor is `inner_x × inner_y` (m), centred on
/// the origin with its top at z = 0; four walls of `wall_height` stand around it.
#[derive(Clone, Debug, PartialEq)]
pub struct BinSpec {
    /// Interior length along x (m).
    pub inner_x: f64,
    /// Interior width along y (m).
    pub inner_y: f64,
    /// Wall height above the floor top (m).
    pub wall_height: f64,
    /// Wall thickness (m).
    pub wall_thickness: f64,
    /// Floor thickness (m).
    pub floor_thickness: f64,
    /// Friction of the bin surfaces.
    pub friction: f64,
    /// Restitution of the bin surfaces.
    pub restitution: f64,
}

impl Default for BinSpec {
    /// The bin of `benches/README.md` ("Drop scenario"): 0.5 m × 0.4 m, walls 0.2 m, 1 cm
    /// walls, 2 cm floor.
    fn default() -> Self {
        BinSpec {
            inner_x: 0.5,
            inner_y: 0.4,
            wall_height: 0.2,
            wall_thickness: 0.01,
            floor_thickness: 0.02,
            friction: 0.5,
            restitution: 0.1,
        }
    }
}

impl BinSpec {
    /// The five slabs as (half extents, centre), floor first.
    pub fn slabs(&self) -> Vec<(Vec3, Vec3)> {
        let (hx, hy, t, h) = (self.inner_x / 2.0, self.inner_y / 2.0, self.wall_thickness, self.wall_height);
        vec![
            (
                Vec3::new(hx + t, hy + t, self.floor_thickness / 2.0),
                Vec3::new(0.0, 0.0, -self.floor_thickness / 2.0),
            ),
            (Vec3::new(t / 2.0, hy + t, h / 2.0), Vec3::new(hx + t / 2.0, 0.0, h / 2.0)),
            (Vec3::new(t / 2.0, hy + t, h / 2.0), Vec3::new(-hx - t / 2.0, 0.0, h / 2.0)),
            (Vec3::new(hx, t / 2.0, h / 2.0), Vec3::new(0.0, hy + t / 2.0, h / 2.0)),
            (Vec3::new(hx, t / 2.0, h / 2.0), Vec3::new(0.0, -hy - t / 2.0, h / 2.0)),
        ]
    }

    /// Whether a point lies inside the bin's interior (above the floor, within the walls).
    pub fn contains(&self, p: Vec3) -> bool {
        p.x.abs() <= self.inner_x / 2.0 && p.y.abs() <= self.inner_y / 2.0 && p.z >= 0.0
    }

    fn validate(&self) -> Result<()> {
        for (what, v) in [
            ("inner_x", self.inner_x),
            ("inner_y", self.inner_y),
            ("wall_height", self.wall_height),
            ("wall_thickness", self.wall_thickness),
            ("floor_thickness", self.floor_thickness),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(
                    format!("BinSpec.{what}"),
                    format!("must be finite and > 0, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

/// One object to drop: its collision shape (already scaled) and material.
#[derive(Clone, Debug)]
pub struct DropObject {
    /// Collision shape in the object's frame (the frame its render mesh uses).
    pub shape: Arc<Shape>,
    /// Density (kg/m³).
    pub density: f64,
    /// Friction coefficient (pair value: geometric mean with the other surface).
    pub friction: f64,
    /// Restitution (pair value: the larger of the two).
    pub restitution: f64,
}

/// How the drops happen and when the pile counts as resting.
#[derive(Clone, Debug, PartialEq)]
pub struct DropScenario {
    /// The bin.
    pub bin: BinSpec,
    /// Simulation parameters.
    pub params: SimParams,
    /// Object i is released at `i · release_interval` (s).
    pub release_interval: f64,
    /// Release heights of the object's frame origin above the floor top (m), uniform.
    pub release_height: (f64, f64),
    /// Simulated time allowed after the last release (s).
    pub settle_limit: f64,
    /// A body rests below this linear speed (m/s)…
    pub rest_linear_speed: f64,
    /// …and this angular speed (rad/s)…
    pub rest_angular_speed: f64,
    /// …when all bodies have done so for this many consecutive steps.
    pub rest_steps: u32,
}

impl Default for DropScenario {
    /// The scenario of `benches/README.md` ("Drop scenario").
    fn default() -> Self {
        DropScenario {
            bin: BinSpec::default(),
            // Ideal rolling never stops a cylinder on its side: give contacts 1 mm of
            // rolling resistance so piles come to rest.
            params: SimParams { rolling_resistance: 1e-3, ..SimParams::default() },
            release_interval: 0.25,
            release_height: (0.30, 0.40),
            settle_limit: 10.0,
            rest_linear_speed: 0.01,
            rest_angular_speed: 0.1,
            rest_steps: 24,
        }
    }
}

/// The final state of one dropped object.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyOutcome {
    /// World pose of the object's frame.
    pub pose: Transform,
    /// Below the rest speeds at the end.
    pub resting: bool,
    /// Its island was asleep at the end.
    pub sleeping: bool,
    /// Its centre of mass is inside the bin interior.
    pub inside_bin: bool,
}

/// Figures of a whole run.
#[derive(Clone, Debug, PartialEq)]
pub struct DropStats {
    /// Steps simulated.
    pub steps: u64,
    /// Simulated seconds in total.
    pub simulated_seconds: f64,
    /// Whether every body came to rest before the limit.
    pub rest_reached: bool,
    /// Simulated time at the first step of the final resting streak (s), if reached.
    pub time_to_rest: Option<f64>,
    /// Deepest interpenetration at the end, bin included (m).
    pub max_penetration: f64,
    /// Top of the highest object above the floor (m).
    pub pile_height: f64,
    /// Objects whose centre of mass is not inside the bin.
    pub bodies_outside: usize,
}

/// Everything [`run_drop`] returns.
#[derive(Clone, Debug, PartialEq)]
pub struct DropOutcome {
    /// Per object, in input order.
    pub bodies: Vec<BodyOutcome>,
    /// Run figures.
    pub stats: DropStats,
    /// [`World::state_hash`] of the final state.
    pub state_hash: u64,
}

/// Drops `objects` in order into the bin of `scenario` and simulates until the pile rests
/// (or `settle_limit` after the last release). Every random draw comes from `seed`:
/// per object x, y (kept one bounding radius from the walls), height, then the three
/// numbers of [`Quat::from_uniform`]. Errors on an empty list or bad parameters.
pub fn run_drop(objects: &[DropObject], scenario: &DropScenario, seed: u64) -> Result<DropOutcome> {
    if objects.is_empty() {
        return Err(Error::invalid("objects", "nothing to drop"));
    }
    scenario.bin.validate()?;
    let (z0, z1) = scenario.release_height;
    let interval_ok = scenario.release_interval.is_finite() && scenario.release_interval >= 0.0;
    if !(z0.is_finite() && z1.is_finite() && z0 <= z1 && interval_ok) {
        return Err(Error::invalid(
            "DropScenario",
            "release heights must be ordered and finite, the interval >= 0",
        ));
    }
    let mut world = World::new(scenario.params.clone())?;
    let bin = &scenario.bin;
    for (half, centre) in bin.slabs() {
        let mut desc = BodyDesc::new(
            Arc::new(Shape::cuboid(half)?),
            Transform::from_translation(centre),
            BodyKind::Static,
        );
        desc.friction = bin.friction;
        desc.restitution = bin.restitution;
        world.add_body(&desc)?;
    }
    let first = world.bodies().len();
    let mut rng = StdRng::seed_from_u64(seed);
    let mut pending = Vec::with_capacity(objects.len());
    for o in objects {
        let radius = o.shape.bounding_radius();
        let margin = radius.min(0.5 * bin.inner_x.min(bin.inner_y) - 0.005).max(0.0);
        let (hx, hy) = (bin.inner_x / 2.0 - margin, bin.inner_y / 2.0 - margin);
        let x = if hx > 0.0 { rng.random_range(-hx..hx) } else { 0.0 };
        let y = if hy > 0.0 { rng.random_range(-hy..hy) } else { 0.0 };
        let z = if z1 > z0 { rng.random_range(z0..z1) } else { z0 };
        let q = Quat::from_uniform(rng.random::<f64>(), rng.random::<f64>(), rng.random::<f64>());
        let mut desc =
            BodyDesc::new(o.shape.clone(), Transform::new(q, Vec3::new(x, y, z)), BodyKind::Dynamic);
        desc.density = o.density;
        desc.friction = o.friction;
        desc.restitution = o.restitution;
        pending.push(desc);
    }
    let dt = scenario.params.dt;
    let release_step = |i: usize| (i as f64 * scenario.release_interval / dt).round() as u64;
    let last_release = release_step(objects.len() - 1);
    let limit = last_release + (scenario.settle_limit / dt).round() as u64;
    let mut next = 0;
    let mut streak = 0u32;
    let mut rest_step = None;
    loop {
        while next < pending.len() && release_step(next) <= world.steps() {
            world.add_body(&pending[next])?;
            next += 1;
        }
        if world.steps() >= limit {
            break;
        }
        world.step();
        if next == pending.len() {
            let all_rest = world.bodies()[first..].iter().all(|b| {
                b.linear_velocity().length() < scenario.rest_linear_speed
                    && b.angular_velocity().length() < scenario.rest_angular_speed
            });
            streak = if all_rest { streak + 1 } else { 0 };
            if streak >= scenario.rest_steps {
                rest_step = Some(world.steps() + 1 - u64::from(streak));
                break;
            }
        }
    }
    let max_penetration = world.max_penetration();
    let mut bodies = Vec::with_capacity(objects.len());
    let mut pile_height = 0.0f64;
    for b in &world.bodies()[first..] {
        let pose = b.pose();
        pile_height = pile_height.max(b.shape().aabb(&pose).max.z);
        bodies.push(BodyOutcome {
            pose,
            resting: b.linear_velocity().length() < scenario.rest_linear_speed
                && b.angular_velocity().length() < scenario.rest_angular_speed,
            sleeping: b.is_sleeping(),
            inside_bin: bin.contains(b.center_of_mass()),
        });
    }
    let bodies_outside = bodies.iter().filter(|b| !b.inside_bin).count();
    Ok(DropOutcome {
        stats: DropStats {
            steps: world.steps(),
            simulated_seconds: world.time(),
            rest_reached: rest_step.is_some(),
            time_to_rest: rest_step.map(|s| s as f64 * dt),
            max_penetration,
            pile_height,
            bodies_outside,
        },
        state_hash: world.state_hash(),
        bodies,
    })
}

/// The object mix of the `drop/*` benchmarks (`benches/README.md`, "Drop scenario"): object
/// i is a box with sides U(3, 8) cm (i mod 3 = 0), a cylinder of radius U(2, 4) cm and
/// height U(4, 10) cm (1), or the convex hull of 30 points uniform in a ball of radius
/// 2.5 cm (2); density 500 kg/m³, friction 0.5, restitution 0.1.
pub fn bench_objects(n: usize, seed: u64) -> Result<Vec<DropObject>> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|i| {
            let shape = match i % 3 {
                0 => Shape::cuboid(Vec3::new(
                    rng.random_range(0.015..0.04),
                    rng.random_range(0.015..0.04),
                    rng.random_range(0.015..0.04),
                ))?,
                1 => Shape::cylinder(rng.random_range(0.02..0.04), rng.random_range(0.02..0.05))?,
                _ => {
                    let pts: Vec<Vec3> = (0..30)
                        .map(|_| loop {
                            let p = Vec3::new(
                                rng.random_range(-1.0..1.0),
                                rng.random_range(-1.0..1.0),
                                rng.random_range(-1.0..1.0),
                            );
                            if p.length_squared() <= 1.0 {
                                break p * 0.025;
                            }
                        })
                        .collect();
                    let hull = Shape::convex_hull(&pts)?;
                    // Re-centre on the centre of mass, as the Bullet twin does.
                    let c = hull.mass_properties(1.0).center;
                    Shape::compound(vec![(Transform::from_translation(-c), hull)])?
                }
            };
            Ok(DropObject { shape: Arc::new(shape), density: 500.0, friction: 0.5, restitution: 0.1 })
        })
        .collect()
}
