//! `drop/mixed_10`, `drop/mixed_30`: the drop scenario of `benches/README.md` ("Drop
//! scenario"), building included (object shapes, hulls, the world), one core.

use criterion::{criterion_group, criterion_main, Criterion};
use pileseg::sim::drop::bench_objects;
use pileseg::sim::{run_drop, DropScenario};

fn drop_bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("drop");
    group.sample_size(10);
    for (n, id) in [(10usize, "mixed_10"), (30, "mixed_30")] {
        let scenario = DropScenario::default();
        let probe = run_drop(&bench_objects(n, 12345).unwrap(), &scenario, 12345).unwrap();
        eprintln!("drop/{id}: {:?}", probe.stats);
        group.bench_function(id, |b| {
            b.iter(|| {
                let objects = bench_objects(n, 12345).unwrap();
                run_drop(&objects, &scenario, 12345).unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, drop_bench);
criterion_main!(benches);
