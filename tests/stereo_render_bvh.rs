//! The BVH against brute force: closest hits (distance, triangle, instance) and occlusion
//! on random meshes and random rays, plus the scene's instancing.

use pileseg::geom::{convex_hull, icosphere, Quat, Transform, Vec3};
use pileseg::stereo::bvh::{Bvh, Ray, RayPacket, Vec3f, LANES};
use pileseg::stereo::Scene;
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::sync::Arc;

/// A random triangle soup: `n` triangles, some of them large, some slivers, in a unit box.
fn soup(rng: &mut StdRng, n: usize) -> (Vec<[Vec3f; 3]>, Vec<(u32, u32)>) {
    let mut p = || {
        Vec3f::new(
            rng.random::<f32>() * 2.0 - 1.0,
            rng.random::<f32>() * 2.0 - 1.0,
            rng.random::<f32>() * 2.0 - 1.0,
        )
    };
    let tris: Vec<[Vec3f; 3]> = (0..n)
        .map(|_| {
            let a = p();
            let size = if p().0[0] > 0.6 { 1.0 } else { 0.15 };
            [a, a + p() * size, a + p() * size]
        })
        .collect();
    let ids = (0..n as u32).map(|i| (i % 5, i)).collect();
    (tris, ids)
}

fn random_ray(rng: &mut StdRng) -> Ray {
    let o = Vec3::new(rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5));
    let target =
        Vec3::new(rng.random_range(-0.8..0.8), rng.random_range(-0.8..0.8), rng.random_range(-0.8..0.8));
    let mut ray = Ray::new(o, (target - o).normalized());
    if rng.random::<f64>() < 0.3 {
        ray.t_max = rng.random_range(0.1..2.0);
    }
    ray
}

fn check_against_brute_force(bvh: &Bvh, ray: &Ray) {
    let fast = bvh.intersect(ray);
    let slow = bvh.intersect_brute_force(ray);
    match (fast, slow) {
        (None, None) => {}
        (Some(f), Some(s)) => {
            assert_eq!(f.t, s.t, "distance for {ray:?}");
            // Ties (a shared edge) may pick either triangle; otherwise the same one.
            if bvh.intersect(&Ray { t_max: f32::from_bits(f.t.to_bits() - 1), ..*ray }).is_none() {
                assert_eq!((f.instance, f.triangle), (s.instance, s.triangle));
            }
        }
        (f, s) => panic!("bvh {f:?} vs brute force {s:?} for {ray:?}"),
    }
    assert_eq!(bvh.occluded(ray), slow.is_some(), "occlusion for {ray:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn closest_hits_equal_brute_force_on_random_soups(seed in 0u64..1_000_000, n in 1usize..3000) {
        let mut rng = StdRng::seed_from_u64(seed);
        let (tris, ids) = soup(&mut rng, n);
        let bvh = Bvh::build(&tris, &ids);
        for _ in 0..200 {
            check_against_brute_force(&bvh, &random_ray(&mut rng));
        }
    }

    #[test]
    fn closest_hits_equal_brute_force_on_random_hull_scenes(seed in 0u64..1_000_000) {
        let mut rng = StdRng::seed_from_u64(seed);
        let sphere = Arc::new(icosphere(0.2, 2).unwrap());
        let mut scene = Scene::new();
        for i in 0..6 {
            let mesh = if i % 2 == 0 {
                sphere.clone()
            } else {
                let pts: Vec<Vec3> = (0..60).map(|_| Vec3::new(rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3))).collect();
                Arc::new(convex_hull(&pts).unwrap())
            };
            let pose = Transform::new(
                Quat::from_uniform(rng.random(), rng.random(), rng.random()),
                Vec3::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5)),
            );
            let scale = Vec3::new(rng.random_range(0.5..1.5), rng.random_range(0.5..1.5), rng.random_range(0.5..1.5));
            scene.add(mesh, pose, scale, i as u16 + 1, 0.5);
        }
        let bvh = scene.build_bvh().unwrap();
        prop_assert_eq!(bvh.triangle_count(), scene.triangle_count());
        for _ in 0..300 {
            check_against_brute_force(&bvh, &random_ray(&mut rng));
        }
    }
}

#[test]
fn instances_share_meshes_and_report_their_index() {
    let sphere = Arc::new(icosphere(0.1, 3).unwrap());
    let mut scene = Scene::new();
    scene.add(
        sphere.clone(),
        Transform::from_translation(Vec3::new(-0.5, 0.0, 0.0)),
        Vec3::splat(1.0),
        7,
        0.5,
    );
    scene.add(
        sphere.clone(),
        Transform::from_translation(Vec3::new(0.5, 0.0, 0.0)),
        Vec3::new(2.0, 1.0, 1.0),
        9,
        0.5,
    );
    assert_eq!(Arc::strong_count(&sphere), 3);
    let bvh = scene.build_bvh().unwrap();
    let hit = bvh.intersect(&Ray::new(Vec3::new(0.5, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0))).unwrap();
    assert_eq!(hit.instance, 1);
    assert!((hit.t - 0.9).abs() < 2e-3, "{}", hit.t);
    // The scaled instance is 0.2 wide along x: a ray at x = 0.5 + 0.15 still hits it.
    assert!(bvh.intersect(&Ray::new(Vec3::new(0.65, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0))).is_some());
    assert!(bvh.intersect(&Ray::new(Vec3::new(-0.35, 0.0, 1.0), Vec3::new(0.0, 0.0, -1.0))).is_none());
    let alone = scene.build_bvh_of(&[0]).unwrap();
    assert_eq!(alone.triangle_count(), sphere.triangles.len());
    assert!(scene.build_bvh_of(&[2]).is_err());
    let mut bad = scene.clone();
    bad.instances[0].albedo = 1.5;
    assert!(bad.build_bvh().is_err());
    assert!(Bvh::build(&[], &[]).intersect(&Ray::new(Vec3::ZERO, Vec3::Z)).is_none());
}

#[test]
fn axis_aligned_rays_inside_slabs_are_not_lost() {
    // Direction components of exactly zero, origins inside and outside the slabs.
    let tris = vec![[Vec3f::new(-1.0, -1.0, 0.0), Vec3f::new(1.0, -1.0, 0.0), Vec3f::new(0.0, 1.0, 0.0)]];
    let bvh = Bvh::build(&tris, &[(0, 0)]);
    for (o, d, expect) in [
        ([0.0, 0.0, 1.0], [0.0, 0.0, -1.0], true),
        ([0.2, -0.3, -2.0], [0.0, 0.0, 1.0], true),
        ([3.0, 0.0, 1.0], [0.0, 0.0, -1.0], false),
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], false),
    ] {
        let r = Ray { origin: Vec3f(o), direction: Vec3f(d), t_max: f32::INFINITY };
        assert_eq!(bvh.intersect(&r).is_some(), expect, "{r:?}");
        assert_eq!(bvh.occluded(&r), expect);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    #[test]
    fn packets_equal_single_rays(seed in 0u64..1_000_000, coherent in any::<bool>(), lanes in 1usize..=LANES) {
        let mut rng = StdRng::seed_from_u64(seed);
        let (tris, ids) = soup(&mut rng, 1500);
        let bvh = Bvh::build(&tris, &ids);
        for _ in 0..20 {
            let mut packet = RayPacket::default();
            let base = random_ray(&mut rng);
            for lane in 0..lanes {
                let ray = if coherent {
                    // A bundle from one origin, or shadow-like rays converging on a point.
                    let jitter = Vec3f::new(rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5) * 0.05;
                    Ray { direction: (base.direction + jitter).normalized(), ..base }
                } else {
                    random_ray(&mut rng)
                };
                packet.set(lane, &ray);
            }
            let hits = bvh.intersect_packet(&packet);
            let blocked = bvh.occluded_packet(&packet);
            for lane in 0..LANES {
                let single = if lane < lanes { bvh.intersect(&packet.ray(lane)) } else { None };
                prop_assert_eq!(hits[lane].map(|h| h.t), single.map(|h| h.t));
                prop_assert_eq!(blocked[lane], lane < lanes && bvh.occluded(&packet.ray(lane)));
            }
        }
    }
}

#[test]
fn the_bench_scene_is_as_specified_and_traces_like_brute_force() {
    let scene = pileseg::stereo::bench_scene::bench_scene30(7).unwrap();
    assert_eq!(scene.instances.len(), 31);
    for (i, inst) in scene.instances.iter().take(30).enumerate() {
        let n = inst.mesh.triangles.len();
        if i % 2 == 0 {
            assert_eq!(n, 5120);
        } else {
            assert!((1996..=4996).contains(&n), "hull {i}: {n} triangles");
        }
        assert_eq!(inst.label as usize, i + 1);
    }
    let bvh = scene.build_bvh().unwrap();
    let camera = pileseg::stereo::bench_scene::bench_camera(640, 480);
    let mut rng = StdRng::seed_from_u64(1);
    for _ in 0..300 {
        let (o, d) = camera.ray(rng.random_range(0.0..640.0), rng.random_range(0.0..480.0));
        let ray = Ray::new(o, d);
        let (fast, slow) = (bvh.intersect(&ray), bvh.intersect_brute_force(&ray));
        assert_eq!(fast.map(|h| h.t), slow.map(|h| h.t));
        assert!(fast.is_some(), "the floor catches every primary ray");
    }
}
