//! The watertight ray–triangle test of Woop, Benthin & Wald (JCGT 2013): the ray is
//! sheared to the +z axis, so each edge test is a 2-D cross product whose sign is exact
//! and consistent between triangles sharing an edge — no ray slips through a shared
//! edge or vertex. Zero edge functions are recomputed in `f64`, as the paper advises.

use super::ray::{Ray, Vec3f};

/// What the test needs of a ray, computed once per ray.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RayPre {
    pub origin: Vec3f,
    pub inv_dir: Vec3f,
    /// `origin · inv_dir`, so slab distances are one fused step.
    pub org_inv: Vec3f,
    /// Whether each direction component is negative (visit order of children).
    pub dir_neg: [bool; 3],
    /// The axis of the largest direction component, and the two others (winding kept).
    pub k: [usize; 3],
    /// Shear constants.
    pub s: [f32; 3],
}

impl RayPre {
    #[inline]
    pub fn new(ray: &Ray) -> RayPre {
        let d = ray.direction.0;
        let kz = if d[0].abs() > d[1].abs() {
            if d[0].abs() > d[2].abs() {
                0
            } else {
                2
            }
        } else if d[1].abs() > d[2].abs() {
            1
        } else {
            2
        };
        let (mut kx, mut ky) = ((kz + 1) % 3, (kz + 2) % 3);
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        // Zero components become tiny ones, so slab products stay finite (no ∞ − ∞).
        let safe_inv = |x: f32| 1.0 / if x.abs() < 1e-20 { 1e-20f32.copysign(x) } else { x };
        let inv_dir = Vec3f([safe_inv(d[0]), safe_inv(d[1]), safe_inv(d[2])]);
        let o = ray.origin.0;
        RayPre {
            origin: ray.origin,
            inv_dir,
            org_inv: Vec3f([o[0] * inv_dir.0[0], o[1] * inv_dir.0[1], o[2] * inv_dir.0[2]]),
            dir_neg: [d[0] < 0.0, d[1] < 0.0, d[2] < 0.0],
            k: [kx, ky, kz],
            s: [d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]],
        }
    }
}

/// The hit parameter of the ray with triangle `tri` if it lies in `(0, t_max]`; both
/// faces count. Hits on an edge or vertex shared by two triangles are found on at least
/// one of them.
#[inline]
pub(crate) fn intersect(pre: &RayPre, tri: &[Vec3f; 3], t_max: f32) -> Option<f32> {
    let [kx, ky, kz] = pre.k;
    let [sx, sy, sz] = pre.s;
    let a = (tri[0] - pre.origin).0;
    let b = (tri[1] - pre.origin).0;
    let c = (tri[2] - pre.origin).0;
    let (ax, ay) = (a[kx] - sx * a[kz], a[ky] - sy * a[kz]);
    let (bx, by) = (b[kx] - sx * b[kz], b[ky] - sy * b[kz]);
    let (cx, cy) = (c[kx] - sx * c[kz], c[ky] - sy * c[kz]);
    let mut u = cx * by - cy * bx;
    let mut v = ax * cy - ay * cx;
    let mut w = bx * ay - by * ax;
    if u == 0.0 || v == 0.0 || w == 0.0 {
        let f = f64::from;
        u = (f(cx) * f(by) - f(cy) * f(bx)) as f32;
        v = (f(ax) * f(cy) - f(ay) * f(cx)) as f32;
        w = (f(bx) * f(ay) - f(by) * f(ax)) as f32;
    }
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 {
        return None;
    }
    let t_scaled = u * (sz * a[kz]) + v * (sz * b[kz]) + w * (sz * c[kz]);
    // Compare t = t_scaled / det with (0, t_max] without dividing.
    let ok = if det > 0.0 {
        t_scaled > 0.0 && t_scaled <= t_max * det
    } else {
        t_scaled < 0.0 && t_scaled >= t_max * det
    };
    ok.then(|| t_scaled / det)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec3;

    fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
        Ray { origin: Vec3f(o), direction: Vec3f(d), t_max: f32::INFINITY }
    }

    #[test]
    fn hits_inside_misses_outside_and_respects_t_max() {
        let tri = [Vec3f::new(0.0, 0.0, 0.0), Vec3f::new(1.0, 0.0, 0.0), Vec3f::new(0.0, 1.0, 0.0)];
        let r = ray([0.25, 0.25, 2.0], [0.0, 0.0, -1.0]);
        assert_eq!(intersect(&RayPre::new(&r), &tri, f32::INFINITY), Some(2.0));
        assert_eq!(intersect(&RayPre::new(&r), &tri, 1.5), None);
        let back = ray([0.25, 0.25, -2.0], [0.0, 0.0, 1.0]);
        assert_eq!(intersect(&RayPre::new(&back), &tri, f32::INFINITY), Some(2.0));
        let away = ray([0.25, 0.25, 2.0], [0.0, 0.0, 1.0]);
        assert_eq!(intersect(&RayPre::new(&away), &tri, f32::INFINITY), None);
        let outside = ray([0.6, 0.6, 2.0], [0.0, 0.0, -1.0]);
        assert_eq!(intersect(&RayPre::new(&outside), &tri, f32::INFINITY), None);
    }

    #[test]
    fn shared_edges_and_vertices_never_leak() {
        // A fan of triangles around a vertex; rays aimed at the shared edges and the
        // vertex itself from many directions must hit at least one triangle.
        let n = 7;
        let centre = Vec3f::new(0.1, -0.2, 0.3);
        let ring: Vec<Vec3f> = (0..n)
            .map(|i| {
                let a = std::f32::consts::TAU * i as f32 / n as f32;
                centre + Vec3f::new(a.cos(), a.sin(), 0.05 * (3.0 * a).sin())
            })
            .collect();
        let tris: Vec<[Vec3f; 3]> = (0..n).map(|i| [centre, ring[i], ring[(i + 1) % n]]).collect();
        for (i, &corner) in ring.iter().enumerate() {
            for s in 0..=20 {
                let target = centre + (corner - centre) * (s as f32 / 21.0);
                for j in 0..16 {
                    let q =
                        crate::geom::Quat::from_uniform(j as f64 / 16.0, 0.37 * j as f64, 0.11 * j as f64);
                    let mut d = Vec3f::from_f64(q.rotate(Vec3::Z));
                    if d.0[2] > -0.2 {
                        d.0[2] = -0.5 - d.0[2].abs();
                    }
                    let r = Ray { origin: target - d * 3.0, direction: d, t_max: f32::INFINITY };
                    let pre = RayPre::new(&r);
                    assert!(
                        tris.iter().any(|t| intersect(&pre, t, f32::INFINITY).is_some()),
                        "leak at {i} {s} {j}"
                    );
                }
            }
        }
    }
}
