//! The weighted logistic loss of Grard et al. (2018), and the dual objective built on it.
//!
//! For logits `X` and binary targets `Y` of one map,
//! `l(λ, Y, X) = −Σ_p [ (1−Y_p) log(1−σ(X_p)) + λ Y_p log σ(X_p) ]`.
//! With `log σ(x) = −softplus(−x)` and `log(1−σ(x)) = −softplus(x)` this is
//! `Σ_p [ (1−Y_p) softplus(X_p) + λ Y_p softplus(−X_p) ]`, finite for any finite logit,
//! and `∂l/∂X_p = (1−Y_p) σ(X_p) − λ Y_p σ(−X_p)`.
//!
//! Sums run over pixels and channels and are averaged over the batch. An optional
//! `valid` map (1 = counted, 0 = ignored, e.g. pixels without depth) weights each pixel.

use super::activation::sigmoid_f32;
use crate::nn::tape::{Tape, Var};
use crate::tensor::Tensor;
use crate::{Error, Result};

/// `softplus(x) = log(1 + eˣ)`, computed as `max(x, 0) + log1p(e^−|x|)` (the tensor
/// module's scalar kernel).
pub use crate::tensor::softplus as softplus_f32;

/// Weights of the dual objective `L = l(λe, E, Ê) + Σ_s l(λm, M_s, M̂_s)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DualLossWeights {
    /// λe, the weight of contour pixels (paper: 10).
    pub contour: f32,
    /// λm, the weight of mask pixels (paper: 1).
    pub mask: f32,
}

impl Default for DualLossWeights {
    fn default() -> Self {
        DualLossWeights { contour: 10.0, mask: 1.0 }
    }
}

fn check(logits: &Tensor, targets: &Tensor, lambdas: &[f32], valid: Option<&Tensor>) -> Result<[usize; 4]> {
    let s = logits.shape();
    if s.len() != 4 || targets.shape() != s {
        return Err(Error::shape(
            "weighted_logistic",
            format!("logits {s:?} and targets {:?} must be the same [N, C, H, W]", targets.shape()),
        ));
    }
    let [n, c, h, w] = [s[0], s[1], s[2], s[3]];
    if lambdas.len() != c {
        return Err(Error::shape("weighted_logistic", format!("{} weights for {c} channels", lambdas.len())));
    }
    if let Some(m) = valid {
        if m.shape() != [n, 1, h, w] && m.shape() != s {
            return Err(Error::shape(
                "weighted_logistic",
                format!("valid map {:?} must be [{n}, 1, {h}, {w}] or {s:?}", m.shape()),
            ));
        }
    }
    Ok([n, c, h, w])
}

/// Per-pixel weight of the `valid` map at logit index `i` (plane `nc`, pixel `p`).
fn valid_at(valid: Option<&Tensor>, c: usize, plane: usize, p: usize, hw: usize) -> f32 {
    match valid {
        None => 1.0,
        Some(m) if m.shape()[1] == 1 && c != 1 => m.data()[(plane / c) * hw + p],
        Some(m) => m.data()[plane * hw + p],
    }
}

/// `Σ_c l(λ_c, Y_c, X_c) / N` over logits `[N, C, H, W]` with one weight per channel;
/// `valid` is `[N, 1, H, W]` (shared by the channels) or `[N, C, H, W]`. A scalar.
pub fn weighted_logistic_channels(
    tape: &mut Tape<'_>,
    logits: Var,
    targets: &Tensor,
    lambdas: &[f32],
    valid: Option<&Tensor>,
) -> Result<Var> {
    let x = tape.value(logits);
    let [n, c, h, w] = check(x, targets, lambdas, valid)?;
    let hw = h * w;
    let mut total = 0.0f64;
    let mut grad = crate::tensor::recycle::zeroed(x.len());
    let inv_n = 1.0 / n as f32;
    for plane in 0..n * c {
        let lambda = lambdas[plane % c];
        let base = plane * hw;
        let mut plane_sum = 0.0f64;
        for p in 0..hw {
            let (xv, yv) = (x.data()[base + p], targets.data()[base + p]);
            let wv = valid_at(valid, c, plane, p, hw);
            let l = (1.0 - yv) * softplus_f32(xv) + lambda * yv * softplus_f32(-xv);
            plane_sum += (wv * l) as f64;
            grad[base + p] = wv * ((1.0 - yv) * sigmoid_f32(xv) - lambda * yv * sigmoid_f32(-xv)) * inv_n;
        }
        total += plane_sum;
    }
    let grad = Tensor::from_vec(x.shape(), grad)?;
    let loss = Tensor::scalar((total / n as f64) as f32);
    Ok(tape.record(&[logits], loss, move |_, g, sink| {
        let s = g.data()[0];
        let mut grad = grad;
        if s != 1.0 {
            grad.data_mut().iter_mut().for_each(|v| *v *= s);
        }
        sink.add(logits, grad);
        Ok(())
    }))
}

/// `l(λ, Y, X) / N` with one weight for every channel (see the module doc).
pub fn weighted_logistic(
    tape: &mut Tape<'_>,
    logits: Var,
    targets: &Tensor,
    lambda: f32,
    valid: Option<&Tensor>,
) -> Result<Var> {
    let c = tape.value(logits).shape().get(1).copied().unwrap_or(0);
    weighted_logistic_channels(tape, logits, targets, &vec![lambda; c], valid)
}

/// The dual objective over logits `[N, 1+S, H, W]`: channel 0 is the contour map
/// (weight λe), channels 1.. the masks of S seeds (weight λm each).
pub fn dual_objective(
    tape: &mut Tape<'_>,
    logits: Var,
    targets: &Tensor,
    weights: DualLossWeights,
    valid: Option<&Tensor>,
) -> Result<Var> {
    let c = tape.value(logits).shape().get(1).copied().unwrap_or(0);
    if c < 1 {
        return Err(Error::shape("dual_objective", "logits need a contour channel"));
    }
    let mut lambdas = vec![weights.mask; c];
    lambdas[0] = weights.contour;
    weighted_logistic_channels(tape, logits, targets, &lambdas, valid)
}
