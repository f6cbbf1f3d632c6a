//! Click latency of the shipped weights (`assets/fcn_dol.safetensors`, so whatever
//! architecture ships is what is measured): `model/segment_320x240` and
//! `model/segment_640x480` (one click on a depth map of that size, buffers warm, the mask
//! cut included; at 640×480 the default samples four sub-pixel phases, `model::Phases`),
//! `model/segment_640x480_phases1` (`--phases 1`) and `model/segment_320x240_views4`
//! (`--views 4`).

use criterion::{criterion_group, criterion_main, Criterion};
use pileseg::model::synthetic::box_pile;
use pileseg::model::{FcnDol, Phases, Segmenter};

fn bench_segment(c: &mut Criterion) {
    let mut group = c.benchmark_group("model");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/fcn_dol.safetensors");
    let model = FcnDol::load(path).expect("the shipped weights load");
    for (w, h) in [(320, 240), (640, 480)] {
        let (depth, _, _) = box_pile(w, h, 12, 7);
        let mut seg = Segmenter::new(model.clone());
        let x = (w / 2..w).find(|&x| *depth.get(x, h / 2) > 0.0).expect("a valid pixel");
        let click = (x, h / 2);
        seg.segment(&depth, click).expect("valid click");
        let mut mask = pileseg::Raster::filled(w, h, 0u8);
        group.bench_function(format!("segment_{w}x{h}"), |b| {
            b.iter(|| seg.segment_into(&depth, click, &mut mask).expect("valid click"));
        });
        if w == 640 {
            // One phase: the plain nearest-neighbour resize to the working size.
            seg.set_phases(Phases::One);
            group.bench_function(format!("segment_{w}x{h}_phases1"), |b| {
                b.iter(|| seg.segment_into(&depth, click, &mut mask).expect("valid click"));
            });
        }
        if w == 320 {
            // Test-time averaging over 4 mirror images (`--views 4`), one batch.
            seg.set_views(4).expect("4 views");
            group.bench_function(format!("segment_{w}x{h}_views4"), |b| {
                b.iter(|| seg.segment_into(&depth, click, &mut mask).expect("valid click"));
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_segment);
criterion_main!(benches);
