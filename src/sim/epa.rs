//! EPA, the expanding polytope algorithm (van den Bergen 2001): the penetration depth and
//! direction of two overlapping convex shapes, grown from the GJK simplex that encloses
//! the origin. Pure function of two support maps in one frame.

use super::gjk::{minkowski_support, SupportPoint};
use super::shape::SupportMap;
use crate::geom::Vec3;

/// Penetration of two overlapping shapes.
#[derive(Clone, Copy, Debug)]
pub struct Penetration {
    /// Unit direction from A into B: moving B by `depth · normal` separates them.
    pub normal: Vec3,
    /// Penetration depth (m, ≥ 0).
    pub depth: f64,
    /// The deepest point of A (inside B).
    pub point_a: Vec3,
    /// The deepest point of B (inside A).
    pub point_b: Vec3,
}

struct Face {
    v: [usize; 3],
    normal: Vec3,
    dist: f64,
}

fn make_face(pts: &[SupportPoint], v: [usize; 3]) -> Option<Face> {
    let (a, b, c) = (pts[v[0]].w, pts[v[1]].w, pts[v[2]].w);
    let n = (b - a).cross(c - a);
    let len = n.length();
    if len <= 1e-30 {
        return None;
    }
    let normal = n / len;
    Some(Face { v, normal, dist: normal.dot(a) })
}

/// Grows a degenerate simplex (origin on a vertex, edge or face) to a tetrahedron.
fn blow_up(a: &impl SupportMap, b: &impl SupportMap, pts: &mut Vec<SupportPoint>) -> bool {
    let axes = [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z];
    while pts.len() < 4 {
        let mut grown = false;
        let dirs: Vec<Vec3> = match pts.len() {
            1 | 2 => {
                let base = if pts.len() == 2 { (pts[1].w - pts[0].w).normalized() } else { Vec3::ZERO };
                axes.iter().map(|&e| e - base * e.dot(base)).filter(|d| d.length_squared() > 1e-6).collect()
            }
            _ => {
                let n = (pts[1].w - pts[0].w).cross(pts[2].w - pts[0].w);
                vec![n, -n]
            }
        };
        for d in dirs {
            let s = minkowski_support(a, b, d);
            let independent = match pts.len() {
                1 => (s.w - pts[0].w).length_squared() > 1e-24,
                2 => (pts[1].w - pts[0].w).cross(s.w - pts[0].w).length_squared() > 1e-30,
                _ => (pts[1].w - pts[0].w).cross(pts[2].w - pts[0].w).dot(s.w - pts[0].w).abs() > 1e-30,
            };
            if independent {
                pts.push(s);
                grown = true;
                break;
            }
        }
        if !grown {
            return false;
        }
    }
    true
}

/// Penetration depth and direction from a GJK overlap simplex. Returns `None` only if
/// the polytope cannot be built (shapes of zero volume).
pub fn epa(
    a: &impl SupportMap,
    b: &impl SupportMap,
    simplex: &[SupportPoint],
    tolerance: f64,
) -> Option<Penetration> {
    let mut pts: Vec<SupportPoint> = simplex.to_vec();
    if !blow_up(a, b, &mut pts) {
        return None;
    }
    // Orient the tetrahedron so every face normal points outwards.
    if (pts[1].w - pts[0].w).cross(pts[2].w - pts[0].w).dot(pts[3].w - pts[0].w) > 0.0 {
        pts.swap(1, 2);
    }
    let mut faces: Vec<Face> =
        [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]].iter().filter_map(|&v| make_face(&pts, v)).collect();
    let mut edges: Vec<(usize, usize)> = Vec::new();
    let mut best = 0usize;
    for _ in 0..96 {
        if faces.is_empty() {
            return None;
        }
        best = (0..faces.len()).min_by(|&i, &j| faces[i].dist.total_cmp(&faces[j].dist)).unwrap_or(0);
        let n = faces[best].normal;
        let s = minkowski_support(a, b, n);
        if s.w.dot(n) - faces[best].dist <= tolerance {
            break;
        }
        // Remove every face that sees the new point; its boundary is the horizon.
        edges.clear();
        let mut i = 0;
        while i < faces.len() {
            let f = &faces[i];
            if f.normal.dot(s.w - pts[f.v[0]].w) > 1e-14 {
                for k in 0..3 {
                    let e = (f.v[k], f.v[(k + 1) % 3]);
                    if let Some(pos) = edges.iter().position(|&(p, q)| p == e.1 && q == e.0) {
                        edges.swap_remove(pos);
                    } else {
                        edges.push(e);
                    }
                }
                faces.swap_remove(i);
            } else {
                i += 1;
            }
        }
        if edges.is_empty() {
            break;
        }
        pts.push(s);
        let new = pts.len() - 1;
        for &(p, q) in &edges {
            if let Some(f) = make_face(&pts, [p, q, new]) {
                faces.push(f);
            }
        }
        best = 0;
    }
    if faces.is_empty() {
        return None;
    }
    if best >= faces.len() {
        best = 0;
    }
    let f = faces.iter().min_by(|x, y| x.dist.total_cmp(&y.dist)).unwrap_or(&faces[best]);
    // Barycentric coordinates of the origin's projection on the face.
    let (pa, pb, pc) = (pts[f.v[0]], pts[f.v[1]], pts[f.v[2]]);
    let p = f.normal * f.dist;
    let (v0, v1, v2) = (pb.w - pa.w, pc.w - pa.w, p - pa.w);
    let (d00, d01, d11, d20, d21) = (v0.dot(v0), v0.dot(v1), v1.dot(v1), v2.dot(v0), v2.dot(v1));
    let den = d00 * d11 - d01 * d01;
    let (l1, l2) = if den.abs() > 1e-300 {
        ((d11 * d20 - d01 * d21) / den, (d00 * d21 - d01 * d20) / den)
    } else {
        (0.0, 0.0)
    };
    let l0 = 1.0 - l1 - l2;
    Some(Penetration {
        normal: f.normal,
        depth: f.dist.max(0.0),
        point_a: pa.a * l0 + pb.a * l1 + pc.a * l2,
        point_b: pa.b * l0 + pb.b * l1 + pc.b * l2,
    })
}
