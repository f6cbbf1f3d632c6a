//! [`TriMesh`]: an indexed triangle mesh, counter-clockwise faces seen from outside.

use super::{Aabb, Transform, Vec3};

/// An indexed triangle mesh in its own local frame (metres).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions.
    pub vertices: Vec<Vec3>,
    /// Triangles as vertex indices, counter-clockwise seen from outside (outward normals).
    pub triangles: Vec<[u32; 3]>,
}

impl TriMesh {
    /// A mesh from vertices and triangles (indices are not checked here; importers check).
    pub fn new(vertices: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Self {
        TriMesh { vertices, triangles }
    }

    /// The three corners of triangle `t`.
    #[inline]
    pub fn triangle(&self, t: usize) -> [Vec3; 3] {
        let [a, b, c] = self.triangles[t];
        [self.vertices[a as usize], self.vertices[b as usize], self.vertices[c as usize]]
    }

    /// Bounding box of the vertices.
    pub fn aabb(&self) -> Aabb {
        Aabb::from_points(self.vertices.iter().copied())
    }

    /// A copy with every vertex mapped by `t`.
    pub fn transformed(&self, t: &Transform) -> TriMesh {
        TriMesh {
            vertices: self.vertices.iter().map(|&v| t.apply_point(v)).collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// A copy with every vertex scaled component-wise by `s` (anisotropic scaling).
    pub fn scaled(&self, s: Vec3) -> TriMesh {
        TriMesh {
            vertices: self.vertices.iter().map(|&v| v.mul_elem(s)).collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// Appends another mesh (indices offset).
    pub fn append(&mut self, other: &TriMesh) {
        let base = self.vertices.len() as u32;
        self.vertices.extend_from_slice(&other.vertices);
        self.triangles.extend(other.triangles.iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
    }

    /// Enclosed volume by the divergence theorem (positive for a closed outward mesh).
    pub fn signed_volume(&self) -> f64 {
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.triangle(t);
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tetrahedron_volume_and_append() {
        let mut m = TriMesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        );
        assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-12);
        let copy = m.transformed(&Transform::from_translation(Vec3::new(5.0, 0.0, 0.0)));
        m.append(&copy);
        assert_eq!(m.triangles.len(), 8);
        assert!((m.signed_volume() - 2.0 / 6.0).abs() < 1e-12);
        assert_eq!(m.scaled(Vec3::new(2.0, 1.0, 1.0)).aabb().max.x, 12.0);
    }
}
