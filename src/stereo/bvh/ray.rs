//! The ray tracer's `f32` vectors, rays and hits (world frame, metres).

use crate::geom::Vec3;
use std::ops::{Add, Mul, Sub};

/// `min(a, b)` as one `minss` instruction (`b` if either is NaN); the ray tracer's inputs
/// are finite, so it needs no NaN care.
#[inline(always)]
pub(crate) fn fmin(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// `max(a, b)` as one `maxss` instruction (`b` if either is NaN).
#[inline(always)]
pub(crate) fn fmax(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

/// A 3-vector of `f32`: the ray tracer works in single precision for speed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec3f(pub [f32; 3]);

impl Vec3f {
    /// From components.
    #[inline]
    pub const fn new(x: f32, y: f32, z: f32) -> Vec3f {
        Vec3f([x, y, z])
    }
    /// Rounded from an `f64` vector.
    #[inline]
    pub fn from_f64(v: Vec3) -> Vec3f {
        Vec3f([v.x as f32, v.y as f32, v.z as f32])
    }
    /// Widened to `f64`.
    #[inline]
    pub fn to_f64(self) -> Vec3 {
        Vec3::new(f64::from(self.0[0]), f64::from(self.0[1]), f64::from(self.0[2]))
    }
    /// Dot product.
    #[inline]
    pub fn dot(self, o: Vec3f) -> f32 {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }
    /// Cross product.
    #[inline]
    pub fn cross(self, o: Vec3f) -> Vec3f {
        let ([ax, ay, az], [bx, by, bz]) = (self.0, o.0);
        Vec3f([ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx])
    }
    /// Length.
    #[inline]
    pub fn length(self) -> f32 {
        self.dot(self).sqrt()
    }
    /// Unit vector (zero stays zero).
    #[inline]
    pub fn normalized(self) -> Vec3f {
        let l = self.length();
        if l > 0.0 {
            self * (1.0 / l)
        } else {
            self
        }
    }
    /// Component-wise minimum (for finite inputs).
    #[inline]
    pub fn min(self, o: Vec3f) -> Vec3f {
        Vec3f([fmin(self.0[0], o.0[0]), fmin(self.0[1], o.0[1]), fmin(self.0[2], o.0[2])])
    }
    /// Component-wise maximum (for finite inputs).
    #[inline]
    pub fn max(self, o: Vec3f) -> Vec3f {
        Vec3f([fmax(self.0[0], o.0[0]), fmax(self.0[1], o.0[1]), fmax(self.0[2], o.0[2])])
    }
}

impl Add for Vec3f {
    type Output = Vec3f;
    #[inline]
    fn add(self, o: Vec3f) -> Vec3f {
        Vec3f([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
}
impl Sub for Vec3f {
    type Output = Vec3f;
    #[inline]
    fn sub(self, o: Vec3f) -> Vec3f {
        Vec3f([self.0[0] - o.0[0], self.0[1] - o.0[1], self.0[2] - o.0[2]])
    }
}
impl Mul<f32> for Vec3f {
    type Output = Vec3f;
    #[inline]
    fn mul(self, s: f32) -> Vec3f {
        Vec3f([self.0[0] * s, self.0[1] * s, self.0[2] * s])
    }
}

/// A ray `origin + t · direction` for `t` in `(0, t_max]`. The direction need not be unit;
/// hit distances are in units of its length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start point.
    pub origin: Vec3f,
    /// Direction (non-zero).
    pub direction: Vec3f,
    /// Largest accepted `t`.
    pub t_max: f32,
}

impl Ray {
    /// A ray from `f64` origin and direction with no distance limit.
    pub fn new(origin: Vec3, direction: Vec3) -> Ray {
        Ray { origin: Vec3f::from_f64(origin), direction: Vec3f::from_f64(direction), t_max: f32::INFINITY }
    }

    /// The point at parameter `t`.
    #[inline]
    pub fn at(&self, t: f32) -> Vec3f {
        self.origin + self.direction * t
    }
}

/// The closest intersection of a ray with the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit (distance when the direction is unit).
    pub t: f32,
    /// Triangle index within its instance's mesh.
    pub triangle: u32,
    /// Instance index in the scene (the order instances were given).
    pub instance: u32,
    /// Index of the triangle in the BVH's own order (for [`super::Bvh::normal`]).
    pub slot: u32,
}
