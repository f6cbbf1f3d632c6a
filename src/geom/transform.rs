//! [`Transform`]: a rigid transform (rotation then translation), the pose of a body or a
//! mesh instance: `world = rotation · local + translation`.

use super::{Quat, Vec3};
use std::ops::Mul;

/// A rigid transform from a local frame to its parent (usually the world).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Transform {
    /// Rotation applied first.
    pub rotation: Quat,
    /// Translation applied after the rotation, in metres.
    pub translation: Vec3,
}

impl Transform {
    /// The identity.
    pub const IDENTITY: Transform = Transform { rotation: Quat::IDENTITY, translation: Vec3::ZERO };

    /// From a rotation and a translation.
    pub fn new(rotation: Quat, translation: Vec3) -> Self {
        Transform { rotation, translation }
    }

    /// A pure translation.
    pub fn from_translation(translation: Vec3) -> Self {
        Transform { rotation: Quat::IDENTITY, translation }
    }

    /// Maps a point of the local frame to the parent frame.
    #[inline]
    pub fn apply_point(&self, p: Vec3) -> Vec3 {
        self.rotation.rotate(p) + self.translation
    }

    /// Maps a direction (no translation).
    #[inline]
    pub fn apply_vector(&self, v: Vec3) -> Vec3 {
        self.rotation.rotate(v)
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Transform {
        let r = self.rotation.conjugate();
        Transform { rotation: r, translation: -r.rotate(self.translation) }
    }

    /// Maps a parent-frame point into the local frame.
    #[inline]
    pub fn inverse_apply_point(&self, p: Vec3) -> Vec3 {
        self.rotation.conjugate().rotate(p - self.translation)
    }
}

impl Mul for Transform {
    type Output = Transform;
    /// Composition: `(a * b).apply_point(p) == a.apply_point(b.apply_point(p))`.
    fn mul(self, o: Transform) -> Transform {
        Transform { rotation: self.rotation * o.rotation, translation: self.apply_point(o.translation) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_and_composition() {
        let a = Transform::new(Quat::from_uniform(0.2, 0.4, 0.6), Vec3::new(1.0, 2.0, 3.0));
        let b = Transform::new(Quat::from_uniform(0.7, 0.1, 0.9), Vec3::new(-0.5, 0.0, 0.25));
        let p = Vec3::new(0.3, -0.2, 0.9);
        assert!(((a * b).apply_point(p) - a.apply_point(b.apply_point(p))).length() < 1e-12);
        assert!((a.inverse().apply_point(a.apply_point(p)) - p).length() < 1e-12);
        assert!((a.inverse_apply_point(a.apply_point(p)) - p).length() < 1e-12);
    }
}
