//! User meshes: every OBJ, STL and PLY file of a folder becomes a catalogue type named
//! after its file stem. The full mesh is rendered; the physics uses its convex hull, or,
//! for an OBJ with several groups/objects, the hull of each group as a compound (so a
//! concave object modelled as convex pieces collides as such).
//!
//! Meshes are used in metres as stored, moved so their bounding box is centred on the
//! local origin, and scaled per instance by 0.9–1.1 isotropically (0.95–1.05 per axis).

use super::{ObjectType, ScaleRange};
use crate::geom::{load_mesh, mesh_io::MeshFormat, Transform};
use crate::sim::Shape;
use crate::{Error, Result};
use std::path::Path;
use std::sync::Arc;

/// The user types of `dir`, in file-name order. Errors name the folder or the file that
/// does not load, and the group whose hull cannot be built.
pub fn load_mesh_dir(dir: &Path) -> Result<Vec<ObjectType>> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut files = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| Error::io(dir, e))?.path();
        if path.is_file() && MeshFormat::from_path(&path).is_some() {
            files.push(path);
        }
    }
    files.sort();
    if files.is_empty() {
        return Err(Error::invalid("mesh dir", format!("{}: no .obj, .stl or .ply file", dir.display())));
    }
    files.iter().map(|f| user_type(f)).collect()
}

fn user_type(path: &Path) -> Result<ObjectType> {
    let file = load_mesh(path)?;
    let centre = Transform::from_translation(-file.mesh.aabb().center());
    let mut parts = Vec::new();
    for part in &file.parts {
        let points: Vec<_> = part.mesh.vertices.iter().map(|&p| centre.apply_point(p)).collect();
        let hull = Shape::convex_hull(&points).map_err(|e| {
            Error::format(path, format!("group {:?} has no convex hull for the physics: {e}", part.name))
        })?;
        parts.push((Transform::IDENTITY, hull));
    }
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    Ok(ObjectType {
        name,
        render_mesh: Arc::new(file.mesh.transformed(&centre)),
        shape: Arc::new(Shape::compound(parts)?),
        scale: ScaleRange { isotropic: [0.9, 1.1], anisotropic: [0.95, 1.05] },
        albedo: [0.3, 0.9],
    })
}
