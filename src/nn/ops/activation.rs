//! Element-wise activations: ReLU and the logistic sigmoid. Both differentiate from their
//! saved output: relu′ = [y > 0], σ′ = y (1 − y).

use crate::nn::tape::{Tape, Var};
use crate::Result;

/// The logistic function `1 / (1 + e^−x)`, without overflow for any finite `x` (the
/// tensor module's scalar kernel).
pub use crate::tensor::sigmoid as sigmoid_f32;

/// Multiplies `grad` by `[y > 0]` in place: the ReLU backward from its output `y`.
pub fn relu_mask_in_place(grad: &mut [f32], y: &[f32]) {
    grad.iter_mut().zip(y).for_each(|(g, &y)| {
        if y <= 0.0 {
            *g = 0.0;
        }
    });
}

fn unary(
    tape: &mut Tape<'_>,
    a: Var,
    f: impl Fn(f32) -> f32 + Sync + Send,
    df_from_y: fn(f32, f32) -> f32,
) -> Result<Var> {
    let out = tape.value(a).map(f);
    Ok(tape.record(&[a], out, move |v, mut g, sink| {
        g.zip_map_inplace(v.output().data(), df_from_y);
        sink.add(a, g);
        Ok(())
    }))
}

/// `max(x, 0)`.
pub fn relu(tape: &mut Tape<'_>, a: Var) -> Result<Var> {
    unary(tape, a, |x| x.max(0.0), |g, y| if y > 0.0 { g } else { 0.0 })
}

/// `σ(x) = 1 / (1 + e^−x)`.
pub fn sigmoid(tape: &mut Tape<'_>, a: Var) -> Result<Var> {
    unary(tape, a, sigmoid_f32, |g, y| g * y * (1.0 - y))
}
