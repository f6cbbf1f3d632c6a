//! Random convex hulls: the quickhull of 6–40 points from one of four clouds (uniform in
//! a ball, on a sphere, in a cube, Gaussian), stretched to proportions from round to
//! elongated (needles, cigars) or flat (pebbles, chips). The render mesh is the hull and
//! so is the collider.

use super::parts::unit_vector;
use super::{between, log_between, RandomShape, LONGEST_SIDE, MIN_SOLID};
use crate::geom::{convex_hull, Aabb, Vec3};
use crate::Result;
use rand::Rng;

/// One point of cloud `kind` (roughly within the unit ball).
fn cloud_point(kind: u32, rng: &mut impl Rng) -> Vec3 {
    match kind {
        0 => unit_vector(rng) * rng.random::<f64>().cbrt(),
        1 => unit_vector(rng),
        2 => Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)),
        _ => {
            // Box–Muller, three normal deviates.
            let normal = |rng: &mut dyn FnMut() -> f64| {
                let (u, v) = (1.0 - rng(), rng());
                (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
            };
            let mut next = || rng.random::<f64>();
            Vec3::new(normal(&mut next), normal(&mut next), normal(&mut next))
        }
    }
}

/// The three side lengths of the hull's box: the longest drawn log-uniformly in
/// [`LONGEST_SIDE`], the other two as fractions of it for a round, elongated, flat or
/// arbitrary object (never thinner than [`MIN_SOLID`]), in a random axis order.
pub(super) fn proportions(rng: &mut impl Rng) -> [f64; 3] {
    let longest = log_between(rng, LONGEST_SIDE[0], LONGEST_SIDE[1]);
    let floor = (MIN_SOLID / longest).min(1.0);
    let style = rng.random_range(0..4u32);
    let mut ratio = |lo: f64, hi: f64| between(rng, lo.max(floor), hi.max(floor));
    let (a, b) = match style {
        0 => (ratio(0.75, 1.0), ratio(0.75, 1.0)),
        1 => (ratio(0.1, 0.45), ratio(0.1, 0.45)),
        2 => (ratio(0.55, 1.0), ratio(0.08, 0.35)),
        _ => (ratio(0.1, 1.0), ratio(0.1, 1.0)),
    };
    let mut sides = [longest, longest * a, longest * b];
    for i in (1..3).rev() {
        sides.swap(i, rng.random_range(0..=i));
    }
    sides
}

/// A random convex hull.
pub(super) fn random_hull(rng: &mut impl Rng) -> Result<RandomShape> {
    let n = rng.random_range(6..=40);
    let kind = rng.random_range(0..4);
    let raw: Vec<Vec3> = (0..n).map(|_| cloud_point(kind, rng)).collect();
    let sides = Vec3::from_array(proportions(rng));
    // Map the cloud's box onto the drawn one, so the hull has exactly these sides.
    let bounds = Aabb::from_points(raw.iter().copied());
    let (centre, extent) = (bounds.center(), bounds.extent());
    let points: Vec<Vec3> = raw
        .iter()
        .map(|&p| {
            Vec3::new((p.x - centre.x) / extent.x, (p.y - centre.y) / extent.y, (p.z - centre.z) / extent.z)
        })
        .map(|p| p.mul_elem(sides))
        .collect();
    let mesh = convex_hull(&points)?;
    RandomShape::new("random_hull", mesh.clone(), vec![mesh])
}
