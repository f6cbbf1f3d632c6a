//! Stereo benchmarks (ids as in DESIGN.md): ray tracing and rendering on the scene of
//! `benches/README.md` ("Ray-tracing scene"), and semi-global matching.

use criterion::{criterion_group, criterion_main, Criterion};

/// The benchmark ids of DESIGN.md (group `bvh`, `render`, `sgm`), named in one place.
mod ids {
    pub const BVH_BUILD: &str = "build_scene30";
    pub const PRIMARY: &str = "primary_640x480";
    pub const STEREO_PAIR: &str = "stereo_pair_640x480";
    pub const SGM: &str = "640x480_d128";
}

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
