//! The ray-tracing benchmark scene of `benches/README.md` ("Ray-tracing scene"; ids
//! `bvh/build_scene30`, `render/primary_640x480`, `render/stereo_pair_640x480`), shared by
//! the benches, the example and the tests so they all measure the same work.

use super::camera::{looking_down, Camera, Intrinsics, StereoRig};
use super::scene::{ground_plane, Scene};
use crate::geom::{convex_hull, icosphere, Quat, Transform, Vec3};
use crate::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::sync::Arc;

/// 30 meshes alternating between icospheres subdivided 4 times (5,120 triangles) scaled
/// to ellipsoids with radii U(2, 4) cm, and convex hulls of 1,000–2,500 random points on
/// an ellipsoid with radii U(2.5, 4) cm; random orientations; centres uniform in
/// x ∈ [−0.25, 0.25], y ∈ [−0.2, 0.2], z ∈ [0, 0.15]; a 2 m floor quad at z = 0 (label 0).
/// Object `i` has label `i + 1` and albedo U(0.3, 0.9).
pub fn bench_scene30(seed: u64) -> Result<Scene> {
    let mut rng = StdRng::seed_from_u64(seed);
    let sphere = Arc::new(icosphere(1.0, 4)?);
    let mut scene = Scene::new();
    for i in 0..30u16 {
        let (mesh, scale) = if i % 2 == 0 {
            let radii = Vec3::new(
                rng.random_range(0.02..0.04),
                rng.random_range(0.02..0.04),
                rng.random_range(0.02..0.04),
            );
            (sphere.clone(), radii)
        } else {
            let n = rng.random_range(1000..=2500);
            let radii = Vec3::new(
                rng.random_range(0.025..0.04),
                rng.random_range(0.025..0.04),
                rng.random_range(0.025..0.04),
            );
            let points: Vec<Vec3> = (0..n)
                .map(|_| {
                    let q = Quat::from_uniform(rng.random(), rng.random(), rng.random());
                    q.rotate(Vec3::Z).mul_elem(radii)
                })
                .collect();
            (Arc::new(convex_hull(&points)?), Vec3::splat(1.0))
        };
        let rotation = Quat::from_uniform(rng.random(), rng.random(), rng.random());
        let centre = Vec3::new(
            rng.random_range(-0.25..0.25),
            rng.random_range(-0.2..0.2),
            rng.random_range(0.0..0.15),
        );
        let albedo = rng.random_range(0.3..0.9);
        scene.add(mesh, Transform::new(rotation, centre), scale, i + 1, albedo);
    }
    scene.add(Arc::new(ground_plane(2.0, 0.0)), Transform::IDENTITY, Vec3::splat(1.0), 0, 0.5);
    Ok(scene)
}

/// The benchmark camera: `width × height` pixels, pinhole at (0, 0, 1) looking straight
/// down, focal length `width / 0.6` pixels.
pub fn bench_camera(width: usize, height: usize) -> Camera {
    Camera {
        intrinsics: Intrinsics::centred(width, height, width as f64 / 0.6),
        pose: Transform::new(looking_down(), Vec3::new(0.0, 0.0, 1.0)),
    }
}

/// The benchmark rig: the bench camera as the left camera, 10 cm baseline, the projector
/// midway (at (0.05, 0, 1)).
pub fn bench_rig(width: usize, height: usize) -> StereoRig {
    let camera = bench_camera(width, height);
    StereoRig::looking_down_at(camera.intrinsics, 0.1, camera.pose.translation)
}
