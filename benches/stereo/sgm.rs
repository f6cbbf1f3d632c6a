//! `sgm/640x480_d128`: semi-global matching (default parameters, 8 paths) of the pair the
//! renderer makes of the scene of `benches/README.md` ("Ray-tracing scene", seed 7) with
//! the bench rig, 128 disparities from 88 px (the exact disparities span about 107..130
//! px). Throughput: disparities evaluated, `W · H · D`.

use criterion::{black_box, Criterion, Throughput};
use pileseg::stereo::bench_scene::{bench_rig, bench_scene30};
use pileseg::stereo::sgm::{match_pair, SgmParams};
use pileseg::stereo::{RenderSettings, Renderer};

/// Registers the SGM benchmark.
pub fn benches(c: &mut Criterion) {
    let (width, height, num_disp) = (640, 480, 128);
    let scene = bench_scene30(7).expect("bench scene");
    let rig = bench_rig(width, height);
    let pair = Renderer::new(&scene, &rig, &RenderSettings::default()).expect("renderer").render_stereo();
    let params = SgmParams::with_range(88, num_disp);
    let mut group = c.benchmark_group("sgm");
    group.throughput(Throughput::Elements((width * height * num_disp) as u64));
    group.sample_size(20);
    group.bench_function(super::ids::SGM, |b| {
        b.iter(|| black_box(match_pair(&pair.left, &pair.right, &params).expect("match")))
    });
    group.finish();
}
