//! Renders a pile in the bin with the default sensor and writes `left.png`, `right.png`,
//! `depth.png` (colourized exact depth) and `labels.png` (colourized instance labels).
//!
//! `cargo run --release --example 05_render -- [OUT_DIR] [SEED] [N_OBJECTS]` (defaults `.`, 1,
//! 25). Without the simulation, objects are stacked on the floor by their bounding boxes.

use pileseg::geom::{
    capsule, convex_hull, cuboid, cylinder, ellipsoid, Aabb, Quat, Transform, TriMesh, Vec3,
};
use pileseg::stereo::{BinGeometry, RenderSettings, Renderer, Scene, StereoRig};
use pileseg::{Error, Result};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

fn random_mesh(rng: &mut StdRng, kind: usize) -> Result<TriMesh> {
    let mut u = |a: f64, b: f64| rng.random_range(a..b);
    match kind % 5 {
        0 => cuboid(Vec3::new(u(0.015, 0.04), u(0.015, 0.04), u(0.015, 0.04))),
        1 => cylinder(u(0.02, 0.04), u(0.02, 0.05), 48),
        2 => ellipsoid(Vec3::new(u(0.02, 0.04), u(0.02, 0.04), u(0.02, 0.04)), 4),
        3 => capsule(u(0.012, 0.025), u(0.01, 0.04), 32, 8),
        _ => {
            let points: Vec<Vec3> =
                (0..40).map(|_| Vec3::new(u(-0.03, 0.03), u(-0.03, 0.03), u(-0.03, 0.03))).collect();
            convex_hull(&points)
        }
    }
}

/// Poses for the meshes: random orientation, random x, y inside the bin, lifted to rest on
/// the floor or on the bounding boxes of the objects already placed below.
fn stack(rng: &mut StdRng, meshes: &[Arc<TriMesh>], bin: &BinGeometry) -> Vec<Transform> {
    let mut placed: Vec<Aabb> = Vec::new();
    let mut poses = Vec::new();
    for mesh in meshes {
        let rotation = Quat::from_uniform(rng.random(), rng.random(), rng.random());
        let local = mesh.transformed(&Transform::new(rotation, Vec3::ZERO)).aabb();
        let half = local.extent() * 0.5;
        let [ix, iy] = bin.inner_size_m;
        let x = rng.random_range(-ix / 2.0 + half.x..ix / 2.0 - half.x);
        let y = rng.random_range(-iy / 2.0 + half.y..iy / 2.0 - half.y);
        let footprint =
            Aabb::new(Vec3::new(x - half.x, y - half.y, -1.0), Vec3::new(x + half.x, y + half.y, 1.0));
        let base = placed.iter().filter(|b| b.overlaps(&footprint)).map(|b| b.max.z).fold(0.0, f64::max);
        let centre = Vec3::new(x - local.center().x, y - local.center().y, base - local.min.z);
        let pose = Transform::new(rotation, centre);
        placed.push(mesh.transformed(&pose).aabb());
        poses.push(pose);
    }
    poses
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = PathBuf::from(args.first().map_or(".", String::as_str));
    let number = |i: usize, default: u64| -> Result<u64> {
        args.get(i).map_or(Ok(default), |s| {
            s.parse().map_err(|_| Error::invalid("argument", format!("not an integer: {s}")))
        })
    };
    let (seed, count) = (number(1, 1)?, number(2, 25)? as usize);
    let mut rng = StdRng::seed_from_u64(seed);
    let bin = BinGeometry::default();
    let meshes: Vec<Arc<TriMesh>> =
        (0..count).map(|i| random_mesh(&mut rng, i).map(Arc::new)).collect::<Result<_>>()?;
    let poses = stack(&mut rng, &meshes, &bin);
    let mut scene = Scene::new();
    scene.add_bin(&bin)?;
    for (i, (mesh, pose)) in meshes.iter().zip(poses).enumerate() {
        let albedo = rng.random_range(0.35..0.9);
        scene.add(mesh.clone(), pose, Vec3::splat(1.0), i as u16 + 1, albedo);
    }
    let rig = StereoRig::default();
    let settings = RenderSettings { samples_per_pixel: 4, seed, ..RenderSettings::default() };
    let start = Instant::now();
    let renderer = Renderer::new(&scene, &rig, &settings)?;
    let built = start.elapsed();
    let render = renderer.render_stereo();
    let rendered = start.elapsed() - built;
    pileseg::io::write_gray8(out.join("left.png"), &render.left)?;
    pileseg::io::write_gray8(out.join("right.png"), &render.right)?;
    pileseg::io::write_rgb8(out.join("depth.png"), &pileseg::colour::depth_colours(&render.depth_m))?;
    pileseg::io::write_rgb8(out.join("labels.png"), &pileseg::colour::label_colours(&render.labels))?;
    println!(
        "{count} objects, {} triangles: BVH and pattern {:.1} ms, stereo pair at {} spp {:.1} ms -> {}",
        scene.triangle_count(),
        built.as_secs_f64() * 1e3,
        settings.samples_per_pixel,
        rendered.as_secs_f64() * 1e3,
        out.display()
    );
    Ok(())
}
