//! Speed of the contour benchmark: one 640×480 image at 99 thresholds (target: under 1 s
//! on 2 cores). The image is a synthetic pile (a Voronoi partition of 40 cells, GT contours
//! by the 3×3 rule and thinned) with a soft, slightly shifted and noisy contour map.

use criterion::{criterion_group, criterion_main, Criterion};
use pileseg::eval::{contour_counts, contours_from_labels, thin, ContourOptions};
use std::hint::black_box;

#[path = "../tests/eval_common/mod.rs"]
mod eval_common;

fn contours_640x480(c: &mut Criterion) {
    let labels = eval_common::voronoi_labels(640, 480, 40, 7);
    let gt = thin(&contours_from_labels(&labels));
    let prob = eval_common::soft_contour_map(&contours_from_labels(&labels), 1.5, 0.2, (1, 0), 8);
    let options = ContourOptions::default();
    let mut group = c.benchmark_group("eval");
    group.sample_size(10);
    group.bench_function("contours_640x480_t99", |b| {
        b.iter(|| contour_counts(black_box(&prob), std::slice::from_ref(&gt), &options).unwrap())
    });
    group.finish();
}

criterion_group!(benches, contours_640x480);
criterion_main!(benches);
