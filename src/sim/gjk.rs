//! GJK distance between two convex shapes (Gilbert, Johnson & Keerthi 1988), as a pure
//! function of two support maps in one frame. The sub-simplex closest to the origin is
//! found by Johnson's method: every face of the simplex is tried and the nearest one whose
//! barycentric weights are all positive wins.

use super::shape::SupportMap;
use crate::geom::{Mat3, Vec3};

/// A point of the Minkowski difference `A − B` with the two points it came from.
#[derive(Clone, Copy, Debug)]
pub struct SupportPoint {
    /// `a − b`.
    pub w: Vec3,
    /// The support point of A.
    pub a: Vec3,
    /// The support point of B.
    pub b: Vec3,
}

/// The support of `A − B` along `d`.
#[inline]
pub fn minkowski_support(a: &impl SupportMap, b: &impl SupportMap, d: Vec3) -> SupportPoint {
    let pa = a.support(d);
    let pb = b.support(-d);
    SupportPoint { w: pa - pb, a: pa, b: pb }
}

/// The outcome of [`gjk`].
#[derive(Clone, Debug)]
pub enum GjkResult {
    /// The shapes are apart by `distance`, with closest points `point_a` and `point_b`.
    Separated {
        /// Distance (m).
        distance: f64,
        /// Closest point on A.
        point_a: Vec3,
        /// Closest point on B.
        point_b: Vec3,
    },
    /// The shapes overlap (or touch within the tolerance); the simplex (1 to 4 points)
    /// encloses or touches the origin and seeds EPA.
    Overlapping(Vec<SupportPoint>),
}

/// Closest point to the origin of the affine hull of `pts`, with its weights, or `None`
/// if the points are affinely dependent.
fn affine_projection(pts: &[SupportPoint]) -> Option<[f64; 4]> {
    let p0 = pts[0].w;
    let mut e = [Vec3::ZERO; 3];
    for (k, p) in pts[1..].iter().enumerate() {
        e[k] = p.w - p0;
    }
    let mut lambda = [0.0; 4];
    match pts.len() - 1 {
        0 => lambda[0] = 1.0,
        1 => {
            let g = e[0].dot(e[0]);
            if g <= 1e-30 {
                return None;
            }
            lambda[1] = -e[0].dot(p0) / g;
            lambda[0] = 1.0 - lambda[1];
        }
        2 => {
            let (g00, g01, g11) = (e[0].dot(e[0]), e[0].dot(e[1]), e[1].dot(e[1]));
            let det = g00 * g11 - g01 * g01;
            if det <= 1e-14 * g00 * g11 || det <= 1e-300 {
                return None;
            }
            let (r0, r1) = (-e[0].dot(p0), -e[1].dot(p0));
            lambda[1] = (r0 * g11 - r1 * g01) / det;
            lambda[2] = (g00 * r1 - g01 * r0) / det;
            lambda[0] = 1.0 - lambda[1] - lambda[2];
        }
        _ => {
            let m =
                Mat3 { m: [[e[0].x, e[1].x, e[2].x], [e[0].y, e[1].y, e[2].y], [e[0].z, e[1].z, e[2].z]] };
            let inv = m.inverse()?;
            let l = inv.mul_vec(-p0);
            lambda[1] = l.x;
            lambda[2] = l.y;
            lambda[3] = l.z;
            lambda[0] = 1.0 - l.x - l.y - l.z;
        }
    }
    Some(lambda)
}

/// Reduces `simplex` to the sub-simplex nearest the origin and returns that nearest point
/// and whether the full tetrahedron contains the origin.
fn reduce(simplex: &mut Vec<SupportPoint>) -> (Vec3, bool) {
    let n = simplex.len();
    let gather = |mask: u32, out: &mut [SupportPoint; 4]| {
        let mut len = 0;
        for (i, p) in simplex.iter().enumerate() {
            if mask & (1 << i) != 0 {
                out[len] = *p;
                len += 1;
            }
        }
        len
    };
    let zero = SupportPoint { w: Vec3::ZERO, a: Vec3::ZERO, b: Vec3::ZERO };
    let mut sub = [zero; 4];
    let mut best: Option<(f64, u32, [f64; 4])> = None;
    // The newest point (last) lies in the nearest sub-simplex whenever GJK has not
    // converged, so its regions are tried first (half the work); the others only when
    // rounding rejects all of those.
    let newest = 1u32 << (n - 1);
    for with_newest in [true, false] {
        if best.is_some() {
            break;
        }
        for mask in (1u32..(1 << n)).filter(|m| (m & newest != 0) == with_newest) {
            let len = gather(mask, &mut sub);
            let Some(l) = affine_projection(&sub[..len]) else { continue };
            if l[..len].iter().any(|&x| x <= 0.0) {
                continue;
            }
            let v = sub[..len].iter().zip(l).fold(Vec3::ZERO, |acc, (p, w)| acc + p.w * w);
            let d2 = v.length_squared();
            if best.is_none_or(|(bd, _, _)| d2 < bd) {
                best = Some((d2, mask, l));
            }
        }
    }
    // Numerically every region may be rejected on a degenerate simplex: keep the nearest vertex.
    let (_, mask, l) = best.unwrap_or_else(|| {
        let i = (0..n)
            .min_by(|&i, &j| simplex[i].w.length_squared().total_cmp(&simplex[j].w.length_squared()))
            .unwrap_or(0);
        (0.0, 1 << i, [1.0, 0.0, 0.0, 0.0])
    });
    let len = gather(mask, &mut sub);
    let v = sub[..len].iter().zip(l).fold(Vec3::ZERO, |acc, (p, w)| acc + p.w * w);
    simplex.clear();
    simplex.extend_from_slice(&sub[..len]);
    (v, len == 4)
}

/// Closest points between two convex shapes given in one frame, or the overlap simplex.
/// `tolerance` (m) is the absolute accuracy of the distance.
pub fn gjk(a: &impl SupportMap, b: &impl SupportMap, initial_dir: Vec3, tolerance: f64) -> GjkResult {
    let d0 = if initial_dir.length_squared() > 1e-30 { initial_dir } else { Vec3::X };
    let mut simplex = vec![minkowski_support(a, b, d0)];
    let mut v = simplex[0].w;
    for _ in 0..64 {
        let vv = v.length_squared();
        if vv <= tolerance * tolerance * 1e-4 {
            return GjkResult::Overlapping(simplex);
        }
        let w = minkowski_support(a, b, -v);
        // Convergence: the support plane is within tolerance of the current point.
        if vv - v.dot(w.w) <= tolerance * vv.sqrt()
            || simplex.iter().any(|p| (p.w - w.w).length_squared() <= 1e-30)
        {
            break;
        }
        simplex.push(w);
        let (nv, inside) = reduce(&mut simplex);
        if inside {
            return GjkResult::Overlapping(simplex);
        }
        v = nv;
    }
    // Recover the closest points from the final simplex's weights.
    let l = affine_projection(&simplex).unwrap_or([1.0, 0.0, 0.0, 0.0]);
    let (mut pa, mut pb) = (Vec3::ZERO, Vec3::ZERO);
    for (p, w) in simplex.iter().zip(l) {
        pa += p.a * w;
        pb += p.b * w;
    }
    let distance = (pa - pb).length();
    if distance <= tolerance * 1e-2 {
        return GjkResult::Overlapping(simplex);
    }
    GjkResult::Separated { distance, point_a: pa, point_b: pb }
}
