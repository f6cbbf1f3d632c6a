//! Superquadrics `(|x/a|^(2/ε₂) + |y/b|^(2/ε₂))^(ε₂/ε₁) + |z/c|^(2/ε₁) = 1` with random
//! exponents, from boxy (ε near 0.1) through ellipsoids (1) and double cones (2) to
//! pinched stars (up to 2.5), and random half-axes.
//!
//! The surface is sampled along the directions of an equi-angular cube-sphere grid (the
//! implicit function is homogeneous, so each direction meets the surface once). Convex
//! ones (both exponents ≤ 2) render and collide as the hull of 218 samples (a hull's
//! support map is a pass over its vertices: the 386 samples of a finer grid make piles
//! of superquadrics settle 40 % slower). Concave ones render as the grid mesh of 386
//! samples and collide as six convex cones from the centre, one over each cube face:
//! the union of their hulls is the star with its concave sides made straight.

use super::hull::proportions;
use super::{between, RandomShape};
use crate::geom::{convex_hull, TriMesh, Vec3};
use crate::Result;
use rand::Rng;
use std::collections::BTreeMap;
use std::f64::consts::FRAC_PI_4;

/// Grid cells along a cube-face edge of convex superquadrics (even, so the axis tips are
/// samples): 218 samples.
const CONVEX_GRID: i32 = 6;
/// Grid cells along a cube-face edge of concave ones: 386 samples.
const CONCAVE_GRID: i32 = 8;

/// A superquadric's half-axes and exponents (ε₁ along z, ε₂ in the xy plane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Superquadric {
    /// Half-axes `a, b, c` (m).
    pub half: Vec3,
    /// Exponent of the z profile.
    pub e1: f64,
    /// Exponent of the xy cross-sections.
    pub e2: f64,
}

impl Superquadric {
    /// Whether the solid is convex (both exponents at most 2).
    pub fn is_convex(&self) -> bool {
        self.e1 <= 2.0 && self.e2 <= 2.0
    }

    /// The implicit function (1 on the surface, < 1 inside).
    pub fn inside_outside(&self, p: Vec3) -> f64 {
        let q = Vec3::new(p.x / self.half.x, p.y / self.half.y, p.z / self.half.z).abs();
        let xy = q.x.powf(2.0 / self.e2) + q.y.powf(2.0 / self.e2);
        xy.powf(self.e2 / self.e1) + q.z.powf(2.0 / self.e1)
    }

    /// The surface point in direction `d` (non-zero). The function is homogeneous of
    /// degree 2/ε₁, evaluated on `d` rescaled so its largest normalised coordinate is 1.
    pub fn surface_point(&self, d: Vec3) -> Vec3 {
        let m = Vec3::new(d.x / self.half.x, d.y / self.half.y, d.z / self.half.z).abs().max_elem();
        let f = self.inside_outside(d / m);
        d / m * f.powf(-self.e1 / 2.0)
    }
}

/// An exponent: boxy, round or pointy with equal odds.
fn exponent(rng: &mut impl Rng) -> f64 {
    match rng.random_range(0..3) {
        0 => between(rng, 0.1, 0.6),
        1 => between(rng, 0.6, 1.4),
        _ => between(rng, 1.4, 2.5),
    }
}

/// A random superquadric.
pub(super) fn random_superquadric(rng: &mut impl Rng) -> Result<RandomShape> {
    let (e1, e2) = (exponent(rng), exponent(rng));
    let half = Vec3::from_array(proportions(rng)) * 0.5;
    superquadric_shape(&Superquadric { half, e1, e2 })
}

/// The object of one superquadric.
pub fn superquadric_shape(sq: &Superquadric) -> Result<RandomShape> {
    if sq.is_convex() {
        let hull = convex_hull(&CubeGrid::new(sq, CONVEX_GRID).vertices)?;
        return RandomShape::new("superquadric", hull.clone(), vec![hull]);
    }
    let grid = CubeGrid::new(sq, CONCAVE_GRID);
    let cones = (0..6).map(|face| grid.cone(face, 0..CONCAVE_GRID, 0..CONCAVE_GRID)).collect();
    RandomShape::new("superquadric", grid.mesh(), cones)
}

/// The surface sampled on a cube-sphere grid: vertices keyed by their lattice point on
/// the cube `[−n, n]³` (every coordinate even), shared along the cube's edges.
struct CubeGrid {
    n: i32,
    vertices: Vec<Vec3>,
    index: BTreeMap<[i32; 3], u32>,
}

impl CubeGrid {
    fn new(sq: &Superquadric, n: i32) -> CubeGrid {
        let mut grid = CubeGrid { n, vertices: Vec::new(), index: BTreeMap::new() };
        for face in 0..6 {
            for j in 0..=n {
                for i in 0..=n {
                    let key = grid.key(face, i, j);
                    if !grid.index.contains_key(&key) {
                        // Equi-angular: lattice coordinate c ↦ tan(π/4 · c/n).
                        let d =
                            Vec3::from_array(key.map(|c| (FRAC_PI_4 * f64::from(c) / f64::from(n)).tan()));
                        grid.index.insert(key, grid.vertices.len() as u32);
                        grid.vertices.push(sq.surface_point(d));
                    }
                }
            }
        }
        grid
    }

    /// The lattice point of grid corner `(i, j)` of `face` (0..6: +x, −x, +y, −y, +z,
    /// −z), with `(u, v, normal)` axes forming a right-handed frame so that cells listed
    /// counter-clockwise in `(i, j)` face outward.
    fn key(&self, face: usize, i: i32, j: i32) -> [i32; 3] {
        let (u, v) = (2 * i - self.n, 2 * j - self.n);
        let n = self.n;
        match face {
            0 => [n, u, v],
            1 => [-n, v, u],
            2 => [v, n, u],
            3 => [u, -n, v],
            4 => [u, v, n],
            _ => [v, u, -n],
        }
    }

    fn at(&self, face: usize, i: i32, j: i32) -> u32 {
        self.index[&self.key(face, i, j)]
    }

    /// The two triangles of cell `(i, j)` of `face`, split along the shorter diagonal.
    fn cell(&self, face: usize, i: i32, j: i32) -> [[u32; 3]; 2] {
        let [a, b, c, d] = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)].map(|(x, y)| self.at(face, x, y));
        let p = |k: u32| self.vertices[k as usize];
        if (p(a) - p(c)).length_squared() <= (p(b) - p(d)).length_squared() {
            [[a, b, c], [a, c, d]]
        } else {
            [[a, b, d], [b, c, d]]
        }
    }

    /// The closed surface mesh.
    fn mesh(&self) -> TriMesh {
        let mut triangles = Vec::with_capacity(12 * (self.n * self.n) as usize);
        for face in 0..6 {
            for j in 0..self.n {
                for i in 0..self.n {
                    triangles.extend(self.cell(face, i, j));
                }
            }
        }
        TriMesh::new(self.vertices.clone(), triangles)
    }

    /// The closed cone from the origin over the cells `is × js` of `face`: the patch's
    /// triangles plus one side triangle per boundary edge, with the origin as apex.
    fn cone(&self, face: usize, is: std::ops::Range<i32>, js: std::ops::Range<i32>) -> TriMesh {
        let mut local: BTreeMap<u32, u32> = BTreeMap::new();
        let mut vertices = vec![Vec3::ZERO];
        let mut triangles = Vec::new();
        let mut edges: BTreeMap<(u32, u32), u32> = BTreeMap::new();
        for j in js {
            for i in is.clone() {
                for t in self.cell(face, i, j) {
                    let t = t.map(|g| {
                        *local.entry(g).or_insert_with(|| {
                            vertices.push(self.vertices[g as usize]);
                            (vertices.len() - 1) as u32
                        })
                    });
                    for e in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                        *edges.entry(e).or_insert(0) += 1;
                    }
                    triangles.push(t);
                }
            }
        }
        for &(p, q) in edges.keys() {
            if !edges.contains_key(&(q, p)) {
                triangles.push([q, p, 0]);
            }
        }
        TriMesh::new(vertices, triangles)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::is_closed_manifold;

    #[test]
    fn samples_lie_on_the_surface_and_meshes_close() {
        for (e1, e2) in [(0.1, 0.1), (1.0, 1.0), (2.0, 2.0), (0.3, 2.5), (2.5, 2.5), (2.4, 0.7)] {
            let sq = Superquadric { half: Vec3::new(0.05, 0.03, 0.02), e1, e2 };
            let grid = CubeGrid::new(&sq, 6);
            assert_eq!(grid.vertices.len(), 6 * 36 + 2);
            for &v in &grid.vertices {
                assert!((sq.inside_outside(v) - 1.0).abs() < 1e-9, "{e1} {e2}: {v:?}");
            }
            let mesh = grid.mesh();
            assert!(is_closed_manifold(&mesh), "{e1} {e2}");
            assert!(mesh.signed_volume() > 0.0);
            let bb = mesh.aabb();
            assert!((bb.max - sq.half).length() < 1e-12 && (bb.min + sq.half).length() < 1e-12);
            // The cones tile the solid: each closed, together the mesh's volume.
            let mut volume = 0.0;
            for face in 0..6 {
                for (i0, j0) in [(0, 0), (3, 0), (0, 3), (3, 3)] {
                    let cone = grid.cone(face, i0..i0 + 3, j0..j0 + 3);
                    assert!(is_closed_manifold(&cone), "{e1} {e2} face {face}");
                    volume += cone.signed_volume();
                }
                let whole = grid.cone(face, 0..6, 0..6);
                assert!(is_closed_manifold(&whole), "{e1} {e2} face {face}");
            }
            assert!((volume - mesh.signed_volume()).abs() < 1e-12 * volume.abs().max(1e-9));
        }
    }

    #[test]
    fn an_ellipsoid_has_the_ellipsoid_volume_in_the_limit() {
        // ε₁ = ε₂ = 1 is the ellipsoid; a fine grid's volume converges to 4/3 π abc.
        let sq = Superquadric { half: Vec3::new(0.05, 0.03, 0.02), e1: 1.0, e2: 1.0 };
        let exact = 4.0 / 3.0 * std::f64::consts::PI * 0.05 * 0.03 * 0.02;
        let coarse = CubeGrid::new(&sq, 8).mesh().signed_volume();
        let fine = CubeGrid::new(&sq, 32).mesh().signed_volume();
        assert!(coarse < fine && fine < exact, "{coarse} {fine} {exact}");
        assert!((exact - fine) / exact < 2e-3, "{fine} vs {exact}");
        // ε → 0 is the box, ε = 2 the octahedron |x/a| + |y/b| + |z/c| = 1.
        let boxy = Superquadric { e1: 0.02, e2: 0.02, ..sq };
        let v = convex_hull(&CubeGrid::new(&boxy, 8).vertices).unwrap().signed_volume();
        assert!((v - 8.0 * 0.05 * 0.03 * 0.02).abs() / v < 0.05, "{v}");
        let octa = Superquadric { e1: 2.0, e2: 2.0, ..sq };
        let v = convex_hull(&CubeGrid::new(&octa, 8).vertices).unwrap().signed_volume();
        assert!((v - 8.0 / 6.0 * 0.05 * 0.03 * 0.02).abs() / v < 1e-9, "{v}");
    }
}
