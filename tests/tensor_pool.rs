//! Pooling, unpooling, upsampling and channel concat/split against direct loops, and
//! their backward against central finite differences.

mod tensor_util;

use pileseg::tensor::{
    concat_channels, max_pool2d, max_pool2d_backward, max_unpool2d, split_channels, subsample2x,
    subsample2x_backward, upsample_bilinear2x, upsample_bilinear2x_backward, upsample_nearest2x,
    upsample_nearest2x_backward, Tensor,
};
use proptest::prelude::*;
use tensor_util::{check_fd, dot, random, rel_err};

fn pool_naive(x: &Tensor, k: usize, s: usize) -> (Tensor, Vec<u32>) {
    let [n, c, h, w] = x.dims4("t").unwrap();
    let (ho, wo) = ((h - k) / s + 1, (w - k) / s + 1);
    let (mut out, mut idx) = (Vec::new(), Vec::new());
    for plane in x.data().chunks(h * w).take(n * c) {
        for oy in 0..ho {
            for ox in 0..wo {
                let cells = (0..k).flat_map(|i| (0..k).map(move |j| (oy * s + i) * w + ox * s + j));
                let best = cells.fold(None, |b: Option<usize>, i| match b {
                    Some(b) if plane[b] >= plane[i] => Some(b),
                    _ => Some(i),
                });
                let best = best.unwrap();
                out.push(plane[best]);
                idx.push(best as u32);
            }
        }
    }
    (Tensor::from_vec(&[n, c, ho, wo], out).unwrap(), idx)
}

/// Bilinear ×2 with align_corners = false, written from the continuous definition: output
/// pixel centre (o + 0.5)/2 in input pixel units, clamped to the first/last centre.
fn bilinear_naive(x: &Tensor) -> Tensor {
    let [n, c, h, w] = x.dims4("t").unwrap();
    let mut out = Tensor::zeros(&[n, c, 2 * h, 2 * w]);
    let sample = |plane: &[f32], yy: f64, xx: f64| {
        let (y, xv) = (yy.clamp(0.0, (h - 1) as f64), xx.clamp(0.0, (w - 1) as f64));
        let (y0, x0) = (y.floor() as usize, xv.floor() as usize);
        let (y1, x1) = ((y0 + 1).min(h - 1), (x0 + 1).min(w - 1));
        let (fy, fx) = (y - y0 as f64, xv - x0 as f64);
        let at = |r: usize, q: usize| f64::from(plane[r * w + q]);
        (1.0 - fy) * ((1.0 - fx) * at(y0, x0) + fx * at(y0, x1))
            + fy * ((1.0 - fx) * at(y1, x0) + fx * at(y1, x1))
    };
    for (p, plane) in x.data().chunks(h * w).enumerate() {
        for oy in 0..2 * h {
            for ox in 0..2 * w {
                let v = sample(plane, (oy as f64 + 0.5) / 2.0 - 0.5, (ox as f64 + 0.5) / 2.0 - 0.5);
                out.data_mut()[(p * 2 * h + oy) * 2 * w + ox] = v as f32;
            }
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn max_pool_matches_direct_loops(n in 1usize..3, c in 1usize..4, h in 2usize..11, w in 2usize..11,
                                     k in 1usize..4, s in 1usize..4, seed in any::<u64>()) {
        prop_assume!(k <= h && k <= w);
        let x = random(&[n, c, h, w], seed);
        let (out, idx) = max_pool2d(&x, k, s).unwrap();
        let (want, want_idx) = pool_naive(&x, k, s);
        prop_assert_eq!(out, want);
        prop_assert_eq!(idx, want_idx);
    }

    #[test]
    fn upsampling_matches_direct_loops(n in 1usize..3, c in 1usize..4, h in 1usize..9, w in 1usize..9,
                                       seed in any::<u64>()) {
        let x = random(&[n, c, h, w], seed);
        let up = upsample_bilinear2x(&x).unwrap();
        prop_assert!(rel_err(&up, &bilinear_naive(&x)) < 1e-6);
        let near = upsample_nearest2x(&x).unwrap();
        for (i, v) in near.data().iter().enumerate() {
            let (ox, oy, p) = (i % (2 * w), (i / (2 * w)) % (2 * h), i / (4 * h * w));
            prop_assert_eq!(*v, x.data()[(p * h + oy / 2) * w + ox / 2]);
        }
        // subsampling the doubled map gives the odd pixels: here each source pixel again
        let back = subsample2x(&near).unwrap();
        prop_assert_eq!(back.data(), x.data());
        let sub = subsample2x(&up).unwrap();
        for (i, v) in sub.data().iter().enumerate() {
            let (sx, sy, p) = (i % w, (i / w) % h, i / (h * w));
            prop_assert_eq!(*v, up.data()[(p * 2 * h + 2 * sy + 1) * 2 * w + 2 * sx + 1]);
        }
        // and its backward is the adjoint: <S x, g> = <x, S* g>
        let g = random(sub.shape(), seed ^ 7);
        let adjoint = subsample2x_backward(&g).unwrap();
        prop_assert!((dot(&sub, &g) - dot(&up, &adjoint)).abs() < 1e-3 * (1.0 + dot(&sub, &g).abs()));
    }
}

#[test]
fn pool_backward_and_unpool_route_to_the_argmax() {
    let x = random(&[2, 3, 6, 8], 5);
    let (y, idx) = max_pool2d(&x, 2, 2).unwrap();
    let up = random(y.shape(), 6);
    let g = max_pool2d_backward(&up, &idx, x.shape()).unwrap();
    // max is piecewise linear: away from ties the finite difference is exact
    let e = check_fd(&x, &g, 96, 1e-3, |x| dot(&max_pool2d(x, 2, 2).unwrap().0, &up));
    assert!(e < 1e-3, "{e}");
    let un = max_unpool2d(&y, &idx, (6, 8)).unwrap();
    for (i, v) in un.data().iter().enumerate() {
        let kept = *v != 0.0;
        assert_eq!(kept, g.data()[i] != 0.0 || x.data()[i] == 0.0);
        if kept {
            assert_eq!(*v, x.data()[i]);
        }
    }
    assert!(max_pool2d_backward(&up, &idx[1..], x.shape()).is_err());
    assert!(max_pool2d_backward(&up, &idx, &[2, 3, 6]).is_err());
    assert!(max_unpool2d(&y, &idx, (2, 2)).is_err());
    // Overlapping windows (3×3, stride 1) that all pick the same maximum: unpooling
    // assigns it once, as PyTorch does, while the backward adds one gradient per window.
    let mut peak = vec![0.0f32; 25];
    peak[12] = 5.0;
    let peak = Tensor::from_vec(&[1, 1, 5, 5], peak).unwrap();
    let (y, idx) = max_pool2d(&peak, 3, 1).unwrap();
    assert!(idx.iter().all(|&i| i == 12));
    let un = max_unpool2d(&y, &idx, (5, 5)).unwrap();
    assert_eq!(un.data()[12], 5.0);
    assert_eq!(un.data().iter().sum::<f32>(), 5.0);
    let g = max_pool2d_backward(&Tensor::full(y.shape(), 1.0), &idx, peak.shape()).unwrap();
    assert_eq!(g.data()[12], 9.0);
    assert!(max_pool2d(&x, 7, 1).is_err());
    assert!(max_pool2d(&random(&[6, 8], 1), 2, 2).is_err());
}

#[test]
fn upsampling_backward_matches_finite_differences() {
    let x = random(&[2, 2, 5, 4], 9);
    let up = random(&[2, 2, 10, 8], 10);
    let g = upsample_bilinear2x_backward(&up).unwrap();
    let e = check_fd(&x, &g, 80, 1e-2, |x| dot(&upsample_bilinear2x(x).unwrap(), &up));
    assert!(e < 1e-3, "bilinear {e}");
    let g = upsample_nearest2x_backward(&up).unwrap();
    let e = check_fd(&x, &g, 80, 1e-2, |x| dot(&upsample_nearest2x(x).unwrap(), &up));
    assert!(e < 1e-3, "nearest {e}");
    assert!(upsample_bilinear2x_backward(&random(&[1, 1, 5, 4], 1)).is_err());
    assert!(upsample_nearest2x(&random(&[5, 4], 1)).is_err());
}

#[test]
fn concat_then_split_round_trips() {
    let a = random(&[2, 3, 4, 5], 1);
    let b = random(&[2, 1, 4, 5], 2);
    let c = concat_channels(&[&a, &b]).unwrap();
    assert_eq!(c.shape(), &[2, 4, 4, 5]);
    assert_eq!(c.data()[20 * 3..20 * 4], b.data()[..20]);
    assert_eq!(c.data()[80..80 + 60], a.data()[60..120]);
    let parts = split_channels(&c, &[3, 1]).unwrap();
    assert_eq!(parts, vec![a.clone(), b]);
    assert!(concat_channels(&[&a, &random(&[2, 1, 4, 6], 3)]).is_err());
    assert!(concat_channels(&[]).is_err());
    assert!(split_channels(&a, &[1, 1]).is_err());
}
