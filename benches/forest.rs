//! Structured edge forest benchmark: `forest/detect_640x480`, the contour map of one
//! default 640×480 multi-object scene with the shipped forest (assets/edge_forest.safetensors,
//! 4 trees, sharpening 2, stride 2), and `forest/channels_640x480`, its 11 channels alone.

use criterion::{criterion_group, criterion_main, Criterion};
use pileseg::data::{GeneratorConfig, SceneGenerator};
use pileseg::forest::{channels, ForestOptions, StructuredForest};

fn forest(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/edge_forest.safetensors");
    let forest = StructuredForest::load(path)
        .expect("the shipped forest (in the repository, not in the published crate)");
    let generator = SceneGenerator::new(&GeneratorConfig::default()).expect("default config");
    let (scene, _) = generator.generate(3).expect("scene");
    let depth = scene.depth_m();
    assert_eq!(depth.size(), (640, 480));
    let mut group = c.benchmark_group("forest");
    group.sample_size(20);
    group.bench_function("detect_640x480", |b| b.iter(|| forest.detect(&depth).expect("detect")));
    let filled = channels::fill_invalid(&depth.data, 640);
    let opts = ForestOptions::default();
    group.bench_function("channels_640x480", |b| b.iter(|| channels::compute(&filled, 640, 480, &opts)));
    group.finish();
}

criterion_group!(benches, forest);
criterion_main!(benches);
