//! Geometry shared by the simulation and the renderer: vectors, quaternions, rigid
//! transforms, boxes, triangle meshes, primitive meshes and convex hulls. SI units
//! (metres), right-handed, z up in world.

mod aabb;
mod hull;
mod mass;
mod mat3;
mod mesh;
pub mod mesh_io;
mod primitives;
mod quat;
mod topology;
mod transform;
mod vec3;

pub use aabb::Aabb;
pub use hull::convex_hull;
pub use mass::{mesh_mass_properties, parallel_axis, MassProperties};
pub use mat3::Mat3;
pub use mesh::TriMesh;
pub use mesh_io::{format_obj, load_mesh, MeshFile, MeshPart};
pub use primitives::{capsule, cuboid, cylinder, ellipsoid, icosphere, uv_sphere};
pub use quat::Quat;
pub use topology::{euler_characteristic, is_closed_manifold};
pub use transform::Transform;
pub use vec3::Vec3;
