//! Optimizers against `torch.optim` traces (tools/golden_optim.py), gradient clipping
//! against `clip_grad_norm_`, and the learning-rate schedules against their formulas.

use pileseg::nn::optim::{
    clip_grad_norm, step_scheduled, Adam, AdamConfig, ConstantLr, CosineLr, LrSchedule, Optimizer, Sgd,
    SgdConfig, StepLr,
};
use pileseg::nn::{ops, read_weights, Gradients, ParamStore, Tape};
use pileseg::tensor::Tensor;
use std::collections::HashMap;

fn golden() -> HashMap<String, Tensor> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/optim_expected.safetensors");
    read_weights(path).unwrap().tensors.into_iter().collect()
}

/// Gradients equal to `grads[i]` for parameter `i`: the gradient of `Σ_i g_i · p_i`.
fn fixed_grads(store: &ParamStore, grads: &[Tensor]) -> Gradients {
    let mut tape = Tape::new(store);
    let ids: Vec<_> = store.iter().map(|(id, _, _)| id).collect();
    let mut total = None;
    for (id, g) in ids.into_iter().zip(grads) {
        let p = tape.param(id);
        let term = ops::dot_const(&mut tape, p, g).unwrap();
        total = Some(match total {
            None => term,
            Some(t) => ops::add(&mut tape, t, term).unwrap(),
        });
    }
    tape.backward(total.unwrap()).unwrap()
}

fn row(t: &Tensor, i: usize) -> Tensor {
    let n = t.shape()[1];
    Tensor::from_vec(&[n], t.data()[i * n..(i + 1) * n].to_vec()).unwrap()
}

fn run(opt: &mut dyn Optimizer, g: &HashMap<String, Tensor>) -> Tensor {
    let mut store = ParamStore::new();
    let id = store.add("p", g["p0"].clone()).unwrap();
    for i in 0..3 {
        let grads = fixed_grads(&store, &[row(&g["grads"], i)]);
        opt.step(&mut store, &grads).unwrap();
    }
    store.get(id).clone()
}

fn assert_close(what: &str, a: &Tensor, b: &Tensor) {
    for (x, y) in a.data().iter().zip(b.data()) {
        assert!((x - y).abs() <= 1e-5 * y.abs().max(1.0), "{what}: {:?} vs {:?}", a.data(), b.data());
    }
}

#[test]
fn updates_match_torch_optim() {
    let g = golden();
    let sgd = SgdConfig { lr: 0.1, momentum: 0.9, dampening: 0.1, weight_decay: 0.01, nesterov: false };
    assert_close("sgd", &run(&mut Sgd::new(sgd), &g), &g["sgd"]);
    let nesterov = SgdConfig { dampening: 0.0, nesterov: true, ..sgd };
    assert_close("nesterov", &run(&mut Sgd::new(nesterov), &g), &g["nesterov"]);
    let adam = AdamConfig { weight_decay: 0.1, ..AdamConfig::adam(0.01) };
    assert_close("adam_l2", &run(&mut Adam::new(adam), &g), &g["adam_l2"]);
    let adamw = AdamConfig { weight_decay: 0.1, ..AdamConfig::adamw(0.01) };
    assert_close("adamw", &run(&mut Adam::new(adamw), &g), &g["adamw"]);
}

#[test]
fn clipping_matches_clip_grad_norm() {
    let g = golden();
    let mut store = ParamStore::new();
    store.add("a", Tensor::zeros(&[7])).unwrap();
    store.add("b", Tensor::zeros(&[3])).unwrap();
    let a = Tensor::from_vec(&[7], row(&g["grads"], 0).data().iter().map(|v| v * 3.0).collect()).unwrap();
    let b = Tensor::from_vec(&[3], vec![1.0, -2.0, 0.5]).unwrap();
    let mut grads = fixed_grads(&store, &[a, b]);
    let norm = clip_grad_norm(&mut grads, 1.5).unwrap();
    assert!((norm - g["clip_norm"].data()[0]).abs() < 1e-5 * norm);
    assert_close("clip a", grads.params()[0].as_ref().unwrap(), &g["clip_a"]);
    assert_close("clip b", grads.params()[1].as_ref().unwrap(), &g["clip_b"]);
    // Below the threshold nothing changes; a non-positive threshold is an error.
    let before = grads.params()[1].clone().unwrap();
    clip_grad_norm(&mut grads, 100.0).unwrap();
    assert_eq!(grads.params()[1].as_ref().unwrap(), &before);
    assert!(clip_grad_norm(&mut grads, 0.0).is_err());
}

#[test]
fn schedules_follow_their_formulas_and_drive_the_optimizer() {
    let step = StepLr { base: 0.1, gamma: 0.5, every: 10 };
    assert_eq!((step.lr_at(0), step.lr_at(9), step.lr_at(10), step.lr_at(25)), (0.1, 0.1, 0.05, 0.025));
    let cosine = CosineLr { base: 1.0, min: 0.0, steps: 100 };
    assert!(
        (cosine.lr_at(50) - 0.5).abs() < 1e-6
            && cosine.lr_at(100).abs() < 1e-6
            && cosine.lr_at(200).abs() < 1e-6
    );
    assert_eq!(ConstantLr(3e-4).lr_at(1000), 3e-4);
    let warmup = |s: usize| 1e-3 * ((s + 1) as f32 / 10.0).min(1.0);
    // Plain SGD: p ← p − lr·g with the scheduled lr at each step.
    let mut store = ParamStore::new();
    let id = store.add("p", Tensor::zeros(&[1])).unwrap();
    let mut sgd = Sgd::new(SgdConfig::default());
    for s in 0..3 {
        let grads = fixed_grads(&store, &[Tensor::full(&[1], 1.0)]);
        step_scheduled(&mut sgd, &warmup, s, &mut store, &grads).unwrap();
    }
    let expected = -(1e-4 + 2e-4 + 3e-4);
    assert!((store.get(id).data()[0] - expected).abs() < 1e-9, "{}", store.get(id).data()[0]);
    assert!((sgd.lr() - 3e-4).abs() < 1e-9);
}

#[test]
fn gradients_of_another_store_are_an_error() {
    let mut small = ParamStore::new();
    small.add("p", Tensor::zeros(&[2])).unwrap();
    let grads = fixed_grads(&small, &[Tensor::full(&[2], 1.0)]);
    let mut big = ParamStore::new();
    big.add("p", Tensor::zeros(&[2])).unwrap();
    big.add("q", Tensor::zeros(&[2])).unwrap();
    assert!(Adam::new(AdamConfig::adam(0.1)).step(&mut big, &grads).is_err());
    let mut other = ParamStore::new();
    other.add("p", Tensor::zeros(&[3])).unwrap();
    let err = Sgd::new(SgdConfig::default()).step(&mut other, &grads).unwrap_err();
    assert!(err.to_string().contains("`p`"), "{err}");
}
