//! Shared helpers of the nn tests: random tensors and the finite-difference gradient check.
#![allow(dead_code)] // reason: each test binary uses a different subset of the helpers

use pileseg::nn::{ops, ParamStore, Tape, Var};
use pileseg::tensor::Tensor;
use pileseg::Result;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// A tensor of `shape` with entries uniform in `[lo, hi)`.
pub fn random(shape: &[usize], lo: f32, hi: f32, seed: u64) -> Tensor {
    let mut rng = StdRng::seed_from_u64(seed);
    let n = shape.iter().product();
    Tensor::from_vec(shape, (0..n).map(|_| rng.random_range(lo..hi)).collect()).unwrap()
}

/// Entries of magnitude in `[0.1, 1)` with random signs: clear of ReLU's kink.
pub fn away_from_zero(shape: &[usize], seed: u64) -> Tensor {
    let mut rng = StdRng::seed_from_u64(seed);
    let n = shape.iter().product();
    let data = (0..n)
        .map(|_| rng.random_range(0.1f32..1.0) * if rng.random::<bool>() { 1.0 } else { -1.0 })
        .collect();
    Tensor::from_vec(shape, data).unwrap()
}

/// Distinct values (a shuffled ramp with steps of `step`): no ties for max-pooling.
pub fn distinct(shape: &[usize], step: f32, seed: u64) -> Tensor {
    let mut rng = StdRng::seed_from_u64(seed);
    let n: usize = shape.iter().product();
    let mut order: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        order.swap(i, rng.random_range(0..=i));
    }
    Tensor::from_vec(shape, order.iter().map(|&k| (k as f32 - n as f32 / 2.0) * step).collect()).unwrap()
}

/// The scalar `Σ c ⊙ f(inputs)` with a fixed random `c`: a non-trivial upstream gradient.
fn objective(
    store: &ParamStore,
    inputs: &[Tensor],
    f: &dyn Fn(&mut Tape, &[Var]) -> Result<Var>,
) -> (f64, Vec<Option<Tensor>>, Vec<Option<Tensor>>) {
    let mut tape = Tape::new(store);
    let vars: Vec<Var> = inputs.iter().map(|t| tape.variable(t.clone())).collect();
    let out = f(&mut tape, &vars).unwrap();
    let c = random(tape.value(out).shape(), -1.0, 1.0, 99);
    let loss = ops::dot_const(&mut tape, out, &c).unwrap();
    let value = tape.value(loss).data()[0] as f64;
    let grads = tape.backward(loss).unwrap();
    let input_grads = vars.iter().map(|&v| grads.of(v).cloned()).collect();
    (value, input_grads, grads.params().to_vec())
}

/// Compares the tape's gradients of `Σ c ⊙ f(inputs)` — for every input and every
/// parameter of `store` — with central differences at up to `probes` coordinates each.
pub fn check_gradients(
    store: &mut ParamStore,
    inputs: &[Tensor],
    probes: usize,
    f: &dyn Fn(&mut Tape, &[Var]) -> Result<Var>,
) {
    let eps = 1e-2f32;
    let (_, input_grads, param_grads) = objective(store, inputs, f);
    let close = |analytic: f32, numeric: f64, what: &str| {
        let tol = 2e-3 + 2e-2 * (analytic.abs() as f64).max(numeric.abs());
        assert!((analytic as f64 - numeric).abs() <= tol, "{what}: analytic {analytic} vs numeric {numeric}");
    };
    let mut rng = StdRng::seed_from_u64(7);
    for (k, input) in inputs.iter().enumerate() {
        let grad = input_grads[k].as_ref().expect("every input gets a gradient");
        assert_eq!(grad.shape(), input.shape());
        for _ in 0..probes.min(input.len()) {
            let i = rng.random_range(0..input.len());
            let eval = |delta: f32| {
                let mut moved = inputs.to_vec();
                moved[k].data_mut()[i] += delta;
                objective(store, &moved, f).0
            };
            let numeric = (eval(eps) - eval(-eps)) / (2.0 * eps as f64);
            close(grad.data()[i], numeric, &format!("input {k}[{i}]"));
        }
    }
    let ids: Vec<_> = store.iter().map(|(id, name, _)| (id, name.to_string())).collect();
    for (id, name) in ids {
        let grad = param_grads[id.index()].clone().expect("every parameter gets a gradient");
        assert_eq!(grad.shape(), store.get(id).shape());
        for _ in 0..probes.min(grad.len()) {
            let i = rng.random_range(0..grad.len());
            let mut eval = |delta: f32| {
                store.get_mut(id).data_mut()[i] += delta;
                let v = objective(store, inputs, f).0;
                store.get_mut(id).data_mut()[i] -= delta;
                v
            };
            let numeric = (eval(eps) - eval(-eps)) / (2.0 * eps as f64);
            close(grad.data()[i], numeric, &format!("{name}[{i}]"));
        }
    }
}
