//! Geometry shared by the simulation and the renderer: vectors, quaternions, rigid
//! transforms, boxes and triangle meshes. SI units (metres), right-handed, z up in world.

mod aabb;
mod mesh;
pub mod mesh_io;
mod quat;
mod transform;
mod vec3;

pub use aabb::Aabb;
pub use mesh::TriMesh;
pub use mesh_io::{load_mesh, MeshFile, MeshPart};
pub use quat::Quat;
pub use transform::Transform;
pub use vec3::Vec3;
