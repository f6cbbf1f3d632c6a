//! Gradient clipping by global norm, as `torch.nn.utils.clip_grad_norm_`:
//! `n = ‖(‖g_i‖₂)_i‖₂`; every gradient is multiplied by `min(1, max_norm / (n + 1e-6))`.

use crate::nn::tape::Gradients;
use crate::{Error, Result};

/// Scales all parameter gradients so their global L2 norm is at most `max_norm`; returns
/// the norm before clipping.
pub fn clip_grad_norm(grads: &mut Gradients, max_norm: f32) -> Result<f32> {
    if max_norm.is_nan() || max_norm <= 0.0 {
        return Err(Error::invalid("max_norm", format!("{max_norm} must be positive")));
    }
    let total: f64 =
        grads.params_mut().map(|g| g.data().iter().map(|&v| (v as f64) * (v as f64)).sum::<f64>()).sum();
    let norm = total.sqrt() as f32;
    let coef = (max_norm / (norm + 1e-6)).min(1.0);
    if coef < 1.0 {
        grads.params_mut().for_each(|g| g.data_mut().iter_mut().for_each(|v| *v *= coef));
    }
    Ok(norm)
}
