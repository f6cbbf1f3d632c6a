//! [`Mat3`]: a 3×3 `f64` matrix, row-major; inertia tensors and rotation matrices.

use super::{Quat, Vec3};
use std::ops::{Add, Mul, Sub};

/// A 3×3 matrix, `m[row][col]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mat3 {
    /// Rows.
    pub m: [[f64; 3]; 3],
}

impl Mat3 {
    /// The zero matrix.
    pub const ZERO: Mat3 = Mat3 { m: [[0.0; 3]; 3] };
    /// The identity.
    pub const IDENTITY: Mat3 = Mat3 { m: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] };

    /// A diagonal matrix.
    pub fn diagonal(d: Vec3) -> Mat3 {
        Mat3 { m: [[d.x, 0.0, 0.0], [0.0, d.y, 0.0], [0.0, 0.0, d.z]] }
    }

    /// The rotation matrix of a unit quaternion.
    pub fn from_quat(q: Quat) -> Mat3 {
        Mat3 { m: q.to_matrix() }
    }

    /// The cross-product matrix: `skew(a) * b == a.cross(b)`.
    pub fn skew(a: Vec3) -> Mat3 {
        Mat3 { m: [[0.0, -a.z, a.y], [a.z, 0.0, -a.x], [-a.y, a.x, 0.0]] }
    }

    /// The outer product `a bᵀ`.
    pub fn outer(a: Vec3, b: Vec3) -> Mat3 {
        Mat3 {
            m: [
                [a.x * b.x, a.x * b.y, a.x * b.z],
                [a.y * b.x, a.y * b.y, a.y * b.z],
                [a.z * b.x, a.z * b.y, a.z * b.z],
            ],
        }
    }

    /// Transpose.
    pub fn transpose(&self) -> Mat3 {
        let m = &self.m;
        Mat3 { m: [[m[0][0], m[1][0], m[2][0]], [m[0][1], m[1][1], m[2][1]], [m[0][2], m[1][2], m[2][2]]] }
    }

    /// Determinant.
    pub fn determinant(&self) -> f64 {
        let m = &self.m;
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    }

    /// The inverse, or `None` if the determinant is (numerically) zero.
    pub fn inverse(&self) -> Option<Mat3> {
        let m = &self.m;
        let det = self.determinant();
        let scale = self.m.iter().flatten().fold(0.0f64, |a, &b| a.max(b.abs()));
        if !det.is_finite() || det.abs() <= 1e-300 || det.abs() <= 1e-14 * scale * scale * scale {
            return None;
        }
        let inv = 1.0 / det;
        let c = |a: usize, b: usize, c: usize, d: usize| m[a][b] * m[c][d] - m[a][d] * m[c][b];
        Some(Mat3 {
            m: [
                [c(1, 1, 2, 2) * inv, -c(0, 1, 2, 2) * inv, c(0, 1, 1, 2) * inv],
                [-c(1, 0, 2, 2) * inv, c(0, 0, 2, 2) * inv, -c(0, 0, 1, 2) * inv],
                [c(1, 0, 2, 1) * inv, -c(0, 0, 2, 1) * inv, c(0, 0, 1, 1) * inv],
            ],
        })
    }

    /// Matrix times vector.
    #[inline]
    pub fn mul_vec(&self, v: Vec3) -> Vec3 {
        let m = &self.m;
        Vec3::new(
            m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
        )
    }

    /// `R M Rᵀ` for a rotation `R`: a tensor expressed in another frame.
    pub fn rotated(&self, r: &Mat3) -> Mat3 {
        *r * *self * r.transpose()
    }

    /// Scalar multiple.
    pub fn scaled(&self, s: f64) -> Mat3 {
        let mut out = *self;
        out.m.iter_mut().flatten().for_each(|x| *x *= s);
        out
    }
}

impl Mul for Mat3 {
    type Output = Mat3;
    fn mul(self, o: Mat3) -> Mat3 {
        let mut out = Mat3::ZERO;
        for (i, row) in out.m.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = (0..3).map(|k| self.m[i][k] * o.m[k][j]).sum();
            }
        }
        out
    }
}

impl Add for Mat3 {
    type Output = Mat3;
    fn add(self, o: Mat3) -> Mat3 {
        let mut out = self;
        out.m.iter_mut().flatten().zip(o.m.iter().flatten()).for_each(|(a, b)| *a += b);
        out
    }
}

impl Sub for Mat3 {
    type Output = Mat3;
    fn sub(self, o: Mat3) -> Mat3 {
        self + o.scaled(-1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_times_matrix_is_identity() {
        let a = Mat3 { m: [[2.0, 0.3, -0.1], [0.3, 1.5, 0.2], [-0.1, 0.2, 3.0]] };
        let p = a * a.inverse().unwrap();
        for i in 0..3 {
            for j in 0..3 {
                assert!((p.m[i][j] - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        assert!(Mat3::ZERO.inverse().is_none());
        let v = Vec3::new(0.1, -2.0, 0.7);
        let w = Vec3::new(1.0, 0.5, -0.3);
        assert!((Mat3::skew(v).mul_vec(w) - v.cross(w)).length() < 1e-15);
    }
}
