//! [`World`]: bodies, persistent manifolds and the fixed-step pipeline: bounding boxes →
//! broad phase → narrow phase → islands and sleeping → solver stages → sleep timers.

use super::body::{BodyDesc, BodyKind, RigidBody};
use super::broad::sweep_and_prune;
use super::clip::ContactSet;
use super::collide::{against_box_face, collide, Scratch};
use super::island::update_sleep;
use super::manifold::Manifold;
use super::params::SimParams;
use super::shape::ConvexShape;
use super::solver::{self, Softness, SolverBody};
use crate::geom::{Aabb, Mat3, Quat, Vec3};
use crate::Result;

/// Index of a body in its world (in order of creation).
pub type BodyId = usize;

/// A set of rigid bodies stepped with a fixed time step.
pub struct World {
    params: SimParams,
    bodies: Vec<RigidBody>,
    manifolds: Vec<Manifold>,
    steps: u64,
    scratch: Scratch,
    order: Vec<usize>,
}

impl World {
    /// An empty world; errors if `params` are out of their domain.
    pub fn new(params: SimParams) -> Result<World> {
        params.validate()?;
        Ok(World {
            params,
            bodies: Vec::new(),
            manifolds: Vec::new(),
            steps: 0,
            scratch: Scratch::default(),
            order: Vec::new(),
        })
    }

    /// Adds a body; errors on a bad pose, density or coefficient.
    pub fn add_body(&mut self, desc: &BodyDesc) -> Result<BodyId> {
        self.bodies.push(RigidBody::from_desc(desc)?);
        Ok(self.bodies.len() - 1)
    }

    /// The parameters.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// All bodies, by id.
    pub fn bodies(&self) -> &[RigidBody] {
        &self.bodies
    }

    /// One body.
    pub fn body(&self, id: BodyId) -> &RigidBody {
        &self.bodies[id]
    }

    /// The manifolds found by the last step, sorted by key.
    pub fn manifolds(&self) -> &[Manifold] {
        &self.manifolds
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.params.dt
    }

    /// Sets a body's velocities (and wakes it).
    pub fn set_velocity(&mut self, id: BodyId, linear: Vec3, angular: Vec3) {
        let b = &mut self.bodies[id];
        if b.kind == BodyKind::Dynamic {
            b.linear_velocity = linear;
            b.angular_velocity = angular;
            b.asleep = false;
            b.sleep_time = 0.0;
        }
    }

    /// Total kinetic energy plus gravitational potential energy (J).
    pub fn energy(&self) -> f64 {
        self.bodies.iter().map(|b| b.kinetic_energy() - b.mass * self.params.gravity.dot(b.position)).sum()
    }

    /// Total linear momentum (kg·m/s).
    pub fn momentum(&self) -> Vec3 {
        self.bodies.iter().fold(Vec3::ZERO, |acc, b| acc + b.linear_velocity * b.mass)
    }

    /// A hash of every body's pose and velocity bits, for determinism checks.
    pub fn state_hash(&self) -> u64 {
        // FNV-1a over the raw bits.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in &self.bodies {
            let q = b.rotation;
            for x in [b.position.x, b.position.y, b.position.z, q.w, q.x, q.y, q.z]
                .into_iter()
                .chain([b.linear_velocity, b.angular_velocity].iter().flat_map(|v| [v.x, v.y, v.z]))
            {
                for byte in x.to_bits().to_le_bytes() {
                    h ^= u64::from(byte);
                    h = h.wrapping_mul(0x0100_0000_01b3);
                }
            }
        }
        h
    }

    /// The deepest interpenetration between any two bodies now (m), from a fresh narrow
    /// phase (independent of the solver's cached contacts).
    pub fn max_penetration(&mut self) -> f64 {
        self.update_aabbs(0.0);
        let boxes: Vec<Aabb> = self.bodies.iter().map(|b| b.aabb).collect();
        let bodies = &self.bodies;
        let pairs = sweep_and_prune(
            &boxes,
            |a, b| bodies[a].kind == BodyKind::Static && bodies[b].kind == BodyKind::Static,
            &mut self.order,
        );
        let mut set = ContactSet::default();
        let mut deepest = 0.0f64;
        for (a, b) in pairs {
            let (a, b) = if self.bodies[a].kind == BodyKind::Static { (b, a) } else { (a, b) };
            for ia in 0..self.bodies[a].pieces.len() {
                for ib in 0..self.bodies[b].pieces.len() {
                    if self.piece_contacts(a, ia, b, ib, 0.0, &mut set) {
                        deepest = set.points.iter().fold(deepest, |d, p| d.max(-p.separation));
                    }
                }
            }
        }
        deepest
    }

    fn update_aabbs(&mut self, margin: f64) {
        let dt = self.params.dt;
        for b in &mut self.bodies {
            let grow = margin + dt * (b.linear_velocity.length() + b.angular_velocity.length() * b.radius);
            let pose = b.com_pose();
            b.piece_aabbs.clear();
            b.piece_aabbs.extend(b.pieces.iter().map(|(t, p)| p.aabb(&(pose * *t))));
            let bb = b.piece_aabbs.iter().fold(Aabb::EMPTY, |acc, &p| acc.union(p));
            b.aabb = bb.expanded(grow);
        }
    }

    /// Contacts between two pieces, with the static-box fast path when B is a static box.
    fn piece_contacts(
        &mut self,
        a: usize,
        ia: usize,
        b: usize,
        ib: usize,
        margin: f64,
        set: &mut ContactSet,
    ) -> bool {
        let (ba, bb) = (&self.bodies[a], &self.bodies[b]);
        // Piece boxes from `update_aabbs`: the poses have not moved since.
        if !ba.piece_aabbs[ia].expanded(margin).overlaps(&bb.piece_aabbs[ib]) {
            return false;
        }
        let (pose_a, pose_b) = (ba.piece_pose(ia), bb.piece_pose(ib));
        let (shape_a, shape_b) = (&ba.pieces[ia].1, &bb.pieces[ib].1);
        if bb.kind == BodyKind::Static {
            if let (ConvexShape::Cuboid { half_extents }, false) =
                (shape_b, matches!(shape_a, ConvexShape::Sphere { .. }))
            {
                if let Some(hit) =
                    against_box_face(shape_a, &pose_a, *half_extents, &pose_b, margin, &mut self.scratch, set)
                {
                    return hit;
                }
            }
        }
        collide(shape_a, &pose_a, shape_b, &pose_b, margin, &mut self.scratch, set)
    }

    fn is_active(&self, i: usize) -> bool {
        self.bodies[i].kind == BodyKind::Dynamic && !self.bodies[i].asleep
    }

    /// Broad and narrow phase: the new manifold list, warm-started from the old one.
    fn find_contacts(&mut self) {
        let p = &self.params;
        self.update_aabbs(p.contact_margin);
        let boxes: Vec<Aabb> = self.bodies.iter().map(|b| b.aabb).collect();
        let bodies = &self.bodies;
        let pairs = sweep_and_prune(
            &boxes,
            |a, b| bodies[a].kind == BodyKind::Static && bodies[b].kind == BodyKind::Static,
            &mut self.order,
        );
        let old = std::mem::take(&mut self.manifolds);
        let mut new = Vec::with_capacity(old.len() + 8);
        let mut set = ContactSet::default();
        let dt = self.params.dt;
        let (margin0, match_distance) = (self.params.contact_margin, self.params.match_distance);
        for (a, b) in pairs {
            // A is always dynamic: the normal points from the moving body into the other.
            let (a, b) = if self.bodies[a].kind == BodyKind::Static { (b, a) } else { (a, b) };
            let start = old.partition_point(|m| (m.body_a, m.body_b) < (a, b));
            let end = start + old[start..].partition_point(|m| (m.body_a, m.body_b) == (a, b));
            if !self.is_active(a) && !self.is_active(b) {
                // Both still: their contacts cannot have changed.
                new.extend_from_slice(&old[start..end]);
                continue;
            }
            let (ba, bb) = (&self.bodies[a], &self.bodies[b]);
            let speed = ba.linear_velocity.length()
                + bb.linear_velocity.length()
                + ba.angular_velocity.length() * ba.radius
                + bb.angular_velocity.length() * bb.radius;
            let margin = margin0 + speed * dt;
            let friction = (ba.friction * bb.friction).sqrt();
            let restitution = ba.restitution.max(bb.restitution);
            let (com_a, rot_a) = (ba.position, ba.rotation);
            let (na, nb) = (ba.pieces.len(), bb.pieces.len());
            for ia in 0..na {
                for ib in 0..nb {
                    if !self.piece_contacts(a, ia, b, ib, margin, &mut set) {
                        continue;
                    }
                    let key = (a, b, ia, ib);
                    let previous = old[start..end].iter().find(|m| m.key() == key);
                    new.push(Manifold::from_contacts(
                        key,
                        &set,
                        com_a,
                        rot_a,
                        friction,
                        restitution,
                        previous,
                        match_distance,
                    ));
                }
            }
        }
        new.sort_by_key(|m| m.key());
        self.manifolds = new;
    }

    /// Advances the world by one fixed step `params.dt`.
    pub fn step(&mut self) {
        self.find_contacts();
        update_sleep(&mut self.bodies, &self.manifolds, self.params.time_to_sleep, self.params.sleeping);
        let p = self.params.clone();
        let h = p.dt / p.substeps as f64;
        let soft = Softness::new(p.contact_hertz, p.contact_damping_ratio, h);

        // Solver view: sleeping and static bodies are immovable.
        let mut sb: Vec<SolverBody> = self
            .bodies
            .iter()
            .map(|b| {
                let moving = b.kind == BodyKind::Dynamic && !b.asleep;
                SolverBody {
                    v: b.linear_velocity,
                    w: b.angular_velocity,
                    inv_mass: if moving { b.inv_mass } else { 0.0 },
                    inv_inertia: if moving { b.inv_inertia_world } else { Mat3::ZERO },
                    dp: Vec3::ZERO,
                    dq: Quat::IDENTITY,
                }
            })
            .collect();
        let centers: Vec<Vec3> = self.bodies.iter().map(|b| b.position).collect();
        let start_rot: Vec<Quat> = self.bodies.iter().map(|b| b.rotation).collect();
        let mut active: Vec<Manifold> = Vec::new();
        let mut keep: Vec<Manifold> = Vec::new();
        for m in std::mem::take(&mut self.manifolds) {
            if self.is_active(m.body_a) || self.is_active(m.body_b) {
                active.push(m);
            } else {
                keep.push(m);
            }
        }
        solver::prepare(&mut active, &sb, &centers);
        let moving: Vec<usize> = (0..self.bodies.len()).filter(|&i| self.is_active(i)).collect();
        for _ in 0..p.substeps {
            self.integrate_velocities(&moving, &mut sb, h);
            solver::warm_start(&active, &mut sb);
            for _ in 0..p.iterations {
                solver::solve(&mut active, &mut sb, &p, soft, h, true);
            }
            self.integrate_positions(&moving, &mut sb, &start_rot, h);
            for _ in 0..p.relax_iterations {
                solver::solve(&mut active, &mut sb, &p, soft, h, false);
            }
        }
        solver::restitution(&mut active, &mut sb, p.restitution_threshold);
        solver::store_impulses(&mut active);
        // Sleep timers.
        for &i in &moving {
            let b = &mut self.bodies[i];
            b.linear_velocity = sb[i].v;
            b.angular_velocity = sb[i].w;
            let still = b.linear_velocity.length() < p.sleep_linear_speed
                && b.angular_velocity.length() < p.sleep_angular_speed;
            b.sleep_time = if still { b.sleep_time + p.dt } else { 0.0 };
        }
        active.append(&mut keep);
        active.sort_by_key(|m| m.key());
        self.manifolds = active;
        self.steps += 1;
    }

    /// Gravity, damping and the implicit gyroscopic term (Catto 2015: one Newton step of
    /// `I ω̇ + ω × I ω = 0` in the body frame, which never adds energy).
    fn integrate_velocities(&self, moving: &[usize], sb: &mut [SolverBody], h: f64) {
        let p = &self.params;
        let lin_damp = 1.0 / (1.0 + h * p.linear_damping);
        let ang_damp = 1.0 / (1.0 + h * p.angular_damping);
        for &i in moving {
            let b = &self.bodies[i];
            let s = &mut sb[i];
            s.v = (s.v + p.gravity * h) * lin_damp;
            let r = Mat3::from_quat(b.rotation);
            let wb = r.transpose().mul_vec(s.w);
            let ib = b.inertia_local;
            let iw = ib.mul_vec(wb);
            let f = wb.cross(iw) * h;
            let jac = ib + (Mat3::skew(wb) * ib - Mat3::skew(iw)).scaled(h);
            let wb = match jac.inverse() {
                Some(inv) => wb - inv.mul_vec(f),
                None => wb,
            };
            s.w = r.mul_vec(wb) * ang_damp;
        }
    }

    fn integrate_positions(&mut self, moving: &[usize], sb: &mut [SolverBody], start_rot: &[Quat], h: f64) {
        for &i in moving {
            let s = &mut sb[i];
            let b = &mut self.bodies[i];
            b.position += s.v * h;
            b.rotation = (Quat::from_scaled_axis(s.w * h) * b.rotation).normalized();
            s.dp += s.v * h;
            s.dq = b.rotation * start_rot[i].conjugate();
            b.update_inertia();
            s.inv_inertia = b.inv_inertia_world;
        }
    }
}
