//! `bvh/build_scene30`, `render/primary_640x480`, `render/stereo_pair_640x480` on the scene
//! of `benches/README.md` ("Ray-tracing scene", seed 7). Throughput: triangles for the
//! build, primary rays for the primary pass, pixels of both images for the stereo pair.
//! Also, to compare: the two-level BVH (`bvh/build_scene30_two_level`,
//! `render/primary_640x480_two_level`) and single-ray tracing
//! (`render/primary_640x480_single_ray`).

use criterion::{black_box, Criterion, Throughput};
use pileseg::stereo::bench_scene::{bench_camera, bench_rig, bench_scene30};
use pileseg::stereo::bvh::TwoLevelBvh;
use pileseg::stereo::render::{cast_primary, cast_primary_single_ray, cast_primary_two_level};
use pileseg::stereo::{RenderSettings, Renderer};

/// Registers the three render benchmarks.
pub fn benches(c: &mut Criterion) {
    let scene = bench_scene30(7).expect("bench scene");
    let (width, height) = (640, 480);
    let mut group = c.benchmark_group("bvh");
    group.throughput(Throughput::Elements(scene.triangle_count() as u64));
    group.bench_function(super::ids::BVH_BUILD, |b| b.iter(|| black_box(scene.build_bvh().expect("bvh"))));
    group.bench_function("build_scene30_two_level", |b| {
        b.iter(|| black_box(TwoLevelBvh::build(&scene).expect("bvh")))
    });
    group.finish();

    let bvh = scene.build_bvh().expect("bvh");
    let camera = bench_camera(width, height);
    let mut group = c.benchmark_group("render");
    group.throughput(Throughput::Elements((width * height) as u64));
    group.bench_function(super::ids::PRIMARY, |b| b.iter(|| black_box(cast_primary(&bvh, &camera))));
    let two = TwoLevelBvh::build(&scene).expect("bvh");
    group.bench_function("primary_640x480_two_level", |b| {
        b.iter(|| black_box(cast_primary_two_level(&two, &camera)))
    });
    group.bench_function("primary_640x480_single_ray", |b| {
        b.iter(|| black_box(cast_primary_single_ray(&bvh, &camera)))
    });

    let rig = bench_rig(width, height);
    let settings = RenderSettings::default();
    let renderer = Renderer::new(&scene, &rig, &settings).expect("renderer");
    group.throughput(Throughput::Elements((2 * width * height) as u64));
    group.bench_function(super::ids::STEREO_PAIR, |b| b.iter(|| black_box(renderer.render_stereo())));
    group.finish();
}
