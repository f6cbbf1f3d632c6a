//! The object models of a BOP data set: one PLY per instance (our instances are scaled
//! per axis, and a BOP pose is rigid, so every scaled instance is its own model), in
//! millimetres, and `models_info.json`'s extent and diameter.

use crate::geom::{TriMesh, Vec3};
use serde::Serialize;

/// `models_info.json`'s entry of one model (millimetres).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModelInfo {
    /// The largest distance between two vertices.
    pub diameter: f64,
    /// The bounding box's corner of least coordinates.
    pub min_x: f64,
    /// See `min_x`.
    pub min_y: f64,
    /// See `min_x`.
    pub min_z: f64,
    /// The bounding box's sides.
    pub size_x: f64,
    /// See `size_x`.
    pub size_y: f64,
    /// See `size_x`.
    pub size_z: f64,
}

/// `mesh` (metres, local frame) scaled per axis by `scale` and to millimetres.
pub fn model_mm(mesh: &TriMesh, scale: Vec3) -> TriMesh {
    mesh.scaled(scale * 1000.0)
}

/// The extent and diameter of `mesh` (brute force over its vertices).
pub fn model_info(mesh: &TriMesh) -> ModelInfo {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for v in &mesh.vertices {
        for (k, c) in v.to_array().into_iter().enumerate() {
            lo[k] = lo[k].min(c);
            hi[k] = hi[k].max(c);
        }
    }
    let mut d2 = 0.0f64;
    for (i, a) in mesh.vertices.iter().enumerate() {
        for b in &mesh.vertices[i + 1..] {
            d2 = d2.max((*a - *b).length_squared());
        }
    }
    ModelInfo {
        diameter: d2.sqrt(),
        min_x: lo[0],
        min_y: lo[1],
        min_z: lo[2],
        size_x: hi[0] - lo[0],
        size_y: hi[1] - lo[1],
        size_z: hi[2] - lo[2],
    }
}

/// `mesh` as a binary little-endian PLY (float x, y, z; faces as `list uchar int
/// vertex_indices`), which bop_toolkit's `inout.load_ply` reads.
pub fn ply_bytes(mesh: &TriMesh) -> Vec<u8> {
    let header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment made by pileseg export bop (millimetres)\n\
         element vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.vertices.len(),
        mesh.triangles.len()
    );
    let mut out = header.into_bytes();
    out.reserve(12 * mesh.vertices.len() + 13 * mesh.triangles.len());
    for v in &mesh.vertices {
        for c in v.to_array() {
            out.extend_from_slice(&(c as f32).to_le_bytes());
        }
    }
    for t in &mesh.triangles {
        out.push(3);
        for &i in t {
            out.extend_from_slice(&(i as i32).to_le_bytes());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::mesh_io::parse_ply;

    fn unit_box() -> TriMesh {
        crate::geom::cuboid(Vec3::new(0.5, 0.5, 0.5)).unwrap()
    }

    #[test]
    fn a_box_scaled_to_mm_has_its_sides_and_diagonal() {
        let m = model_mm(&unit_box(), Vec3::new(0.1, 0.2, 0.3));
        let info = model_info(&m);
        assert!((info.size_x - 100.0).abs() < 1e-9 && (info.size_y - 200.0).abs() < 1e-9);
        assert!((info.size_z - 300.0).abs() < 1e-9 && (info.min_z + 150.0).abs() < 1e-9);
        let diagonal = (100.0f64.powi(2) + 200.0f64.powi(2) + 300.0f64.powi(2)).sqrt();
        assert!((info.diameter - diagonal).abs() < 1e-9);
    }

    #[test]
    fn the_ply_reads_back_with_our_parser() {
        let m = model_mm(&unit_box(), Vec3::new(0.1, 0.2, 0.3));
        let back = parse_ply(&ply_bytes(&m), std::path::Path::new("box.ply")).unwrap();
        assert_eq!(back.triangles, m.triangles);
        for (a, b) in back.vertices.iter().zip(&m.vertices) {
            assert!((*a - *b).length() < 1e-4);
        }
    }
}
