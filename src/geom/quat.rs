//! [`Quat`]: unit quaternions for rotations, stored `w, x, y, z` (scalar first, as in
//! `scene.json`).

use super::Vec3;
use std::ops::Mul;

/// A rotation as a unit quaternion `w + xi + yj + zk`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quat {
    /// Scalar part.
    pub w: f64,
    /// i component.
    pub x: f64,
    /// j component.
    pub y: f64,
    /// k component.
    pub z: f64,
}

impl Default for Quat {
    fn default() -> Self {
        Quat::IDENTITY
    }
}

impl Quat {
    /// No rotation.
    pub const IDENTITY: Quat = Quat { w: 1.0, x: 0.0, y: 0.0, z: 0.0 };

    /// From components (not normalized).
    pub const fn new(w: f64, x: f64, y: f64, z: f64) -> Self {
        Quat { w, x, y, z }
    }

    /// Rotation of `angle` radians about `axis` (any non-zero length).
    pub fn from_axis_angle(axis: Vec3, angle: f64) -> Quat {
        let a = axis.normalized();
        let (s, c) = (angle * 0.5).sin_cos();
        Quat::new(c, a.x * s, a.y * s, a.z * s)
    }

    /// A uniformly distributed random rotation from three uniform numbers in [0, 1)
    /// (Shoemake's method), so callers keep control of the random stream.
    pub fn from_uniform(u1: f64, u2: f64, u3: f64) -> Quat {
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        let (t1, t2) = (std::f64::consts::TAU * u2, std::f64::consts::TAU * u3);
        Quat::new(b * t2.cos(), a * t1.sin(), a * t1.cos(), b * t2.sin())
    }

    /// The rotation as a scaled axis (axis × angle), for integrating angular velocity.
    pub fn from_scaled_axis(v: Vec3) -> Quat {
        let angle = v.length();
        if angle < 1e-12 {
            Quat::new(1.0, v.x * 0.5, v.y * 0.5, v.z * 0.5).normalized()
        } else {
            Quat::from_axis_angle(v, angle)
        }
    }

    /// Norm.
    pub fn length(self) -> f64 {
        (self.w * self.w + self.x * self.x + self.y * self.y + self.z * self.z).sqrt()
    }

    /// Scaled to unit norm.
    pub fn normalized(self) -> Quat {
        let l = self.length();
        Quat::new(self.w / l, self.x / l, self.y / l, self.z / l)
    }

    /// The inverse rotation (conjugate; assumes unit norm).
    pub fn conjugate(self) -> Quat {
        Quat::new(self.w, -self.x, -self.y, -self.z)
    }

    /// Rotates a vector.
    #[inline]
    pub fn rotate(self, v: Vec3) -> Vec3 {
        let u = Vec3::new(self.x, self.y, self.z);
        let t = u.cross(v) * 2.0;
        v + t * self.w + u.cross(t)
    }

    /// The 3×3 rotation matrix, row-major.
    pub fn to_matrix(self) -> [[f64; 3]; 3] {
        let Quat { w, x, y, z } = self;
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
            [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
        ]
    }

    /// `[w, x, y, z]`.
    pub fn to_array(self) -> [f64; 4] {
        [self.w, self.x, self.y, self.z]
    }
}

impl Mul for Quat {
    type Output = Quat;
    /// Hamilton product: `(a * b).rotate(v) == a.rotate(b.rotate(v))`.
    fn mul(self, o: Quat) -> Quat {
        Quat::new(
            self.w * o.w - self.x * o.x - self.y * o.y - self.z * o.z,
            self.w * o.x + self.x * o.w + self.y * o.z - self.z * o.y,
            self.w * o.y - self.x * o.z + self.y * o.w + self.z * o.x,
            self.w * o.z + self.x * o.y - self.y * o.x + self.z * o.w,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn rotation_matches_matrix_and_composes() {
        let q = Quat::from_axis_angle(Vec3::Z, std::f64::consts::FRAC_PI_2);
        assert!(close(q.rotate(Vec3::X), Vec3::Y));
        let r = Quat::from_uniform(0.3, 0.7, 0.1);
        let p = Quat::from_uniform(0.9, 0.2, 0.5);
        let v = Vec3::new(0.2, -1.0, 3.0);
        assert!(close((r * p).rotate(v), r.rotate(p.rotate(v))));
        let m = r.to_matrix();
        let mv = Vec3::new(
            m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
        );
        assert!(close(mv, r.rotate(v)));
        assert!(close(r.conjugate().rotate(r.rotate(v)), v));
        assert!((r.length() - 1.0).abs() < 1e-12);
    }
}
