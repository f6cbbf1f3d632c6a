//! Random compounds of two to four convex parts glued by overlapping: L shapes, T shapes,
//! U and Z shapes (limbs are boxes or polygonal rods), dumbbells (a rod between two
//! blobs) and chains of random blocks, rods and blobs, each centred on a vertex of the
//! previous one. The render mesh is the union of the parts; each part is a collider piece.

use super::parts::{blob, rod};
use super::{between, random_rotation, RandomShape, LONGEST_SIDE, MIN_SOLID};
use crate::geom::{cuboid, Quat, Transform, TriMesh, Vec3};
use crate::Result;
use rand::Rng;
use std::f64::consts::PI;

/// A limb along x over `[x0, x1]` of width `w`: a box (height 0.5–1.5 w) or a rod of
/// 6–10 sides.
fn limb(rng: &mut impl Rng, x0: f64, x1: f64, w: f64) -> Result<TriMesh> {
    let (half, centre) = ((x1 - x0) / 2.0, (x0 + x1) / 2.0);
    let mesh = if rng.random_range(0..2) == 0 {
        let h = (w * between(rng, 0.5, 1.5)).max(MIN_SOLID);
        cuboid(Vec3::new(half, w / 2.0, h / 2.0))?
    } else {
        rod(w / 2.0, half, rng.random_range(6..=10))?
    };
    Ok(mesh.transformed(&Transform::from_translation(Vec3::new(centre, 0.0, 0.0))))
}

/// A rotation by `degrees` about z, then a move to `at`.
fn turned(degrees: f64, at: Vec3) -> Transform {
    Transform::new(Quat::from_axis_angle(Vec3::Z, degrees * PI / 180.0), at)
}

/// A width for a limb: 1–3.5 cm.
fn width(rng: &mut impl Rng) -> f64 {
    between(rng, 0.01, 0.035)
}

/// Two limbs meeting at one end at 60–120°.
fn l_shape(rng: &mut impl Rng) -> Result<Vec<TriMesh>> {
    let (wa, wb) = (width(rng), width(rng));
    let la = between(rng, 0.05, 0.15);
    let lb = between(rng, 0.03, la);
    let a = limb(rng, -wa / 2.0, la, wa)?;
    let angle = between(rng, 60.0, 120.0);
    let b = limb(rng, -wb / 2.0, lb, wb)?.transformed(&turned(angle, Vec3::ZERO));
    Ok(vec![a, b])
}

/// A limb standing at 70–110° on another, somewhere along its middle.
fn t_shape(rng: &mut impl Rng) -> Result<Vec<TriMesh>> {
    let (wa, wb) = (width(rng), width(rng));
    let la = between(rng, 0.06, 0.16);
    let lb = between(rng, 0.03, 0.1);
    let a = limb(rng, -la / 2.0, la / 2.0, wa)?;
    let at = Vec3::new(la * between(rng, -0.3, 0.3), 0.0, 0.0);
    let b = limb(rng, 0.0, lb, wb)?.transformed(&turned(between(rng, 70.0, 110.0), at));
    Ok(vec![a, b])
}

/// A base limb with an arm at each end, both on one side (U) or on opposite sides (Z).
fn u_or_z(rng: &mut impl Rng) -> Result<Vec<TriMesh>> {
    let w = width(rng);
    let la = between(rng, 0.05, 0.15);
    let base = limb(rng, -la / 2.0, la / 2.0, w)?;
    let mut parts = vec![base];
    let z_shape = rng.random_range(0..2) == 0;
    for (end, side) in [(1.0, 1.0), (-1.0, if z_shape { -1.0 } else { 1.0 })] {
        let wa = (w * between(rng, 0.7, 1.2)).max(MIN_SOLID);
        let length = between(rng, 0.03, 0.09);
        let at = Vec3::new(end * (la - wa) / 2.0, 0.0, 0.0);
        let angle = side * between(rng, 70.0, 110.0);
        parts.push(limb(rng, 0.0, length, wa)?.transformed(&turned(angle, at)));
    }
    Ok(parts)
}

/// A rod along x with a blob at each end.
fn dumbbell(rng: &mut impl Rng) -> Result<Vec<TriMesh>> {
    let r = between(rng, MIN_SOLID / 2.0, 0.01);
    let half = between(rng, 0.025, 0.075);
    let mut parts = vec![rod(r, half, rng.random_range(6..=10))?];
    for end in [-1.0, 1.0] {
        let mut radius = || between(rng, (1.5 * r).max(0.01), 0.035);
        let radii = Vec3::new(radius(), radius(), radius());
        parts.push(blob(radii, rng)?.transformed(&Transform::from_translation(Vec3::new(
            end * half,
            0.0,
            0.0,
        ))));
    }
    Ok(parts)
}

/// Two to four random blocks, rods or blobs, each centred on a vertex of the previous
/// one (so they overlap) and randomly turned.
fn chain(rng: &mut impl Rng) -> Result<Vec<TriMesh>> {
    let count = rng.random_range(2..=4);
    let mut parts: Vec<TriMesh> = Vec::with_capacity(count);
    for _ in 0..count {
        let part = match rng.random_range(0..3) {
            0 => {
                let mut side = || between(rng, MIN_SOLID / 2.0 + 0.002, 0.04);
                cuboid(Vec3::new(side(), side(), side()))?
            }
            1 => {
                let radius = between(rng, 0.006, 0.02);
                rod(radius, between(rng, 0.015, 0.05), rng.random_range(6..=10))?
            }
            _ => {
                let mut radius = || between(rng, 0.01, 0.035);
                let radii = Vec3::new(radius(), radius(), radius());
                blob(radii, rng)?
            }
        };
        let at = match parts.last() {
            Some(previous) => previous.vertices[rng.random_range(0..previous.vertices.len())],
            None => Vec3::ZERO,
        };
        parts.push(part.transformed(&Transform::new(random_rotation(rng), at)));
    }
    Ok(parts)
}

/// A random compound.
pub(super) fn random_compound(rng: &mut impl Rng) -> Result<RandomShape> {
    let mut parts = match rng.random_range(0..5) {
        0 => l_shape(rng)?,
        1 => t_shape(rng)?,
        2 => u_or_z(rng)?,
        3 => dumbbell(rng)?,
        _ => chain(rng)?,
    };
    let mut render = TriMesh::default();
    for p in &parts {
        render.append(p);
    }
    let longest = render.aabb().extent().max_elem();
    let factor = longest.clamp(LONGEST_SIDE[0], LONGEST_SIDE[1]) / longest;
    if factor != 1.0 {
        render = render.scaled(Vec3::splat(factor));
        parts = parts.iter().map(|p| p.scaled(Vec3::splat(factor))).collect();
    }
    RandomShape::new("compound", render, parts)
}
