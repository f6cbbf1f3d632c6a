//! conv2d and conv_transpose2d against direct loops (proptest) and their backward against
//! central finite differences.

mod tensor_util;

use pileseg::tensor::{
    conv2d, conv2d_backward, conv2d_into, conv_transpose2d, conv_transpose2d_backward, Conv2dParams,
    ConvTranspose2dParams, Tensor, Workspace,
};
use proptest::prelude::*;
use tensor_util::{check_fd, conv2d_naive, conv_transpose2d_naive, dot, random, rel_err};

#[derive(Debug, Clone)]
struct Case {
    batch: usize,
    cin: usize,
    cout: usize,
    h: usize,
    w: usize,
    kh: usize,
    kw: usize,
    stride: (usize, usize),
    padding: (usize, usize),
    dilation: (usize, usize),
    seed: u64,
}

fn case() -> impl Strategy<Value = Case> {
    (1usize..4, 1usize..6, 1usize..6, 1usize..4, 1usize..4, 1usize..3, 0usize..3, 1usize..3, any::<u64>())
        .prop_flat_map(|(batch, cin, cout, kh, kw, s, pad, d, seed)| {
            let min_h = d * (kh - 1) + 1;
            let min_w = d * (kw - 1) + 1;
            (min_h..min_h + 9, min_w..min_w + 9, 1usize..3).prop_map(move |(h, w, s2)| Case {
                batch,
                cin,
                cout,
                h,
                w,
                kh,
                kw,
                stride: (s, s2),
                padding: (pad, pad.min(1)),
                dilation: (d, 1),
                seed,
            })
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn conv2d_matches_direct_loops(c in case()) {
        let x = random(&[c.batch, c.cin, c.h, c.w], c.seed);
        let w = random(&[c.cout, c.cin, c.kh, c.kw], c.seed ^ 1);
        let b = random(&[c.cout], c.seed ^ 2);
        let p = Conv2dParams { stride: c.stride, padding: c.padding, dilation: c.dilation };
        let got = conv2d(&x, &w, Some(&b), p).unwrap();
        prop_assert!(rel_err(&got, &conv2d_naive(&x, &w, Some(&b), p)) < 1e-5);
    }

    #[test]
    fn conv_transpose2d_matches_direct_loops(c in case(), op in 0usize..2) {
        let x = random(&[c.batch, c.cin, c.h, c.w], c.seed);
        let w = random(&[c.cin, c.cout, c.kh, c.kw], c.seed ^ 1);
        let b = random(&[c.cout], c.seed ^ 2);
        let output_padding = (op.min(c.stride.0.max(c.dilation.0) - 1), 0);
        let p = ConvTranspose2dParams { stride: c.stride, padding: (0, 0), output_padding, dilation: c.dilation };
        let got = conv_transpose2d(&x, &w, Some(&b), p).unwrap();
        prop_assert!(rel_err(&got, &conv_transpose2d_naive(&x, &w, Some(&b), p)) < 1e-5);
    }
}

/// Shapes crossing the pointwise and parallel paths: 1×1, batch 1 and batch 5.
#[test]
fn special_paths_match_direct_loops() {
    for (batch, cin, cout, k, h, w, p) in [
        (1, 3, 4, 1, 5, 7, Conv2dParams::default()),
        (5, 3, 4, 1, 5, 7, Conv2dParams::default()),
        (1, 4, 3, 3, 9, 8, Conv2dParams::same3x3()),
        (5, 4, 3, 3, 9, 8, Conv2dParams::same3x3()),
        (2, 2, 2, 3, 6, 6, Conv2dParams { stride: (2, 2), padding: (1, 1), dilation: (1, 1) }),
    ] {
        let x = random(&[batch, cin, h, w], 7);
        let wt = random(&[cout, cin, k, k], 8);
        let mut out = Tensor::zeros(&[1]);
        let mut ws = Workspace::new();
        conv2d_into(&x, &wt, None, p, &mut out, &mut ws, true).unwrap();
        let want = conv2d_naive(&x, &wt, None, p).relu();
        assert!(rel_err(&out, &want) < 1e-5, "{batch} {cin} {cout} {k} {p:?}");
    }
}

fn conv_grads_case(batch: usize, cin: usize, cout: usize, k: usize, h: usize, w: usize, p: Conv2dParams) {
    let x = random(&[batch, cin, h, w], 11);
    let wt = random(&[cout, cin, k, k], 12);
    let b = random(&[cout], 13);
    let out = conv2d(&x, &wt, Some(&b), p).unwrap();
    let up = random(out.shape(), 14);
    let g = conv2d_backward(&x, &wt, &up, p, true, true).unwrap();
    // L = Σ conv(x, w, b) · up: linear in each argument, so central differences are exact
    // up to rounding.
    let gi = g.input.unwrap();
    let e = check_fd(&x, &gi, 40, 1e-2, |x| dot(&conv2d(x, &wt, Some(&b), p).unwrap(), &up));
    assert!(e < 1e-3, "input grad {e} for {p:?}");
    let e = check_fd(&wt, &g.weight, 40, 1e-2, |w| dot(&conv2d(&x, w, Some(&b), p).unwrap(), &up));
    assert!(e < 1e-3, "weight grad {e}");
    let gb = g.bias.unwrap();
    let e = check_fd(&b, &gb, 40, 1e-2, |b| dot(&conv2d(&x, &wt, Some(b), p).unwrap(), &up));
    assert!(e < 1e-3, "bias grad {e}");
}

#[test]
fn conv2d_backward_matches_finite_differences() {
    conv_grads_case(2, 3, 4, 3, 7, 6, Conv2dParams::same3x3());
    conv_grads_case(1, 3, 2, 3, 8, 7, Conv2dParams { stride: (2, 1), padding: (1, 2), dilation: (2, 1) });
    conv_grads_case(3, 4, 2, 1, 5, 5, Conv2dParams::default());
    conv_grads_case(3, 2, 3, 2, 6, 5, Conv2dParams { stride: (2, 2), padding: (0, 1), dilation: (1, 1) });
}

#[test]
fn conv2d_backward_input_through_a_nonlinear_loss() {
    // L = mean(exp(conv(x))): the upstream gradient exp(y)/n varies per element.
    let p = Conv2dParams::same3x3();
    let (x, wt) = (random(&[2, 3, 6, 6], 21), random(&[4, 3, 3, 3], 22).scale(0.3));
    let loss = |x: &Tensor| f64::from(conv2d(x, &wt, None, p).unwrap().exp().mean());
    let y = conv2d(&x, &wt, None, p).unwrap();
    let up = y.exp().scale(1.0 / y.len() as f32);
    let gi = conv2d_backward(&x, &wt, &up, p, true, false).unwrap().input.unwrap();
    assert!(check_fd(&x, &gi, 40, 1e-2, loss) < 1e-3);
}

fn convt_grads_case(batch: usize, cin: usize, cout: usize, k: usize, h: usize, p: ConvTranspose2dParams) {
    let x = random(&[batch, cin, h, h + 1], 31);
    let wt = random(&[cin, cout, k, k], 32);
    let b = random(&[cout], 33);
    let out = conv_transpose2d(&x, &wt, Some(&b), p).unwrap();
    let up = random(out.shape(), 34);
    let g = conv_transpose2d_backward(&x, &wt, &up, p, true, true).unwrap();
    let gi = g.input.unwrap();
    let e = check_fd(&x, &gi, 40, 1e-2, |x| dot(&conv_transpose2d(x, &wt, Some(&b), p).unwrap(), &up));
    assert!(e < 1e-3, "input grad {e} for {p:?}");
    let e = check_fd(&wt, &g.weight, 40, 1e-2, |w| dot(&conv_transpose2d(&x, w, Some(&b), p).unwrap(), &up));
    assert!(e < 1e-3, "weight grad {e}");
    let gb = g.bias.unwrap();
    let e = check_fd(&b, &gb, 40, 1e-2, |b| dot(&conv_transpose2d(&x, &wt, Some(b), p).unwrap(), &up));
    assert!(e < 1e-3, "bias grad {e}");
}

#[test]
fn conv_transpose2d_backward_matches_finite_differences() {
    convt_grads_case(2, 3, 4, 2, 4, ConvTranspose2dParams::stride(2));
    convt_grads_case(
        1,
        2,
        3,
        3,
        4,
        ConvTranspose2dParams { stride: (2, 2), padding: (1, 1), output_padding: (1, 1), dilation: (1, 1) },
    );
    convt_grads_case(
        3,
        2,
        2,
        3,
        3,
        ConvTranspose2dParams { dilation: (2, 2), ..ConvTranspose2dParams::default() },
    );
}

#[test]
fn shape_mismatches_are_errors() {
    let x = random(&[1, 3, 8, 8], 1);
    let p = Conv2dParams::same3x3();
    assert!(conv2d(&x, &random(&[4, 2, 3, 3], 2), None, p).is_err());
    assert!(conv2d(&x, &random(&[4, 3, 3, 3], 2), Some(&random(&[3], 3)), p).is_err());
    assert!(conv2d(&random(&[3, 8, 8], 1), &random(&[4, 3, 3, 3], 2), None, p).is_err());
    assert!(conv2d(&x, &random(&[4, 3, 11, 11], 2), None, p).is_err());
    assert!(conv2d(&x, &random(&[4, 3, 3, 3], 2), None, Conv2dParams { stride: (0, 1), ..p }).is_err());
    let wt = random(&[4, 3, 3, 3], 2);
    assert!(conv2d_backward(&x, &wt, &random(&[1, 4, 7, 8], 3), p, true, true).is_err());
    let wt_t = random(&[3, 4, 2, 2], 2);
    assert!(conv_transpose2d(&x, &random(&[4, 3, 2, 2], 2), None, ConvTranspose2dParams::stride(2)).is_err());
    let bad_op = ConvTranspose2dParams { output_padding: (2, 0), ..ConvTranspose2dParams::stride(2) };
    assert!(conv_transpose2d(&x, &wt_t, None, bad_op).is_err());
    assert!(conv_transpose2d_backward(
        &x,
        &wt_t,
        &random(&[1, 4, 8, 8], 3),
        ConvTranspose2dParams::stride(2),
        true,
        true
    )
    .is_err());
}

/// Up-convolutions (kernel = stride: every output pixel takes one input pixel, the
/// decoder's 2×2 stride-2 layers) take a path of their own; with bias and fused ReLU.
#[test]
fn up_convolutions_match_direct_loops() {
    for (k, (batch, cin, cout, h, w)) in [(2, (2, 5, 3, 7, 6)), (1, (1, 4, 2, 3, 5)), (3, (1, 16, 8, 4, 9))] {
        let x = random(&[batch, cin, h, w], 81);
        let wt = random(&[cin, cout, k, k], 82);
        let b = random(&[cout], 83);
        let p = ConvTranspose2dParams::stride(k);
        let want = conv_transpose2d_naive(&x, &wt, Some(&b), p);
        assert!(rel_err(&conv_transpose2d(&x, &wt, Some(&b), p).unwrap(), &want) < 1e-5, "k = {k}");
        let mut out = Tensor::zeros(&[1]);
        let mut ws = pileseg::tensor::Workspace::new();
        pileseg::tensor::conv_transpose2d_into(&x, &wt, Some(&b), p, &mut out, &mut ws, true).unwrap();
        assert!(rel_err(&out, &want.relu()) < 1e-5, "k = {k}, fused ReLU");
    }
}
