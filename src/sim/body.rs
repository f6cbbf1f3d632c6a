//! Rigid bodies: pose of the centre of mass, velocities, mass properties from density.

use super::shape::{ConvexShape, Shape};
use crate::geom::{Aabb, Mat3, Quat, Transform, Vec3};
use crate::{Error, Result};
use std::sync::Arc;

/// Whether a body moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodyKind {
    /// Moves under forces and contacts.
    Dynamic,
    /// Never moves (infinite mass); bins, floors, inclines.
    Static,
}

/// What a body is made of and where it starts.
#[derive(Clone, Debug)]
pub struct BodyDesc {
    /// The collision shape, in the body's shape frame.
    pub shape: Arc<Shape>,
    /// Pose of the shape frame in the world.
    pub pose: Transform,
    /// Dynamic or static.
    pub kind: BodyKind,
    /// Density (kg/m³), for dynamic bodies.
    pub density: f64,
    /// Coulomb friction coefficient (pair value: geometric mean of the two).
    pub friction: f64,
    /// Restitution (pair value: the larger of the two).
    pub restitution: f64,
    /// Initial velocity of the centre of mass (m/s).
    pub linear_velocity: Vec3,
    /// Initial angular velocity (rad/s, world frame).
    pub angular_velocity: Vec3,
}

impl BodyDesc {
    /// A body of `shape` at `pose`, at rest, density 1000 kg/m³, friction 0.5,
    /// restitution 0.
    pub fn new(shape: Arc<Shape>, pose: Transform, kind: BodyKind) -> BodyDesc {
        BodyDesc {
            shape,
            pose,
            kind,
            density: 1000.0,
            friction: 0.5,
            restitution: 0.0,
            linear_velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
        }
    }
}

/// A rigid body in a [`World`](super::World).
#[derive(Clone, Debug)]
pub struct RigidBody {
    pub(crate) kind: BodyKind,
    pub(crate) shape: Arc<Shape>,
    /// Pieces placed relative to the centre-of-mass frame.
    pub(crate) pieces: Vec<(Transform, ConvexShape)>,
    pub(crate) com_local: Vec3,
    pub(crate) position: Vec3,
    pub(crate) rotation: Quat,
    pub(crate) linear_velocity: Vec3,
    pub(crate) angular_velocity: Vec3,
    pub(crate) mass: f64,
    pub(crate) inv_mass: f64,
    pub(crate) inertia_local: Mat3,
    pub(crate) inv_inertia_local: Mat3,
    pub(crate) inv_inertia_world: Mat3,
    pub(crate) friction: f64,
    pub(crate) restitution: f64,
    pub(crate) radius: f64,
    pub(crate) sleep_time: f64,
    pub(crate) asleep: bool,
    pub(crate) aabb: Aabb,
    /// World bounding box of each piece at the last [`World`](super::World) box update.
    pub(crate) piece_aabbs: Vec<Aabb>,
}

impl RigidBody {
    pub(crate) fn from_desc(desc: &BodyDesc) -> Result<RigidBody> {
        let finite = desc.pose.translation.is_finite()
            && desc.linear_velocity.is_finite()
            && desc.angular_velocity.is_finite();
        let q = desc.pose.rotation;
        if !finite || !(q.length() - 1.0).abs().lt(&1e-6) {
            return Err(Error::invalid(
                "body pose",
                "translation and velocities must be finite, rotation a unit quaternion",
            ));
        }
        for (what, v) in [("friction", desc.friction), ("restitution", desc.restitution)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(
                    format!("body {what}"),
                    format!("must be finite and >= 0, got {v}"),
                ));
            }
        }
        let (mass, com_local, inertia) = match desc.kind {
            BodyKind::Static => (0.0, Vec3::ZERO, Mat3::ZERO),
            BodyKind::Dynamic => {
                if !(desc.density.is_finite() && desc.density > 0.0) {
                    return Err(Error::invalid(
                        "body density",
                        format!("must be finite and > 0, got {}", desc.density),
                    ));
                }
                let mp = desc.shape.mass_properties(desc.density);
                (mp.mass, mp.center, mp.inertia)
            }
        };
        let (inv_mass, inv_inertia_local) = match desc.kind {
            BodyKind::Static => (0.0, Mat3::ZERO),
            BodyKind::Dynamic => {
                let inv = inertia
                    .inverse()
                    .ok_or_else(|| Error::invalid("body shape", "inertia tensor is singular"))?;
                (1.0 / mass, inv)
            }
        };
        let pieces: Vec<_> = desc
            .shape
            .pieces()
            .iter()
            .map(|(t, p)| (Transform::new(t.rotation, t.translation - com_local), p.clone()))
            .collect();
        let radius =
            pieces.iter().map(|(t, p)| t.translation.length() + p.bounding_radius()).fold(0.0, f64::max);
        let mut body = RigidBody {
            kind: desc.kind,
            shape: desc.shape.clone(),
            pieces,
            com_local,
            position: desc.pose.apply_point(com_local),
            rotation: q.normalized(),
            linear_velocity: desc.linear_velocity,
            angular_velocity: desc.angular_velocity,
            mass,
            inv_mass,
            inertia_local: inertia,
            inv_inertia_local,
            inv_inertia_world: Mat3::ZERO,
            friction: desc.friction,
            restitution: desc.restitution,
            radius,
            sleep_time: 0.0,
            asleep: false,
            aabb: Aabb::EMPTY,
            piece_aabbs: Vec::new(),
        };
        if body.kind == BodyKind::Static {
            body.linear_velocity = Vec3::ZERO;
            body.angular_velocity = Vec3::ZERO;
        }
        body.update_inertia();
        Ok(body)
    }

    pub(crate) fn update_inertia(&mut self) {
        if self.kind == BodyKind::Dynamic {
            self.inv_inertia_world = self.inv_inertia_local.rotated(&Mat3::from_quat(self.rotation));
        }
    }

    /// The pose of the centre-of-mass frame (axes of the shape frame).
    pub(crate) fn com_pose(&self) -> Transform {
        Transform::new(self.rotation, self.position)
    }

    /// The world pose of piece `i`.
    pub(crate) fn piece_pose(&self, i: usize) -> Transform {
        self.com_pose() * self.pieces[i].0
    }

    /// Pose of the shape frame in the world (what the renderer places meshes with).
    pub fn pose(&self) -> Transform {
        Transform::new(self.rotation, self.position - self.rotation.rotate(self.com_local))
    }

    /// Dynamic or static.
    pub fn kind(&self) -> BodyKind {
        self.kind
    }

    /// The collision shape.
    pub fn shape(&self) -> &Arc<Shape> {
        &self.shape
    }

    /// World position of the centre of mass (m).
    pub fn center_of_mass(&self) -> Vec3 {
        self.position
    }

    /// Velocity of the centre of mass (m/s).
    pub fn linear_velocity(&self) -> Vec3 {
        self.linear_velocity
    }

    /// Angular velocity (rad/s, world frame).
    pub fn angular_velocity(&self) -> Vec3 {
        self.angular_velocity
    }

    /// Mass (kg; 0 for static bodies).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Whether the body's island is asleep.
    pub fn is_sleeping(&self) -> bool {
        self.asleep
    }

    /// Largest distance from the centre of mass to the surface (m).
    pub fn bounding_radius(&self) -> f64 {
        self.radius
    }

    /// Kinetic energy (J).
    pub fn kinetic_energy(&self) -> f64 {
        if self.kind == BodyKind::Static {
            return 0.0;
        }
        let r = Mat3::from_quat(self.rotation);
        let w_local = r.transpose().mul_vec(self.angular_velocity);
        0.5 * self.mass * self.linear_velocity.length_squared()
            + 0.5 * w_local.dot(self.inertia_local.mul_vec(w_local))
    }
}
