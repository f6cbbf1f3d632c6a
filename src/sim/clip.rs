//! Contact manifolds from support features: both shapes' features along the contact
//! normal are projected on the contact plane, intersected there (Sutherland–Hodgman for
//! polygons, parametric clipping for segments), lifted back onto each feature, filtered by
//! separation and reduced to at most four points that span the largest area.

use crate::geom::Vec3;

/// One contact point pair, in a common frame.
#[derive(Clone, Copy, Debug, Default)]
pub struct ContactPoint {
    /// The point on A's surface.
    pub point_a: Vec3,
    /// The point on B's surface.
    pub point_b: Vec3,
    /// `(point_b − point_a) · normal` (m): negative when penetrating.
    pub separation: f64,
}

/// At most four contact points sharing one normal (from A into B).
#[derive(Clone, Debug, Default)]
pub struct ContactSet {
    /// Unit normal from A to B.
    pub normal: Vec3,
    /// The points, at most four.
    pub points: Vec<ContactPoint>,
}

/// Most contact points kept per manifold.
pub const MAX_POINTS: usize = 4;

#[derive(Clone, Copy)]
struct P2 {
    x: f64,
    y: f64,
}

fn cross2(o: P2, a: P2, b: P2) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// A feature projected on the contact plane: its 2-D convex hull (counter-clockwise)
/// and the 3-D points behind each hull vertex.
struct Feature {
    hull: Vec<P2>,
    pts: Vec<Vec3>,
    plane: Option<(Vec3, Vec3)>,
}

impl Feature {
    fn new(points: &[Vec3], t1: Vec3, t2: Vec3, normal: Vec3) -> Feature {
        let mut idx: Vec<usize> = (0..points.len()).collect();
        let proj: Vec<P2> = points.iter().map(|p| P2 { x: p.dot(t1), y: p.dot(t2) }).collect();
        idx.sort_by(|&i, &j| proj[i].x.total_cmp(&proj[j].x).then(proj[i].y.total_cmp(&proj[j].y)));
        let eps = 1e-14 * proj.iter().map(|p| p.x.abs() + p.y.abs()).fold(1e-12, f64::max).powi(2);
        // Monotone chain.
        let mut hull: Vec<usize> = Vec::with_capacity(2 * idx.len());
        for pass in 0..2 {
            let start = hull.len();
            let iter: Box<dyn Iterator<Item = &usize>> =
                if pass == 0 { Box::new(idx.iter()) } else { Box::new(idx.iter().rev()) };
            for &i in iter {
                while hull.len() >= start + 2
                    && cross2(proj[hull[hull.len() - 2]], proj[hull[hull.len() - 1]], proj[i]) <= eps
                {
                    hull.pop();
                }
                hull.push(i);
            }
            hull.pop();
        }
        if hull.is_empty() && !idx.is_empty() {
            hull.push(idx[0]);
        }
        // Collapse coincident points (a segment seen end-on, a duplicated vertex).
        hull.dedup_by(|a, b| {
            let (p, q) = (proj[*a], proj[*b]);
            (p.x - q.x).abs() + (p.y - q.y).abs() <= 1e-9
        });
        if hull.len() == 2 {
            let (p, q) = (proj[hull[0]], proj[hull[1]]);
            if (p.x - q.x).abs() + (p.y - q.y).abs() <= 1e-9 {
                hull.pop();
            }
        }
        let pts: Vec<Vec3> = hull.iter().map(|&i| points[i]).collect();
        let plane = if pts.len() >= 3 {
            // Newell's normal and the centroid; a face seen edge-on cannot lift points.
            let mut n = Vec3::ZERO;
            for k in 0..pts.len() {
                let (p, q) = (pts[k], pts[(k + 1) % pts.len()]);
                n += Vec3::new(
                    (p.y - q.y) * (p.z + q.z),
                    (p.z - q.z) * (p.x + q.x),
                    (p.x - q.x) * (p.y + q.y),
                );
            }
            let c = pts.iter().fold(Vec3::ZERO, |a, &p| a + p) / pts.len() as f64;
            let n = n.normalized();
            (n.dot(normal).abs() > 0.2).then_some((n, c))
        } else {
            None
        };
        Feature { hull: hull.iter().map(|&i| proj[i]).collect(), pts, plane }
    }

    /// The point of the feature above the plane point `u` (along the contact normal).
    fn lift(&self, u: P2, t1: Vec3, t2: Vec3, normal: Vec3) -> Vec3 {
        let base = t1 * u.x + t2 * u.y;
        match self.pts.len() {
            1 => self.pts[0],
            2 => {
                let (a, b) = (self.hull[0], self.hull[1]);
                let (dx, dy) = (b.x - a.x, b.y - a.y);
                let t = (((u.x - a.x) * dx + (u.y - a.y) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
                self.pts[0].lerp(self.pts[1], t)
            }
            _ => match self.plane {
                Some((n, c)) => base + normal * ((c - base).dot(n) / normal.dot(n)),
                None => base + normal * self.pts[0].dot(normal),
            },
        }
    }
}

/// Clips the subject (1, 2 or more points, convex, counter-clockwise) by a convex region
/// of at least three points.
fn clip_by_polygon(subject: &[P2], region: &[P2]) -> Vec<P2> {
    let mut poly = subject.to_vec();
    let closed = poly.len() >= 3;
    for k in 0..region.len() {
        let (a, b) = (region[k], region[(k + 1) % region.len()]);
        let side = |p: P2| cross2(a, b, p);
        let mut next = Vec::with_capacity(poly.len() + 2);
        let count = if closed { poly.len() } else { poly.len().saturating_sub(1).max(1) };
        if poly.len() == 1 {
            if side(poly[0]) >= 0.0 {
                next.push(poly[0]);
            }
        } else {
            for i in 0..count {
                let p = poly[i];
                let q = poly[(i + 1) % poly.len()];
                let (sp, sq) = (side(p), side(q));
                if sp >= 0.0 {
                    next.push(p);
                }
                if (sp >= 0.0) != (sq >= 0.0) {
                    let t = sp / (sp - sq);
                    next.push(P2 { x: p.x + t * (q.x - p.x), y: p.y + t * (q.y - p.y) });
                }
                if !closed && sq >= 0.0 {
                    next.push(q);
                }
            }
        }
        if !closed {
            next.dedup_by(|a, b| (a.x - b.x).abs() + (a.y - b.y).abs() <= 1e-12);
        }
        poly = next;
        if poly.is_empty() {
            break;
        }
    }
    poly
}

/// Overlap of two 2-D segments: their common part when parallel, else their crossing.
fn clip_segments(s: &[P2], r: &[P2]) -> Vec<P2> {
    let (a, b, c, d) = (s[0], s[1], r[0], r[1]);
    let (ux, uy, vx, vy) = (b.x - a.x, b.y - a.y, d.x - c.x, d.y - c.y);
    let denom = ux * vy - uy * vx;
    let len2 = ux * ux + uy * uy;
    if denom.abs() <= 1e-3 * len2.sqrt() * (vx * vx + vy * vy).sqrt() {
        // Parallel: keep the part of s within r's extent.
        let tc = ((c.x - a.x) * ux + (c.y - a.y) * uy) / len2;
        let td = ((d.x - a.x) * ux + (d.y - a.y) * uy) / len2;
        let (lo, hi) = (tc.min(td).max(0.0), tc.max(td).min(1.0));
        if lo > hi {
            return Vec::new();
        }
        return [lo, hi].iter().map(|&t| P2 { x: a.x + t * ux, y: a.y + t * uy }).collect();
    }
    let t = ((c.x - a.x) * vy - (c.y - a.y) * vx) / denom;
    let w = ((c.x - a.x) * uy - (c.y - a.y) * ux) / denom;
    if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&w) {
        vec![P2 { x: a.x + t * ux, y: a.y + t * uy }]
    } else {
        Vec::new()
    }
}

/// Builds the contact points of two features (points of A's and B's surfaces near the
/// contact, common frame) along `normal` (A into B), keeping those with separation below
/// `margin`. Falls back to the witness pair when the features do not overlap.
pub fn manifold_from_features(
    feature_a: &[Vec3],
    feature_b: &[Vec3],
    normal: Vec3,
    witness: ContactPoint,
    margin: f64,
    out: &mut Vec<ContactPoint>,
) {
    out.clear();
    let t1 = normal.any_orthogonal().normalized();
    let t2 = normal.cross(t1);
    let fa = Feature::new(feature_a, t1, t2, normal);
    let fb = Feature::new(feature_b, t1, t2, normal);
    let region = match (fa.hull.len(), fb.hull.len()) {
        (0, _) | (_, 0) | (1, _) | (_, 1) => Vec::new(),
        (2, 2) => clip_segments(&fb.hull, &fa.hull),
        (_, 2) | (2, _) if fa.hull.len() < fb.hull.len() => clip_by_polygon(&fa.hull, &fb.hull),
        _ => clip_by_polygon(&fb.hull, &fa.hull),
    };
    for u in region {
        let pa = fa.lift(u, t1, t2, normal);
        let pb = fb.lift(u, t1, t2, normal);
        let separation = (pb - pa).dot(normal);
        if separation < margin {
            out.push(ContactPoint { point_a: pa, point_b: pb, separation });
        }
    }
    if out.is_empty() {
        out.push(witness);
    }
    reduce_to_four(out, normal);
}

/// Keeps at most four points spanning the largest region among those near the deepest.
pub fn reduce_to_four(points: &mut Vec<ContactPoint>, normal: Vec3) {
    if points.len() <= MAX_POINTS {
        return;
    }
    // Points near the deepest come first: a far speculative point must never displace a
    // touching one (that makes a body rock between two manifolds). Keep every point within
    // `NEAR` of the deepest (or of touching), topped up by separation to four.
    const NEAR: f64 = 5e-4;
    points.sort_by(|a, b| a.separation.total_cmp(&b.separation));
    let threshold = points[0].separation.max(0.0) + NEAR;
    let near = points.iter().take_while(|p| p.separation <= threshold).count();
    points.truncate(near.max(MAX_POINTS));
    if points.len() <= MAX_POINTS {
        return;
    }
    // The widest quadrilateral (after Jolt's pruning): the point farthest from the
    // centroid, the point farthest from it, then the extreme points on either side of
    // that diagonal, so the support polygon spans the whole contact region.
    let p = |c: &ContactPoint| (c.point_a + c.point_b) * 0.5;
    let centroid = points.iter().fold(Vec3::ZERO, |acc, c| acc + p(c)) / points.len() as f64;
    let farthest_from = |q: Vec3| {
        (0..points.len())
            .max_by(|&i, &j| {
                (p(&points[i]) - q).length_squared().total_cmp(&(p(&points[j]) - q).length_squared())
            })
            .unwrap_or(0)
    };
    let deepest = farthest_from(centroid);
    let p0 = p(&points[deepest]);
    let far = farthest_from(p0);
    let p1 = p(&points[far]);
    let area = |q: Vec3| (p1 - p0).cross(q - p0).dot(normal);
    let third =
        (0..points.len()).max_by(|&i, &j| area(p(&points[i])).total_cmp(&area(p(&points[j])))).unwrap_or(0);
    let fourth =
        (0..points.len()).min_by(|&i, &j| area(p(&points[i])).total_cmp(&area(p(&points[j])))).unwrap_or(0);
    let mut keep = vec![deepest, far, third, fourth];
    keep.sort_unstable();
    keep.dedup();
    let kept: Vec<ContactPoint> = keep.iter().map(|&i| points[i]).collect();
    *points = kept;
}
