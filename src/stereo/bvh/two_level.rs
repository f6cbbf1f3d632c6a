//! The two-level alternative to the flat world BVH: one bottom-level BVH per distinct
//! mesh (shared by its instances, built in the mesh's local frame) and a top-level BVH
//! over the instances' world boxes; rays enter an instance through its world → local
//! affine map (rotation, translation and anisotropic scale; the ray parameter `t` is the
//! same in both frames). Kept to measure against the flat BVH the renderer uses (see
//! `benches/stereo/render.rs`): it builds faster when instances share meshes and traces
//! slower.

#![allow(
    clippy::needless_range_loop,
    reason = "lane loops index several arrays in step, the form the compiler vectorises"
)]

use super::build::{Bvh, MAX_DEPTH};
use super::packet::{slab_any, PacketPre, RayPacket, LANES};
use super::ray::{Hit, Vec3f};
use crate::stereo::scene::Scene;
use crate::Result;
use rayon::prelude::*;
use std::sync::Arc;

/// An instance as the top level sees it: its bottom BVH and its world → local map.
#[derive(Clone, Debug)]
struct Placed {
    bottom: usize,
    /// `local = rows · (world, 1)`.
    rows: [[f32; 4]; 3],
}

/// Bottom-level BVHs per distinct mesh under a top-level BVH of instances.
#[derive(Clone, Debug)]
pub struct TwoLevelBvh {
    top: Bvh,
    bottoms: Vec<Bvh>,
    placed: Vec<Placed>,
}

impl TwoLevelBvh {
    /// Builds the bottom levels (in parallel) and the top level of `scene`.
    pub fn build(scene: &Scene) -> Result<TwoLevelBvh> {
        scene.validate()?;
        let mut meshes: Vec<&Arc<crate::geom::TriMesh>> = Vec::new();
        let mut placed = Vec::with_capacity(scene.instances.len());
        for inst in &scene.instances {
            let bottom = match meshes.iter().position(|m| Arc::ptr_eq(m, &inst.mesh)) {
                Some(b) => b,
                None => {
                    meshes.push(&inst.mesh);
                    meshes.len() - 1
                }
            };
            // world → local: S⁻¹ · Rᵀ · (world − t).
            let m = inst.pose.rotation.to_matrix();
            let s = inst.scale.to_array();
            let t = inst.pose.translation.to_array();
            let mut rows = [[0.0f32; 4]; 3];
            for (i, row) in rows.iter_mut().enumerate() {
                let r = [m[0][i] / s[i], m[1][i] / s[i], m[2][i] / s[i]];
                *row = [
                    r[0] as f32,
                    r[1] as f32,
                    r[2] as f32,
                    -(r[0] * t[0] + r[1] * t[1] + r[2] * t[2]) as f32,
                ];
            }
            placed.push(Placed { bottom, rows });
        }
        let bottoms: Vec<Bvh> = meshes
            .par_iter()
            .map(|mesh| {
                let tris: Vec<[Vec3f; 3]> = mesh
                    .triangles
                    .iter()
                    .map(|t| t.map(|v| Vec3f::from_f64(mesh.vertices[v as usize])))
                    .collect();
                let ids: Vec<(u32, u32)> = (0..tris.len() as u32).map(|t| (0, t)).collect();
                Bvh::build(&tris, &ids)
            })
            .collect();
        // The top level: each instance's world box as a degenerate "triangle" spanning it.
        let boxes: Vec<[Vec3f; 3]> = scene
            .instances
            .iter()
            .map(|inst| {
                let b = crate::geom::Aabb::from_points(
                    inst.mesh.vertices.iter().map(|&v| inst.pose.apply_point(v.mul_elem(inst.scale))),
                );
                [Vec3f::from_f64(b.min), Vec3f::from_f64(b.max), Vec3f::from_f64(b.min)]
            })
            .collect();
        let ids: Vec<(u32, u32)> = (0..boxes.len() as u32).map(|i| (i, 0)).collect();
        Ok(TwoLevelBvh { top: Bvh::build(&boxes, &ids), bottoms, placed })
    }

    /// Closest hits of the active lanes: instance and triangle as in the flat BVH;
    /// `slot` indexes the instance's bottom-level BVH.
    pub fn intersect_packet(&self, packet: &RayPacket) -> [Option<Hit>; LANES] {
        let mut t_max: [f32; LANES] =
            std::array::from_fn(|i| if packet.active[i] { packet.t_max[i] } else { f32::NEG_INFINITY });
        let mut best = [None; LANES];
        let Some(pre) = PacketPre::new(packet) else {
            // Mixed shear axes: one lane at a time.
            for lane in (0..LANES).filter(|&l| packet.active[l]) {
                let mut single = RayPacket::default();
                single.set(lane, &packet.ray(lane));
                best[lane] = self.intersect_packet(&single)[lane];
            }
            return best;
        };
        if self.top.nodes.is_empty() {
            return best;
        }
        let mut stack = [0u32; MAX_DEPTH];
        let mut sp = 0;
        let mut node = 0usize;
        loop {
            let n = &self.top.nodes[node];
            if slab_any(&n.min, &n.max, &pre, &t_max) {
                if n.count > 0 {
                    for s in n.offset as usize..(n.offset + u32::from(n.count)) as usize {
                        let instance = self.top.ids[s].0;
                        self.enter(instance, packet, &mut t_max, &mut best);
                    }
                } else {
                    let (near, far) = n.near_far(node, &pre.dir_neg);
                    stack[sp] = far as u32;
                    sp += 1;
                    node = near;
                    continue;
                }
            }
            if sp == 0 {
                return best;
            }
            sp -= 1;
            node = stack[sp] as usize;
        }
    }

    /// Traces the packet through one instance in its local frame, shrinking `t_max`.
    fn enter(
        &self,
        instance: u32,
        packet: &RayPacket,
        t_max: &mut [f32; LANES],
        best: &mut [Option<Hit>; LANES],
    ) {
        let placed = &self.placed[instance as usize];
        let bottom = &self.bottoms[placed.bottom];
        let mut local = *packet;
        for lane in 0..LANES {
            let o = [packet.origin[0][lane], packet.origin[1][lane], packet.origin[2][lane]];
            let d = [packet.direction[0][lane], packet.direction[1][lane], packet.direction[2][lane]];
            for (axis, r) in placed.rows.iter().enumerate() {
                local.origin[axis][lane] = r[0] * o[0] + r[1] * o[1] + r[2] * o[2] + r[3];
                local.direction[axis][lane] = r[0] * d[0] + r[1] * d[1] + r[2] * d[2];
            }
            local.active[lane] = packet.active[lane] && t_max[lane] > f32::NEG_INFINITY;
        }
        let Some(pre) = PacketPre::new(&local) else {
            for lane in (0..LANES).filter(|&l| local.active[l]) {
                let ray = super::ray::Ray { t_max: t_max[lane], ..local.ray(lane) };
                if let Some(hit) = bottom.intersect(&ray) {
                    t_max[lane] = hit.t;
                    best[lane] = Some(Hit { instance, ..hit });
                }
            }
            return;
        };
        let mut slot = [u32::MAX; LANES];
        bottom.traverse_packet(&local, &pre, t_max, false, &mut slot);
        for lane in 0..LANES {
            if slot[lane] != u32::MAX {
                let triangle = bottom.ids[slot[lane] as usize].1;
                best[lane] = Some(Hit { t: t_max[lane], triangle, instance, slot: slot[lane] });
            }
        }
    }
}
