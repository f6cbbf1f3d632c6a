//! The sequential-impulse contact solver (Catto), in the soft-step form of Box2D v3:
//! prepare → per substep {integrate velocities, warm start, solve with a soft position
//! bias, integrate positions, relax without bias} → restitution → store impulses.
//! Contacts are soft springs of a given frequency and damping ratio, so position
//! correction is stable and the relax pass removes the velocity it added.

use super::manifold::Manifold;
use super::params::SimParams;
use crate::geom::{Mat3, Quat, Vec3};

/// The velocity state of one body as the solver sees it.
#[derive(Clone, Copy, Debug)]
pub struct SolverBody {
    /// Linear velocity (m/s).
    pub v: Vec3,
    /// Angular velocity (rad/s).
    pub w: Vec3,
    /// Inverse mass (0 for static or sleeping bodies).
    pub inv_mass: f64,
    /// World inverse inertia.
    pub inv_inertia: Mat3,
    /// Position change since the step began (m).
    pub dp: Vec3,
    /// Rotation change since the step began.
    pub dq: Quat,
}

/// Soft-constraint coefficients for a spring of `hertz` and damping `zeta` over step `h`.
#[derive(Clone, Copy, Debug)]
pub struct Softness {
    bias_rate: f64,
    mass_scale: f64,
    impulse_scale: f64,
}

impl Softness {
    /// Box2D v3's `b2MakeSoft`.
    pub fn new(hertz: f64, zeta: f64, h: f64) -> Softness {
        let omega = 2.0 * std::f64::consts::PI * hertz;
        let a1 = 2.0 * zeta + h * omega;
        let a2 = h * omega * a1;
        let a3 = 1.0 / (1.0 + a2);
        Softness { bias_rate: omega / a1, mass_scale: a2 * a3, impulse_scale: a3 }
    }
}

#[inline]
fn effective_mass(a: &SolverBody, b: &SolverBody, ra: Vec3, rb: Vec3, dir: Vec3) -> f64 {
    let ka = ra.cross(dir);
    let kb = rb.cross(dir);
    let k = a.inv_mass + b.inv_mass + ka.dot(a.inv_inertia.mul_vec(ka)) + kb.dot(b.inv_inertia.mul_vec(kb));
    if k > 0.0 {
        1.0 / k
    } else {
        0.0
    }
}

#[inline]
fn apply(bodies: &mut [SolverBody], ia: usize, ib: usize, ra: Vec3, rb: Vec3, p: Vec3) {
    let a = &mut bodies[ia];
    a.v -= p * a.inv_mass;
    a.w -= a.inv_inertia.mul_vec(ra.cross(p));
    let b = &mut bodies[ib];
    b.v += p * b.inv_mass;
    b.w += b.inv_inertia.mul_vec(rb.cross(p));
}

#[inline]
fn relative_velocity(bodies: &[SolverBody], ia: usize, ib: usize, ra: Vec3, rb: Vec3) -> Vec3 {
    let (a, b) = (&bodies[ia], &bodies[ib]);
    (b.v + b.w.cross(rb)) - (a.v + a.w.cross(ra))
}

/// Stage 1: lever arms, effective masses and the pre-solve normal velocity.
pub fn prepare(manifolds: &mut [Manifold], bodies: &[SolverBody], centers: &[Vec3]) {
    for m in manifolds.iter_mut() {
        let (ia, ib) = (m.body_a, m.body_b);
        let n = m.normal;
        let t1 = n.any_orthogonal().normalized();
        let t2 = n.cross(t1);
        m.tangents = [t1, t2];
        m.rolling_impulse = Vec3::ZERO;
        for p in &mut m.points {
            let mid = (p.point_a + p.point_b) * 0.5;
            p.ra = mid - centers[ia];
            p.rb = mid - centers[ib];
            p.adjusted_separation = p.separation - (p.rb - p.ra).dot(n);
            p.normal_mass = effective_mass(&bodies[ia], &bodies[ib], p.ra, p.rb, n);
            p.tangent_mass = [
                effective_mass(&bodies[ia], &bodies[ib], p.ra, p.rb, t1),
                effective_mass(&bodies[ia], &bodies[ib], p.ra, p.rb, t2),
            ];
            p.relative_velocity = relative_velocity(bodies, ia, ib, p.ra, p.rb).dot(n);
            p.max_normal_impulse = 0.0;
            p.tangent_impulse = [p.friction_impulse.dot(t1), p.friction_impulse.dot(t2)];
        }
    }
}

/// Stage 2: apply last step's impulses again.
pub fn warm_start(manifolds: &[Manifold], bodies: &mut [SolverBody]) {
    for m in manifolds {
        for p in &m.points {
            let impulse = m.normal * p.normal_impulse
                + m.tangents[0] * p.tangent_impulse[0]
                + m.tangents[1] * p.tangent_impulse[1];
            apply(bodies, m.body_a, m.body_b, p.ra, p.rb, impulse);
        }
    }
}

/// Stages 3 and 5: one pass over every contact; `use_bias` adds the soft position bias
/// (solve), without it only speculative contacts keep their bias (relax).
pub fn solve(
    manifolds: &mut [Manifold],
    bodies: &mut [SolverBody],
    params: &SimParams,
    soft: Softness,
    h: f64,
    use_bias: bool,
) {
    let inv_h = 1.0 / h;
    for m in manifolds.iter_mut() {
        let (ia, ib) = (m.body_a, m.body_b);
        let n = m.normal;
        let (dpa, dqa, dpb, dqb) = (bodies[ia].dp, bodies[ia].dq, bodies[ib].dp, bodies[ib].dq);
        // Non-penetration, each point: Δλ = −m (vₙ + bias), clamped so the total stays ≥ 0.
        for p in &mut m.points {
            // Current separation from how far the anchors have moved this step.
            let moved = (dpb + dqb.rotate(p.rb)) - (dpa + dqa.rotate(p.ra));
            let s = moved.dot(n) + p.adjusted_separation;
            let (mut bias, mut mass_scale, mut impulse_scale) = (0.0, 1.0, 0.0);
            if s > 0.0 {
                bias = s * inv_h; // speculative: close the gap this step, no more
            } else if use_bias {
                let depth = (s + params.allowed_penetration).min(0.0);
                bias = (soft.bias_rate * depth).max(-params.max_push_velocity);
                mass_scale = soft.mass_scale;
                impulse_scale = soft.impulse_scale;
            }
            let vn = relative_velocity(bodies, ia, ib, p.ra, p.rb).dot(n);
            let delta = -p.normal_mass * mass_scale * (vn + bias) - impulse_scale * p.normal_impulse;
            let total = (p.normal_impulse + delta).max(0.0);
            let delta = total - p.normal_impulse;
            p.normal_impulse = total;
            p.max_normal_impulse = p.max_normal_impulse.max(delta);
            apply(bodies, ia, ib, p.ra, p.rb, n * delta);
        }
        // Coulomb friction, each point: the tangent impulse stays in the disc μ λₙ.
        let [t1, t2] = m.tangents;
        for p in &mut m.points {
            let dv = relative_velocity(bodies, ia, ib, p.ra, p.rb);
            let old = p.tangent_impulse;
            let mut new = [old[0] - p.tangent_mass[0] * dv.dot(t1), old[1] - p.tangent_mass[1] * dv.dot(t2)];
            let limit = m.friction * p.normal_impulse;
            let len = (new[0] * new[0] + new[1] * new[1]).sqrt();
            if len > limit {
                let s = if len > 0.0 { limit / len } else { 0.0 };
                new = [new[0] * s, new[1] * s];
            }
            p.tangent_impulse = new;
            let impulse = t1 * (new[0] - old[0]) + t2 * (new[1] - old[1]);
            apply(bodies, ia, ib, p.ra, p.rb, impulse);
        }
        // Rolling resistance: an angular impulse against the relative rotation, at most
        // `rolling_resistance` (m) times the manifold's normal impulse.
        if params.rolling_resistance > 0.0 {
            let rel = bodies[ib].w - bodies[ia].w;
            let speed = rel.length();
            if speed > 0.0 {
                let u = rel / speed;
                let k = u.dot(bodies[ia].inv_inertia.mul_vec(u)) + u.dot(bodies[ib].inv_inertia.mul_vec(u));
                if k > 0.0 {
                    let limit =
                        params.rolling_resistance * m.points.iter().map(|p| p.normal_impulse).sum::<f64>();
                    let old = m.rolling_impulse;
                    let mut new = old - u * (speed / k);
                    if new.length() > limit {
                        new = new.normalized() * limit;
                    }
                    m.rolling_impulse = new;
                    let delta = new - old;
                    let a = &mut bodies[ia];
                    a.w -= a.inv_inertia.mul_vec(delta);
                    let b = &mut bodies[ib];
                    b.w += b.inv_inertia.mul_vec(delta);
                }
            }
        }
    }
}

/// Stage 6: bounce where the approach was fast enough and the contact pushed.
pub fn restitution(manifolds: &mut [Manifold], bodies: &mut [SolverBody], threshold: f64) {
    for m in manifolds.iter_mut() {
        if m.restitution == 0.0 {
            continue;
        }
        let (ia, ib) = (m.body_a, m.body_b);
        for p in &mut m.points {
            if p.relative_velocity > -threshold || p.max_normal_impulse == 0.0 {
                continue;
            }
            let vn = relative_velocity(bodies, ia, ib, p.ra, p.rb).dot(m.normal);
            let delta = -p.normal_mass * (vn + m.restitution * p.relative_velocity);
            let total = (p.normal_impulse + delta).max(0.0);
            let delta = total - p.normal_impulse;
            p.normal_impulse = total;
            apply(bodies, ia, ib, p.ra, p.rb, m.normal * delta);
        }
    }
}

/// Stage 7: keep the friction impulses as world vectors for the next step's warm start.
pub fn store_impulses(manifolds: &mut [Manifold]) {
    for m in manifolds.iter_mut() {
        let [t1, t2] = m.tangents;
        for p in &mut m.points {
            p.friction_impulse = t1 * p.tangent_impulse[0] + t2 * p.tangent_impulse[1];
        }
    }
}
