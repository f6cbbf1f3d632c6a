//! Property tests: GJK distances against brute force over convex vertex sets, EPA depth of
//! known overlaps, random drops that must come to rest inside the bin, determinism.

use pileseg::geom::{convex_hull, Quat, Transform, TriMesh, Vec3};
use pileseg::sim::drop::bench_objects;
use pileseg::sim::epa::epa;
use pileseg::sim::gjk::{gjk, GjkResult};
use pileseg::sim::{run_drop, ConvexShape, DropScenario, Shape, SupportMap};
use proptest::prelude::*;

struct Posed<'a>(&'a ConvexShape, Transform);
impl SupportMap for Posed<'_> {
    fn support(&self, d: Vec3) -> Vec3 {
        self.1.apply_point(self.0.support(self.1.rotation.conjugate().rotate(d)))
    }
}

fn closest_on_segment(p: Vec3, a: Vec3, b: Vec3) -> Vec3 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
    a + ab * t
}

/// Distance from p to a triangle: the plane projection if inside, else the nearest edge.
fn point_triangle(p: Vec3, [a, b, c]: [Vec3; 3]) -> f64 {
    let n = (b - a).cross(c - a).normalized();
    let q = p - n * (p - a).dot(n);
    let inside = [(a, b), (b, c), (c, a)].iter().all(|&(u, v)| (v - u).cross(q - u).dot(n) >= 0.0);
    if inside {
        return (p - q).length();
    }
    [(a, b), (b, c), (c, a)]
        .iter()
        .map(|&(u, v)| (p - closest_on_segment(p, u, v)).length())
        .fold(f64::INFINITY, f64::min)
}

/// Segment–segment distance by dense sampling refined with point–segment projections.
fn segment_segment(a0: Vec3, a1: Vec3, b0: Vec3, b1: Vec3) -> f64 {
    let mut best = f64::INFINITY;
    for i in 0..=64 {
        let p = a0.lerp(a1, i as f64 / 64.0);
        let q = closest_on_segment(p, b0, b1);
        let p2 = closest_on_segment(q, a0, a1);
        best = best.min((p2 - closest_on_segment(p2, b0, b1)).length());
    }
    best
}

/// Brute-force distance between two disjoint convex polyhedra.
fn brute_distance(a: &TriMesh, b: &TriMesh) -> f64 {
    let mut best = f64::INFINITY;
    for t in 0..b.triangles.len() {
        for &v in &a.vertices {
            best = best.min(point_triangle(v, b.triangle(t)));
        }
    }
    for t in 0..a.triangles.len() {
        for &v in &b.vertices {
            best = best.min(point_triangle(v, a.triangle(t)));
        }
    }
    let edges = |m: &TriMesh| -> Vec<(Vec3, Vec3)> {
        m.triangles
            .iter()
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .filter(|(i, j)| i < j)
            .map(|(i, j)| (m.vertices[i as usize], m.vertices[j as usize]))
            .collect()
    };
    for (a0, a1) in edges(a) {
        for &(b0, b1) in &edges(b) {
            best = best.min(segment_segment(a0, a1, b0, b1));
        }
    }
    best
}

fn cloud() -> impl Strategy<Value = Vec<Vec3>> {
    prop::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), 6..14)
        .prop_map(|v| v.into_iter().map(|(x, y, z)| Vec3::new(x, y, z) * 0.03).collect())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn gjk_distance_equals_brute_force(pa in cloud(), pb in cloud(), u in (0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), gap in 0.0f64..0.05, dir in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0)) {
        let (Ok(ha), Ok(hb)) = (convex_hull(&pa), convex_hull(&pb)) else { return Ok(()) };
        let d = Vec3::new(dir.0, dir.1, dir.2);
        prop_assume!(d.length() > 0.1);
        let shape_a = Shape::convex_hull(&pa).unwrap();
        let shape_b = Shape::convex_hull(&pb).unwrap();
        let pose = Transform::new(Quat::from_uniform(u.0, u.1, u.2), d.normalized() * (0.11 + gap));
        let mesh_b = hb.transformed(&pose);
        let expected = brute_distance(&ha, &mesh_b);
        prop_assume!(expected > 1e-4);
        let a = &shape_a.pieces()[0].1;
        let b = Posed(&shape_b.pieces()[0].1, pose);
        match gjk(a, &b, Vec3::X, 1e-9) {
            GjkResult::Separated { distance, point_a, point_b } => {
                prop_assert!((distance - expected).abs() < 1e-6, "gjk {} brute {}", distance, expected);
                prop_assert!(((point_a - point_b).length() - distance).abs() < 1e-9);
            }
            GjkResult::Overlapping(_) => prop_assert!(false, "reported overlap at distance {}", expected),
        }
    }

    #[test]
    fn epa_depth_of_overlapping_boxes_is_the_smallest_overlap(h in (0.02f64..0.06, 0.02f64..0.06, 0.02f64..0.06), depth in 0.0005f64..0.01, axis in 0usize..3) {
        let half = Vec3::new(h.0, h.1, h.2);
        let a = ConvexShape::Cuboid { half_extents: half };
        let b_shape = ConvexShape::Cuboid { half_extents: Vec3::splat(0.2) };
        let mut c = Vec3::ZERO;
        match axis { 0 => c.x = half.x + 0.2 - depth, 1 => c.y = half.y + 0.2 - depth, _ => c.z = half.z + 0.2 - depth }
        let b = Posed(&b_shape, Transform::from_translation(c));
        let GjkResult::Overlapping(simplex) = gjk(&a, &b, Vec3::X, 1e-9) else { return Err(TestCaseError::fail("no overlap")) };
        let p = epa(&a, &b, &simplex, 1e-9).unwrap();
        prop_assert!((p.depth - depth).abs() < 1e-7, "epa {} expected {}", p.depth, depth);
        prop_assert!((p.normal - c.normalized()).length() < 1e-6);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(6))]

    #[test]
    fn random_small_drops_rest_inside_the_bin_without_interpenetration(seed in 0u64..1000) {
        let objects = bench_objects(6, seed).unwrap();
        let out = run_drop(&objects, &DropScenario::default(), seed).unwrap();
        prop_assert!(out.stats.rest_reached, "no rest: {:?}", out.stats);
        prop_assert!(out.stats.max_penetration < 1e-3, "penetration {} m", out.stats.max_penetration);
        prop_assert_eq!(out.stats.bodies_outside, 0);
        for b in &out.bodies {
            prop_assert!(b.inside_bin && b.resting);
        }
        // With one more second every island falls asleep.
        let longer = DropScenario { rest_steps: 240, ..DropScenario::default() };
        let out = run_drop(&objects, &longer, seed).unwrap();
        prop_assert!(out.bodies.iter().all(|b| b.sleeping), "awake bodies: {:?}", out.bodies.iter().filter(|b| !b.sleeping).count());
    }
}

#[test]
fn same_seed_gives_bit_identical_poses() {
    let objects = bench_objects(6, 3).unwrap();
    let a = run_drop(&objects, &DropScenario::default(), 3).unwrap();
    let b = run_drop(&objects, &DropScenario::default(), 3).unwrap();
    assert_eq!(a.state_hash, b.state_hash);
    assert_eq!(a.bodies, b.bodies);
    let c = run_drop(&objects, &DropScenario::default(), 4).unwrap();
    assert_ne!(a.state_hash, c.state_hash);
}

#[test]
fn compound_l_bracket_rests_on_the_floor() {
    // Two boxes forming an L: its mass centre is off both parts; it must come to rest.
    let leg = Shape::cuboid(Vec3::new(0.04, 0.01, 0.01)).unwrap();
    let l = Shape::compound(vec![
        (Transform::IDENTITY, leg.clone()),
        (
            Transform::new(
                Quat::from_axis_angle(Vec3::Y, std::f64::consts::FRAC_PI_2),
                Vec3::new(0.03, 0.0, 0.03),
            ),
            leg,
        ),
    ])
    .unwrap();
    let mp = l.mass_properties(1.0);
    assert!((mp.mass - 2.0 * 0.08 * 0.02 * 0.02).abs() < 1e-12);
    let objects = vec![
        pileseg::sim::DropObject {
            shape: std::sync::Arc::new(l),
            density: 800.0,
            friction: 0.5,
            restitution: 0.1
        };
        3
    ];
    let out = run_drop(&objects, &DropScenario::default(), 9).unwrap();
    assert!(
        out.stats.rest_reached && out.stats.max_penetration < 1e-3 && out.stats.bodies_outside == 0,
        "{:?}",
        out.stats
    );
}

#[test]
fn bad_inputs_are_errors() {
    assert!(Shape::sphere(-1.0).is_err());
    assert!(Shape::cuboid(Vec3::new(1.0, 0.0, 1.0)).is_err());
    assert!(Shape::compound(vec![]).is_err());
    assert!(Shape::convex_hull(&[Vec3::ZERO, Vec3::X, Vec3::Y]).is_err());
    assert!(run_drop(&[], &DropScenario::default(), 0).is_err());
    let mut bad = DropScenario::default();
    bad.params.dt = 0.0;
    assert!(run_drop(&bench_objects(1, 0).unwrap(), &bad, 0).is_err());
}

#[test]
#[ignore = "long: the 30-object benchmark scene, several seeds (run with --ignored)"]
fn thirty_object_drops_rest_inside_the_bin() {
    for seed in [12345, 1, 2, 3] {
        let out = run_drop(&bench_objects(30, seed).unwrap(), &DropScenario::default(), seed).unwrap();
        assert!(out.stats.rest_reached && out.stats.bodies_outside == 0, "seed {seed}: {:?}", out.stats);
        assert!(out.stats.max_penetration < 5e-4, "seed {seed}: {:?}", out.stats);
    }
}
