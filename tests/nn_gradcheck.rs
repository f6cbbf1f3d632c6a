//! Finite-difference gradient checks of every differentiable op and layer, over random
//! shapes (proptest), each through a random linear upstream `Σ c ⊙ f(x)`.

mod nn_util;

use nn_util::{away_from_zero, check_gradients, random};
use pileseg::nn::{ops, ParamStore};
use pileseg::tensor::Tensor;
use proptest::prelude::*;

fn shape4() -> impl Strategy<Value = Vec<usize>> {
    (1usize..3, 1usize..4, 1usize..6, 1usize..6).prop_map(|(n, c, h, w)| vec![n, c, h, w])
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn arithmetic(shape in shape4(), seed in 0u64..1000) {
        let (a, b) = (random(&shape, -1.0, 1.0, seed), random(&shape, -1.0, 1.0, seed + 1));
        let mut store = ParamStore::new();
        // d(a+b)/da = d(a+b)/db = 1
        check_gradients(&mut store, &[a.clone(), b.clone()], 6, &|t, v| ops::add(t, v[0], v[1]));
        // d(ab)/da = b, d(ab)/db = a; and a node used twice: d(a·a)/da = 2a
        check_gradients(&mut store, &[a.clone(), b], 6, &|t, v| ops::mul(t, v[0], v[1]));
        check_gradients(&mut store, std::slice::from_ref(&a), 6, &|t, v| ops::mul(t, v[0], v[0]));
        // d(s a)/da = s; d mean(a)/da = 1/n; d sum/da = 1
        check_gradients(&mut store, std::slice::from_ref(&a), 6, &|t, v| ops::scale(t, v[0], -2.5));
        check_gradients(&mut store, std::slice::from_ref(&a), 6, &|t, v| ops::mean(t, v[0]));
        check_gradients(&mut store, &[a], 6, &|t, v| ops::sum(t, v[0]));
    }

    #[test]
    fn activations(shape in shape4(), seed in 0u64..1000) {
        let mut store = ParamStore::new();
        // relu' = [x > 0] (inputs kept clear of the kink); σ' = σ(1 − σ)
        check_gradients(&mut store, &[away_from_zero(&shape, seed)], 8, &|t, v| ops::relu(t, v[0]));
        check_gradients(&mut store, &[random(&shape, -4.0, 4.0, seed)], 8, &|t, v| ops::sigmoid(t, v[0]));
    }

    #[test]
    fn weighted_logistic_loss(shape in shape4(), seed in 0u64..1000, lambda in 0.5f32..10.0, masked: bool) {
        // ∂l/∂X = (1−Y)σ(X) − λ Y σ(−X), times the valid weight, over the batch size
        let targets = random(&shape, 0.0, 1.0, seed + 5);
        let targets = Tensor::from_vec(&shape, targets.data().iter().map(|&v| (v > 0.5) as u8 as f32).collect()).unwrap();
        let valid = masked.then(|| {
            let m = random(&[shape[0], 1, shape[2], shape[3]], 0.0, 1.0, seed + 9);
            Tensor::from_vec(m.shape(), m.data().iter().map(|&v| (v > 0.3) as u8 as f32).collect()).unwrap()
        });
        let mut store = ParamStore::new();
        check_gradients(&mut store, &[random(&shape, -5.0, 5.0, seed)], 8, &|t, v| {
            ops::weighted_logistic(t, v[0], &targets, lambda, valid.as_ref())
        });
        check_gradients(&mut store, &[random(&shape, -5.0, 5.0, seed)], 8, &|t, v| {
            ops::dual_objective(t, v[0], &targets, ops::DualLossWeights::default(), valid.as_ref())
        });
    }

    #[test]
    fn group_norm(n in 1usize..3, groups in 1usize..3, per_group in 1usize..3, h in 1usize..5, w in 2usize..5, seed in 0u64..1000) {
        // see src/nn/ops/group_norm.rs for the analytic backward
        let c = groups * per_group;
        let x = random(&[n, c, h, w], -2.0, 2.0, seed);
        let (gamma, beta) = (random(&[c], 0.5, 1.5, seed + 1), random(&[c], -0.5, 0.5, seed + 2));
        let mut store = ParamStore::new();
        check_gradients(&mut store, &[x, gamma, beta], 8, &|t, v| ops::group_norm(t, v[0], v[1], v[2], groups, 1e-5));
    }
}

mod spatial {
    use super::nn_util::{check_gradients, distinct, random};
    use pileseg::nn::layers::{Conv2d, ConvTranspose2d, GroupNorm};
    use pileseg::nn::{ops, ParamStore, Tape};
    use pileseg::tensor::{Conv2dParams, ConvTranspose2dParams, Tensor};
    use proptest::prelude::*;
    use rand::rngs::StdRng;
    use rand::SeedableRng;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

        #[test]
        fn conv2d(n in 1usize..3, cin in 1usize..4, cout in 1usize..4, k in 1usize..4, stride in 1usize..3,
                  pad in 0usize..2, dil in 1usize..3, extra_h in 0usize..4, extra_w in 0usize..4, seed in 0u64..1000) {
            // ∂x = conv_transpose(∂y, w), ∂w = Σ ∂y ⊗ x-patches, ∂b = Σ ∂y
            let reach = dil * (k - 1) + 1;
            let (h, w) = (reach + extra_h, reach + extra_w);
            let p = Conv2dParams { stride: (stride, stride), padding: (pad, pad), dilation: (dil, dil) };
            let x = random(&[n, cin, h, w], -1.0, 1.0, seed);
            let (wt, b) = (random(&[cout, cin, k, k], -1.0, 1.0, seed + 1), random(&[cout], -1.0, 1.0, seed + 2));
            let mut store = ParamStore::new();
            check_gradients(&mut store, &[x.clone(), wt.clone(), b], 6, &|t, v| ops::conv2d(t, v[0], v[1], Some(v[2]), p, false));
            check_gradients(&mut store, &[x, wt], 6, &|t, v| ops::conv2d(t, v[0], v[1], None, p, false));
        }

        #[test]
        fn conv_transpose2d(n in 1usize..3, cin in 1usize..4, cout in 1usize..4, k in 1usize..4, stride in 1usize..3,
                            pad in 0usize..2, h in 1usize..4, w in 1usize..4, seed in 0u64..1000) {
            // the adjoint of conv2d: ∂x = conv2d(∂y, w), ∂w = Σ x ⊗ ∂y-patches
            prop_assume!(pad < k);
            let p = ConvTranspose2dParams { stride: (stride, stride), padding: (pad, pad), output_padding: (0, 0), dilation: (1, 1) };
            let x = random(&[n, cin, h, w], -1.0, 1.0, seed);
            let (wt, b) = (random(&[cin, cout, k, k], -1.0, 1.0, seed + 1), random(&[cout], -1.0, 1.0, seed + 2));
            prop_assume!((h.min(w) - 1) * stride + k > 2 * pad);
            let mut store = ParamStore::new();
            check_gradients(&mut store, &[x, wt, b], 6, &|t, v| ops::conv_transpose2d(t, v[0], v[1], Some(v[2]), p, false));
        }

        #[test]
        fn fused_relu_equals_conv_then_relu(cin in 1usize..4, cout in 1usize..4, seed in 0u64..1000) {
            // the fused kernel's value and gradients equal relu(conv(x)) exactly
            let store = ParamStore::new();
            let c = random(&[2, cout, 5, 6], -1.0, 1.0, seed + 3);
            let run = |fused: bool| {
                let mut tape = Tape::new(&store);
                let x = tape.variable(random(&[2, cin, 5, 6], -1.0, 1.0, seed));
                let w = tape.variable(random(&[cout, cin, 3, 3], -1.0, 1.0, seed + 1));
                let b = tape.variable(random(&[cout], -1.0, 1.0, seed + 2));
                let y = ops::conv2d(&mut tape, x, w, Some(b), Conv2dParams::same3x3(), fused).unwrap();
                let y = if fused { y } else { ops::relu(&mut tape, y).unwrap() };
                let value = tape.value(y).clone();
                let loss = ops::dot_const(&mut tape, y, &c).unwrap();
                let g = tape.backward(loss).unwrap();
                (value, [x, w, b].map(|v| g.of(v).unwrap().clone()))
            };
            prop_assert_eq!(run(true), run(false));
        }

        #[test]
        fn max_pool_and_unpool(n in 1usize..3, c in 1usize..3, k in 2usize..4, stride in 1usize..3,
                               extra_h in 0usize..4, extra_w in 0usize..4, seed in 0u64..1000) {
            // pool: the gradient goes to each window's argmax; unpool: gathered back from it.
            // Values 0.05 apart (> 2·eps of the differences) so no argmax changes.
            let x = distinct(&[n, c, k + extra_h, k + extra_w], 0.05, seed);
            let mut store = ParamStore::new();
            check_gradients(&mut store, std::slice::from_ref(&x), 10, &|t, v| Ok(ops::max_pool2d(t, v[0], k, stride)?.0));
            let pooled_store = ParamStore::new();
            let mut tape = Tape::new(&pooled_store);
            let xi = tape.input(x.clone());
            let (y, indices) = ops::max_pool2d(&mut tape, xi, k, stride).unwrap();
            let pooled = tape.value(y).clone();
            check_gradients(&mut store, &[random(pooled.shape(), -1.0, 1.0, seed + 4)], 10, &|t, v| ops::max_unpool2d(t, v[0], &indices));
            // pool then unpool keeps each window's maximum at its place and zeros elsewhere
            // (a maximum picked by several overlapping windows is placed once)
            let unpooled = ops::max_unpool2d(&mut tape, y, &indices).unwrap();
            let (plane_in, plane_out) = (x.shape()[2] * x.shape()[3], pooled.shape()[2] * pooled.shape()[3]);
            let at: std::collections::HashSet<usize> =
                indices.indices().iter().enumerate().map(|(i, &j)| (i / plane_out) * plane_in + j as usize).collect();
            for (p, (&u, &xv)) in tape.value(unpooled).data().iter().zip(x.data()).enumerate() {
                prop_assert_eq!(u, if at.contains(&p) { xv } else { 0.0 });
            }
        }

        #[test]
        fn upsampling(n in 1usize..3, c in 1usize..3, h in 1usize..5, w in 1usize..5, seed in 0u64..1000) {
            // linear maps: the gradient is the adjoint (sum over each source's footprint)
            let x = random(&[n, c, h, w], -1.0, 1.0, seed);
            let mut store = ParamStore::new();
            check_gradients(&mut store, std::slice::from_ref(&x), 8, &|t, v| ops::upsample_nearest2x(t, v[0]));
            check_gradients(&mut store, std::slice::from_ref(&x), 8, &|t, v| ops::upsample_bilinear2x(t, v[0]));
            // and its partner: ∂ of subsampling puts each gradient back on its odd pixel
            let big = random(&[n, c, 2 * h, 2 * w], -1.0, 1.0, seed + 3);
            check_gradients(&mut store, &[big], 8, &|t, v| ops::subsample2x(t, v[0]));
        }

        #[test]
        fn reshaping(n in 1usize..3, c in 1usize..4, h in 1usize..4, w in 1usize..4, seed in 0u64..1000) {
            // a flat head seen as a map and back: the gradient follows the values
            let x = random(&[n, c * h * w, 1, 1], -1.0, 1.0, seed);
            let mut store = ParamStore::new();
            check_gradients(&mut store, std::slice::from_ref(&x), 8, &|t, v| ops::reshape(t, v[0], &[n, c, h, w]));
            let mut tape = Tape::new(&store);
            let xi = tape.input(x.clone());
            prop_assert!(ops::reshape(&mut tape, xi, &[n, c * h * w + 1]).is_err());
            let y = ops::reshape(&mut tape, xi, &[n, c, h, w]).unwrap();
            prop_assert_eq!(tape.value(y).data(), x.data());
        }

        #[test]
        fn concat(n in 1usize..3, c1 in 1usize..4, c2 in 1usize..4, h in 1usize..4, w in 1usize..4, seed in 0u64..1000) {
            // ∂parts = the channel slices of ∂y; a part used twice gets both slices
            let (a, b) = (random(&[n, c1, h, w], -1.0, 1.0, seed), random(&[n, c2, h, w], -1.0, 1.0, seed + 1));
            let mut store = ParamStore::new();
            check_gradients(&mut store, &[a, b], 8, &|t, v| ops::concat_channels(t, &[v[0], v[1], v[0]]));
        }

        #[test]
        fn layers(cin in 1usize..3, cout in 1usize..4, seed in 0u64..1000) {
            // parameters reach the store's gradients through the layers
            let mut rng = StdRng::seed_from_u64(seed);
            let mut store = ParamStore::new();
            let conv = Conv2d::new(&mut store, "conv", (cin, cout, 3), Conv2dParams::same3x3(), true, &mut rng).unwrap();
            let up = ConvTranspose2d::new(&mut store, "up", (cout, 2, 2), ConvTranspose2dParams::stride(2), true, &mut rng).unwrap();
            let norm = GroupNorm::new(&mut store, "norm", 2, 2).unwrap();
            for (id, _, _) in store.clone().iter() {
                let s = store.get(id).shape().to_vec();
                *store.get_mut(id) = random(&s, -1.0, 1.0, seed + id.index() as u64); // non-trivial biases and affine
            }
            let x = random(&[1, cin, 4, 3], -1.0, 1.0, seed + 50);
            check_gradients(&mut store, &[x], 5, &|t, v| {
                let h = conv.forward(t, v[0], false)?;
                let h = up.forward(t, h, false)?;
                norm.forward(t, h)
            });
        }
    }

    #[test]
    fn infer_into_matches_the_taped_forward() {
        let mut rng = StdRng::seed_from_u64(3);
        let mut store = ParamStore::new();
        let conv =
            Conv2d::new(&mut store, "conv", (2, 4, 3), Conv2dParams::same3x3(), true, &mut rng).unwrap();
        let norm = GroupNorm::new(&mut store, "norm", 2, 4).unwrap();
        let x = random(&[1, 2, 6, 5], -1.0, 1.0, 4);
        let mut tape = Tape::new(&store);
        let xv = tape.input(x.clone());
        let h = conv.forward(&mut tape, xv, true).unwrap();
        let y = norm.forward(&mut tape, h).unwrap();
        let (mut mid, mut out, mut ws) = (Tensor::zeros(&[0]), Tensor::zeros(&[0]), Default::default());
        conv.infer_into(&store, &x, &mut mid, &mut ws, true).unwrap();
        norm.infer_into(&store, &mid, &mut out).unwrap();
        assert_eq!(tape.value(h), &mid);
        assert_eq!(tape.value(y), &out);
    }
}
