//! Topological checks on [`TriMesh`]es: closedness and the Euler characteristic.

use super::TriMesh;
use std::collections::HashMap;

/// Whether every directed edge `a → b` of the mesh occurs exactly once and its reverse
/// `b → a` occurs exactly once too: a closed, consistently oriented 2-manifold (edge-wise).
/// Triangles with a repeated index make it `false`.
pub fn is_closed_manifold(mesh: &TriMesh) -> bool {
    let mut edges: HashMap<(u32, u32), u32> = HashMap::with_capacity(mesh.triangles.len() * 3);
    for &[a, b, c] in &mesh.triangles {
        if a == b || b == c || c == a {
            return false;
        }
        for e in [(a, b), (b, c), (c, a)] {
            *edges.entry(e).or_insert(0) += 1;
        }
    }
    !mesh.triangles.is_empty()
        && edges.iter().all(|(&(a, b), &count)| count == 1 && edges.get(&(b, a)) == Some(&1))
}

/// `V − E + F` over the vertices referenced by triangles (2 for a closed mesh of genus 0).
pub fn euler_characteristic(mesh: &TriMesh) -> i64 {
    let mut used = vec![false; mesh.vertices.len()];
    let mut edges = std::collections::HashSet::with_capacity(mesh.triangles.len() * 3 / 2);
    for &[a, b, c] in &mesh.triangles {
        for (p, q) in [(a, b), (b, c), (c, a)] {
            used[p as usize] = true;
            edges.insert((p.min(q), p.max(q)));
        }
    }
    let v = used.iter().filter(|&&u| u).count() as i64;
    v - edges.len() as i64 + mesh.triangles.len() as i64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec3;

    #[test]
    fn tetrahedron_is_closed_and_an_open_one_is_not() {
        let v = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
        let mut m = TriMesh::new(v, vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]);
        assert!(is_closed_manifold(&m));
        assert_eq!(euler_characteristic(&m), 2);
        m.triangles[3] = [1, 3, 2]; // flipped face: inconsistent orientation
        assert!(!is_closed_manifold(&m));
        m.triangles.pop();
        assert!(!is_closed_manifold(&m));
        assert_eq!(euler_characteristic(&m), 1);
    }
}
