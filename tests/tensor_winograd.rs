//! The Winograd path (stride-1 3×3 layers with more than 8 channels in and out, or ≥ 8
//! when asked for) and the direct path (3×3 layers with 8 channels or fewer on a side):
//! forward, fused bias/ReLU, input and weight gradients against direct loops, accuracy
//! per algorithm, and buffer reuse.

mod tensor_util;

use pileseg::tensor::{
    conv2d, conv2d_backward, conv2d_into, conv2d_into_with, Conv2dParams, ConvAlgo, ConvTranspose2dParams,
    Tensor, Workspace,
};
use tensor_util::{conv2d_naive, conv_transpose2d_naive, random, rel_err};

/// Layers the automatic choice sends to Winograd (the variant given) or the direct path:
/// sizes that are not multiples of the tile or the strip, paddings 0..2, channel counts
/// that are not multiples of 16 (down to the 3 of an input), batch 1 and several.
const CASES: [(usize, usize, usize, usize, usize, usize, ConvAlgo); 11] = [
    (2, 8, 8, 40, 36, 1, ConvAlgo::Direct),
    (1, 8, 12, 64, 48, 1, ConvAlgo::Direct),
    (1, 3, 8, 32, 40, 1, ConvAlgo::Direct),
    (3, 16, 5, 11, 29, 1, ConvAlgo::Direct),
    (2, 9, 12, 40, 36, 1, ConvAlgo::WinogradF4),
    (2, 8, 8, 40, 36, 2, ConvAlgo::WinogradF4),
    (4, 16, 16, 26, 22, 1, ConvAlgo::WinogradF4),
    (4, 17, 20, 25, 23, 0, ConvAlgo::WinogradF4),
    (8, 16, 33, 16, 16, 1, ConvAlgo::WinogradF2),
    (2, 32, 16, 30, 27, 2, ConvAlgo::WinogradF4),
    (9, 16, 16, 6, 40, 1, ConvAlgo::WinogradF2),
];

#[test]
fn forward_and_input_gradient_match_direct_loops() {
    for (batch, cin, cout, h, w, pad, algo) in CASES {
        let p = Conv2dParams { padding: (pad, pad), ..Conv2dParams::default() };
        let x = random(&[batch, cin, h, w], 41);
        let wt = random(&[cout, cin, 3, 3], 42).scale(0.2);
        let b = random(&[cout], 43);
        let y = conv2d(&x, &wt, Some(&b), p).unwrap();
        let mut explicit = Tensor::zeros(&[1]);
        conv2d_into_with(&x, &wt, Some(&b), p, &mut explicit, &mut Workspace::new(), false, algo).unwrap();
        assert_eq!(y, explicit, "the automatic choice is {algo:?}");
        let e = rel_err(&y, &conv2d_naive(&x, &wt, Some(&b), p));
        assert!(e < 2e-5, "forward {e} for {:?}", (batch, cin, cout, h, w, pad));
        // the input gradient is the transposed convolution of the upstream gradient with
        // the same weight buffer, read as [Cin_t = Cout, Cout_t = Cin, 3, 3]
        let up = random(y.shape(), 44);
        let grads = conv2d_backward(&x, &wt, &up, p, true, false).unwrap();
        let e = rel_err(&grads.weight, &weight_grad_naive(&x, &up, 3, pad));
        assert!(e < 2e-5, "weight grad {e} for {:?}", (batch, cin, cout, h, w, pad));
        let gi = grads.input.unwrap();
        let convt_p = ConvTranspose2dParams { padding: (pad, pad), ..ConvTranspose2dParams::default() };
        let e = rel_err(&gi, &conv_transpose2d_naive(&up, &wt, None, convt_p));
        assert!(e < 2e-5, "input grad {e} for {:?}", (batch, cin, cout, h, w, pad));
    }
}

/// `dW[k][c][i][j] = Σ_{n,y,x} dY[n][k][y][x] · X[n][c][y + i − p][x + j − p]` in f64.
fn weight_grad_naive(x: &Tensor, up: &Tensor, k: usize, pad: usize) -> Tensor {
    let [n, cin, h, w] = x.dims4("t").unwrap();
    let [_, cout, ho, wo] = up.dims4("t").unwrap();
    let mut dw = vec![0.0f64; cout * cin * k * k];
    for (idx, v) in dw.iter_mut().enumerate() {
        let (co, ci, i, j) = (idx / (cin * k * k), idx / (k * k) % cin, idx / k % k, idx % k);
        for b in 0..n {
            for y in 0..ho {
                for xx in 0..wo {
                    let (iy, ix) = ((y + i) as isize - pad as isize, (xx + j) as isize - pad as isize);
                    if iy >= 0 && ix >= 0 && (iy as usize) < h && (ix as usize) < w {
                        let xv = x.data()[((b * cin + ci) * h + iy as usize) * w + ix as usize];
                        *v += f64::from(up.data()[((b * cout + co) * ho + y) * wo + xx]) * f64::from(xv);
                    }
                }
            }
        }
    }
    Tensor::from_vec(&[cout, cin, k, k], dw.into_iter().map(|v| v as f32).collect()).unwrap()
}

#[test]
fn every_algorithm_with_fused_bias_and_relu() {
    let (x, wt, b) = (random(&[2, 16, 9, 10], 51), random(&[24, 16, 3, 3], 52).scale(0.2), random(&[24], 53));
    let p = Conv2dParams::same3x3();
    let want = conv2d_naive(&x, &wt, Some(&b), p).relu();
    let mut ws = Workspace::new();
    let algos =
        [ConvAlgo::Auto, ConvAlgo::Im2col, ConvAlgo::WinogradF2, ConvAlgo::WinogradF4, ConvAlgo::Direct];
    for algo in algos {
        let mut out = Tensor::zeros(&[1]);
        conv2d_into_with(&x, &wt, Some(&b), p, &mut out, &mut ws, true, algo).unwrap();
        assert!(rel_err(&out, &want) < 2e-5, "{algo:?}");
    }
    let strided = Conv2dParams { stride: (2, 2), ..p };
    let unpadded = Conv2dParams::default();
    let mut out = Tensor::zeros(&[1]);
    assert!(conv2d_into_with(&x, &wt, None, strided, &mut out, &mut ws, false, ConvAlgo::WinogradF4).is_err());
    assert!(conv2d_into_with(&x, &wt, None, strided, &mut out, &mut ws, false, ConvAlgo::Direct).is_err());
    assert!(conv2d_into_with(&x, &wt, None, unpadded, &mut out, &mut ws, false, ConvAlgo::Direct).is_err());
}

/// Max relative error (|err| / max |reference|) of each algorithm against f64 direct
/// loops on a 64-channel layer; printed with `--nocapture` and bounded.
#[test]
fn winograd_accuracy_per_variant() {
    let (x, wt) = (random(&[2, 64, 16, 16], 61), random(&[64, 64, 3, 3], 62).scale(1.0 / 24.0));
    let p = Conv2dParams::same3x3();
    let reference = conv2d_naive(&x, &wt, None, p);
    let peak = reference.data().iter().fold(0.0f32, |m, v| m.max(v.abs()));
    let mut ws = Workspace::new();
    for (algo, bound) in [
        (ConvAlgo::Im2col, 2e-6),
        (ConvAlgo::Direct, 2e-6),
        (ConvAlgo::WinogradF2, 5e-6),
        (ConvAlgo::WinogradF4, 5e-5),
    ] {
        let mut out = Tensor::zeros(&[1]);
        conv2d_into_with(&x, &wt, None, p, &mut out, &mut ws, false, algo).unwrap();
        let err =
            out.data().iter().zip(reference.data()).fold(0.0f32, |m, (a, b)| m.max((a - b).abs())) / peak;
        println!("{algo:?}: max |err| / max |y| = {err:.2e}");
        assert!(err < bound, "{algo:?}: {err}");
    }
}

#[test]
fn repeated_calls_reuse_the_buffers() {
    // 12×12 goes to im2col, 32×32 to Winograd F4, 8 channels out to the direct path
    for (hw, cout) in [(12, 16), (32, 16), (32, 8)] {
        let (x, wt) = (random(&[2, 16, hw, hw], 71), random(&[cout, 16, 3, 3], 72));
        let mut ws = Workspace::new();
        let mut out = Tensor::zeros(&[1]);
        conv2d_into(&x, &wt, None, Conv2dParams::same3x3(), &mut out, &mut ws, false).unwrap();
        let (held, ptr) = (ws.capacity(), out.data().as_ptr());
        conv2d_into(&x, &wt, None, Conv2dParams::same3x3(), &mut out, &mut ws, false).unwrap();
        assert_eq!((ws.capacity(), out.data().as_ptr()), (held, ptr));
    }
}
