//! Random object families, drawn fresh for each drop so that a network trained on them
//! meets no object out of distribution: random convex hulls (`hull.rs`), superquadrics
//! (`superquadric.rs`), compounds of two to four glued convex parts (`compound.rs`) and
//! thin or flat objects (`thin.rs`: plates, sheets, sticks, discs).
//!
//! Every drawn object is a [`RandomShape`]: a catalogue [`ObjectType`] (render mesh,
//! collider, instance scaling, albedo range) plus the closed meshes its collider pieces
//! are the convex hulls of. Sizes are those of the procedural types: the longest side of
//! the template is 4–21 cm (log-uniform for hulls and superquadrics), it holds at most
//! [`MAX_VOLUME`], and the instance scaling (0.9–1.1 isotropic times 0.95–1.05 per
//! axis, as user meshes get) keeps instances within about 3.4–24 cm. Objects are centred
//! on their bounding box, z up, in metres. Everything comes from the given RNG: the same
//! RNG state gives the same bytes.

mod compound;
mod hull;
mod parts;
mod superquadric;
mod thin;

pub use superquadric::{superquadric_shape, Superquadric};

use super::{ObjectType, ScaleRange};
use crate::geom::{format_obj, Transform, TriMesh};
use crate::sim::Shape;
use crate::{Error, Result};
use rand::Rng;
use std::sync::Arc;

/// The names random objects carry in `scene.json` (and COCO categories), in order.
pub const RANDOM_SHAPE_NAMES: [&str; 7] =
    ["random_hull", "superquadric", "compound", "plate", "sheet", "stick", "disc"];

/// Instance scaling of every random object (the user meshes' ranges).
pub const RANDOM_SCALE: ScaleRange = ScaleRange { isotropic: [0.9, 1.1], anisotropic: [0.95, 1.05] };

/// The smallest factor [`RANDOM_SCALE`] can apply to an axis.
const SCALE_MIN: f64 = 0.9 * 0.95;

/// Range of the longest side of a template (m).
pub const LONGEST_SIDE: [f64; 2] = [0.04, 0.21];

/// The thinnest side of a plate, sheet or disc after instance scaling (m). The
/// simulation's soft contacts let light bodies sink into the floor under heavier ones
/// (by about the load over the body's own mass, 1–2 mm for plates in a pile), and a plate
/// sunk to its middle can be pushed through: in piles of 24 plates at the default step,
/// 1 in 100 plates 2 mm thick fell through the floor, 1 in 300 at 3 mm, 1 in 600 at
/// 4 mm and none of 600 at 5 mm.
pub const MIN_THICKNESS: f64 = 0.004;

/// The thinnest side of a solid (hull, superquadric, compound) template (m).
const MIN_SOLID: f64 = 0.008;

/// The largest template volume (m³): bigger objects are scaled down to it, so instances
/// hold at most 0.92 litres, as the catalogue's largest. The simulation's soft contacts
/// let light bodies sink into the floor under heavy ones (by about the load over the
/// body's own mass), and heavier objects pressed thin ones in by several millimetres.
pub const MAX_VOLUME: f64 = 6e-4;

/// Range of the IR albedo of random objects.
const ALBEDO: [f64; 2] = [0.25, 0.95];

/// A family of random objects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RandomFamily {
    /// Convex hulls of random point clouds, from round to elongated or flat.
    Hull,
    /// Superquadrics with random exponents (boxy to pointy) and half-axes.
    Superquadric,
    /// Two to four convex parts glued: L, T, U/Z shapes, dumbbells and random chains.
    Compound,
    /// Plates, sheets (flat or folded), sticks and discs, a few millimetres thick.
    Thin,
}

impl RandomFamily {
    /// Every family, in the order [`RandomFamily::draw_any`] picks from.
    pub const ALL: [RandomFamily; 4] =
        [RandomFamily::Hull, RandomFamily::Superquadric, RandomFamily::Compound, RandomFamily::Thin];

    /// The family's name on the command line (`hull`, `superquadric`, `compound`, `thin`).
    pub fn as_str(self) -> &'static str {
        match self {
            RandomFamily::Hull => "hull",
            RandomFamily::Superquadric => "superquadric",
            RandomFamily::Compound => "compound",
            RandomFamily::Thin => "thin",
        }
    }

    /// The object names this family gives (a subset of [`RANDOM_SHAPE_NAMES`]).
    pub fn names(self) -> &'static [&'static str] {
        match self {
            RandomFamily::Hull => &RANDOM_SHAPE_NAMES[0..1],
            RandomFamily::Superquadric => &RANDOM_SHAPE_NAMES[1..2],
            RandomFamily::Compound => &RANDOM_SHAPE_NAMES[2..3],
            RandomFamily::Thin => &RANDOM_SHAPE_NAMES[3..7],
        }
    }

    /// Draws one object of this family.
    pub fn draw(self, rng: &mut impl Rng) -> Result<RandomShape> {
        match self {
            RandomFamily::Hull => hull::random_hull(rng),
            RandomFamily::Superquadric => superquadric::random_superquadric(rng),
            RandomFamily::Compound => compound::random_compound(rng),
            RandomFamily::Thin => thin::random_thin(rng),
        }
    }

    /// Draws a family uniformly, then one object of it.
    pub fn draw_any(rng: &mut impl Rng) -> Result<RandomShape> {
        let family = RandomFamily::ALL[rng.random_range(0..RandomFamily::ALL.len())];
        family.draw(rng)
    }
}

impl std::str::FromStr for RandomFamily {
    type Err = Error;
    fn from_str(s: &str) -> Result<RandomFamily> {
        RandomFamily::ALL.into_iter().find(|f| f.as_str() == s).ok_or_else(|| {
            Error::invalid("random family", format!("{s:?} is not hull, superquadric, compound or thin"))
        })
    }
}

/// One drawn random object.
#[derive(Clone, Debug)]
pub struct RandomShape {
    /// The object as a catalogue type (its name is one of [`RANDOM_SHAPE_NAMES`]).
    pub object: ObjectType,
    /// Closed meshes in the object's frame, one per collider piece: piece k is the convex
    /// hull of `parts[k]`'s vertices, and the pieces together contain every render-mesh
    /// vertex. A convex object has one part, its render mesh. A compound's parts are
    /// convex and its render mesh is their union; a concave superquadric's parts are
    /// cones from its centre over the six faces of its grid, which together render as
    /// its mesh.
    pub parts: Vec<TriMesh>,
}

impl RandomShape {
    /// Builds the object from a render mesh and its collider's parts (any frame): both are
    /// moved so the render mesh's bounding box is centred on the origin, and scaled down
    /// to [`MAX_VOLUME`] if the render mesh holds more.
    fn new(name: &str, render: TriMesh, parts: Vec<TriMesh>) -> Result<RandomShape> {
        let volume = render.signed_volume();
        let factor = if volume > MAX_VOLUME { (MAX_VOLUME / volume).cbrt() } else { 1.0 };
        let centre = render.aabb().center();
        let place = |m: &TriMesh| TriMesh {
            vertices: m.vertices.iter().map(|&v| (v - centre) * factor).collect(),
            triangles: m.triangles.clone(),
        };
        let (render, parts): (TriMesh, Vec<TriMesh>) = (place(&render), parts.iter().map(place).collect());
        let pieces = parts
            .iter()
            .map(|p| Ok((Transform::IDENTITY, Shape::convex_hull(&p.vertices)?)))
            .collect::<Result<Vec<_>>>()?;
        Ok(RandomShape {
            object: ObjectType {
                name: name.to_string(),
                render_mesh: Arc::new(render),
                shape: Arc::new(Shape::compound(pieces)?),
                scale: RANDOM_SCALE,
                albedo: ALBEDO,
            },
            parts,
        })
    }

    /// The object as Wavefront OBJ text in metres, one group per part (`part_0`,
    /// `part_1`, …). Loaded with `--mesh-dir`, it renders as this object (the parts'
    /// union) and collides as its collider (each group as its hull).
    pub fn to_obj(&self) -> String {
        let names: Vec<String> = (0..self.parts.len()).map(|k| format!("part_{k}")).collect();
        let groups: Vec<(&str, &TriMesh)> = names.iter().map(String::as_str).zip(&self.parts).collect();
        format_obj(&groups)
    }
}

/// A log-uniform draw in `[lo, hi)` (as many objects from 4 to 8 cm as from 8 to 16).
fn log_between(rng: &mut impl Rng, lo: f64, hi: f64) -> f64 {
    between(rng, lo.ln(), hi.ln()).exp()
}

/// A uniform draw in `[lo, hi)`.
fn between(rng: &mut impl Rng, lo: f64, hi: f64) -> f64 {
    if hi > lo {
        rng.random_range(lo..hi)
    } else {
        lo
    }
}

/// A random rotation.
fn random_rotation(rng: &mut impl Rng) -> crate::geom::Quat {
    crate::geom::Quat::from_uniform(rng.random::<f64>(), rng.random::<f64>(), rng.random::<f64>())
}
