//! The tape itself: scalar-only backward, accumulation into shared nodes, parameters
//! borrowed once, constants and unreachable parameters without gradients.

use pileseg::nn::{ops, ParamStore, Tape};
use pileseg::tensor::Tensor;

#[test]
fn backward_needs_a_scalar() {
    let store = ParamStore::new();
    let mut tape = Tape::new(&store);
    let x = tape.variable(Tensor::zeros(&[2]));
    let e = tape.backward(x).unwrap_err();
    assert!(e.to_string().contains("backward") && e.to_string().contains("[2]"), "{e}");
}

#[test]
fn parameters_are_one_node_and_accumulate_every_use() {
    let mut store = ParamStore::new();
    let w = store.add("w", Tensor::from_vec(&[2], vec![3.0, -1.0]).unwrap()).unwrap();
    let unused = store.add("unused", Tensor::zeros(&[1])).unwrap();
    let mut tape = Tape::new(&store);
    let (a, b) = (tape.param(w), tape.param(w));
    assert_eq!(a, b);
    let c = tape.input(Tensor::from_vec(&[2], vec![2.0, 5.0]).unwrap());
    // L = Σ w·w + Σ w·c + Σ w  ⇒  ∂L/∂w = 2w + c + 1
    let sq = ops::mul(&mut tape, a, b).unwrap();
    let wc = ops::mul(&mut tape, a, c).unwrap();
    let t1 = ops::add(&mut tape, sq, wc).unwrap();
    let t2 = ops::add(&mut tape, t1, a).unwrap();
    let loss = ops::sum(&mut tape, t2).unwrap();
    assert_eq!(tape.value(loss).data(), &[9.0 + 1.0 + 6.0 - 5.0 + 2.0]);
    let grads = tape.backward(loss).unwrap();
    assert_eq!(grads.param(w).unwrap().data(), &[9.0, 4.0]);
    assert!(grads.param(unused).is_none());
}

#[test]
fn constants_record_nothing() {
    let store = ParamStore::new();
    let mut tape = Tape::new(&store);
    let c = tape.input(Tensor::full(&[3], 2.0));
    let y = ops::relu(&mut tape, c).unwrap();
    assert!(!tape.requires_grad(y));
    let s = ops::sum(&mut tape, y).unwrap();
    let grads = tape.backward(s).unwrap();
    assert!(grads.of(c).is_none());
}
