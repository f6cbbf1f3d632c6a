//! Element-wise ops with broadcasting, reductions and matmul against direct loops.

mod tensor_util;

use pileseg::tensor::{gemm, matmul, Parallelism, Tensor};
use proptest::prelude::*;
use tensor_util::{random, rel_err};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn gemm_matches_triple_loop(m in 1usize..40, n in 1usize..40, k in 0usize..40, ta: bool, tb: bool,
                                acc: bool, seed in any::<u64>()) {
        let a = random(&[m * k], seed);
        let b = random(&[k * n], seed ^ 1);
        let c0 = random(&[m * n], seed ^ 2);
        let mut c = c0.clone();
        let par = if seed % 2 == 0 { Parallelism::Seq } else { Parallelism::Rayon };
        gemm(m, n, k, a.data(), ta, b.data(), tb, c.data_mut(), acc, par);
        for i in 0..m {
            for j in 0..n {
                let mut want = if acc { f64::from(c0.data()[i * n + j]) } else { 0.0 };
                for l in 0..k {
                    let av = if ta { a.data()[l * m + i] } else { a.data()[i * k + l] };
                    let bv = if tb { b.data()[j * k + l] } else { b.data()[l * n + j] };
                    want += f64::from(av) * f64::from(bv);
                }
                prop_assert!((f64::from(c.data()[i * n + j]) - want).abs() < 1e-4);
            }
        }
    }

    #[test]
    fn broadcasting_matches_index_arithmetic(a0 in 1usize..4, a1 in 1usize..4, a2 in 1usize..4,
                                             mask in 0u8..8, drop in 0usize..3, seed in any::<u64>()) {
        let full = [a0, a1, a2];
        let small: Vec<usize> = full.iter().enumerate().map(|(i, &d)| if mask >> i & 1 == 1 { 1 } else { d }).collect();
        let small = small[drop..].to_vec();
        let x = random(&full, seed);
        let y = random(&small, seed ^ 3);
        let s = x.sub(&y).unwrap();
        let ys = y.mul(&x).unwrap();
        prop_assert_eq!(s.shape(), &full);
        for i in 0..a0 { for j in 0..a1 { for k in 0..a2 {
            let idx = [i, j, k];
            let sidx: Vec<usize> = idx[drop..].iter().zip(&small).map(|(&v, &d)| if d == 1 { 0 } else { v }).collect();
            let yo = sidx.iter().zip(&small).fold(0, |o, (&v, &d)| o * d + v);
            let xv = x.data()[(i * a1 + j) * a2 + k];
            prop_assert_eq!(s.data()[(i * a1 + j) * a2 + k], xv - y.data()[yo]);
            prop_assert_eq!(ys.data()[(i * a1 + j) * a2 + k], xv * y.data()[yo]);
        }}}
        // the backward of broadcasting: summing back to the operand's shape
        let back = Tensor::full(&full, 1.0).sum_to_shape(&small).unwrap();
        let ratio = (a0 * a1 * a2 / small.iter().product::<usize>()) as f32;
        prop_assert!(back.data().iter().all(|&v| v == ratio));
    }
}

/// Products over the pool are cut into column blocks of sequential products: the same
/// bits as one sequential product, whatever the thread count (the network's shapes, a
/// row vector, odd widths, and a depth past faer's 512-deep blocking).
#[test]
fn pool_products_have_the_sequential_bits_on_any_thread_count() {
    let shapes = [
        (2, 81920, 8),
        (1, 20480, 16),
        (32, 5120, 144),
        (64, 320, 576),
        (256, 80, 64),
        (7, 4099, 33),
        (16, 1000, 700),
    ];
    for (i, &(m, n, k)) in shapes.iter().enumerate() {
        for (ta, tb, acc) in [(false, false, false), (true, false, true), (false, true, false)] {
            let a = random(&[m * k], i as u64);
            let b = random(&[k * n], i as u64 ^ 1);
            let c0 = random(&[m * n], i as u64 ^ 2);
            let mut seq = c0.clone();
            gemm(m, n, k, a.data(), ta, b.data(), tb, seq.data_mut(), acc, Parallelism::Seq);
            for threads in 1..=3 {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let mut par = c0.clone();
                pool.install(|| {
                    gemm(m, n, k, a.data(), ta, b.data(), tb, par.data_mut(), acc, Parallelism::Rayon)
                });
                let same = seq.data().iter().zip(par.data()).all(|(x, y)| x.to_bits() == y.to_bits());
                assert!(same, "{m}x{n}x{k} ta {ta} tb {tb} acc {acc} on {threads} threads");
            }
        }
    }
}

#[test]
fn reductions_along_axes() {
    let t = Tensor::from_vec(&[2, 3], vec![1.0, 5.0, 3.0, -4.0, 2.0, 6.0]).unwrap();
    assert_eq!(t.sum_axis(0).unwrap().data(), &[-3.0, 7.0, 9.0]);
    assert_eq!(t.sum_axis(1).unwrap().data(), &[9.0, 4.0]);
    assert_eq!(t.max_axis(0).unwrap().data(), &[1.0, 5.0, 6.0]);
    assert_eq!(t.max_axis(1).unwrap().shape(), &[2]);
    assert_eq!(t.mean_axis(1).unwrap().data(), &[3.0, 4.0 / 3.0]);
    assert_eq!(t.sum(), 13.0);
    assert_eq!(t.max(), 6.0);
    assert!((t.mean() - 13.0 / 6.0).abs() < 1e-6);
    assert!(t.sum_axis(2).is_err());
    assert!(t.sum_to_shape(&[3, 1]).is_err());
}

#[test]
fn unary_maps_are_stable() {
    let t = Tensor::from_vec(&[4], vec![-100.0, -1.0, 0.0, 100.0]).unwrap();
    let s = t.sigmoid();
    assert_eq!(s.data()[0], (-100.0f32).exp());
    assert_eq!(s.data()[2], 0.5);
    assert_eq!(s.data()[3], 1.0);
    let sp = t.softplus();
    assert!((sp.data()[1] - (1.0 + (-1.0f32).exp()).ln()).abs() < 1e-7);
    assert_eq!(sp.data()[3], 100.0);
    assert_eq!(t.relu().data(), &[0.0, 0.0, 0.0, 100.0]);
    assert!((t.exp().log().data()[1] + 1.0).abs() < 1e-6);
    assert_eq!(t.scale(2.0).add_scalar(1.0).data(), &[-199.0, -1.0, 1.0, 201.0]);
    let r = random(&[3, 4], 1);
    assert!(rel_err(&r.div(&r.map(|v| v * 2.0)).unwrap(), &Tensor::full(&[3, 4], 0.5)) < 1e-7);
    let mut acc = r.clone();
    acc.add_scaled_inplace(&r, -1.0).unwrap();
    assert_eq!(acc, Tensor::zeros(&[3, 4]));
    assert!(acc.add_scaled_inplace(&random(&[4, 3], 1), 1.0).is_err());
    assert!(r.add(&random(&[3, 5], 1)).is_err());
}

#[test]
fn matmul_checks_shapes() {
    let a = random(&[3, 4], 1);
    let b = random(&[4, 2], 2);
    let c = matmul(&a, &b).unwrap();
    assert_eq!(c.shape(), &[3, 2]);
    let want: f32 = (0..4).map(|l| a.data()[l] * b.data()[l * 2]).sum();
    assert!((c.data()[0] - want).abs() < 1e-6);
    assert!(matmul(&a, &a).is_err());
    assert!(matmul(&random(&[4], 1), &b).is_err());
}
