//! The narrow phase for one pair of convex pieces: fast paths where they pay (sphere
//! pairs, sphere–box, any piece against a large face of a static box), otherwise GJK (and
//! EPA when overlapping) for the normal and deepest points, then feature clipping for the
//! full manifold. Every query runs in A's local frame; results are in the world frame.

use super::clip::{manifold_from_features, reduce_to_four, ContactPoint, ContactSet};
use super::epa::epa;
use super::gjk::{gjk, GjkResult};
use super::shape::{ConvexShape, SupportMap};
use crate::geom::{Transform, Vec3};

/// Accuracy of GJK/EPA distances (m).
const GJK_TOLERANCE: f64 = 1e-7;

/// A shape seen from another frame.
struct Posed<'a> {
    shape: &'a ConvexShape,
    pose: Transform,
}

impl SupportMap for Posed<'_> {
    #[inline]
    fn support(&self, d: Vec3) -> Vec3 {
        self.pose.apply_point(self.shape.support(self.pose.rotation.conjugate().rotate(d)))
    }
}

/// Scratch buffers reused across pairs.
#[derive(Default)]
pub struct Scratch {
    feature_a: Vec<Vec3>,
    feature_b: Vec<Vec3>,
}

/// Contacts between piece `a` at `pose_a` and piece `b` at `pose_b` (world), keeping
/// points with separation below `margin` (m). `b_static_box` enables the static-face fast
/// path when `b` is a box that does not move. Returns false (and leaves `out` empty)
/// when the pieces are farther apart than `margin`.
pub fn collide(
    a: &ConvexShape,
    pose_a: &Transform,
    b: &ConvexShape,
    pose_b: &Transform,
    margin: f64,
    scratch: &mut Scratch,
    out: &mut ContactSet,
) -> bool {
    out.points.clear();
    match (a, b) {
        (ConvexShape::Sphere { radius: ra }, ConvexShape::Sphere { radius: rb }) => {
            let d = pose_b.translation - pose_a.translation;
            let len = d.length();
            let normal = if len > 1e-12 { d / len } else { Vec3::Z };
            let separation = len - ra - rb;
            if separation >= margin {
                return false;
            }
            out.normal = normal;
            out.points.push(ContactPoint {
                point_a: pose_a.translation + normal * *ra,
                point_b: pose_b.translation - normal * *rb,
                separation,
            });
            true
        }
        (ConvexShape::Sphere { radius }, ConvexShape::Cuboid { half_extents }) => {
            let hit = sphere_box(*radius, pose_a, *half_extents, pose_b, margin, out);
            if hit {
                out.normal = -out.normal;
                for p in &mut out.points {
                    std::mem::swap(&mut p.point_a, &mut p.point_b);
                }
            }
            hit
        }
        (ConvexShape::Cuboid { half_extents }, ConvexShape::Sphere { radius }) => {
            sphere_box(*radius, pose_b, *half_extents, pose_a, margin, out)
        }
        _ => general(a, pose_a, b, pose_b, margin, scratch, out),
    }
}

/// Sphere against box; the normal points from the box to the sphere.
fn sphere_box(
    radius: f64,
    pose_s: &Transform,
    h: Vec3,
    pose_box: &Transform,
    margin: f64,
    out: &mut ContactSet,
) -> bool {
    let c = pose_box.inverse_apply_point(pose_s.translation);
    let clamped = Vec3::new(c.x.clamp(-h.x, h.x), c.y.clamp(-h.y, h.y), c.z.clamp(-h.z, h.z));
    let d = c - clamped;
    let dist = d.length();
    let (normal_local, surface_local, separation) = if dist > 1e-12 {
        (d / dist, clamped, dist - radius)
    } else {
        // Centre inside: push out through the nearest face.
        let gaps = [h.x - c.x.abs(), h.y - c.y.abs(), h.z - c.z.abs()];
        let k = (0..3).min_by(|&i, &j| gaps[i].total_cmp(&gaps[j])).unwrap_or(0);
        let mut n = Vec3::ZERO;
        let mut s = c;
        match k {
            0 => (n.x, s.x) = (1f64.copysign(c.x), h.x.copysign(c.x)),
            1 => (n.y, s.y) = (1f64.copysign(c.y), h.y.copysign(c.y)),
            _ => (n.z, s.z) = (1f64.copysign(c.z), h.z.copysign(c.z)),
        }
        (n, s, -gaps[k] - radius)
    };
    if separation >= margin {
        return false;
    }
    let normal = pose_box.apply_vector(normal_local);
    out.normal = normal;
    out.points.push(ContactPoint {
        point_a: pose_box.apply_point(surface_local),
        point_b: pose_s.translation - normal * radius,
        separation,
    });
    true
}

/// Piece `a` against the face of a large static box `b` that it rests on, if its contact
/// region lies wholly inside that face: then the face plane is the exact contact plane
/// and every feature point of `a` below `margin` is a contact. Returns `None` when the
/// fast path does not apply.
pub fn against_box_face(
    a: &ConvexShape,
    pose_a: &Transform,
    h: Vec3,
    pose_b: &Transform,
    margin: f64,
    scratch: &mut Scratch,
    out: &mut ContactSet,
) -> Option<bool> {
    out.points.clear();
    let rel = pose_b.inverse() * *pose_a; // a in the box frame
    let c = rel.translation;
    // The face whose outward side holds a's centre by the widest relative margin.
    let outside = [c.x.abs() - h.x, c.y.abs() - h.y, c.z.abs() - h.z];
    let k = (0..3).max_by(|&i, &j| outside[i].total_cmp(&outside[j])).unwrap_or(2);
    if outside[k] <= 0.0 {
        return None;
    }
    let mut n = Vec3::ZERO;
    let (hk, ck) = match k {
        0 => (h.x, c.x),
        1 => (h.y, c.y),
        _ => (h.z, c.z),
    };
    match k {
        0 => n.x = 1f64.copysign(ck),
        1 => n.y = 1f64.copysign(ck),
        _ => n.z = 1f64.copysign(ck),
    }
    // Deepest point of a towards the face.
    let dir_a = rel.rotation.conjugate().rotate(-n);
    let deepest = rel.apply_point(a.support(dir_a));
    let min_sep = deepest.dot(n) - hk;
    if min_sep >= margin {
        return Some(false);
    }
    a.support_feature(dir_a, margin - min_sep, &mut scratch.feature_a);
    let in_face = |p: Vec3| {
        let q = p - n * p.dot(n);
        (0..3).all(|i| i == k || q[i].abs() <= h[i])
    };
    for &local in &scratch.feature_a {
        let p = rel.apply_point(local);
        if !in_face(p) {
            out.points.clear();
            return None;
        }
        let separation = p.dot(n) - hk;
        if separation < margin {
            // Normal from a (A) into the box (B) is -n.
            let on_face = p - n * separation;
            out.points.push(ContactPoint {
                point_a: pose_b.apply_point(p),
                point_b: pose_b.apply_point(on_face),
                separation,
            });
        }
    }
    out.normal = -pose_b.apply_vector(n);
    reduce_to_four(&mut out.points, out.normal);
    Some(!out.points.is_empty())
}

fn general(
    a: &ConvexShape,
    pose_a: &Transform,
    b: &ConvexShape,
    pose_b: &Transform,
    margin: f64,
    scratch: &mut Scratch,
    out: &mut ContactSet,
) -> bool {
    let rel = pose_a.inverse() * *pose_b;
    let posed_b = Posed { shape: b, pose: rel };
    let (normal, witness) = match gjk(a, &posed_b, -rel.translation, GJK_TOLERANCE) {
        GjkResult::Separated { distance, point_a, point_b } => {
            if distance >= margin {
                return false;
            }
            ((point_b - point_a) / distance, ContactPoint { point_a, point_b, separation: distance })
        }
        GjkResult::Overlapping(simplex) => match epa(a, &posed_b, &simplex, GJK_TOLERANCE) {
            Some(p) => {
                (p.normal, ContactPoint { point_a: p.point_a, point_b: p.point_b, separation: -p.depth })
            }
            None => return false,
        },
    };
    // Features within a few degrees of the normal become faces.
    let tol_a = 0.03 * a.bounding_radius();
    let tol_b = 0.03 * b.bounding_radius();
    a.support_feature(normal, tol_a, &mut scratch.feature_a);
    b.support_feature(rel.rotation.conjugate().rotate(-normal), tol_b, &mut scratch.feature_b);
    for p in &mut scratch.feature_b {
        *p = rel.apply_point(*p);
    }
    manifold_from_features(&scratch.feature_a, &scratch.feature_b, normal, witness, margin, &mut out.points);
    out.normal = pose_a.apply_vector(normal);
    for p in &mut out.points {
        p.point_a = pose_a.apply_point(p.point_a);
        p.point_b = pose_a.apply_point(p.point_b);
    }
    !out.points.is_empty()
}
