//! Thin and flat objects: plates (rectangles, corners sharp or rounded), sheets (random
//! convex outlines, flat or folded once) and discs down to [`MIN_THICKNESS`] (4 mm)
//! after instance scaling, and sticks of square-cut sections down to 5 mm. All are convex
//! but folded sheets, which are two panels.

use super::parts::{rounded_rectangle, slab};
use super::{between, RandomShape, MIN_THICKNESS, SCALE_MIN};
use crate::geom::{cuboid, Quat, Transform, TriMesh, Vec3};
use crate::Result;
use rand::Rng;
use std::f64::consts::{PI, TAU};

/// The narrowest side of a stick after instance scaling (m): in piles, sticks 3–4 mm
/// thick sank into the floor to their middle (see [`MIN_THICKNESS`]), 5 mm ones did not.
const MIN_STICK: f64 = 0.005;

/// A template thickness up to `max`, never below [`MIN_THICKNESS`] once scaled.
fn thickness(rng: &mut impl Rng, max: f64) -> f64 {
    between(rng, MIN_THICKNESS / SCALE_MIN, max)
}

fn convex(name: &str, mesh: TriMesh) -> Result<RandomShape> {
    RandomShape::new(name, mesh.clone(), vec![mesh])
}

/// A rectangular plate 6–21 cm long, 4.7–10 mm thick, corners sharp or rounded.
fn plate(rng: &mut impl Rng) -> Result<RandomShape> {
    let length = between(rng, 0.06, 0.21);
    let width = length * between(rng, 0.35, 1.0);
    let t = thickness(rng, 0.01);
    let radius = if rng.random_range(0..2) == 0 { 0.0 } else { width * between(rng, 0.05, 0.25) };
    convex("plate", slab(&rounded_rectangle(length / 2.0, width / 2.0, radius), t / 2.0)?)
}

/// A random convex outline of 5–12 corners in an ellipse of semi-axes `a × b`.
fn outline(rng: &mut impl Rng, a: f64, b: f64) -> Vec<(f64, f64)> {
    let k = rng.random_range(5..=12);
    (0..k)
        .map(|i| {
            let angle = TAU * (f64::from(i) + between(rng, -0.3, 0.3)) / f64::from(k);
            let r = between(rng, 0.85, 1.0);
            (a * r * angle.cos(), b * r * angle.sin())
        })
        .collect()
}

/// A sheet 6–21 cm across, 4.7–6 mm thick: a flat convex outline, or (one in three) a
/// rectangle folded once along y by 25–80°, as two overlapping panels.
fn sheet(rng: &mut impl Rng) -> Result<RandomShape> {
    let length = between(rng, 0.06, 0.21);
    let width = length * between(rng, 0.4, 1.0);
    let t = thickness(rng, 0.006);
    if rng.random_range(0..3) != 0 {
        return convex("sheet", slab(&outline(rng, length / 2.0, width / 2.0), t / 2.0)?);
    }
    let split = length * between(rng, 0.3, 0.7);
    let (hy, ht) = (width / 2.0, t / 2.0);
    let panel = |x0: f64, x1: f64| slab(&[(x0, -hy), (x1, -hy), (x1, hy), (x0, hy)], ht);
    // Each panel runs half a thickness past the fold line, so they overlap there.
    let left = panel(-split, ht)?;
    let fold = Quat::from_axis_angle(Vec3::Y, between(rng, 25.0, 80.0) * PI / 180.0);
    let right = panel(-ht, length - split)?.transformed(&Transform::new(fold, Vec3::ZERO));
    let mut render = left.clone();
    render.append(&right);
    RandomShape::new("sheet", render, vec![left, right])
}

/// A stick 6–21 cm long with a rectangular section 5.8–16 mm wide and 5.8 mm to as high.
/// Sticks are square-cut: rods of 6 or 12 sides roll in a pile of sticks, and rolling
/// ones sank into the floor by up to their radius.
fn stick(rng: &mut impl Rng) -> Result<RandomShape> {
    let length = between(rng, 0.06, 0.21);
    let width = between(rng, MIN_STICK / SCALE_MIN, 0.016);
    let height = between(rng, MIN_STICK / SCALE_MIN, width);
    convex("stick", cuboid(Vec3::new(length / 2.0, width / 2.0, height / 2.0))?)
}

/// A disc 4–20 cm across, 4.7–10 mm thick, as a 12–20-sided prism (in piles of 24-sided
/// discs, one in five kept rocking after the settling time).
fn disc(rng: &mut impl Rng) -> Result<RandomShape> {
    let radius = between(rng, 0.02, 0.1);
    let t = thickness(rng, 0.01);
    let sides = rng.random_range(12..=20);
    let ring: Vec<(f64, f64)> = (0..sides)
        .map(|k| {
            let a = TAU * f64::from(k) / f64::from(sides);
            (radius * a.cos(), radius * a.sin())
        })
        .collect();
    convex("disc", slab(&ring, t / 2.0)?)
}

/// A random thin object: plate, sheet, stick or disc with equal odds.
pub(super) fn random_thin(rng: &mut impl Rng) -> Result<RandomShape> {
    match rng.random_range(0..4) {
        0 => plate(rng),
        1 => sheet(rng),
        2 => stick(rng),
        _ => disc(rng),
    }
}
