//! Click latency of the shipped weights (`assets/fcn_dol.safetensors`, so whatever
//! architecture ships is what is measured): `model/segment_320x240` and
//! `model/segment_640x480` (one click on a depth map of that size, buffers warm, the mask
//! cut included; at 640×480 the default samples four sub-pixel phases, `model::Phases`),
//! `model/segment_640x480_phases1` (`--phases 1`) and `model/segment_320x240_views4`
//! (`--views 4`), and `model/segment_320x240_clicks3`: a third click (two positive, one
//! negative) with the previous mask, through `Segmenter::segment_query` (a model of the
//! shipped architecture with corrective-click inputs if the shipped one has none).

use criterion::{criterion_group, criterion_main, Criterion};
use pileseg::model::synthetic::box_pile;
use pileseg::model::{ClickEncoding, FcnDol, Phases, Query, Segmenter};
use pileseg::Click;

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
            let corrective = match model.config().click {
                ClickEncoding::Clicks => model.clone(),
                _ => FcnDol::with_clicks(&model, 0.0).expect("a disk model"),
            };
            let mut seg = Segmenter::new(corrective);
            let first = [Click::positive(click.0, click.1)];
            let prev = seg.segment_query(&Query::new(&depth, &first)).expect("valid click").mask.clone();
            let clicks =
                [first[0], Click::negative(click.0 - 20, click.1), Click::positive(click.0 + 6, click.1 + 4)];
            let query = Query::new(&depth, &clicks).with_prev_mask(Some(&prev));
            seg.segment_query(&query).expect("valid clicks");
            group.bench_function(format!("segment_{w}x{h}_clicks3"), |b| {
                b.iter(|| seg.segment_query(&query).expect("valid clicks").mask.data.len());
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
