//! Persistent contact manifolds: up to four points per pair of convex pieces, rebuilt by
//! the narrow phase every step and matched to the previous step's points (by anchor
//! position on body A) so their impulses warm-start the solver.

use super::clip::{ContactPoint, ContactSet};
use crate::geom::{Quat, Vec3};

/// One point of a manifold, with its solver state.
#[derive(Clone, Copy, Debug, Default)]
pub struct ManifoldPoint {
    /// Point on A's surface (world, at detection).
    pub point_a: Vec3,
    /// Point on B's surface (world, at detection).
    pub point_b: Vec3,
    /// Separation at detection (m, negative when penetrating).
    pub separation: f64,
    /// The contact midpoint in A's centre-of-mass frame, for matching across steps.
    pub anchor_a: Vec3,
    /// Accumulated normal impulse (N·s).
    pub normal_impulse: f64,
    /// Accumulated friction impulse as a world vector (N·s), kept between steps.
    pub friction_impulse: Vec3,
    pub(crate) tangent_impulse: [f64; 2],
    pub(crate) ra: Vec3,
    pub(crate) rb: Vec3,
    pub(crate) adjusted_separation: f64,
    pub(crate) normal_mass: f64,
    pub(crate) tangent_mass: [f64; 2],
    pub(crate) relative_velocity: f64,
    pub(crate) max_normal_impulse: f64,
}

/// The contact between piece `piece_a` of body `body_a` and piece `piece_b` of body `body_b`.
#[derive(Clone, Debug)]
pub struct Manifold {
    /// Index of body A.
    pub body_a: usize,
    /// Index of body B.
    pub body_b: usize,
    /// Piece of A.
    pub piece_a: usize,
    /// Piece of B.
    pub piece_b: usize,
    /// Unit normal from A into B (world).
    pub normal: Vec3,
    /// Combined friction coefficient.
    pub friction: f64,
    /// Combined restitution.
    pub restitution: f64,
    /// The points (at most four).
    pub points: Vec<ManifoldPoint>,
    pub(crate) tangents: [Vec3; 2],
    pub(crate) rolling_impulse: Vec3,
}

impl Manifold {
    /// The sort key: manifolds are kept ordered by it, so every pass is deterministic.
    pub fn key(&self) -> (usize, usize, usize, usize) {
        (self.body_a, self.body_b, self.piece_a, self.piece_b)
    }

    /// Builds a manifold from a fresh contact set, warm-starting each point from the
    /// nearest point of `previous` (same key) within `match_distance`.
    #[allow(clippy::too_many_arguments)] // reason: one pair's full identity and frame
    pub fn from_contacts(
        key: (usize, usize, usize, usize),
        set: &ContactSet,
        com_a: Vec3,
        rot_a: Quat,
        friction: f64,
        restitution: f64,
        previous: Option<&Manifold>,
        match_distance: f64,
    ) -> Manifold {
        let inv = rot_a.conjugate();
        // Each previous point warm-starts at most one new point (nearest first).
        let mut used = [false; 8];
        let points = set
            .points
            .iter()
            .map(|c: &ContactPoint| {
                let anchor_a = inv.rotate((c.point_a + c.point_b) * 0.5 - com_a);
                let mut p = ManifoldPoint {
                    point_a: c.point_a,
                    point_b: c.point_b,
                    separation: c.separation,
                    anchor_a,
                    ..ManifoldPoint::default()
                };
                if let Some(old) = previous {
                    let nearest = old
                        .points
                        .iter()
                        .enumerate()
                        .filter(|(k, _)| !used[*k])
                        .map(|(k, q)| ((q.anchor_a - anchor_a).length_squared(), k, q))
                        .min_by(|x, y| x.0.total_cmp(&y.0));
                    if let Some((d2, k, q)) = nearest {
                        if d2 <= match_distance * match_distance {
                            used[k] = true;
                            p.normal_impulse = q.normal_impulse;
                            p.friction_impulse = q.friction_impulse;
                        }
                    }
                }
                p
            })
            .collect();
        Manifold {
            body_a: key.0,
            body_b: key.1,
            piece_a: key.2,
            piece_b: key.3,
            normal: set.normal,
            friction,
            restitution,
            points,
            tangents: [Vec3::ZERO; 2],
            rolling_impulse: Vec3::ZERO,
        }
    }

    /// The deepest penetration among the points (m, ≥ 0).
    pub fn max_penetration(&self) -> f64 {
        self.points.iter().map(|p| -p.separation).fold(0.0, f64::max)
    }
}
