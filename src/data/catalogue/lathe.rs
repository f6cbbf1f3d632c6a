//! Surfaces of revolution about z from a profile of `(radius, z)` points, for bottles,
//! cans, jars and hollow cups whose profile goes up the outside and down the inside.

use crate::geom::{TriMesh, Vec3};

/// The closed mesh swept by `profile` around z with `segments` vertices per ring.
///
/// `profile` lists `(radius, z)` points in order along the outline; a point with radius
/// 0 is a pole (allowed only first and last), so a profile from the bottom pole up the
/// outside and back to the top pole gives a solid, and one that goes up the outside, over
/// the rim, down the inside to an inner pole gives an open cup. Triangles are oriented
/// outward (the winding is chosen so the enclosed volume is positive).
pub fn revolve(profile: &[(f64, f64)], segments: u32) -> TriMesh {
    debug_assert!(profile.len() >= 2 && segments >= 3);
    let n = segments;
    let mut vertices = Vec::new();
    // First vertex of each profile point: a pole has one vertex, a ring has n.
    let mut first = Vec::with_capacity(profile.len());
    for &(r, z) in profile {
        first.push(vertices.len() as u32);
        if r == 0.0 {
            vertices.push(Vec3::new(0.0, 0.0, z));
        } else {
            for s in 0..n {
                let a = std::f64::consts::TAU * f64::from(s) / f64::from(n);
                vertices.push(Vec3::new(r * a.cos(), r * a.sin(), z));
            }
        }
    }
    let at = |j: usize, s: u32| if profile[j].0 == 0.0 { first[j] } else { first[j] + s % n };
    let mut triangles = Vec::new();
    for j in 0..profile.len() - 1 {
        for s in 0..n {
            let (a, b, c, d) = (at(j, s), at(j, s + 1), at(j + 1, s), at(j + 1, s + 1));
            if a != b {
                triangles.push([a, b, d]);
            }
            if c != d {
                triangles.push([a, d, c]);
            }
        }
    }
    let mut mesh = TriMesh::new(vertices, triangles);
    if mesh.signed_volume() < 0.0 {
        mesh.triangles.iter_mut().for_each(|t| t.swap(1, 2));
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::is_closed_manifold;

    #[test]
    fn a_cylinder_and_a_hollow_cup_are_closed_with_the_right_volume() {
        let n = 256;
        let (r, h) = (0.03, 0.1);
        let cyl = revolve(&[(0.0, 0.0), (r, 0.0), (r, h), (0.0, h)], n);
        assert!(is_closed_manifold(&cyl));
        let polygon_area = 0.5 * f64::from(n) * r * r * (std::f64::consts::TAU / f64::from(n)).sin();
        assert!((cyl.signed_volume() - polygon_area * h).abs() < 1e-12);
        // A cup: wall thickness t, bottom thickness t.
        let t = 0.005;
        let cup = revolve(&[(0.0, 0.0), (r, 0.0), (r, h), (r - t, h), (r - t, t), (0.0, t)], n);
        assert!(is_closed_manifold(&cup));
        let k = polygon_area / (r * r);
        let expected = k * (r * r * h - (r - t) * (r - t) * (h - t));
        assert!((cup.signed_volume() - expected).abs() < 1e-12, "{} vs {expected}", cup.signed_volume());
    }
}
