//! 3-D convex hull by quickhull (Barber, Dobkin & Huhdanpaa 1996), with a distance
//! tolerance so duplicate and coplanar points are handled: a point within the tolerance
//! of a face counts as inside. The result is a closed, triangulated [`TriMesh`] with
//! outward counter-clockwise faces, holding only hull vertices.

use super::{TriMesh, Vec3};
use crate::{Error, Result};
use std::collections::HashMap;

struct Face {
    v: [usize; 3],
    normal: Vec3,
    offset: f64,
    outside: Vec<usize>,
    alive: bool,
}

impl Face {
    fn new(points: &[Vec3], v: [usize; 3]) -> Face {
        let [a, b, c] = v.map(|i| points[i]);
        let normal = (b - a).cross(c - a).normalized();
        Face { v, normal, offset: normal.dot(a), outside: Vec::new(), alive: true }
    }

    #[inline]
    fn distance(&self, p: Vec3) -> f64 {
        self.normal.dot(p) - self.offset
    }
}

/// The convex hull of `points` (metres).
///
/// Errors with [`Error::InvalidInput`] for fewer than four points, non-finite coordinates,
/// or points that span no volume (all coincident, collinear or coplanar within the
/// tolerance of `1e-10 ×` the bounding box size).
///
/// ```
/// use pileseg::geom::{convex_hull, Vec3};
/// let pts: Vec<Vec3> = (0..8).map(|i| Vec3::new((i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2) as f64)).collect();
/// let hull = convex_hull(&pts)?;
/// assert!((hull.signed_volume() - 1.0).abs() < 1e-12);
/// # Ok::<(), pileseg::Error>(())
/// ```
pub fn convex_hull(points: &[Vec3]) -> Result<TriMesh> {
    if points.len() < 4 {
        return Err(Error::invalid("convex hull points", format!("need at least 4, got {}", points.len())));
    }
    if let Some(i) = points.iter().position(|p| !p.is_finite()) {
        return Err(Error::invalid(
            "convex hull points",
            format!("point {i} is not finite: {:?}", points[i]),
        ));
    }
    let bounds = super::Aabb::from_points(points.iter().copied());
    let scale = bounds.extent().max_elem().max(bounds.min.abs().max(bounds.max.abs()).max_elem());
    let eps = 1e-10 * scale.max(f64::MIN_POSITIVE);
    let simplex = initial_simplex(points, eps)?;
    let mut faces: Vec<Face> = Vec::new();
    // Directed edge (a, b) → the face holding it.
    let mut edge_face: HashMap<(usize, usize), usize> = HashMap::new();
    let [i0, i1, i2, i3] = simplex;
    let mut tets = [[i0, i1, i2], [i0, i3, i1], [i1, i3, i2], [i0, i2, i3]];
    if Face::new(points, tets[0]).distance(points[i3]) > 0.0 {
        for t in &mut tets {
            t.swap(1, 2);
        }
    }
    for t in tets {
        add_face(points, &mut faces, &mut edge_face, t);
    }
    let candidates: Vec<usize> = (0..points.len()).filter(|i| !simplex.contains(i)).collect();
    assign_outside(points, &mut faces, 0..4, &candidates, eps);

    let mut stack: Vec<usize> = (0..4).collect();
    while let Some(f) = stack.pop() {
        if !faces[f].alive || faces[f].outside.is_empty() {
            continue;
        }
        let eye_pos = faces[f]
            .outside
            .iter()
            .copied()
            .max_by(|&a, &b| faces[f].distance(points[a]).total_cmp(&faces[f].distance(points[b])))
            .expect("non-empty outside set");
        let eye = points[eye_pos];
        // Visible faces: flood fill from f across edges to faces the eye is above.
        let mut visible = vec![f];
        faces[f].alive = false;
        let mut horizon: Vec<(usize, usize)> = Vec::new();
        let mut k = 0;
        while k < visible.len() {
            let vf = visible[k];
            k += 1;
            let [a, b, c] = faces[vf].v;
            for (p, q) in [(a, b), (b, c), (c, a)] {
                let Some(&nf) = edge_face.get(&(q, p)) else { return Err(internal_error()) };
                if !faces[nf].alive {
                    if !visible.contains(&nf) {
                        return Err(internal_error());
                    }
                    continue;
                }
                if faces[nf].distance(eye) > eps {
                    faces[nf].alive = false;
                    visible.push(nf);
                } else {
                    horizon.push((p, q));
                }
            }
        }
        let mut orphans = Vec::new();
        for &vf in &visible {
            let [a, b, c] = faces[vf].v;
            for e in [(a, b), (b, c), (c, a)] {
                edge_face.remove(&e);
            }
            orphans.append(&mut faces[vf].outside);
        }
        let first_new = faces.len();
        for &(p, q) in &horizon {
            add_face(points, &mut faces, &mut edge_face, [p, q, eye_pos]);
        }
        orphans.retain(|&i| i != eye_pos);
        let new_faces = first_new..faces.len();
        assign_outside(points, &mut faces, new_faces.clone(), &orphans, eps);
        stack.extend(new_faces);
    }
    let mesh = compact(points, &faces);
    if super::topology::is_closed_manifold(&mesh) {
        Ok(mesh)
    } else {
        Err(internal_error())
    }
}

fn internal_error() -> Error {
    Error::invalid("convex hull points", "numerically degenerate input: the hull did not close")
}

fn add_face(
    points: &[Vec3],
    faces: &mut Vec<Face>,
    edge_face: &mut HashMap<(usize, usize), usize>,
    v: [usize; 3],
) {
    let id = faces.len();
    for e in [(v[0], v[1]), (v[1], v[2]), (v[2], v[0])] {
        edge_face.insert(e, id);
    }
    faces.push(Face::new(points, v));
}

/// Gives each candidate point to the first face in `range` it lies above by more than
/// `eps`; points above none are inside the hull and dropped.
fn assign_outside(
    points: &[Vec3],
    faces: &mut [Face],
    range: std::ops::Range<usize>,
    candidates: &[usize],
    eps: f64,
) {
    for &i in candidates {
        if let Some(f) = range.clone().find(|&f| faces[f].distance(points[i]) > eps) {
            faces[f].outside.push(i);
        }
    }
}

/// Four points spanning a tetrahedron of non-negligible volume, or an error.
fn initial_simplex(points: &[Vec3], eps: f64) -> Result<[usize; 4]> {
    let degenerate = |what: &str| Error::invalid("convex hull points", format!("all points are {what}"));
    let argmax = |f: &dyn Fn(Vec3) -> f64| {
        (0..points.len()).max_by(|&a, &b| f(points[a]).total_cmp(&f(points[b]))).expect("non-empty")
    };
    // The two farthest apart of the six axis-extreme points.
    let mut extremes = Vec::with_capacity(6);
    for axis in 0..3 {
        extremes.push(argmax(&|p: Vec3| p[axis]));
        extremes.push(argmax(&|p: Vec3| -p[axis]));
    }
    let (mut a, mut b, mut best) = (0, 0, -1.0);
    for &i in &extremes {
        for &j in &extremes {
            let d = (points[i] - points[j]).length_squared();
            if d > best {
                (a, b, best) = (i, j, d);
            }
        }
    }
    if best.sqrt() <= eps {
        return Err(degenerate("coincident"));
    }
    let (pa, axis) = (points[a], (points[b] - points[a]).normalized());
    let line_dist = |p: Vec3| {
        let d = p - pa;
        (d - axis * d.dot(axis)).length()
    };
    let c = argmax(&line_dist);
    if line_dist(points[c]) <= eps {
        return Err(degenerate("collinear"));
    }
    let normal = (points[b] - pa).cross(points[c] - pa).normalized();
    let d = argmax(&|p: Vec3| (p - pa).dot(normal).abs());
    if (points[d] - pa).dot(normal).abs() <= eps {
        return Err(degenerate("coplanar"));
    }
    Ok([a, b, c, d])
}

/// The live faces as a mesh holding only the vertices they use.
fn compact(points: &[Vec3], faces: &[Face]) -> TriMesh {
    let mut remap: HashMap<usize, u32> = HashMap::new();
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for f in faces.iter().filter(|f| f.alive) {
        triangles.push(f.v.map(|i| {
            *remap.entry(i).or_insert_with(|| {
                vertices.push(points[i]);
                (vertices.len() - 1) as u32
            })
        }));
    }
    TriMesh::new(vertices, triangles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::topology::{euler_characteristic, is_closed_manifold};
    use proptest::prelude::*;
    use rand::rngs::StdRng;
    use rand::{Rng, SeedableRng};

    /// Closed, Euler 2, convex, and every input point inside (within tolerance).
    fn check_hull(points: &[Vec3], hull: &TriMesh) {
        assert!(is_closed_manifold(hull));
        assert_eq!(euler_characteristic(hull), 2);
        let tol = 1e-9 * points.iter().map(|p| p.abs().max_elem()).fold(1e-300, f64::max);
        for t in 0..hull.triangles.len() {
            let [a, b, c] = hull.triangle(t);
            let n = (b - a).cross(c - a).normalized();
            for p in points.iter().chain(&hull.vertices) {
                assert!(n.dot(*p - a) <= tol, "point {p:?} outside face {t}");
            }
        }
        assert!(hull.signed_volume() > 0.0);
    }

    #[test]
    fn cube_with_coplanar_and_duplicate_points() {
        let mut pts: Vec<Vec3> =
            (0..8).map(|i| Vec3::new((i & 1) as f64, (i >> 1 & 1) as f64, (i >> 2 & 1) as f64)).collect();
        let mut rng = StdRng::seed_from_u64(3);
        for _ in 0..200 {
            // Face points, edge points, interior points and exact duplicates.
            let mut p = Vec3::new(rng.random(), rng.random(), rng.random());
            match rng.random_range(0..3) {
                0 => p.x = 1.0,
                1 => p.z = 0.0,
                _ => {}
            }
            pts.push(p);
            pts.push(pts[rng.random_range(0..8)]);
        }
        let hull = convex_hull(&pts).unwrap();
        check_hull(&pts, &hull);
        assert!((hull.signed_volume() - 1.0).abs() < 1e-12);
        assert_eq!(hull.vertices.len(), 8);
    }

    #[test]
    fn points_on_a_sphere_are_all_hull_vertices() {
        let mut rng = StdRng::seed_from_u64(11);
        let pts: Vec<Vec3> = (0..2000)
            .map(|_| {
                let q = crate::geom::Quat::from_uniform(rng.random(), rng.random(), rng.random());
                q.rotate(Vec3::Z) * 0.03
            })
            .collect();
        let hull = convex_hull(&pts).unwrap();
        check_hull(&pts, &hull);
        assert_eq!(hull.vertices.len(), 2000);
        assert_eq!(hull.triangles.len(), 2 * 2000 - 4);
        let sphere = 4.0 / 3.0 * std::f64::consts::PI * 0.03f64.powi(3);
        assert!((hull.signed_volume() / sphere - 1.0).abs() < 0.01);
    }

    #[test]
    fn hull_of_a_primitive_recovers_its_volume() {
        let m = crate::geom::cylinder(0.02, 0.05, 24).unwrap();
        let hull = convex_hull(&m.vertices).unwrap();
        check_hull(&m.vertices, &hull);
        assert!((hull.signed_volume() - m.signed_volume()).abs() < 1e-15);
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        let p = Vec3::new(0.1, 0.2, 0.3);
        assert!(convex_hull(&[p; 3]).is_err());
        assert!(convex_hull(&[p; 10]).is_err());
        let line: Vec<Vec3> = (0..10).map(|i| p + Vec3::X * f64::from(i)).collect();
        assert!(convex_hull(&line).is_err());
        let plane: Vec<Vec3> = (0..20).map(|i| Vec3::new(f64::from(i % 5), f64::from(i / 5), 2.0)).collect();
        assert!(convex_hull(&plane).is_err());
        assert!(convex_hull(&[p, p, p, Vec3::new(f64::NAN, 0.0, 0.0)]).is_err());
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn random_clouds_give_valid_hulls(seed in 0u64..10_000, n in 4usize..200, grid in any::<bool>()) {
            let mut rng = StdRng::seed_from_u64(seed);
            // Snapped to a coarse grid, clouds hold many coplanar and duplicate points.
            let pts: Vec<Vec3> = (0..n)
                .map(|_| {
                    let p = Vec3::new(rng.random::<f64>(), rng.random(), rng.random()) * 2.0 - Vec3::splat(1.0);
                    if grid { Vec3::new((p.x * 2.0).round(), (p.y * 2.0).round(), (p.z * 2.0).round()) } else { p }
                })
                .collect();
            if let Ok(hull) = convex_hull(&pts) {
                check_hull(&pts, &hull);
            }
        }
    }
}
