//! The weighted logistic loss on analytic cases: `l(λ, Y, X) = Σ (1−Y) softplus(X) +
//! λ Y softplus(−X)` over pixels, averaged over the batch; finite at logits ±100.

use pileseg::nn::ops::{dual_objective, weighted_logistic, DualLossWeights};
use pileseg::nn::{ParamStore, Tape};
use pileseg::tensor::Tensor;

/// Loss and gradient for logits/targets of shape `shape`.
fn loss(
    shape: &[usize],
    logits: &[f32],
    targets: &[f32],
    lambda: f32,
    valid: Option<&Tensor>,
) -> (f32, Vec<f32>) {
    let store = ParamStore::new();
    let mut tape = Tape::new(&store);
    let x = tape.variable(Tensor::from_vec(shape, logits.to_vec()).unwrap());
    let y = Tensor::from_vec(shape, targets.to_vec()).unwrap();
    let l = weighted_logistic(&mut tape, x, &y, lambda, valid).unwrap();
    let value = tape.value(l).data()[0];
    (value, tape.backward(l).unwrap().of(x).unwrap().data().to_vec())
}

#[test]
fn extreme_logits_give_exact_finite_values() {
    // X = −100, Y = 1: λ·softplus(100) = 100λ, ∂ = −λσ(100) = −λ.
    // X = 100, Y = 0: softplus(100) = 100, ∂ = σ(100) = 1.  X = 100, Y = 1 and X = −100,
    // Y = 0: ≈ e^−100 and ∂ ≈ 0.
    let (l, g) = loss(&[1, 1, 2, 2], &[-100.0, 100.0, 100.0, -100.0], &[1.0, 0.0, 1.0, 0.0], 10.0, None);
    assert!((l - 1100.0).abs() < 1e-3, "{l}");
    let want = [-10.0, 1.0, 0.0, 0.0];
    for (g, w) in g.iter().zip(want) {
        assert!(g.is_finite() && (g - w).abs() < 1e-6, "{g} vs {w}");
    }
}

#[test]
fn zero_logits_cost_log2_per_pixel_weighted_by_lambda() {
    // σ(0) = 1/2: each background pixel costs ln 2, each foreground pixel λ ln 2;
    // ∂ = 1/2 for background, −λ/2 for foreground.
    let (l, g) = loss(&[1, 1, 1, 3], &[0.0; 3], &[0.0, 1.0, 1.0], 4.0, None);
    assert!((l - 9.0 * std::f32::consts::LN_2).abs() < 1e-5, "{l}");
    assert_eq!(g, vec![0.5, -2.0, -2.0]);
}

#[test]
fn batch_is_averaged_and_ignored_pixels_do_not_count() {
    let one = loss(&[1, 1, 1, 2], &[0.3, -1.2], &[1.0, 0.0], 10.0, None);
    let two = loss(&[2, 1, 1, 2], &[0.3, -1.2, 0.3, -1.2], &[1.0, 0.0, 1.0, 0.0], 10.0, None);
    assert!((one.0 - two.0).abs() < 1e-6);
    assert!((one.1[0] / 2.0 - two.1[0]).abs() < 1e-7);
    let valid = Tensor::from_vec(&[1, 1, 1, 2], vec![1.0, 0.0]).unwrap();
    let masked = loss(&[1, 1, 1, 2], &[0.3, -1.2], &[1.0, 0.0], 10.0, Some(&valid));
    let first = loss(&[1, 1, 1, 1], &[0.3], &[1.0], 10.0, None);
    assert!((masked.0 - first.0).abs() < 1e-6);
    assert_eq!(masked.1[1], 0.0);
}

#[test]
fn dual_objective_weights_contours_by_lambda_e_and_masks_by_lambda_m() {
    // channel 0 (contours) with λe = 10, channels 1 and 2 (two seeds' masks) with λm = 1
    let store = ParamStore::new();
    let mut tape = Tape::new(&store);
    let x = tape.variable(Tensor::zeros(&[1, 3, 1, 1]));
    let targets = Tensor::full(&[1, 3, 1, 1], 1.0);
    let l = dual_objective(&mut tape, x, &targets, DualLossWeights::default(), None).unwrap();
    assert!((tape.value(l).data()[0] - 12.0 * std::f32::consts::LN_2).abs() < 1e-5);
    assert_eq!(tape.backward(l).unwrap().of(x).unwrap().data(), &[-5.0, -0.5, -0.5]);
}

#[test]
fn mismatched_shapes_are_errors() {
    let store = ParamStore::new();
    let mut tape = Tape::new(&store);
    let x = tape.variable(Tensor::zeros(&[1, 2, 3, 3]));
    assert!(weighted_logistic(&mut tape, x, &Tensor::zeros(&[1, 2, 3, 4]), 1.0, None).is_err());
    let bad_valid = Tensor::zeros(&[1, 2, 2, 2]);
    assert!(weighted_logistic(&mut tape, x, &Tensor::zeros(&[1, 2, 3, 3]), 1.0, Some(&bad_valid)).is_err());
    let flat = tape.variable(Tensor::zeros(&[9]));
    let e = weighted_logistic(&mut tape, flat, &Tensor::zeros(&[9]), 1.0, None).unwrap_err();
    assert!(e.to_string().contains("weighted_logistic"), "{e}");
}
