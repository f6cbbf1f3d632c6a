//! Exact mass properties of closed triangle meshes (convex polyhedra, or any closed,
//! consistently oriented mesh): volume, centre of mass and inertia tensor, by signed
//! tetrahedron decomposition (Blow & Binstock 2004: each face spans a tetrahedron with a
//! reference point; second moments add as covariance matrices).

use super::{Mat3, TriMesh, Vec3};
use crate::{Error, Result};

/// Mass properties of a solid of uniform density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// Mass in kg (the volume in m³ when computed for unit density).
    pub mass: f64,
    /// Centre of mass, in the frame of the geometry (metres).
    pub center: Vec3,
    /// Inertia tensor about the centre of mass, axes of the geometry frame (kg·m²).
    pub inertia: Mat3,
}

impl MassProperties {
    /// These properties with every mass-proportional quantity scaled by `density`.
    pub fn with_density(&self, density: f64) -> MassProperties {
        MassProperties {
            mass: self.mass * density,
            center: self.center,
            inertia: self.inertia.scaled(density),
        }
    }

    /// The properties of several parts taken together (parallel-axis theorem).
    pub fn combine(parts: &[MassProperties]) -> MassProperties {
        let mass: f64 = parts.iter().map(|p| p.mass).sum();
        let center = parts.iter().fold(Vec3::ZERO, |acc, p| acc + p.center * p.mass) / mass;
        let inertia = parts
            .iter()
            .fold(Mat3::ZERO, |acc, p| acc + p.inertia + parallel_axis(p.mass, p.center - center));
        MassProperties { mass, center, inertia }
    }

    /// The properties seen from a frame in which the geometry is rotated by `r` and moved
    /// by `t` (`x' = r x + t`).
    pub fn transformed(&self, r: &Mat3, t: Vec3) -> MassProperties {
        MassProperties {
            mass: self.mass,
            center: r.mul_vec(self.center) + t,
            inertia: self.inertia.rotated(r),
        }
    }
}

/// The inertia of a point mass `m` at offset `d`: `m (|d|² I − d dᵀ)`.
pub fn parallel_axis(m: f64, d: Vec3) -> Mat3 {
    (Mat3::diagonal(Vec3::splat(d.length_squared())) - Mat3::outer(d, d)).scaled(m)
}

/// Volume, centre of mass and inertia tensor of the solid bounded by `mesh` at unit
/// density (so `mass` is the volume in m³). The mesh must be closed with outward,
/// counter-clockwise faces; errors with [`Error::InvalidInput`] if the enclosed volume is
/// not positive or not finite (open, inverted or degenerate mesh).
pub fn mesh_mass_properties(mesh: &TriMesh) -> Result<MassProperties> {
    if mesh.vertices.is_empty() || mesh.triangles.is_empty() {
        return Err(Error::invalid("mesh", "empty mesh has no volume"));
    }
    // A reference point inside the vertex cloud keeps the products well conditioned.
    let reference = mesh.vertices.iter().fold(Vec3::ZERO, |a, &v| a + v) / mesh.vertices.len() as f64;
    let mut volume = 0.0;
    let mut first = Vec3::ZERO;
    let mut covariance = Mat3::ZERO;
    // Covariance of the canonical tetrahedron (0, e1, e2, e3), times 6 (its volume is 1/6).
    let canonical = Mat3 { m: [[2.0, 1.0, 1.0], [1.0, 2.0, 1.0], [1.0, 1.0, 2.0]] }.scaled(1.0 / 120.0);
    for t in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.triangle(t).map(|p| p - reference);
        let columns = Mat3 { m: [[a.x, b.x, c.x], [a.y, b.y, c.y], [a.z, b.z, c.z]] };
        let det = columns.determinant();
        volume += det / 6.0;
        first += (a + b + c) * (det / 24.0);
        covariance = covariance + (columns * canonical * columns.transpose()).scaled(det);
    }
    if !(volume.is_finite() && volume > 0.0) {
        return Err(Error::invalid("mesh", format!("enclosed volume {volume:e} m³ is not positive")));
    }
    let center_rel = first / volume;
    let covariance = covariance - Mat3::outer(center_rel, center_rel).scaled(volume);
    let trace = covariance.m[0][0] + covariance.m[1][1] + covariance.m[2][2];
    let inertia = Mat3::diagonal(Vec3::splat(trace)) - covariance;
    Ok(MassProperties { mass: volume, center: center_rel + reference, inertia })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::{cuboid, Quat, Transform};

    fn close(a: &Mat3, b: &Mat3, tol: f64) -> bool {
        a.m.iter().flatten().zip(b.m.iter().flatten()).all(|(x, y)| (x - y).abs() <= tol)
    }

    #[test]
    fn box_matches_closed_form_after_rotation_and_translation() {
        let h = Vec3::new(0.1, 0.2, 0.3);
        let q = Quat::from_uniform(0.3, 0.6, 0.8);
        let t = Vec3::new(1.0, -2.0, 0.5);
        let mesh = cuboid(h).unwrap().transformed(&Transform::new(q, t));
        let p = mesh_mass_properties(&mesh).unwrap();
        let v = 8.0 * h.x * h.y * h.z;
        assert!((p.mass - v).abs() < 1e-12);
        assert!((p.center - t).length() < 1e-12);
        let (a, b, c) = (2.0 * h.x, 2.0 * h.y, 2.0 * h.z);
        let body = Mat3::diagonal(Vec3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (v / 12.0));
        assert!(close(&p.inertia, &body.rotated(&Mat3::from_quat(q)), 1e-12));
    }

    #[test]
    fn tetrahedron_matches_tonon_formula() {
        // Unit right tetrahedron: V = 1/6, centre (1/4,1/4,1/4), I_xx about the centre = 1/80,
        // products of inertia = +1/480 (Tonon 2004, with I_xy = -∫xy).
        let m = TriMesh::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        );
        let p = mesh_mass_properties(&m).unwrap();
        assert!((p.mass - 1.0 / 6.0).abs() < 1e-14);
        assert!((p.center - Vec3::splat(0.25)).length() < 1e-14);
        assert!((p.inertia.m[0][0] - 1.0 / 80.0).abs() < 1e-14);
        assert!((p.inertia.m[0][1] - 1.0 / 480.0).abs() < 1e-14);
        let inverted =
            TriMesh::new(m.vertices.clone(), m.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect());
        assert!(mesh_mass_properties(&inverted).is_err());
    }

    #[test]
    fn combine_two_boxes_equals_one_long_box() {
        let h = Vec3::new(0.5, 0.5, 0.5);
        let a = mesh_mass_properties(&cuboid(h).unwrap()).unwrap();
        let b = a.transformed(&Mat3::IDENTITY, Vec3::new(1.0, 0.0, 0.0));
        let both = MassProperties::combine(&[a, b]);
        let long = mesh_mass_properties(&cuboid(Vec3::new(1.0, 0.5, 0.5)).unwrap()).unwrap();
        assert!((both.mass - long.mass).abs() < 1e-12);
        assert!((both.center - Vec3::new(0.5, 0.0, 0.0)).length() < 1e-12);
        assert!(close(&both.inertia, &long.inertia, 1e-12));
    }
}
