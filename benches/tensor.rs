//! Tensor kernels: sgemm 1024³ and a 3×3 convolution (8×64×32×32, 64 filters, padding 1,
//! bias) forward and forward+backward. Throughput in FLOP/s (2 per multiply-add; the
//! backward counts as twice the forward, as in tools/anchors/bench_unet.py).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use pileseg::tensor::{conv2d_backward, conv2d_into, gemm, Conv2dParams, Parallelism, Tensor, Workspace};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn random(shape: &[usize], seed: u64) -> Tensor {
    let mut rng = StdRng::seed_from_u64(seed);
    let n = shape.iter().product();
    Tensor::from_vec(shape, (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect()).unwrap()
}

fn bench_gemm(c: &mut Criterion) {
    let n = 1024;
    let a = random(&[n, n], 1);
    let b = random(&[n, n], 2);
    let mut out = vec![0.0f32; n * n];
    let mut g = c.benchmark_group("gemm");
    g.throughput(Throughput::Elements(2 * (n * n * n) as u64));
    g.bench_function("sgemm_1024", |bch| {
        bch.iter(|| gemm(n, n, n, a.data(), false, b.data(), false, &mut out, false, Parallelism::Rayon))
    });
    g.finish();
}

fn bench_conv(c: &mut Criterion) {
    let x = random(&[8, 64, 32, 32], 3);
    let w = random(&[64, 64, 3, 3], 4).scale(0.05);
    let b = random(&[64], 5);
    let up = random(&[8, 64, 32, 32], 6);
    let p = Conv2dParams::same3x3();
    let flops = 2 * 64 * 64 * 9 * 32 * 32 * 8u64;
    let mut out = Tensor::zeros(&[1]);
    let mut ws = Workspace::new();
    let mut g = c.benchmark_group("conv");
    g.throughput(Throughput::Elements(flops));
    g.bench_function("conv3x3_64_32x32_b8_fwd", |bch| {
        bch.iter(|| conv2d_into(&x, &w, Some(&b), p, &mut out, &mut ws, false).unwrap())
    });
    g.throughput(Throughput::Elements(3 * flops));
    g.bench_function("conv3x3_64_32x32_b8_fwd_bwd", |bch| {
        bch.iter(|| {
            conv2d_into(&x, &w, Some(&b), p, &mut out, &mut ws, false).unwrap();
            conv2d_backward(&x, &w, &up, p, true, true).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench_gemm, bench_conv);
criterion_main!(benches);
