//! Data benchmark (id as in DESIGN.md): `generate/scene_640x480`, one complete
//! multi-object scene of 30 objects at 640×480: drawing the objects, the drop simulation
//! to rest, the stereo render, SGM, the unoccluded renders and the labels. After the
//! measurement, the median of each stage over the same seeds is printed.

use criterion::{criterion_group, criterion_main, Criterion};
use pileseg::data::{GeneratorConfig, SceneGenerator, StageTimes};
use std::cell::RefCell;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn generate(c: &mut Criterion) {
    let config = GeneratorConfig { objects: [30, 30], ..GeneratorConfig::default() };
    let generator = SceneGenerator::new(&config).expect("default config is valid");
    let times: RefCell<Vec<StageTimes>> = RefCell::new(Vec::new());
    let mut group = c.benchmark_group("generate");
    group.sample_size(10);
    let mut seed = 0u64;
    group.bench_function("scene_640x480", |b| {
        b.iter(|| {
            // The same few piles in turn, so every sample does comparable work.
            seed = (seed + 1) % 5;
            let (scene, t) = generator.generate(seed).expect("scene");
            times.borrow_mut().push(t);
            scene
        })
    });
    group.finish();
    let t = times.into_inner();
    let stage = |f: fn(&StageTimes) -> f64| median(t.iter().map(f).collect());
    println!(
        "generate/scene_640x480 stage medians over {} scenes: drop {:.3} s ({} steps), render {:.3} s, sgm {:.3} s, labels {:.3} s",
        t.len(),
        stage(|s| s.drop_s),
        median(t.iter().map(|s| s.drop_steps as f64).collect()),
        stage(|s| s.render_s),
        stage(|s| s.sgm_s),
        stage(|s| s.labels_s)
    );
}

criterion_group!(benches, generate);
criterion_main!(benches);
