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
