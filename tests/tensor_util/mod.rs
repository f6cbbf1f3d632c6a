//! Shared helpers for the tensor tests: seeded random tensors, naive reference kernels,
//! central finite differences, and closeness checks.

#![allow(dead_code)] // reason: each test crate uses a different subset of these helpers

use pileseg::tensor::{Conv2dParams, ConvTranspose2dParams, Tensor};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// A tensor of uniform values in [-1, 1) from `seed`.
pub fn random(shape: &[usize], seed: u64) -> Tensor {
    let mut rng = StdRng::seed_from_u64(seed);
    let n = shape.iter().product();
    Tensor::from_vec(shape, (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect()).unwrap()
}

/// Max |a − b| / (1 + max |b|) over all elements, after checking the shapes agree.
pub fn rel_err(a: &Tensor, b: &Tensor) -> f32 {
    assert_eq!(a.shape(), b.shape(), "shapes differ");
    let scale = 1.0 + b.data().iter().fold(0.0f32, |m, v| m.max(v.abs()));
    a.data().iter().zip(b.data()).fold(0.0f32, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// Direct-loop convolution in f64 (independent of im2col).
pub fn conv2d_naive(x: &Tensor, w: &Tensor, b: Option<&Tensor>, p: Conv2dParams) -> Tensor {
    let (s, n) = (x.shape(), w.shape());
    let (batch, cin, h, wd) = (s[0], s[1], s[2], s[3]);
    let (cout, kh, kw) = (n[0], n[2], n[3]);
    let ho = (h + 2 * p.padding.0 - p.dilation.0 * (kh - 1) - 1) / p.stride.0 + 1;
    let wo = (wd + 2 * p.padding.1 - p.dilation.1 * (kw - 1) - 1) / p.stride.1 + 1;
    let mut out = vec![0.0f32; batch * cout * ho * wo];
    for bn in 0..batch {
        for co in 0..cout {
            for oy in 0..ho {
                for ox in 0..wo {
                    let mut acc = b.map_or(0.0, |b| f64::from(b.data()[co]));
                    for ci in 0..cin {
                        for ky in 0..kh {
                            for kx in 0..kw {
                                let iy =
                                    (oy * p.stride.0 + ky * p.dilation.0) as isize - p.padding.0 as isize;
                                let ix =
                                    (ox * p.stride.1 + kx * p.dilation.1) as isize - p.padding.1 as isize;
                                if iy < 0 || ix < 0 || iy >= h as isize || ix >= wd as isize {
                                    continue;
                                }
                                let xv = x.data()[((bn * cin + ci) * h + iy as usize) * wd + ix as usize];
                                let wv = w.data()[((co * cin + ci) * kh + ky) * kw + kx];
                                acc += f64::from(xv) * f64::from(wv);
                            }
                        }
                    }
                    out[((bn * cout + co) * ho + oy) * wo + ox] = acc as f32;
                }
            }
        }
    }
    Tensor::from_vec(&[batch, cout, ho, wo], out).unwrap()
}

/// Direct scatter definition of the transposed convolution, weight `[Cin, Cout, kh, kw]`.
pub fn conv_transpose2d_naive(
    x: &Tensor,
    w: &Tensor,
    b: Option<&Tensor>,
    p: ConvTranspose2dParams,
) -> Tensor {
    let (s, n) = (x.shape(), w.shape());
    let (batch, cin, h, wd) = (s[0], s[1], s[2], s[3]);
    let (cout, kh, kw) = (n[1], n[2], n[3]);
    let ho = (h - 1) * p.stride.0 + p.dilation.0 * (kh - 1) + p.output_padding.0 + 1 - 2 * p.padding.0;
    let wo = (wd - 1) * p.stride.1 + p.dilation.1 * (kw - 1) + p.output_padding.1 + 1 - 2 * p.padding.1;
    let mut out = vec![0.0f64; batch * cout * ho * wo];
    for bn in 0..batch {
        for ci in 0..cin {
            for iy in 0..h {
                for ix in 0..wd {
                    let xv = f64::from(x.data()[((bn * cin + ci) * h + iy) * wd + ix]);
                    for co in 0..cout {
                        for ky in 0..kh {
                            for kx in 0..kw {
                                let oy =
                                    (iy * p.stride.0 + ky * p.dilation.0) as isize - p.padding.0 as isize;
                                let ox =
                                    (ix * p.stride.1 + kx * p.dilation.1) as isize - p.padding.1 as isize;
                                if oy < 0 || ox < 0 || oy >= ho as isize || ox >= wo as isize {
                                    continue;
                                }
                                let wv = f64::from(w.data()[((ci * cout + co) * kh + ky) * kw + kx]);
                                out[((bn * cout + co) * ho + oy as usize) * wo + ox as usize] += xv * wv;
                            }
                        }
                    }
                }
            }
        }
    }
    if let Some(b) = b {
        for (i, v) in out.iter_mut().enumerate() {
            *v += f64::from(b.data()[(i / (ho * wo)) % cout]);
        }
    }
    Tensor::from_vec(&[batch, cout, ho, wo], out.into_iter().map(|v| v as f32).collect()).unwrap()
}

/// `Σ f(x) · upstream`: a scalar loss with a non-trivial upstream gradient.
pub fn dot(a: &Tensor, b: &Tensor) -> f64 {
    assert_eq!(a.shape(), b.shape());
    a.data().iter().zip(b.data()).map(|(&x, &y)| f64::from(x) * f64::from(y)).sum()
}

/// Checks `analytic` (the gradient of `loss` at `x`) against central differences at up
/// to `probes` coordinates spread over `x`; returns the worst relative error.
pub fn check_fd(
    x: &Tensor,
    analytic: &Tensor,
    probes: usize,
    eps: f32,
    loss: impl Fn(&Tensor) -> f64,
) -> f64 {
    assert_eq!(x.shape(), analytic.shape(), "gradient shape must equal its tensor's");
    let mut rng = StdRng::seed_from_u64(x.len() as u64);
    let scale = 1e-3 + analytic.data().iter().fold(0.0f64, |m, &v| m.max(f64::from(v).abs()));
    let mut worst = 0.0f64;
    for probe in 0..probes.min(x.len()) {
        let i = if probes >= x.len() { probe } else { rng.random_range(0..x.len()) };
        let mut xp = x.clone();
        xp.data_mut()[i] += eps;
        let mut xm = x.clone();
        xm.data_mut()[i] -= eps;
        let fd = (loss(&xp) - loss(&xm)) / (2.0 * f64::from(eps));
        worst = worst.max((fd - f64::from(analytic.data()[i])).abs() / scale);
    }
    worst
}
