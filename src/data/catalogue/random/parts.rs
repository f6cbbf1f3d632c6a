//! Convex building blocks of the compound and thin families: closed meshes that are their
//! own convex hulls, centred on their local origin.

use super::between;
use crate::geom::{convex_hull, TriMesh, Vec3};
use crate::Result;
use rand::Rng;
use std::f64::consts::TAU;

/// A prism along x: a regular `sides`-gon of circumradius `radius` in the yz plane,
/// x ∈ [−half_length, half_length].
pub(super) fn rod(radius: f64, half_length: f64, sides: u32) -> Result<TriMesh> {
    let mut points = Vec::with_capacity(2 * sides as usize);
    for x in [-half_length, half_length] {
        for k in 0..sides {
            let a = TAU * f64::from(k) / f64::from(sides);
            points.push(Vec3::new(x, radius * a.cos(), radius * a.sin()));
        }
    }
    convex_hull(&points)
}

/// A slab: the convex `outline` (points `(x, y)`) extruded over z ∈ [−half_thickness,
/// half_thickness].
pub(super) fn slab(outline: &[(f64, f64)], half_thickness: f64) -> Result<TriMesh> {
    let points: Vec<Vec3> = [-half_thickness, half_thickness]
        .into_iter()
        .flat_map(|z| outline.iter().map(move |&(x, y)| Vec3::new(x, y, z)))
        .collect();
    convex_hull(&points)
}

/// A rectangle of half sides `half_x × half_y` with corners rounded to `radius` (four
/// points per corner; `radius` 0 gives the plain rectangle).
pub(super) fn rounded_rectangle(half_x: f64, half_y: f64, radius: f64) -> Vec<(f64, f64)> {
    let r = radius.min(half_x).min(half_y).max(0.0);
    if r == 0.0 {
        return vec![(-half_x, -half_y), (half_x, -half_y), (half_x, half_y), (-half_x, half_y)];
    }
    let mut outline = Vec::with_capacity(16);
    for (q, (cx, cy)) in [
        (half_x - r, half_y - r),
        (r - half_x, half_y - r),
        (r - half_x, r - half_y),
        (half_x - r, r - half_y),
    ]
    .into_iter()
    .enumerate()
    {
        for k in 0..4 {
            let a = TAU / 4.0 * (q as f64 + f64::from(k) / 3.0);
            outline.push((cx + r * a.cos(), cy + r * a.sin()));
        }
    }
    outline
}

/// A random convex blob: the hull of 10–16 points on the ellipsoid of semi-axes `radii`,
/// each pulled in by up to 15 %, plus the six axis tips (so its box is the ellipsoid's).
pub(super) fn blob(radii: Vec3, rng: &mut impl Rng) -> Result<TriMesh> {
    let n = rng.random_range(10..=16);
    let mut points = vec![
        Vec3::new(radii.x, 0.0, 0.0),
        Vec3::new(-radii.x, 0.0, 0.0),
        Vec3::new(0.0, radii.y, 0.0),
        Vec3::new(0.0, -radii.y, 0.0),
        Vec3::new(0.0, 0.0, radii.z),
        Vec3::new(0.0, 0.0, -radii.z),
    ];
    for _ in 0..n {
        let d = unit_vector(rng);
        points.push(d.mul_elem(radii) * between(rng, 0.85, 1.0));
    }
    convex_hull(&points)
}

/// A direction uniform on the unit sphere (by rejection from the cube).
pub(super) fn unit_vector(rng: &mut impl Rng) -> Vec3 {
    loop {
        let p =
            Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let l = p.length_squared();
        if l > 1e-4 && l <= 1.0 {
            return p / l.sqrt();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::is_closed_manifold;
    use rand::SeedableRng;

    #[test]
    fn blocks_are_closed_with_the_volumes_of_their_solids() {
        let (r, h, n) = (0.01, 0.05, 6u32);
        let hexagon = rod(r, h, n).unwrap();
        assert!(is_closed_manifold(&hexagon));
        let area = 0.5 * f64::from(n) * r * r * (TAU / f64::from(n)).sin();
        assert!((hexagon.signed_volume() - area * 2.0 * h).abs() < 1e-15);

        let outline = rounded_rectangle(0.05, 0.03, 0.01);
        let plate = slab(&outline, 0.001).unwrap();
        assert!(is_closed_manifold(&plate));
        // The rectangle minus its four corners plus four quarter 4-point arcs: each arc is
        // a 3-segment polygon of a quarter circle.
        let quarter = 0.5 * 3.0 * 0.01f64.powi(2) * (TAU / 12.0).sin();
        let area = 0.1 * 0.06 - 4.0 * 0.01f64.powi(2) + 4.0 * quarter;
        assert!((plate.signed_volume() - area * 0.002).abs() < 1e-12, "{}", plate.signed_volume());
        let square = slab(&rounded_rectangle(0.05, 0.03, 0.0), 0.001).unwrap();
        assert!((square.signed_volume() - 0.1 * 0.06 * 0.002).abs() < 1e-15);

        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let radii = Vec3::new(0.03, 0.02, 0.01);
        let b = blob(radii, &mut rng).unwrap();
        assert!(is_closed_manifold(&b));
        let bb = b.aabb();
        assert!((bb.max - radii).length() < 1e-15 && (bb.min + radii).length() < 1e-15);
        for _ in 0..100 {
            assert!((unit_vector(&mut rng).length() - 1.0).abs() < 1e-12);
        }
    }
}
