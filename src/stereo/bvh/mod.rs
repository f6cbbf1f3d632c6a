//! Ray tracing over triangles: a binned-SAH bounding volume hierarchy in `f32`, flattened
//! nodes, watertight ray–triangle tests, closest-hit and any-hit (occlusion) queries.

mod build;
mod packet;
mod ray;
mod traverse;
mod triangle;

pub use build::Bvh;
pub use packet::{RayPacket, LANES};
pub use ray::{Hit, Ray, Vec3f};
