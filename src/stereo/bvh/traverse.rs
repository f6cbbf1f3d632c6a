//! Single-ray traversal of the flattened [`Bvh`] (pbrt-v4 style): a fixed stack, the near
//! child first (by the sign of the ray direction on the node's split axis), `t_max`
//! shrinking on every hit for closest-hit queries, and a separate any-hit query that
//! stops at the first blocker (shadow rays).

use super::build::{Bvh, Node, MAX_DEPTH};
use super::ray::{fmax, fmin, Hit, Ray, Vec3f};
use super::triangle::{intersect, RayPre};

/// Widening of the slab exit distance that covers `f32` rounding (pbrt's `1 + 2γ₃`).
pub(crate) const SLAB_WIDEN: f32 = 1.0 + 2.0 * 3.0 * f32::EPSILON * 0.5 / (1.0 - 3.0 * f32::EPSILON * 0.5);

/// Whether the ray enters the node's box before `t_max`.
#[inline(always)]
pub(crate) fn slab(node: &Node, pre: &RayPre, t_max: f32) -> bool {
    let (inv, oi) = (pre.inv_dir.0, pre.org_inv.0);
    let mut t_near = 0.0f32;
    let mut t_far = t_max;
    for axis in 0..3 {
        let t0 = node.min[axis] * inv[axis] - oi[axis];
        let t1 = node.max[axis] * inv[axis] - oi[axis];
        t_near = fmax(t_near, fmin(t0, t1));
        t_far = fmin(t_far, fmax(t0, t1) * SLAB_WIDEN);
    }
    t_near <= t_far
}

impl Bvh {
    /// The closest hit with `t` in `(0, ray.t_max]`, both faces counting.
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        if self.nodes.is_empty() {
            return None;
        }
        let pre = RayPre::new(ray);
        let mut t_max = ray.t_max;
        let mut best: Option<usize> = None;
        let mut stack = [0u32; MAX_DEPTH];
        let mut sp = 0;
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if slab(n, &pre, t_max) {
                if n.count > 0 {
                    let first = n.offset as usize;
                    for slot in first..first + n.count as usize {
                        if let Some(t) = intersect(&pre, &self.triangles[slot], t_max) {
                            t_max = t;
                            best = Some(slot);
                        }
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
                break;
            }
            sp -= 1;
            node = stack[sp] as usize;
        }
        best.map(|slot| {
            let (instance, triangle) = self.ids[slot];
            Hit { t: t_max, triangle, instance, slot: slot as u32 }
        })
    }

    /// Whether anything blocks the ray for `t` in `(0, ray.t_max]` (any hit, no order).
    pub fn occluded(&self, ray: &Ray) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let pre = RayPre::new(ray);
        let mut stack = [0u32; MAX_DEPTH];
        let mut sp = 0;
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if slab(n, &pre, ray.t_max) {
                if n.count > 0 {
                    let first = n.offset as usize;
                    let tris = &self.triangles[first..first + n.count as usize];
                    if tris.iter().any(|t| intersect(&pre, t, ray.t_max).is_some()) {
                        return true;
                    }
                } else {
                    stack[sp] = n.offset;
                    sp += 1;
                    node += 1;
                    continue;
                }
            }
            if sp == 0 {
                return false;
            }
            sp -= 1;
            node = stack[sp] as usize;
        }
    }

    /// Unit geometric normal of the hit triangle (the side facing the ray's origin when
    /// `toward` is the ray direction: pass it to get a normal with `n · toward < 0`).
    pub fn normal(&self, hit: &Hit, toward: Vec3f) -> Vec3f {
        let [a, b, c] = self.triangles[hit.slot as usize];
        let n = (b - a).cross(c - a).normalized();
        if n.dot(toward) > 0.0 {
            n * -1.0
        } else {
            n
        }
    }

    /// The corners of the hit triangle in world space.
    pub fn triangle_corners(&self, hit: &Hit) -> [Vec3f; 3] {
        self.triangles[hit.slot as usize]
    }

    /// The closest hit by testing every triangle (the reference for tests).
    pub fn intersect_brute_force(&self, ray: &Ray) -> Option<Hit> {
        let pre = RayPre::new(ray);
        let mut t_max = ray.t_max;
        let mut best = None;
        for (slot, tri) in self.triangles.iter().enumerate() {
            if let Some(t) = intersect(&pre, tri, t_max) {
                t_max = t;
                best = Some(slot);
            }
        }
        best.map(|slot| {
            let (instance, triangle) = self.ids[slot];
            Hit { t: t_max, triangle, instance, slot: slot as u32 }
        })
    }
}
