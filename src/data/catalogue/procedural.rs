//! The procedural types: household waste like the paper's scanned objects (boxes of
//! several proportions, bottles, cans, jars, tubes, balls, soap bars, cups and mugs,
//! blister packs, brackets, trays, pouches). Sizes in metres, each type centred near its
//! local origin, z up; concave types (cups, mugs, blister packs, brackets, trays, the
//! U channel) collide as compounds of convex parts.

use super::{revolve, ObjectType, ScaleRange};
use crate::geom::{convex_hull, cuboid, icosphere, Transform, TriMesh, Vec3};
use crate::sim::Shape;
use crate::Result;
use std::f64::consts::TAU;
use std::sync::Arc;

const SEGMENTS: u32 = 24;
const COLLIDER_SEGMENTS: u32 = 10;

/// Convex pieces placed in an object's frame, before they become one [`Shape`].
type Parts = Vec<(Transform, Shape)>;

fn kind(
    name: &str,
    render: TriMesh,
    parts: Parts,
    iso: [f64; 2],
    aniso: [f64; 2],
    albedo: [f64; 2],
) -> Result<ObjectType> {
    Ok(ObjectType {
        name: name.to_string(),
        render_mesh: Arc::new(render),
        shape: Arc::new(Shape::compound(parts)?),
        scale: ScaleRange { isotropic: iso, anisotropic: aniso },
        albedo,
    })
}

fn at(position: Vec3, shape: Shape) -> (Transform, Shape) {
    (Transform::from_translation(position), shape)
}

/// A round cylinder's collider: the hull of a `COLLIDER_SEGMENTS`-sided prism along z.
/// Polygonal prisms come to rest where exact cylinders keep rolling, and cost less to
/// collide.
fn prism(radius: f64, half_height: f64) -> Result<Shape> {
    let ring = revolve(
        &[(0.0, -half_height), (radius, -half_height), (radius, half_height), (0.0, half_height)],
        COLLIDER_SEGMENTS,
    );
    Shape::convex_hull(&ring.vertices)
}

fn hull_part(points: &[Vec3]) -> Result<(Transform, Shape)> {
    Ok(at(Vec3::ZERO, Shape::convex_hull(points)?))
}

fn boxed(half: Vec3, position: Vec3) -> Result<(TriMesh, (Transform, Shape))> {
    let mesh = cuboid(half)?.transformed(&Transform::from_translation(position));
    Ok((mesh, at(position, Shape::cuboid(half)?)))
}

/// A compound of boxes `(half extents, centre)`: render meshes appended, one part each.
fn boxes(pieces: &[(Vec3, Vec3)]) -> Result<(TriMesh, Parts)> {
    let mut mesh = TriMesh::default();
    let mut parts = Vec::new();
    for &(half, position) in pieces {
        let (m, p) = boxed(half, position)?;
        mesh.append(&m);
        parts.push(p);
    }
    Ok((mesh, parts))
}

/// A convex type: the render mesh is the hull of `points`, and so is the collider.
fn convex(points: &[Vec3]) -> Result<(TriMesh, Parts)> {
    let hull = convex_hull(points)?;
    let parts = vec![hull_part(&hull.vertices)?];
    Ok((hull, parts))
}

/// A profile's vertices at collision resolution, for the hull of a convex solid of revolution.
fn revolved_points(profile: &[(f64, f64)]) -> Vec<Vec3> {
    revolve(profile, COLLIDER_SEGMENTS).vertices
}

/// An open cup: a tapered wall of `thickness` from `r_bottom` to `r_top`, `height` tall,
/// centred on z = 0; the collider is the bottom disc plus 6 wall wedges.
fn open_cup(r_bottom: f64, r_top: f64, height: f64, thickness: f64) -> Result<(TriMesh, Parts)> {
    let (z0, z1) = (-height / 2.0, height / 2.0);
    let profile = [
        (0.0, z0),
        (r_bottom, z0),
        (r_top, z1),
        (r_top - thickness, z1),
        (r_bottom - thickness, z0 + thickness),
        (0.0, z0 + thickness),
    ];
    let mesh = revolve(&profile, SEGMENTS);
    let bottom = at(Vec3::new(0.0, 0.0, z0 + thickness / 2.0), prism(r_bottom, thickness / 2.0)?);
    let mut parts = vec![bottom];
    const WEDGES: usize = 6;
    for k in 0..WEDGES {
        let mut points = Vec::new();
        for a in [0.0, 0.5, 1.0].map(|f| TAU * (k as f64 + f) / WEDGES as f64) {
            let dir = Vec3::new(a.cos(), a.sin(), 0.0);
            for (r, z) in [(r_bottom, z0), (r_bottom - thickness, z0), (r_top, z1), (r_top - thickness, z1)] {
                points.push(dir * r + Vec3::new(0.0, 0.0, z));
            }
        }
        parts.push(hull_part(&points)?);
    }
    Ok((mesh, parts))
}

/// A rounded box (chamfered by an icosahedron): the Minkowski sum of a box of half sides `half - radius` and a sphere.
fn rounded_box(half: Vec3, radius: f64) -> Result<(TriMesh, Parts)> {
    // The 12 corners of an icosahedron round each corner: enough for soap, few faces.
    let ball = icosphere(radius, 0)?;
    let inner = half - Vec3::splat(radius);
    let mut points = Vec::new();
    for k in 0..8 {
        let sign = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
        let corner = Vec3::new(sign(1) * inner.x, sign(2) * inner.y, sign(4) * inner.z);
        points.extend(ball.vertices.iter().map(|&v| v + corner));
    }
    convex(&points)
}

/// A dome (half ellipsoid) standing on z = `base`, radius `r`, height `h`, as a profile.
fn dome_profile(r: f64, h: f64, base: f64) -> Vec<(f64, f64)> {
    let mut profile = vec![(0.0, base)];
    let steps = 4;
    for i in 0..steps {
        let t = std::f64::consts::FRAC_PI_2 * i as f64 / steps as f64;
        profile.push((r * t.cos(), base + h * t.sin()));
    }
    profile.push((0.0, base + h));
    profile
}

/// The procedural catalogue (19 types), in a fixed order.
pub fn procedural_types() -> Result<Vec<ObjectType>> {
    let cardboard = [0.35, 0.8];
    let plastic = [0.25, 0.95];
    let metal = [0.5, 0.9];
    let mut types = Vec::new();

    // Boxes of several proportions.
    for (name, half) in [
        ("box_cube", Vec3::new(0.03, 0.03, 0.03)),
        ("box_flat", Vec3::new(0.06, 0.04, 0.015)),
        ("box_long", Vec3::new(0.08, 0.02, 0.02)),
    ] {
        let (mesh, collider) = boxes(&[(half, Vec3::ZERO)])?;
        types.push(kind(name, mesh, collider, [0.8, 1.2], [0.8, 1.25], cardboard)?);
    }

    // A drink carton with a gabled top.
    let (w, d, h, roof) = (0.035, 0.035, 0.07, 0.02);
    let mut points = Vec::new();
    for (x, y) in [(-w, -d), (w, -d), (w, d), (-w, d)] {
        points.push(Vec3::new(x, y, -h));
        points.push(Vec3::new(x, y, h - roof));
    }
    points.extend([Vec3::new(-w, 0.0, h), Vec3::new(w, 0.0, h)]);
    let (mesh, collider) = convex(&points)?;
    types.push(kind("carton", mesh, collider, [0.8, 1.1], [0.9, 1.1], cardboard)?);

    // A plastic bottle: body cylinder, shoulder and neck as one hull.
    let (r, h, neck, shoulder) = (0.032, 0.1, 0.012, 0.035);
    let body_top = h - shoulder - 0.025;
    let profile = [(0.0, -h), (r, -h), (r, body_top), (neck, h - 0.025), (neck, h), (0.0, h)];
    let mesh = revolve(&profile, SEGMENTS);
    let body = at(Vec3::new(0.0, 0.0, (body_top - h) / 2.0), prism(r, (body_top + h) / 2.0)?);
    let top = hull_part(&revolved_points(&profile[2..]))?;
    types.push(kind("bottle", mesh, vec![body, top], [0.8, 1.15], [0.9, 1.1], plastic)?);

    // A drink can with bevelled rims.
    let (r, h) = (0.033, 0.06);
    let profile = [(0.0, -h), (0.85 * r, -h), (r, -h + 0.006), (r, h - 0.006), (0.85 * r, h), (0.0, h)];
    let collider = vec![at(Vec3::ZERO, prism(r, h)?)];
    types.push(kind("can", revolve(&profile, SEGMENTS), collider, [0.85, 1.15], [0.95, 1.05], metal)?);

    // A jar with a narrower lid.
    let (r, h, lid) = (0.04, 0.045, 0.036);
    let profile = [(0.0, -h), (r, -h), (r, h - 0.015), (lid, h - 0.012), (lid, h), (0.0, h)];
    let (_, collider) = convex(&revolved_points(&profile))?;
    types.push(kind("jar", revolve(&profile, SEGMENTS), collider, [0.8, 1.2], [0.95, 1.05], plastic)?);

    // A pill bottle with a wider cap.
    let profile =
        [(0.0, -0.035), (0.02, -0.035), (0.02, 0.022), (0.022, 0.022), (0.022, 0.035), (0.0, 0.035)];
    let body = at(Vec3::new(0.0, 0.0, -0.0065), prism(0.02, 0.0285)?);
    let cap = at(Vec3::new(0.0, 0.0, 0.0285), prism(0.022, 0.0065)?);
    let collider = vec![body, cap];
    types.push(kind(
        "pill_bottle",
        revolve(&profile, SEGMENTS),
        collider,
        [0.8, 1.3],
        [0.95, 1.05],
        plastic,
    )?);

    // A spray can: cylinder with a domed top.
    let (r, h) = (0.026, 0.07);
    let mut profile = vec![(0.0, -h), (r, -h)];
    profile.extend(dome_profile(r, 0.025, h).into_iter().skip(1));
    let body = at(Vec3::ZERO, prism(r, h)?);
    let dome = hull_part(&revolved_points(&dome_profile(r, 0.025, h)))?;
    types.push(kind(
        "spray_can",
        revolve(&profile, SEGMENTS),
        vec![body, dome],
        [0.85, 1.15],
        [0.95, 1.05],
        metal,
    )?);

    // A yoghurt pot: a tapered closed tub.
    let profile = [(0.0, -0.037), (0.028, -0.037), (0.038, 0.037), (0.0, 0.037)];
    let (_, collider) = convex(&revolved_points(&profile))?;
    types.push(kind(
        "yoghurt_pot",
        revolve(&profile, SEGMENTS),
        collider,
        [0.85, 1.2],
        [0.95, 1.05],
        plastic,
    )?);

    // A toothpaste tube: round at the cap end, flattened to a seam at the other.
    let mut points: Vec<Vec3> = (0..10)
        .map(|s| {
            let a = TAU * s as f64 / 10.0;
            Vec3::new(-0.07, 0.015 * a.cos(), 0.015 * a.sin())
        })
        .collect();
    for (y, z) in [(-0.024, -0.002), (-0.024, 0.002), (0.024, -0.002), (0.024, 0.002)] {
        points.push(Vec3::new(0.075, y, z));
    }
    let (mut mesh, mut collider) = convex(&points)?;
    let cap = revolve(&[(0.0, -0.01), (0.009, -0.01), (0.009, 0.0), (0.0, 0.0)], SEGMENTS);
    let turn = Transform::new(
        crate::geom::Quat::from_axis_angle(Vec3::Y, std::f64::consts::FRAC_PI_2),
        Vec3::new(-0.07, 0.0, 0.0),
    );
    mesh.append(&cap.transformed(&turn));
    collider.push((Transform::new(turn.rotation, Vec3::new(-0.075, 0.0, 0.0)), prism(0.009, 0.005)?));
    types.push(kind("tube", mesh, collider, [0.8, 1.2], [0.9, 1.1], plastic)?);

    // A ball (isotropic only).
    let mesh = icosphere(0.035, 3)?;
    types.push(kind(
        "ball",
        mesh,
        vec![hull_part(&icosphere(0.035, 1)?.vertices)?],
        [0.7, 1.2],
        [1.0, 1.0],
        plastic,
    )?);

    // A soap bar: a rounded box.
    let (mesh, collider) = rounded_box(Vec3::new(0.045, 0.03, 0.0125), 0.008)?;
    types.push(kind("soap_bar", mesh, collider, [0.85, 1.15], [0.9, 1.1], [0.5, 0.95])?);

    // A pouch / sachet: a pillow with flat faces (three elliptic rings).
    let mut points = Vec::new();
    for (scale, z) in [(0.8, -0.008), (1.0, 0.0), (0.8, 0.008)] {
        for k in 0..10 {
            let a = TAU * f64::from(k) / 10.0;
            points.push(Vec3::new(0.06 * scale * a.cos(), 0.045 * scale * a.sin(), z));
        }
    }
    let (mesh, collider) = convex(&points)?;
    types.push(kind("pouch", mesh, collider, [0.8, 1.2], [0.85, 1.15], plastic)?);

    // A paper cup (tapered, open) and a mug (straight, open, with a handle).
    let (mesh, collider) = open_cup(0.027, 0.04, 0.09, 0.003)?;
    types.push(kind("cup", mesh, collider, [0.85, 1.15], [0.95, 1.05], [0.5, 0.95])?);
    let (mut mesh, mut collider) = open_cup(0.04, 0.04, 0.095, 0.005)?;
    let (handle_mesh, handle) = boxes(&[
        (Vec3::new(0.012, 0.006, 0.004), Vec3::new(0.05, 0.0, 0.03)),
        (Vec3::new(0.004, 0.006, 0.034), Vec3::new(0.058, 0.0, 0.0)),
        (Vec3::new(0.012, 0.006, 0.004), Vec3::new(0.05, 0.0, -0.03)),
    ])?;
    mesh.append(&handle_mesh);
    collider.extend(handle);
    types.push(kind("mug", mesh, collider, [0.85, 1.15], [0.95, 1.05], [0.3, 0.9])?);

    // A blister pack: a card with four bubbles.
    let card_half = Vec3::new(0.05, 0.035, 0.00125);
    let (mut mesh, mut collider) = boxes(&[(card_half, Vec3::ZERO)])?;
    for (x, y) in [(-0.022, -0.015), (0.022, -0.015), (-0.022, 0.015), (0.022, 0.015)] {
        let profile = dome_profile(0.011, 0.008, 0.0);
        let place = Transform::from_translation(Vec3::new(x, y, card_half.z));
        mesh.append(&revolve(&profile, SEGMENTS).transformed(&place));
        let points: Vec<Vec3> = revolved_points(&profile).into_iter().map(|p| place.apply_point(p)).collect();
        collider.push(hull_part(&points)?);
    }
    types.push(kind("blister_pack", mesh, collider, [0.85, 1.2], [0.9, 1.1], [0.4, 0.9])?);

    // Brackets, a U channel and a tray (concave compounds of boxes).
    let t = 0.002;
    let shapes: [(&str, Vec<(Vec3, Vec3)>); 3] = [
        (
            "l_bracket",
            vec![
                (Vec3::new(0.04, 0.012, t), Vec3::new(0.0, 0.0, -0.025)),
                (Vec3::new(t, 0.012, 0.025), Vec3::new(-0.04 + t, 0.0, 0.0)),
            ],
        ),
        (
            "u_channel",
            vec![
                (Vec3::new(0.06, 0.02, t), Vec3::new(0.0, 0.0, -0.012)),
                (Vec3::new(0.06, t, 0.012), Vec3::new(0.0, -0.02 + t, 0.0)),
                (Vec3::new(0.06, t, 0.012), Vec3::new(0.0, 0.02 - t, 0.0)),
            ],
        ),
        (
            "tray",
            vec![
                (Vec3::new(0.07, 0.05, t), Vec3::new(0.0, 0.0, -0.01)),
                (Vec3::new(0.07, t, 0.01), Vec3::new(0.0, -0.05 + t, 0.0)),
                (Vec3::new(0.07, t, 0.01), Vec3::new(0.0, 0.05 - t, 0.0)),
                (Vec3::new(t, 0.05, 0.01), Vec3::new(-0.07 + t, 0.0, 0.0)),
                (Vec3::new(t, 0.05, 0.01), Vec3::new(0.07 - t, 0.0, 0.0)),
            ],
        ),
    ];
    for (name, pieces) in shapes {
        let (mesh, collider) = boxes(&pieces)?;
        types.push(kind(name, mesh, collider, [0.85, 1.2], [0.9, 1.1], [0.3, 0.85])?);
    }
    Ok(types)
}
