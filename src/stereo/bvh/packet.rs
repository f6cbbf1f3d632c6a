//! Packet traversal: [`LANES`] coherent rays (a 4×4 pixel block, or the shadow rays of its
//! hit points) walk the tree together. Each node's slab test runs over all lanes as plain
//! array loops the compiler vectorises; a node is entered when any lane enters it. Leaf
//! triangles are tested with the same watertight test as single rays, lane-parallel, when
//! all lanes share the test's axis permutation (otherwise lanes fall back to single-ray
//! queries), so packet and single-ray results are identical.
#![allow(
    clippy::needless_range_loop,
    reason = "lane loops index several arrays in step, the form the compiler vectorises"
)]

use super::build::{Bvh, MAX_DEPTH};
use super::ray::{fmax, fmin, Hit, Ray, Vec3f};
use super::triangle::RayPre;

/// Rays per packet.
pub const LANES: usize = 16;

/// Up to [`LANES`] rays in structure-of-arrays form; `active[i]` marks the lanes in use.
#[derive(Clone, Copy, Debug)]
pub struct RayPacket {
    /// Origins, per axis.
    pub origin: [[f32; LANES]; 3],
    /// Directions, per axis (non-zero).
    pub direction: [[f32; LANES]; 3],
    /// Largest accepted `t` per lane.
    pub t_max: [f32; LANES],
    /// Lanes holding a ray.
    pub active: [bool; LANES],
}

impl Default for RayPacket {
    fn default() -> Self {
        RayPacket {
            origin: [[0.0; LANES]; 3],
            direction: [[0.0; LANES]; 3],
            t_max: [0.0; LANES],
            active: [false; LANES],
        }
    }
}

impl RayPacket {
    /// Puts `ray` in lane `lane` and marks it active.
    #[inline]
    pub fn set(&mut self, lane: usize, ray: &Ray) {
        for axis in 0..3 {
            self.origin[axis][lane] = ray.origin.0[axis];
            self.direction[axis][lane] = ray.direction.0[axis];
        }
        self.t_max[lane] = ray.t_max;
        self.active[lane] = true;
    }

    /// The ray of lane `lane`.
    #[inline]
    pub fn ray(&self, lane: usize) -> Ray {
        Ray {
            origin: Vec3f([self.origin[0][lane], self.origin[1][lane], self.origin[2][lane]]),
            direction: Vec3f([self.direction[0][lane], self.direction[1][lane], self.direction[2][lane]]),
            t_max: self.t_max[lane],
        }
    }
}

/// Per-lane constants of the traversal and of the watertight test.
struct PacketPre {
    inv: [[f32; LANES]; 3],
    org_inv: [[f32; LANES]; 3],
    /// The sheared-frame axes shared by all lanes.
    k: [usize; 3],
    shear: [[f32; LANES]; 3],
    /// Visit order of children, from the first active lane.
    dir_neg: [bool; 3],
}

impl PacketPre {
    /// `None` when the active lanes do not share the watertight test's axis permutation.
    fn new(p: &RayPacket) -> Option<PacketPre> {
        let first = RayPre::new(&p.ray(p.active.iter().position(|&a| a)?));
        let mut pre = PacketPre {
            inv: [[0.0; LANES]; 3],
            org_inv: [[0.0; LANES]; 3],
            k: first.k,
            shear: [[0.0; LANES]; 3],
            dir_neg: first.dir_neg,
        };
        for i in (0..LANES).filter(|&i| p.active[i]) {
            let r = RayPre::new(&p.ray(i));
            if r.k != first.k {
                return None;
            }
            for axis in 0..3 {
                pre.inv[axis][i] = r.inv_dir.0[axis];
                pre.org_inv[axis][i] = r.org_inv.0[axis];
                pre.shear[axis][i] = r.s[axis];
            }
        }
        Some(pre)
    }
}

impl Bvh {
    /// Closest hits of the active lanes (`None` for inactive lanes and misses), equal to
    /// [`Bvh::intersect`] lane by lane.
    pub fn intersect_packet(&self, packet: &RayPacket) -> [Option<Hit>; LANES] {
        let Some((t_max, slot)) = self.walk(packet, false) else {
            return std::array::from_fn(|i| {
                packet.active[i].then(|| self.intersect(&packet.ray(i))).flatten()
            });
        };
        std::array::from_fn(|i| {
            (slot[i] != u32::MAX).then(|| {
                let (instance, triangle) = self.ids[slot[i] as usize];
                Hit { t: t_max[i], triangle, instance, slot: slot[i] }
            })
        })
    }

    /// Whether each active lane's ray is blocked (inactive lanes: `false`), equal to
    /// [`Bvh::occluded`] lane by lane.
    pub fn occluded_packet(&self, packet: &RayPacket) -> [bool; LANES] {
        match self.walk(packet, true) {
            Some((_, slot)) => slot.map(|s| s != u32::MAX),
            None => std::array::from_fn(|i| packet.active[i] && self.occluded(&packet.ray(i))),
        }
    }

    /// Runs the packet walk: per lane the final `t_max` and the slot of the triangle hit
    /// (`u32::MAX` for none). `None` when the lanes need single-ray queries instead.
    fn walk(&self, packet: &RayPacket, any_hit: bool) -> Option<([f32; LANES], [u32; LANES])> {
        let mut slot = [u32::MAX; LANES];
        // Inactive lanes get t_max = −∞: no box or triangle accepts them.
        let mut t_max: [f32; LANES] =
            std::array::from_fn(|i| if packet.active[i] { packet.t_max[i] } else { f32::NEG_INFINITY });
        if self.nodes.is_empty() || !packet.active.iter().any(|&a| a) {
            return Some((t_max, slot));
        }
        let pre = PacketPre::new(packet)?;
        self.traverse_packet(packet, &pre, &mut t_max, any_hit, &mut slot);
        Some((t_max, slot))
    }

    /// The shared walk. Closest-hit mode shrinks `t_max` to each hit; any-hit mode sets a
    /// blocked lane's `t_max` to −∞ (it stops) and returns once every lane has stopped.
    fn traverse_packet(
        &self,
        packet: &RayPacket,
        pre: &PacketPre,
        t_max: &mut [f32; LANES],
        any_hit: bool,
        slot: &mut [u32; LANES],
    ) {
        let mut stack = [0u32; MAX_DEPTH];
        let mut sp = 0;
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if slab_any(&n.min, &n.max, pre, t_max) {
                if n.count > 0 {
                    let first = n.offset as usize;
                    for s in first..first + n.count as usize {
                        let (hit, t) = watertight_lanes(packet, pre, &self.triangles[s], t_max);
                        for i in 0..LANES {
                            if hit[i] {
                                t_max[i] = if any_hit { f32::NEG_INFINITY } else { t[i] };
                                slot[i] = s as u32;
                            }
                        }
                    }
                    if any_hit && t_max.iter().all(|&t| t == f32::NEG_INFINITY) {
                        return;
                    }
                } else {
                    let (near, far) = if pre.dir_neg[n.axis as usize] {
                        (n.offset as usize, node + 1)
                    } else {
                        (node + 1, n.offset as usize)
                    };
                    stack[sp] = far as u32;
                    sp += 1;
                    node = near;
                    continue;
                }
            }
            if sp == 0 {
                return;
            }
            sp -= 1;
            node = stack[sp] as usize;
        }
    }
}

/// Whether any lane enters the box before its `t_max` (same arithmetic as the single-ray
/// slab test).
#[inline(always)]
fn slab_any(min: &[f32; 3], max: &[f32; 3], pre: &PacketPre, t_max: &[f32; LANES]) -> bool {
    let mut t_near = [0.0f32; LANES];
    let mut t_far = *t_max;
    for axis in 0..3 {
        let (inv, oi) = (&pre.inv[axis], &pre.org_inv[axis]);
        for i in 0..LANES {
            let t0 = min[axis] * inv[i] - oi[i];
            let t1 = max[axis] * inv[i] - oi[i];
            t_near[i] = fmax(t_near[i], fmin(t0, t1));
            t_far[i] = fmin(t_far[i], fmax(t0, t1) * super::traverse::SLAB_WIDEN);
        }
    }
    let mut any = false;
    for i in 0..LANES {
        any |= t_near[i] <= t_far[i];
    }
    any
}

/// The watertight test of `triangle.rs` on every lane: hit flags and distances.
#[inline(always)]
fn watertight_lanes(
    p: &RayPacket,
    pre: &PacketPre,
    tri: &[Vec3f; 3],
    t_max: &[f32; LANES],
) -> ([bool; LANES], [f32; LANES]) {
    let [kx, ky, kz] = pre.k;
    let (mut u, mut v, mut w) = ([0.0f32; LANES], [0.0f32; LANES], [0.0f32; LANES]);
    let mut e = [[0.0f32; LANES]; 6];
    let mut z = [[0.0f32; LANES]; 3];
    for i in 0..LANES {
        let (sx, sy, sz) = (pre.shear[0][i], pre.shear[1][i], pre.shear[2][i]);
        let rel = |c: usize, k: usize| tri[c].0[k] - p.origin[k][i];
        let (ax, ay, az) = (rel(0, kx), rel(0, ky), rel(0, kz));
        let (bx, by, bz) = (rel(1, kx), rel(1, ky), rel(1, kz));
        let (cx, cy, cz) = (rel(2, kx), rel(2, ky), rel(2, kz));
        let (ax, ay) = (ax - sx * az, ay - sy * az);
        let (bx, by) = (bx - sx * bz, by - sy * bz);
        let (cx, cy) = (cx - sx * cz, cy - sy * cz);
        u[i] = cx * by - cy * bx;
        v[i] = ax * cy - ay * cx;
        w[i] = bx * ay - by * ax;
        e[0][i] = ax;
        e[1][i] = ay;
        e[2][i] = bx;
        e[3][i] = by;
        e[4][i] = cx;
        e[5][i] = cy;
        z[0][i] = sz * az;
        z[1][i] = sz * bz;
        z[2][i] = sz * cz;
    }
    let mut zero = false;
    for i in 0..LANES {
        zero |= u[i] == 0.0 || v[i] == 0.0 || w[i] == 0.0;
    }
    if zero {
        for i in 0..LANES {
            if u[i] == 0.0 || v[i] == 0.0 || w[i] == 0.0 {
                let f = |k: usize| f64::from(e[k][i]);
                u[i] = (f(4) * f(3) - f(5) * f(2)) as f32;
                v[i] = (f(0) * f(5) - f(1) * f(4)) as f32;
                w[i] = (f(2) * f(1) - f(3) * f(0)) as f32;
            }
        }
    }
    let mut hit = [false; LANES];
    let mut t = [0.0f32; LANES];
    for i in 0..LANES {
        let mixed = (u[i] < 0.0 || v[i] < 0.0 || w[i] < 0.0) && (u[i] > 0.0 || v[i] > 0.0 || w[i] > 0.0);
        let det = u[i] + v[i] + w[i];
        let t_scaled = u[i] * z[0][i] + v[i] * z[1][i] + w[i] * z[2][i];
        let limit = t_max[i] * det;
        let ok =
            if det > 0.0 { t_scaled > 0.0 && t_scaled <= limit } else { t_scaled < 0.0 && t_scaled >= limit };
        hit[i] = !mixed && det != 0.0 && ok;
        t[i] = t_scaled / det;
    }
    (hit, t)
}
