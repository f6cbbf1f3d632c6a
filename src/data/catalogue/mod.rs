//! The object catalogue: the types of household waste that scenes are made of, each a
//! render mesh, a collision shape, scaling ranges and an albedo range. Procedural types
//! are built in code ([`procedural`]); user meshes come from a folder ([`user`]); random
//! objects (hulls, superquadrics, compounds, thin objects) are drawn per drop
//! ([`random`]).
//!
//! An [`ObjectType`] is a template in its local frame (metres, z up); an instance draws
//! a per-axis scale and an albedo from it ([`ObjectType::instantiate`]).

mod lathe;
mod procedural;
pub mod random;
mod user;

pub use lathe::revolve;
pub use procedural::procedural_types;
pub use random::{RandomFamily, RandomShape, RANDOM_SHAPE_NAMES};
pub use user::load_mesh_dir;

use crate::geom::{TriMesh, Vec3};
use crate::sim::Shape;
use crate::{Error, Result};
use rand::Rng;
use std::sync::Arc;

/// Random scaling of an instance: one isotropic factor times one anisotropic factor per
/// axis, each uniform in its range (`[lo, hi]`, `lo = hi` for a fixed value).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScaleRange {
    /// Range of the factor applied to all three axes.
    pub isotropic: [f64; 2],
    /// Range of the extra factor drawn independently per axis.
    pub anisotropic: [f64; 2],
}

impl ScaleRange {
    /// Draws a per-axis scale.
    pub fn sample(&self, rng: &mut impl Rng) -> Vec3 {
        let iso = uniform(rng, self.isotropic);
        let ax = uniform(rng, self.anisotropic);
        let ay = uniform(rng, self.anisotropic);
        let az = uniform(rng, self.anisotropic);
        Vec3::new(iso * ax, iso * ay, iso * az)
    }
}

/// A uniform draw in `[lo, hi)`, or `lo` when the range is empty.
fn uniform(rng: &mut impl Rng, [lo, hi]: [f64; 2]) -> f64 {
    if hi > lo {
        rng.random_range(lo..hi)
    } else {
        lo
    }
}

/// A catalogue entry: what one kind of object looks like and how it collides.
#[derive(Clone, Debug)]
pub struct ObjectType {
    /// Catalogue name, written to `scene.json` (`"bottle"`, or a user mesh's file stem).
    pub name: String,
    /// The mesh the renderer draws, in the local frame (m).
    pub render_mesh: Arc<TriMesh>,
    /// The collision shape in the same frame (a compound of convex pieces where the
    /// object is concave).
    pub shape: Arc<Shape>,
    /// Instance scaling.
    pub scale: ScaleRange,
    /// Range of the IR albedo (reflectance in [0, 1]) drawn per instance.
    pub albedo: [f64; 2],
}

/// One object of a scene before it is dropped: a type, scaled, with its albedo.
#[derive(Clone, Debug)]
pub struct ObjectInstance {
    /// Index of the type among the generator's categories (the catalogue's types, then
    /// [`RANDOM_SHAPE_NAMES`] when random objects are drawn).
    pub type_index: usize,
    /// The type's name.
    pub name: String,
    /// Per-axis scale applied to the type's local frame.
    pub scale: Vec3,
    /// IR albedo in [0, 1].
    pub albedo: f64,
    /// The type's render mesh, unscaled and shared (the renderer applies `scale`).
    pub render_mesh: Arc<TriMesh>,
    /// The scaled collision shape (local frame, m).
    pub shape: Arc<Shape>,
}

impl ObjectType {
    /// Draws a scale and an albedo and builds the scaled instance.
    pub fn instantiate(&self, type_index: usize, rng: &mut impl Rng) -> Result<ObjectInstance> {
        let scale = self.scale.sample(rng);
        let albedo = uniform(rng, self.albedo);
        Ok(ObjectInstance {
            type_index,
            name: self.name.clone(),
            scale,
            albedo,
            render_mesh: self.render_mesh.clone(),
            shape: Arc::new(self.shape.scaled(scale)?),
        })
    }
}

/// The types scenes draw from: the procedural ones, then the user meshes.
#[derive(Clone, Debug)]
pub struct Catalogue {
    /// Every type, procedural first.
    pub types: Vec<ObjectType>,
}

impl Catalogue {
    /// The procedural types plus every OBJ/STL/PLY file in `mesh_dir` (if given).
    pub fn new(mesh_dir: Option<&std::path::Path>) -> Result<Catalogue> {
        let mut types = procedural_types()?;
        if let Some(dir) = mesh_dir {
            types.extend(load_mesh_dir(dir)?);
        }
        Ok(Catalogue { types })
    }

    /// The index of the type called `name`.
    pub fn index_of(&self, name: &str) -> Result<usize> {
        self.types.iter().position(|t| t.name == name).ok_or_else(|| {
            let names: Vec<&str> = self.types.iter().map(|t| t.name.as_str()).collect();
            Error::invalid("object type", format!("{name:?} is not in the catalogue ({})", names.join(", ")))
        })
    }

    /// The type names in order.
    pub fn names(&self) -> Vec<String> {
        self.types.iter().map(|t| t.name.clone()).collect()
    }
}
