//! What the renderer sees: mesh instances (a shared mesh, a pose, an anisotropic scale,
//! an instance label and an albedo) and the bin. Meshes are shared through [`Arc`], never
//! copied into the description; transforms are applied once per BVH build, into a flat
//! world-space hierarchy.

use super::bvh::{Bvh, Vec3f};
use crate::geom::{cuboid, Transform, TriMesh, Vec3};
use crate::{Error, Result};
use std::sync::Arc;

/// One object in the scene. World vertex = `pose.apply_point(scale ⊙ local vertex)`.
#[derive(Clone, Debug)]
pub struct Instance {
    /// The mesh in its local frame (shared between instances).
    pub mesh: Arc<TriMesh>,
    /// Local → world (the body pose from the simulation).
    pub pose: Transform,
    /// Per-axis scale applied in the local frame before the pose.
    pub scale: Vec3,
    /// Instance label written to the label map (0 = bin and floor, 1..K objects).
    pub label: u16,
    /// Diffuse reflectance in [0, 1] at the projector's wavelength.
    pub albedo: f32,
}

/// The bin: an open box with its interior floor top at z = 0, centred on the origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BinGeometry {
    /// Interior floor size along x and y, metres.
    pub inner_size_m: [f64; 2],
    /// Wall height above the floor top, metres.
    pub wall_height_m: f64,
    /// Wall thickness, metres.
    pub wall_thickness_m: f64,
    /// Floor thickness, metres.
    pub floor_thickness_m: f64,
    /// Albedo of the bin.
    pub albedo: f32,
    /// Albedo of the ground plane around the bin (a 2 m square under the bin).
    pub ground_albedo: f32,
}

impl Default for BinGeometry {
    /// The bin of the benchmark scenes: 0.5 × 0.4 m inside, 0.2 m walls 1 cm thick, a 2 cm
    /// floor; albedo 0.5, ground 0.3.
    fn default() -> Self {
        BinGeometry {
            inner_size_m: [0.5, 0.4],
            wall_height_m: 0.2,
            wall_thickness_m: 0.01,
            floor_thickness_m: 0.02,
            albedo: 0.5,
            ground_albedo: 0.3,
        }
    }
}

/// Instances to render.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// The instances; hits report their index in this list.
    pub instances: Vec<Instance>,
}

impl Scene {
    /// An empty scene.
    pub fn new() -> Scene {
        Scene::default()
    }

    /// Adds an instance and returns its index.
    pub fn add(
        &mut self,
        mesh: Arc<TriMesh>,
        pose: Transform,
        scale: Vec3,
        label: u16,
        albedo: f32,
    ) -> usize {
        self.instances.push(Instance { mesh, pose, scale, label, albedo });
        self.instances.len() - 1
    }

    /// Adds the bin (floor, four walls, label 0) and a ground plane under it (label 0).
    pub fn add_bin(&mut self, bin: &BinGeometry) -> Result<()> {
        let [ix, iy] = bin.inner_size_m;
        let (t, h, f) = (bin.wall_thickness_m, bin.wall_height_m, bin.floor_thickness_m);
        let mut boxes = vec![
            (Vec3::new(ix / 2.0 + t, iy / 2.0 + t, f / 2.0), Vec3::new(0.0, 0.0, -f / 2.0)),
            (Vec3::new(t / 2.0, iy / 2.0 + t, h / 2.0), Vec3::new(ix / 2.0 + t / 2.0, 0.0, h / 2.0)),
            (Vec3::new(t / 2.0, iy / 2.0 + t, h / 2.0), Vec3::new(-ix / 2.0 - t / 2.0, 0.0, h / 2.0)),
            (Vec3::new(ix / 2.0, t / 2.0, h / 2.0), Vec3::new(0.0, iy / 2.0 + t / 2.0, h / 2.0)),
            (Vec3::new(ix / 2.0, t / 2.0, h / 2.0), Vec3::new(0.0, -iy / 2.0 - t / 2.0, h / 2.0)),
        ];
        let mut bin_mesh = TriMesh::default();
        for (half, centre) in boxes.drain(..) {
            bin_mesh.append(&cuboid(half)?.transformed(&Transform::from_translation(centre)));
        }
        self.add(Arc::new(bin_mesh), Transform::IDENTITY, Vec3::splat(1.0), 0, bin.albedo);
        self.add(
            Arc::new(ground_plane(2.0, -f)),
            Transform::IDENTITY,
            Vec3::splat(1.0),
            0,
            bin.ground_albedo,
        );
        Ok(())
    }

    /// Errors for an albedo outside [0, 1], a non-finite pose or a non-positive scale,
    /// naming the instance.
    pub fn validate(&self) -> Result<()> {
        for (i, inst) in self.instances.iter().enumerate() {
            let what = || format!("scene instance {i} (label {})", inst.label);
            if !(0.0..=1.0).contains(&inst.albedo) {
                return Err(Error::invalid(what(), format!("albedo {} is not in [0, 1]", inst.albedo)));
            }
            let s = inst.scale;
            if !(s.is_finite() && s.min_elem() > 0.0) {
                return Err(Error::invalid(what(), format!("scale {s:?} must be finite and > 0")));
            }
            let q = inst.pose.rotation;
            if !(inst.pose.translation.is_finite() && q.to_array().iter().all(|v| v.is_finite())) {
                return Err(Error::invalid(what(), format!("pose {:?} is not finite", inst.pose)));
            }
            if let Some(v) = inst.mesh.vertices.iter().position(|v| !v.is_finite()) {
                return Err(Error::invalid(what(), format!("mesh vertex {v} is not finite")));
            }
            if let Some(t) = inst
                .mesh
                .triangles
                .iter()
                .position(|t| t.iter().any(|&v| v as usize >= inst.mesh.vertices.len()))
            {
                return Err(Error::invalid(what(), format!("triangle {t} indexes past the mesh's vertices")));
            }
        }
        Ok(())
    }

    /// Total triangle count over all instances.
    pub fn triangle_count(&self) -> usize {
        self.instances.iter().map(|i| i.mesh.triangles.len()).sum()
    }

    /// World-space triangles and their `(instance, triangle)` ids; `only` restricts to the
    /// given instance indices.
    pub fn world_triangles(&self, only: Option<&[usize]>) -> (Vec<[Vec3f; 3]>, Vec<(u32, u32)>) {
        let chosen: Vec<usize> = match only {
            Some(list) => list.to_vec(),
            None => (0..self.instances.len()).collect(),
        };
        let count = chosen.iter().map(|&i| self.instances[i].mesh.triangles.len()).sum();
        let (mut tris, mut ids) = (Vec::with_capacity(count), Vec::with_capacity(count));
        for i in chosen {
            let inst = &self.instances[i];
            let world: Vec<Vec3f> = inst
                .mesh
                .vertices
                .iter()
                .map(|&v| Vec3f::from_f64(inst.pose.apply_point(v.mul_elem(inst.scale))))
                .collect();
            for (t, tri) in inst.mesh.triangles.iter().enumerate() {
                tris.push(tri.map(|v| world[v as usize]));
                ids.push((i as u32, t as u32));
            }
        }
        (tris, ids)
    }

    /// The BVH of the whole scene (after [`Scene::validate`]).
    pub fn build_bvh(&self) -> Result<Bvh> {
        self.validate()?;
        let (tris, ids) = self.world_triangles(None);
        Ok(Bvh::build(&tris, &ids))
    }

    /// The BVH of some instances only (e.g. one object alone, for unoccluded masks).
    pub fn build_bvh_of(&self, instances: &[usize]) -> Result<Bvh> {
        self.validate()?;
        if let Some(&bad) = instances.iter().find(|&&i| i >= self.instances.len()) {
            return Err(Error::invalid(
                "instance index",
                format!("{bad} but the scene has {}", self.instances.len()),
            ));
        }
        let (tris, ids) = self.world_triangles(Some(instances));
        Ok(Bvh::build(&tris, &ids))
    }

    /// The albedo of every instance, indexed by instance.
    pub fn albedos(&self) -> Vec<f32> {
        self.instances.iter().map(|i| i.albedo).collect()
    }

    /// The label of every instance, indexed by instance.
    pub fn labels(&self) -> Vec<u16> {
        self.instances.iter().map(|i| i.label).collect()
    }
}

/// A square `size_m` on a side at height `z`, facing up (two triangles).
pub fn ground_plane(size_m: f64, z: f64) -> TriMesh {
    let h = size_m / 2.0;
    TriMesh::new(
        vec![Vec3::new(-h, -h, z), Vec3::new(h, -h, z), Vec3::new(h, h, z), Vec3::new(-h, h, z)],
        vec![[0, 1, 2], [0, 2, 3]],
    )
}
