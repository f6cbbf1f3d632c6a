//! PyTorch agrees: the U-Net of `benches/README.md` ("bench-unet"; widths reduced to
//! 4-8-16-32, input 1×2×32×32), with the weights `tools/golden_unet.py` wrote, gives
//! PyTorch's logits, loss, parameter gradients and parameters after two Adam steps, to 1e-4
//! relative.

use pileseg::nn::ops::{dual_objective, DualLossWeights};
use pileseg::nn::optim::{Adam, AdamConfig, Optimizer};
use pileseg::nn::unet::{Unet, UnetBuffers, UnetConfig};
use pileseg::nn::{load_weights, read_weights, ParamStore, Tape};
use pileseg::tensor::{Tensor, Workspace};
use std::collections::HashMap;

const DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden");

/// `max |a − b| ≤ 1e-4 · max(max |b|, 1e-3)`: relative to the tensor's scale.
fn assert_close(what: &str, actual: &Tensor, expected: &Tensor) {
    assert_eq!(actual.shape(), expected.shape(), "{what}");
    let scale = expected.data().iter().fold(1e-3f32, |m, v| m.max(v.abs()));
    let worst = actual.data().iter().zip(expected.data()).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    assert!(worst <= 1e-4 * scale, "{what}: max error {worst} for scale {scale}");
}

fn setup() -> (ParamStore, Unet, HashMap<String, Tensor>) {
    let weights = format!("{DIR}/unet_weights.safetensors");
    let config: UnetConfig =
        serde_json::from_str(&read_weights(&weights).unwrap().metadata["config"]).unwrap();
    let mut store = ParamStore::new();
    let net = Unet::new(&mut store, config, 1).unwrap();
    load_weights(&mut store, &weights).unwrap();
    let expected =
        read_weights(format!("{DIR}/unet_expected.safetensors")).unwrap().tensors.into_iter().collect();
    (store, net, expected)
}

#[test]
fn forward_loss_and_gradients_match_pytorch() {
    let (store, net, expected) = setup();
    let (input, targets) = (&expected["input"], &expected["targets"]);
    let mut tape = Tape::new(&store);
    let x = tape.input(input.clone());
    let logits = net.forward(&mut tape, x).unwrap();
    assert_close("logits", tape.value(logits), &expected["logits"]);
    let loss = dual_objective(&mut tape, logits, targets, DualLossWeights::default(), None).unwrap();
    let value = tape.value(loss).data()[0];
    let want = expected["loss"].data()[0];
    assert!((value - want).abs() <= 1e-4 * want.abs(), "loss {value} vs {want}");
    let grads = tape.backward(loss).unwrap();
    for (id, name, _) in store.iter() {
        assert_close(&format!("grad {name}"), grads.param(id).unwrap(), &expected[&format!("grad.{name}")]);
    }
    // The tape-free path gives the same logits.
    let mut buffers = UnetBuffers::default();
    assert_close("infer logits", net.infer(&store, input, &mut buffers).unwrap(), &expected["logits"]);
}

#[test]
fn two_adam_steps_match_pytorch() {
    let (mut store, net, expected) = setup();
    let (input, targets) = (&expected["input"], &expected["targets"]);
    let mut adam = Adam::new(AdamConfig::adam(1e-3));
    let mut ws = Workspace::new();
    for _ in 0..2 {
        net.train_step(&mut store, &mut adam, input, targets, DualLossWeights::default(), &mut ws).unwrap();
    }
    assert_eq!(adam.lr(), 1e-3);
    for (_, name, p) in store.iter() {
        assert_close(&format!("after adam {name}"), p, &expected[&format!("adam2.{name}")]);
    }
}
