//! Primitive meshes centred on the origin: boxes, spheres (UV and icosphere), ellipsoids,
//! capsules and cylinders. Every mesh is closed, with counter-clockwise faces seen from
//! outside (outward normals); axes of revolution are along local z. Metres.

use super::{TriMesh, Vec3};
use crate::{Error, Result};
use std::collections::HashMap;

fn check_positive(what: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(what, format!("must be finite and > 0, got {v}")))
    }
}

fn check_at_least(what: &str, v: u32, min: u32) -> Result<()> {
    if v >= min {
        Ok(())
    } else {
        Err(Error::invalid(what, format!("must be at least {min}, got {v}")))
    }
}

/// Flips every triangle whose normal points towards the origin; valid for meshes
/// star-shaped about the origin (all primitives here).
fn orient_outward_from_origin(mesh: &mut TriMesh) {
    for t in 0..mesh.triangles.len() {
        let [a, b, c] = mesh.triangle(t);
        if (b - a).cross(c - a).dot(a + b + c) < 0.0 {
            mesh.triangles[t].swap(1, 2);
        }
    }
}

/// A box with half side lengths `half_extents` (12 triangles).
///
/// ```
/// let m = pileseg::geom::cuboid(pileseg::geom::Vec3::new(0.5, 1.0, 1.5))?;
/// assert!((m.signed_volume() - 6.0).abs() < 1e-12);
/// # Ok::<(), pileseg::Error>(())
/// ```
pub fn cuboid(half_extents: Vec3) -> Result<TriMesh> {
    check_positive("cuboid half extent x", half_extents.x)?;
    check_positive("cuboid half extent y", half_extents.y)?;
    check_positive("cuboid half extent z", half_extents.z)?;
    let h = half_extents;
    let vertices = (0..8)
        .map(|i| {
            let s = |bit: u32| if i & (1 << bit) != 0 { 1.0 } else { -1.0 };
            Vec3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z)
        })
        .collect();
    // Each face as a quad of corner indices (bit 0 = x, bit 1 = y, bit 2 = z).
    let quads: [[u32; 4]; 6] =
        [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let triangles = quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect();
    let mut mesh = TriMesh::new(vertices, triangles);
    orient_outward_from_origin(&mut mesh);
    Ok(mesh)
}

/// A unit icosphere: the icosahedron with each triangle split in four `subdivisions`
/// times, vertices pushed onto the sphere; `20 · 4^subdivisions` triangles (5,120 at 4).
fn unit_icosphere(subdivisions: u32) -> TriMesh {
    let p = (1.0 + 5f64.sqrt()) / 2.0;
    let raw = [
        (-1.0, p, 0.0),
        (1.0, p, 0.0),
        (-1.0, -p, 0.0),
        (1.0, -p, 0.0),
        (0.0, -1.0, p),
        (0.0, 1.0, p),
        (0.0, -1.0, -p),
        (0.0, 1.0, -p),
        (p, 0.0, -1.0),
        (p, 0.0, 1.0),
        (-p, 0.0, -1.0),
        (-p, 0.0, 1.0),
    ];
    let mut vertices: Vec<Vec3> = raw.iter().map(|&(x, y, z)| Vec3::new(x, y, z).normalized()).collect();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
        let mut midpoint = |a: u32, b: u32, vertices: &mut Vec<Vec3>| -> u32 {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let m = (vertices[a as usize] + vertices[b as usize]).normalized();
                vertices.push(m);
                (vertices.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for &[a, b, c] in &triangles {
            let ab = midpoint(a, b, &mut vertices);
            let bc = midpoint(b, c, &mut vertices);
            let ca = midpoint(c, a, &mut vertices);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }
    let mut mesh = TriMesh::new(vertices, triangles);
    orient_outward_from_origin(&mut mesh);
    mesh
}

/// A sphere of `radius` from a subdivided icosahedron (`20 · 4^subdivisions` triangles;
/// `subdivisions` at most 8).
pub fn icosphere(radius: f64, subdivisions: u32) -> Result<TriMesh> {
    ellipsoid(Vec3::splat(radius), subdivisions)
}

/// An ellipsoid with semi-axes `radii` along local x, y, z: an icosphere scaled
/// anisotropically (`20 · 4^subdivisions` triangles; `subdivisions` at most 8).
pub fn ellipsoid(radii: Vec3, subdivisions: u32) -> Result<TriMesh> {
    check_positive("ellipsoid radius x", radii.x)?;
    check_positive("ellipsoid radius y", radii.y)?;
    check_positive("ellipsoid radius z", radii.z)?;
    if subdivisions > 8 {
        return Err(Error::invalid("icosphere subdivisions", format!("at most 8, got {subdivisions}")));
    }
    Ok(unit_icosphere(subdivisions).scaled(radii))
}

/// A surface of revolution about z through `profile`: `(ring radius, z)` pairs from top
/// to bottom, all with radius > 0, closed by a pole vertex at `(0, top_z)` and
/// `(0, bottom_z)`; `segments` vertices per ring.
fn lathe(profile: &[(f64, f64)], top_z: f64, bottom_z: f64, segments: u32) -> TriMesh {
    let n = segments;
    let mut vertices = vec![Vec3::new(0.0, 0.0, top_z)];
    for &(r, z) in profile {
        for s in 0..n {
            let angle = std::f64::consts::TAU * f64::from(s) / f64::from(n);
            vertices.push(Vec3::new(r * angle.cos(), r * angle.sin(), z));
        }
    }
    vertices.push(Vec3::new(0.0, 0.0, bottom_z));
    let bottom = (vertices.len() - 1) as u32;
    let ring = |j: usize, s: u32| 1 + j as u32 * n + s % n;
    let mut triangles = Vec::new();
    for s in 0..n {
        triangles.push([0, ring(0, s), ring(0, s + 1)]);
    }
    for j in 0..profile.len() - 1 {
        for s in 0..n {
            let (a, b, c, d) = (ring(j, s), ring(j, s + 1), ring(j + 1, s), ring(j + 1, s + 1));
            triangles.push([a, c, d]);
            triangles.push([a, d, b]);
        }
    }
    let last = profile.len() - 1;
    for s in 0..n {
        triangles.push([bottom, ring(last, s + 1), ring(last, s)]);
    }
    TriMesh::new(vertices, triangles)
}

/// A UV sphere of `radius`: `segments` (≥ 3) around z, `rings` (≥ 2) latitude bands
/// from pole to pole.
pub fn uv_sphere(radius: f64, segments: u32, rings: u32) -> Result<TriMesh> {
    check_positive("uv sphere radius", radius)?;
    check_at_least("uv sphere segments", segments, 3)?;
    check_at_least("uv sphere rings", rings, 2)?;
    let profile: Vec<(f64, f64)> = (1..rings)
        .map(|i| {
            let polar = std::f64::consts::PI * f64::from(i) / f64::from(rings);
            (radius * polar.sin(), radius * polar.cos())
        })
        .collect();
    Ok(lathe(&profile, radius, -radius, segments))
}

/// A capsule along z: a cylinder of `radius` and length `2 · half_length` (≥ 0) capped by
/// hemispheres; `segments` (≥ 3) around z and `rings` (≥ 1) latitude bands per hemisphere.
pub fn capsule(radius: f64, half_length: f64, segments: u32, rings: u32) -> Result<TriMesh> {
    check_positive("capsule radius", radius)?;
    if !(half_length.is_finite() && half_length >= 0.0) {
        return Err(Error::invalid(
            "capsule half length",
            format!("must be finite and >= 0, got {half_length}"),
        ));
    }
    check_at_least("capsule segments", segments, 3)?;
    check_at_least("capsule rings", rings, 1)?;
    let band = |i: u32| std::f64::consts::FRAC_PI_2 * f64::from(i) / f64::from(rings);
    let mut profile: Vec<(f64, f64)> =
        (1..=rings).map(|i| (radius * band(i).sin(), radius * band(i).cos() + half_length)).collect();
    let first_bottom = if half_length > 0.0 { 0 } else { 1 };
    profile.extend(
        (first_bottom..rings).map(|i| (radius * band(i).cos(), -radius * band(i).sin() - half_length)),
    );
    Ok(lathe(&profile, radius + half_length, -radius - half_length, segments))
}

/// A cylinder along z of `radius` and height `2 · half_height`, `segments` (≥ 3) around
/// z, flat caps fanned from their centres.
pub fn cylinder(radius: f64, half_height: f64, segments: u32) -> Result<TriMesh> {
    check_positive("cylinder radius", radius)?;
    check_positive("cylinder half height", half_height)?;
    check_at_least("cylinder segments", segments, 3)?;
    Ok(lathe(&[(radius, half_height), (radius, -half_height)], half_height, -half_height, segments))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::topology::{euler_characteristic, is_closed_manifold};
    use std::f64::consts::PI;

    fn check_closed(m: &TriMesh) {
        assert!(is_closed_manifold(m));
        assert_eq!(euler_characteristic(m), 2);
        for t in 0..m.triangles.len() {
            let [a, b, c] = m.triangle(t);
            assert!((b - a).cross(c - a).length() > 0.0, "degenerate triangle {t}");
        }
    }

    #[test]
    fn box_and_cylinder_volumes_are_exact() {
        let b = cuboid(Vec3::new(0.1, 0.2, 0.3)).unwrap();
        check_closed(&b);
        assert!((b.signed_volume() - 8.0 * 0.006).abs() < 1e-12);
        for n in [3u32, 7, 32] {
            let c = cylinder(0.5, 0.25, n).unwrap();
            check_closed(&c);
            // The inscribed n-gon prism: n/2 · r² · sin(2π/n) · h.
            let exact = f64::from(n) / 2.0 * 0.25 * (2.0 * PI / f64::from(n)).sin() * 0.5;
            assert!((c.signed_volume() - exact).abs() < 1e-12, "n = {n}");
        }
    }

    #[test]
    fn spheres_converge_to_the_analytic_volume() {
        let sphere = 4.0 / 3.0 * PI * 0.008;
        let ico = icosphere(0.2, 4).unwrap();
        check_closed(&ico);
        assert_eq!(ico.triangles.len(), 5120);
        assert_eq!(ico.vertices.len(), 2562);
        assert!((ico.signed_volume() / sphere - 1.0).abs() < 0.005);
        assert!(ico.vertices.iter().all(|v| (v.length() - 0.2).abs() < 1e-12));
        let coarse = icosphere(0.2, 1).unwrap().signed_volume();
        assert!(coarse < ico.signed_volume() && ico.signed_volume() < sphere);
        let uv = uv_sphere(0.2, 64, 32).unwrap();
        check_closed(&uv);
        assert!((uv.signed_volume() / sphere - 1.0).abs() < 0.01);
        let e = ellipsoid(Vec3::new(0.02, 0.03, 0.04), 4).unwrap();
        check_closed(&e);
        assert!((e.signed_volume() / (4.0 / 3.0 * PI * 0.02 * 0.03 * 0.04) - 1.0).abs() < 0.005);
    }

    #[test]
    fn capsule_volume_is_cylinder_plus_sphere() {
        let (r, h) = (0.03, 0.05);
        let exact = PI * r * r * 2.0 * h + 4.0 / 3.0 * PI * r * r * r;
        let c = capsule(r, h, 64, 16).unwrap();
        check_closed(&c);
        assert!((c.signed_volume() / exact - 1.0).abs() < 0.01);
        let ball = capsule(r, 0.0, 64, 16).unwrap();
        check_closed(&ball);
        assert!((ball.signed_volume() / (4.0 / 3.0 * PI * r * r * r) - 1.0).abs() < 0.01);
    }

    #[test]
    fn bad_parameters_are_errors() {
        assert!(cuboid(Vec3::new(1.0, 0.0, 1.0)).is_err());
        assert!(icosphere(f64::NAN, 2).is_err());
        assert!(icosphere(1.0, 9).is_err());
        assert!(cylinder(1.0, 1.0, 2).is_err());
        assert!(capsule(1.0, -0.1, 8, 2).is_err());
        assert!(uv_sphere(1.0, 8, 1).is_err());
    }
}
