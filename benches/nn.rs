//! The bench-unet benchmarks (`benches/README.md`, "bench-unet"): a training step (forward,
//! dual loss, backward, Adam lr 1e-4) at batch 8, 128×128, and tape-free batch-1 inference
//! at three sizes. Before the timings, prints the peak heap of one training step, measured
//! by a counting global allocator.

#![deny(unsafe_code)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use pileseg::nn::ops::DualLossWeights;
use pileseg::nn::optim::{Adam, AdamConfig};
use pileseg::nn::unet::{Unet, UnetBuffers, UnetConfig};
use pileseg::nn::ParamStore;
use pileseg::tensor::{Tensor, Workspace};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The system allocator, counting live bytes and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

#[allow(unsafe_code)] // reason: a global allocator must implement the unsafe GlobalAlloc trait
                      // SAFETY: every call forwards to `System` with the caller's layout and pointer unchanged;
                      // the counters are plain atomics and do not touch the memory.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        PEAK.fetch_max(live, Ordering::Relaxed);
        System.alloc(layout)
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        System.dealloc(ptr, layout)
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > layout.size() {
            let live = LIVE.fetch_add(new_size - layout.size(), Ordering::Relaxed) + new_size - layout.size();
            PEAK.fetch_max(live, Ordering::Relaxed);
        } else {
            LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn random_batch(shape: &[usize], seed: u64) -> (Tensor, Tensor) {
    let mut rng = StdRng::seed_from_u64(seed);
    let n: usize = shape.iter().product();
    let input = Tensor::from_vec(shape, (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect()).unwrap();
    let targets = (0..n).map(|_| (rng.random::<f32>() < 0.3) as u8 as f32).collect();
    (input, Tensor::from_vec(shape, targets).unwrap())
}

fn train_step(c: &mut Criterion) {
    let mut store = ParamStore::new();
    let net = Unet::new(&mut store, UnetConfig::default(), 0).unwrap();
    let mut adam = Adam::new(AdamConfig::adam(1e-4));
    let (input, targets) = random_batch(&[8, 2, 128, 128], 1);
    let weights = DualLossWeights::default();
    let mut ws = Workspace::new();
    net.train_step(&mut store, &mut adam, &input, &targets, weights, &mut ws).unwrap(); // optimizer state exists
    let base = LIVE.load(Ordering::Relaxed);
    PEAK.store(base, Ordering::Relaxed);
    net.train_step(&mut store, &mut adam, &input, &targets, weights, &mut ws).unwrap();
    let peak = PEAK.load(Ordering::Relaxed);
    let mib = |b: usize| b as f64 / (1 << 20) as f64;
    eprintln!(
        "bench_unet train step b8 128x128: peak heap {:.1} MiB = {:.1} MiB held before the step (weights, \
         Adam state, batch, kept conv scratch) + {:.1} MiB during it",
        mib(peak),
        mib(base),
        mib(peak - base)
    );
    let mut group = c.benchmark_group("bench_unet");
    group.sample_size(10);
    group.throughput(Throughput::Elements(8));
    group.bench_function("train_step_b8_128", |b| {
        b.iter(|| net.train_step(&mut store, &mut adam, &input, &targets, weights, &mut ws).unwrap())
    });
    group.finish();
}

fn inference(c: &mut Criterion) {
    let mut store = ParamStore::new();
    let net = Unet::new(&mut store, UnetConfig::default(), 0).unwrap();
    let mut group = c.benchmark_group("bench_unet");
    for (id, h, w) in [("infer_b1_128", 128, 128), ("infer_b1_256", 256, 256), ("infer_b1_480x640", 480, 640)]
    {
        let (input, _) = random_batch(&[1, 2, h, w], 2);
        let mut buffers = UnetBuffers::default();
        net.infer(&store, &input, &mut buffers).unwrap();
        group.throughput(Throughput::Elements((h * w) as u64));
        group.bench_function(BenchmarkId::from_parameter(id), |b| {
            b.iter(|| net.infer(&store, &input, &mut buffers).unwrap().len())
        });
    }
    group.finish();
}

criterion_group!(benches, train_step, inference);
criterion_main!(benches);
