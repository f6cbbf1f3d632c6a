//! Stereo benchmarks (ids as in DESIGN.md): ray tracing and rendering on the scene of
//! `bench-scenes.md`, and semi-global matching.

use criterion::{criterion_group, criterion_main, Criterion};

#[path = "stereo/render.rs"]
mod render;
#[path = "stereo/sgm.rs"]
mod sgm;

fn all(c: &mut Criterion) {
    render::benches(c);
    sgm::benches(c);
}

criterion_group!(benches, all);
criterion_main!(benches);
