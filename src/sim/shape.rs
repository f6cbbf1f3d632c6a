//! Collision shapes: convex primitives behind one support-map trait, and compounds of
//! them (for concave objects such as a mug or an L-bracket). Every shape lives in its own
//! local frame (metres); axes of revolution (capsule, cylinder) are along local z.

use crate::geom::{self, Aabb, MassProperties, Mat3, Quat, Transform, Vec3};
use crate::{Error, Result};
use std::f64::consts::{PI, TAU};
use std::sync::Arc;

/// A convex set given by its support function, in its local frame.
pub trait SupportMap {
    /// The point of the shape farthest along `dir` (any non-zero length).
    fn support(&self, dir: Vec3) -> Vec3;
}

/// A convex polyhedron: the vertices of a convex hull and its unit-density mass.
#[derive(Clone, Debug)]
pub struct ConvexHull {
    vertices: Vec<Vec3>,
    unit_mass: MassProperties,
    /// The largest vertex distance from the origin (the narrow phase asks per pair).
    radius: f64,
}

impl ConvexHull {
    /// The hull vertices (local frame).
    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices
    }
}

/// A convex primitive.
#[derive(Clone, Debug)]
pub enum ConvexShape {
    /// A ball of `radius` about the origin.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// An axis-aligned box centred on the origin.
    Cuboid {
        /// Half side lengths (m).
        half_extents: Vec3,
    },
    /// The set of points within `radius` of the segment z ∈ [−half_length, half_length].
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Half length of the core segment (m).
        half_length: f64,
    },
    /// A solid cylinder along z, z ∈ [−half_height, half_height].
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Half height (m).
        half_height: f64,
    },
    /// A convex polyhedron.
    Hull(Arc<ConvexHull>),
}

/// Rim samples per cylinder cap used for contact features.
const RIM_SAMPLES: usize = 8;

impl SupportMap for ConvexShape {
    #[inline]
    fn support(&self, d: Vec3) -> Vec3 {
        match self {
            ConvexShape::Sphere { radius } => d.normalized() * *radius,
            ConvexShape::Cuboid { half_extents: h } => {
                Vec3::new(h.x.copysign(d.x), h.y.copysign(d.y), h.z.copysign(d.z))
            }
            ConvexShape::Capsule { radius, half_length } => {
                Vec3::new(0.0, 0.0, half_length.copysign(d.z)) + d.normalized() * *radius
            }
            ConvexShape::Cylinder { radius, half_height } => {
                let rho = (d.x * d.x + d.y * d.y).sqrt();
                let (x, y) = if rho > 1e-300 { (d.x / rho * radius, d.y / rho * radius) } else { (0.0, 0.0) };
                Vec3::new(x, y, half_height.copysign(d.z))
            }
            ConvexShape::Hull(h) => {
                let mut best = h.vertices[0];
                let mut best_dot = best.dot(d);
                for &v in &h.vertices[1..] {
                    let dot = v.dot(d);
                    if dot > best_dot {
                        best = v;
                        best_dot = dot;
                    }
                }
                best
            }
        }
    }
}

impl ConvexShape {
    /// Points of the support feature along `dir` (local frame): every vertex (rim sample
    /// for cylinders, segment end for capsules) within `tol` of the support plane. A face
    /// gives a polygon, an edge two points, a vertex one.
    pub fn support_feature(&self, dir: Vec3, tol: f64, out: &mut Vec<Vec3>) {
        out.clear();
        let d = dir.normalized();
        let top = self.support(d).dot(d) - tol;
        let mut keep = |p: Vec3| {
            if p.dot(d) >= top {
                out.push(p);
            }
        };
        match self {
            ConvexShape::Sphere { radius } => keep(d * *radius),
            ConvexShape::Cuboid { half_extents: h } => {
                for i in 0..8 {
                    let s = |bit: u32| if i & (1 << bit) != 0 { 1.0 } else { -1.0 };
                    keep(Vec3::new(s(0) * h.x, s(1) * h.y, s(2) * h.z));
                }
            }
            ConvexShape::Capsule { radius, half_length } => {
                keep(Vec3::new(0.0, 0.0, *half_length) + d * *radius);
                keep(Vec3::new(0.0, 0.0, -*half_length) + d * *radius);
            }
            ConvexShape::Cylinder { radius, half_height } => {
                let rho = (d.x * d.x + d.y * d.y).sqrt();
                let base = if rho > 1e-12 { d.y.atan2(d.x) } else { 0.0 };
                for z in [*half_height, -*half_height] {
                    // The exact support direction first, then a regular polygon around it.
                    for k in 0..RIM_SAMPLES {
                        let a = base + TAU * k as f64 / RIM_SAMPLES as f64;
                        keep(Vec3::new(radius * a.cos(), radius * a.sin(), z));
                    }
                }
            }
            ConvexShape::Hull(h) => h.vertices.iter().for_each(|&v| keep(v)),
        }
    }

    /// Mass properties at unit density (mass = volume), local frame.
    pub fn unit_mass(&self) -> MassProperties {
        let diag = |m: f64, ixx: f64, izz: f64| MassProperties {
            mass: m,
            center: Vec3::ZERO,
            inertia: Mat3::diagonal(Vec3::new(ixx, ixx, izz)),
        };
        match self {
            ConvexShape::Sphere { radius: r } => {
                let m = 4.0 / 3.0 * PI * r * r * r;
                diag(m, 0.4 * m * r * r, 0.4 * m * r * r)
            }
            ConvexShape::Cuboid { half_extents: h } => {
                let m = 8.0 * h.x * h.y * h.z;
                let (a, b, c) = (h.x * h.x, h.y * h.y, h.z * h.z);
                MassProperties {
                    mass: m,
                    center: Vec3::ZERO,
                    inertia: Mat3::diagonal(Vec3::new(b + c, a + c, a + b) * (m / 3.0)),
                }
            }
            ConvexShape::Capsule { radius: r, half_length: l } => {
                // Cylinder of height 2l plus two hemispheres (centre of each hemisphere's
                // mass 3r/8 from its flat face), parallel axis to the capsule centre.
                let mc = PI * r * r * 2.0 * l;
                let ms = 4.0 / 3.0 * PI * r * r * r;
                let h = 2.0 * l;
                let ixx_cyl = mc * (3.0 * r * r + h * h) / 12.0;
                let ixx_hemis = ms * (0.4 * r * r + l * l + 0.75 * l * r);
                diag(mc + ms, ixx_cyl + ixx_hemis, 0.5 * mc * r * r + 0.4 * ms * r * r)
            }
            ConvexShape::Cylinder { radius: r, half_height: hh } => {
                let m = PI * r * r * 2.0 * hh;
                diag(m, m * (3.0 * r * r + 4.0 * hh * hh) / 12.0, 0.5 * m * r * r)
            }
            ConvexShape::Hull(h) => h.unit_mass,
        }
    }

    /// The bounding box of this shape placed at `pose`.
    pub fn aabb(&self, pose: &Transform) -> Aabb {
        let inv = pose.rotation.conjugate();
        let mut min = Vec3::ZERO;
        let mut max = Vec3::ZERO;
        for axis in 0..3 {
            let mut e = Vec3::ZERO;
            match axis {
                0 => e.x = 1.0,
                1 => e.y = 1.0,
                _ => e.z = 1.0,
            }
            let local = inv.rotate(e);
            let hi = pose.rotation.rotate(self.support(local)).dot(e);
            let lo = pose.rotation.rotate(self.support(-local)).dot(e);
            let t = pose.translation.dot(e);
            match axis {
                0 => (min.x, max.x) = (lo + t, hi + t),
                1 => (min.y, max.y) = (lo + t, hi + t),
                _ => (min.z, max.z) = (lo + t, hi + t),
            }
        }
        Aabb::new(min, max)
    }

    /// The largest distance from the local origin to a point of the shape.
    pub fn bounding_radius(&self) -> f64 {
        match self {
            ConvexShape::Sphere { radius } => *radius,
            ConvexShape::Cuboid { half_extents } => half_extents.length(),
            ConvexShape::Capsule { radius, half_length } => radius + half_length,
            ConvexShape::Cylinder { radius, half_height } => radius.hypot(*half_height),
            ConvexShape::Hull(h) => h.radius,
        }
    }

    /// Points whose convex hull approximates (boxes and hulls: equals) the shape.
    fn sample_points(&self) -> Result<Vec<Vec3>> {
        Ok(match self {
            ConvexShape::Sphere { radius } => geom::icosphere(*radius, 2)?.vertices,
            ConvexShape::Cuboid { half_extents } => geom::cuboid(*half_extents)?.vertices,
            ConvexShape::Capsule { radius, half_length } => {
                geom::capsule(*radius, *half_length, 16, 4)?.vertices
            }
            ConvexShape::Cylinder { radius, half_height } => {
                geom::cylinder(*radius, *half_height, 24)?.vertices
            }
            ConvexShape::Hull(h) => h.vertices.clone(),
        })
    }
}

/// A collision shape: one or more convex pieces, each placed in the shape's frame.
#[derive(Clone, Debug)]
pub struct Shape {
    pieces: Vec<(Transform, ConvexShape)>,
}

fn positive(what: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(what, format!("must be finite and > 0, got {v}")))
    }
}

impl Shape {
    /// A ball of `radius` (m).
    pub fn sphere(radius: f64) -> Result<Shape> {
        positive("sphere radius", radius)?;
        Ok(Shape::single(ConvexShape::Sphere { radius }))
    }

    /// A box of half side lengths `half_extents` (m).
    pub fn cuboid(half_extents: Vec3) -> Result<Shape> {
        for (name, v) in [("x", half_extents.x), ("y", half_extents.y), ("z", half_extents.z)] {
            positive(&format!("cuboid half extent {name}"), v)?;
        }
        Ok(Shape::single(ConvexShape::Cuboid { half_extents }))
    }

    /// A capsule along z: core segment of `half_length` (≥ 0) and `radius` (m).
    pub fn capsule(radius: f64, half_length: f64) -> Result<Shape> {
        positive("capsule radius", radius)?;
        if !(half_length.is_finite() && half_length >= 0.0) {
            return Err(Error::invalid(
                "capsule half length",
                format!("must be finite and >= 0, got {half_length}"),
            ));
        }
        Ok(Shape::single(ConvexShape::Capsule { radius, half_length }))
    }

    /// A cylinder along z of `radius` and height `2 · half_height` (m).
    pub fn cylinder(radius: f64, half_height: f64) -> Result<Shape> {
        positive("cylinder radius", radius)?;
        positive("cylinder half height", half_height)?;
        Ok(Shape::single(ConvexShape::Cylinder { radius, half_height }))
    }

    /// The convex hull of `points` (m); errors if they span no volume.
    pub fn convex_hull(points: &[Vec3]) -> Result<Shape> {
        let mesh = geom::convex_hull(points)?;
        let unit_mass = geom::mesh_mass_properties(&mesh)?;
        let radius = mesh.vertices.iter().map(|v| v.length()).fold(0.0, f64::max);
        Ok(Shape::single(ConvexShape::Hull(Arc::new(ConvexHull {
            vertices: mesh.vertices,
            unit_mass,
            radius,
        }))))
    }

    /// A compound of shapes, each placed by its transform in the new shape's frame
    /// (nested compounds are flattened). Errors when `parts` is empty.
    pub fn compound(parts: Vec<(Transform, Shape)>) -> Result<Shape> {
        let pieces: Vec<_> = parts
            .into_iter()
            .flat_map(|(t, s)| s.pieces.into_iter().map(move |(pt, p)| (t * pt, p)))
            .collect();
        if pieces.is_empty() {
            return Err(Error::invalid("compound", "needs at least one part"));
        }
        Ok(Shape { pieces })
    }

    fn single(piece: ConvexShape) -> Shape {
        Shape { pieces: vec![(Transform::IDENTITY, piece)] }
    }

    /// The convex pieces and their placements in the shape frame.
    pub fn pieces(&self) -> &[(Transform, ConvexShape)] {
        &self.pieces
    }

    /// Mass properties at `density` (kg/m³), in the shape frame. Overlapping compound
    /// pieces are counted twice.
    pub fn mass_properties(&self, density: f64) -> MassProperties {
        let parts: Vec<_> = self
            .pieces
            .iter()
            .map(|(t, p)| p.unit_mass().transformed(&Mat3::from_quat(t.rotation), t.translation))
            .collect();
        MassProperties::combine(&parts).with_density(density)
    }

    /// This shape scaled by `s` along the axes of its frame (anisotropic scaling). Pieces
    /// that stay primitives under the scaling are scaled exactly (uniform scaling; boxes
    /// whose axes are the frame's; cylinders and capsules along z scaled equally in x
    /// and y); the others become convex hulls of their scaled sample points.
    pub fn scaled(&self, s: Vec3) -> Result<Shape> {
        for (name, v) in [("x", s.x), ("y", s.y), ("z", s.z)] {
            positive(&format!("scale {name}"), v)?;
        }
        let uniform = s.x == s.y && s.y == s.z;
        let mut pieces = Vec::with_capacity(self.pieces.len());
        for (t, p) in &self.pieces {
            let axis_aligned = t.rotation == Quat::IDENTITY;
            let moved = Transform::from_translation(t.translation.mul_elem(s));
            let exact = match p {
                ConvexShape::Sphere { radius } if uniform => {
                    Some(ConvexShape::Sphere { radius: radius * s.x })
                }
                ConvexShape::Cuboid { half_extents } if axis_aligned => {
                    Some(ConvexShape::Cuboid { half_extents: half_extents.mul_elem(s) })
                }
                ConvexShape::Capsule { radius, half_length } if uniform => {
                    Some(ConvexShape::Capsule { radius: radius * s.x, half_length: half_length * s.z })
                }
                ConvexShape::Cylinder { radius, half_height } if uniform || (axis_aligned && s.x == s.y) => {
                    Some(ConvexShape::Cylinder { radius: radius * s.x, half_height: half_height * s.z })
                }
                _ => None,
            };
            match exact {
                Some(e) if axis_aligned => pieces.push((moved, e)),
                Some(e) => pieces.push((Transform::new(t.rotation, t.translation.mul_elem(s)), e)),
                None => {
                    let pts: Vec<Vec3> =
                        p.sample_points()?.into_iter().map(|v| t.apply_point(v).mul_elem(s)).collect();
                    let hull = Shape::convex_hull(&pts)?;
                    pieces.extend(hull.pieces);
                }
            }
        }
        Ok(Shape { pieces })
    }

    /// The bounding box of the shape placed at `pose`.
    pub fn aabb(&self, pose: &Transform) -> Aabb {
        self.pieces.iter().fold(Aabb::EMPTY, |b, (t, p)| b.union(p.aabb(&(*pose * *t))))
    }

    /// The largest distance from the shape-frame origin to a point of the shape.
    pub fn bounding_radius(&self) -> f64 {
        self.pieces.iter().map(|(t, p)| t.translation.length() + p.bounding_radius()).fold(0.0, f64::max)
    }
}
