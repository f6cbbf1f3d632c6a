//! Shapes and narrow-phase fast paths against independent references: mass properties
//! against meshes, scaling, and every fast path against the general GJK/EPA path.

use pileseg::geom::{capsule, cylinder, mesh_mass_properties, Quat, Transform, Vec3};
use pileseg::sim::clip::ContactSet;
use pileseg::sim::collide::{against_box_face, collide, Scratch};
use pileseg::sim::epa::epa;
use pileseg::sim::gjk::{gjk, GjkResult};
use pileseg::sim::{ConvexShape, Shape, SupportMap};
use proptest::prelude::*;

struct Posed<'a>(&'a ConvexShape, Transform);
impl SupportMap for Posed<'_> {
    fn support(&self, d: Vec3) -> Vec3 {
        self.1.apply_point(self.0.support(self.1.rotation.conjugate().rotate(d)))
    }
}

/// Signed distance by GJK, or minus the EPA depth: the reference for the fast paths.
fn signed_distance(a: &ConvexShape, pa: Transform, b: &ConvexShape, pb: Transform) -> f64 {
    let (sa, sb) = (Posed(a, pa), Posed(b, pb));
    match gjk(&sa, &sb, Vec3::X, 1e-10) {
        GjkResult::Separated { distance, .. } => distance,
        GjkResult::Overlapping(s) => -epa(&sa, &sb, &s, 1e-10).unwrap().depth,
    }
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs()
}

#[test]
fn primitive_mass_properties_match_fine_meshes() {
    let cyl = Shape::cylinder(0.03, 0.05).unwrap().mass_properties(1.0);
    let mesh = mesh_mass_properties(&cylinder(0.03, 0.05, 512).unwrap()).unwrap();
    assert!(rel_close(cyl.mass, mesh.mass, 1e-4));
    assert!(rel_close(cyl.inertia.m[0][0], mesh.inertia.m[0][0], 1e-3));
    assert!(rel_close(cyl.inertia.m[2][2], mesh.inertia.m[2][2], 1e-3));
    let cap = Shape::capsule(0.02, 0.04).unwrap().mass_properties(1.0);
    let mesh = mesh_mass_properties(&capsule(0.02, 0.04, 256, 64).unwrap()).unwrap();
    assert!(rel_close(cap.mass, mesh.mass, 1e-3));
    assert!(rel_close(cap.inertia.m[0][0], mesh.inertia.m[0][0], 2e-3));
    assert!(rel_close(cap.inertia.m[2][2], mesh.inertia.m[2][2], 2e-3));
}

#[test]
fn scaling_keeps_primitives_exact_and_hulls_volume_true() {
    let s = Vec3::new(1.5, 0.5, 2.0);
    let b = Shape::cuboid(Vec3::new(0.01, 0.02, 0.03)).unwrap().scaled(s).unwrap();
    assert!(
        matches!(b.pieces()[0].1, ConvexShape::Cuboid { half_extents } if (half_extents - Vec3::new(0.015, 0.01, 0.06)).length() < 1e-15)
    );
    // A rotated box under anisotropic scaling is a parallelepiped: volume scales by sx·sy·sz.
    let tilted = Shape::compound(vec![(
        Transform::new(Quat::from_uniform(0.3, 0.2, 0.7), Vec3::ZERO),
        Shape::cuboid(Vec3::splat(0.01)).unwrap(),
    )])
    .unwrap();
    let v = tilted.scaled(s).unwrap().mass_properties(1.0).mass;
    assert!(rel_close(v, 8e-6 * s.x * s.y * s.z, 1e-9), "volume {v}");
    assert!(Shape::sphere(0.01).unwrap().scaled(Vec3::new(1.0, 0.0, 1.0)).is_err());
}

fn pose() -> impl Strategy<Value = Transform> {
    ((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), (-0.1f64..0.1, -0.1f64..0.1, -0.1f64..0.1))
        .prop_map(|(u, t)| Transform::new(Quat::from_uniform(u.0, u.1, u.2), Vec3::new(t.0, t.1, t.2)))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn sphere_box_fast_path_matches_gjk_epa(r in 0.01f64..0.05, h in (0.01f64..0.05, 0.01f64..0.05, 0.01f64..0.05), pa in pose(), pb in pose()) {
        let sphere = ConvexShape::Sphere { radius: r };
        let cube = ConvexShape::Cuboid { half_extents: Vec3::new(h.0, h.1, h.2) };
        let reference = signed_distance(&sphere, pa, &cube, pb);
        prop_assume!(reference > -r * 0.9); // deep inside, EPA and the face rule may pick other faces
        let mut set = ContactSet::default();
        let hit = collide(&sphere, &pa, &cube, &pb, 1.0, &mut Scratch::default(), &mut set);
        prop_assert!(hit);
        prop_assert!((set.points[0].separation - reference).abs() < 1e-7, "fast {} gjk {}", set.points[0].separation, reference);
    }

    #[test]
    fn static_face_fast_path_matches_gjk_epa(h in (0.01f64..0.04, 0.01f64..0.04, 0.01f64..0.04), u in (0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), x in -0.2f64..0.2, y in -0.2f64..0.2, z in 0.0f64..0.05) {
        let body = ConvexShape::Cuboid { half_extents: Vec3::new(h.0, h.1, h.2) };
        let slab = ConvexShape::Cuboid { half_extents: Vec3::new(0.3, 0.3, 0.01) };
        let slab_pose = Transform::from_translation(Vec3::new(0.0, 0.0, -0.01));
        let pa = Transform::new(Quat::from_uniform(u.0, u.1, u.2), Vec3::new(x, y, z));
        let reference = signed_distance(&body, pa, &slab, slab_pose);
        prop_assume!(reference < 0.005 && reference > -0.003);
        let mut set = ContactSet::default();
        let hit = against_box_face(&body, &pa, Vec3::new(0.3, 0.3, 0.01), &slab_pose, 0.01, &mut Scratch::default(), &mut set);
        prop_assert_eq!(hit, Some(true));
        let deepest = set.points.iter().map(|p| p.separation).fold(f64::INFINITY, f64::min);
        prop_assert!((deepest - reference).abs() < 1e-7, "fast {} gjk {}", deepest, reference);
        prop_assert!((set.normal - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-12);
    }

    #[test]
    fn general_manifold_deepest_point_matches_epa(u in (0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), dir in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), off in -0.004f64..0.0, h in (0.01f64..0.04, 0.01f64..0.04, 0.01f64..0.04)) {
        let a = ConvexShape::Cylinder { radius: 0.03, half_height: 0.02 };
        let b = ConvexShape::Cuboid { half_extents: Vec3::new(h.0, h.1, h.2) };
        let d = Vec3::new(dir.0, dir.1, dir.2);
        prop_assume!(d.length() > 0.2);
        let d = d.normalized();
        let rot = Quat::from_uniform(u.0, u.1, u.2);
        let reach_b = Posed(&b, Transform::new(rot, Vec3::ZERO)).support(-d).dot(-d);
        let pb = Transform::new(rot, d * (a.support(d).dot(d) + reach_b + off));
        let reference = signed_distance(&a, Transform::IDENTITY, &b, pb);
        prop_assume!(reference < 0.0);
        let mut set = ContactSet::default();
        prop_assert!(collide(&a, &Transform::IDENTITY, &b, &pb, 0.002, &mut Scratch::default(), &mut set));
        let deepest = set.points.iter().map(|p| p.separation).fold(f64::INFINITY, f64::min);
        // Clipped points lie on the features: never deeper than the true penetration.
        prop_assert!(deepest >= reference - 1e-6, "manifold {} epa {}", deepest, reference);
        // …and not much shallower (the cylinder rim is sampled as a polygon).
        prop_assert!(deepest <= reference + 2e-4, "manifold {} epa {}", deepest, reference);
        prop_assert!(set.points.len() <= 4);
    }
}
