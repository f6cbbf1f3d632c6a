//! [`Collider`]: the collision shape of a catalogue object, a compound of convex parts
//! in the object's local frame, and its scaling. The simulation adapter maps each part
//! to a `sim` shape one to one.

use crate::geom::{Aabb, Transform, Vec3};

/// One convex piece of a collider, in its part frame.
#[derive(Clone, Debug, PartialEq)]
pub enum ConvexShape {
    /// A sphere of `radius` (m).
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A box of half side lengths `half_extents` (m).
    Cuboid {
        /// Half side lengths (m).
        half_extents: Vec3,
    },
    /// A cylinder along the part's z axis.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Half the height (m).
        half_height: f64,
    },
    /// A capsule along the part's z axis (segment of length `2 · half_length`).
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Half the length of the inner segment (m).
        half_length: f64,
    },
    /// The convex hull of `points` (m).
    Hull {
        /// At least 4 non-coplanar points.
        points: Vec<Vec3>,
    },
}

/// A convex part placed in the object's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct ColliderPart {
    /// Part frame → object frame.
    pub pose: Transform,
    /// The convex shape in the part frame.
    pub shape: ConvexShape,
}

/// An object's collision shape: the union of convex parts (one part for convex objects).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Collider {
    /// The parts, in the object's local frame.
    pub parts: Vec<ColliderPart>,
}

/// Points sampling a shape's surface (exactly its hull for boxes and hulls; polygonal for
/// round shapes), used when a round shape is scaled anisotropically.
fn sample_points(shape: &ConvexShape) -> Vec<Vec3> {
    const SEGMENTS: usize = 16;
    let ring = |r: f64, z: f64| {
        (0..SEGMENTS).map(move |s| {
            let a = std::f64::consts::TAU * s as f64 / SEGMENTS as f64;
            Vec3::new(r * a.cos(), r * a.sin(), z)
        })
    };
    match shape {
        ConvexShape::Cuboid { half_extents: h } => (0..8)
            .map(|k| {
                let sign = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                Vec3::new(sign(1) * h.x, sign(2) * h.y, sign(4) * h.z)
            })
            .collect(),
        ConvexShape::Hull { points } => points.clone(),
        ConvexShape::Cylinder { radius, half_height } => {
            ring(*radius, *half_height).chain(ring(*radius, -*half_height)).collect()
        }
        ConvexShape::Sphere { radius } => spherical(*radius, 0.0, 8),
        ConvexShape::Capsule { radius, half_length } => spherical(*radius, *half_length, 8),
    }
}

/// Rings of latitude of a sphere of `radius`, its two hemispheres `±half_length` apart.
fn spherical(radius: f64, half_length: f64, rings: usize) -> Vec<Vec3> {
    let mut points =
        vec![Vec3::new(0.0, 0.0, radius + half_length), Vec3::new(0.0, 0.0, -radius - half_length)];
    for i in 1..rings {
        let polar = std::f64::consts::PI * i as f64 / rings as f64;
        let (r, z) = (radius * polar.sin(), radius * polar.cos());
        let z = if z >= 0.0 { z + half_length } else { z - half_length };
        for s in 0..16 {
            let a = std::f64::consts::TAU * s as f64 / 16.0;
            points.push(Vec3::new(r * a.cos(), r * a.sin(), z));
        }
    }
    points
}

impl ColliderPart {
    /// This part with the object frame scaled by `scale` per axis. Exact for boxes, hulls,
    /// isotropic scaling and (round) cylinders scaled equally in x and y when the part is
    /// unrotated; otherwise the shape becomes the hull of its sample points, scaled.
    pub fn scaled(&self, scale: Vec3) -> ColliderPart {
        let unrotated = self.pose.rotation == crate::geom::Quat::IDENTITY;
        let iso = scale.x == scale.y && scale.y == scale.z;
        // Every exact case is unrotated (or a sphere), and converted shapes have their
        // points already turned into the object's axes, so the scaled part is unrotated.
        let pose = Transform::from_translation(self.pose.translation.mul_elem(scale));
        let shape = match (&self.shape, unrotated) {
            (ConvexShape::Cuboid { half_extents }, true) => {
                ConvexShape::Cuboid { half_extents: half_extents.mul_elem(scale) }
            }
            (ConvexShape::Sphere { radius }, _) if iso => ConvexShape::Sphere { radius: radius * scale.x },
            (ConvexShape::Capsule { radius, half_length }, true) if iso => {
                ConvexShape::Capsule { radius: radius * scale.x, half_length: half_length * scale.x }
            }
            (ConvexShape::Cylinder { radius, half_height }, true) if scale.x == scale.y => {
                ConvexShape::Cylinder { radius: radius * scale.x, half_height: half_height * scale.z }
            }
            (shape, _) => ConvexShape::Hull {
                points: sample_points(shape)
                    .into_iter()
                    .map(|p| self.pose.apply_vector(p).mul_elem(scale))
                    .collect(),
            },
        };
        ColliderPart { pose, shape }
    }

    /// The part's bounding box in the object frame.
    pub fn aabb(&self) -> Aabb {
        Aabb::from_points(sample_points(&self.shape).into_iter().map(|p| self.pose.apply_point(p)))
    }
}

impl Collider {
    /// A collider of one convex part at the origin.
    pub fn single(shape: ConvexShape) -> Collider {
        Collider { parts: vec![ColliderPart { pose: Transform::IDENTITY, shape }] }
    }

    /// Every part scaled by `scale` per axis of the object frame (see [`ColliderPart::scaled`]).
    pub fn scaled(&self, scale: Vec3) -> Collider {
        Collider { parts: self.parts.iter().map(|p| p.scaled(scale)).collect() }
    }

    /// The bounding box of all parts in the object frame.
    pub fn aabb(&self) -> Aabb {
        self.parts.iter().fold(Aabb::EMPTY, |b, p| b.union(p.aabb()))
    }
}
