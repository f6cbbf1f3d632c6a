//! Stochastic gradient descent with momentum, dampening, Nesterov and L2 weight decay,
//! as `torch.optim.SGD`:
//! `g ← g + wd·p`; `b ← g` (first step) or `b ← μ b + (1−τ) g`; `g ← g + μ b` (Nesterov)
//! or `g ← b`; `p ← p − lr·g`.

use super::{check_grads, state_for, Optimizer};
use crate::nn::store::ParamStore;
use crate::nn::tape::Gradients;
use crate::Result;

/// Hyper-parameters of [`Sgd`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SgdConfig {
    /// Learning rate.
    pub lr: f32,
    /// Momentum μ (0 = plain SGD).
    pub momentum: f32,
    /// Dampening τ of the momentum.
    pub dampening: f32,
    /// L2 weight decay added to the gradient.
    pub weight_decay: f32,
    /// Nesterov momentum.
    pub nesterov: bool,
}

impl Default for SgdConfig {
    fn default() -> Self {
        SgdConfig { lr: 1e-2, momentum: 0.0, dampening: 0.0, weight_decay: 0.0, nesterov: false }
    }
}

/// SGD (see the module doc).
#[derive(Clone, Debug)]
pub struct Sgd {
    /// Hyper-parameters; `lr` is what a schedule changes.
    pub config: SgdConfig,
    momentum: Vec<Option<Vec<f32>>>,
}

impl Sgd {
    /// A new optimizer with no state.
    pub fn new(config: SgdConfig) -> Self {
        Sgd { config, momentum: Vec::new() }
    }
}

impl Optimizer for Sgd {
    fn step(&mut self, store: &mut ParamStore, grads: &Gradients) -> Result<()> {
        check_grads("sgd", store, grads)?;
        let c = self.config;
        let mut g_eff = Vec::new();
        for (i, (p, g)) in store.tensors_mut().iter_mut().zip(grads.params()).enumerate() {
            let Some(g) = g else { continue };
            g_eff.clear();
            g_eff.extend(g.data().iter().zip(p.data()).map(|(&g, &p)| g + c.weight_decay * p));
            if c.momentum != 0.0 {
                let (buf, fresh) = state_for(&mut self.momentum, i, p.len());
                if fresh {
                    buf.copy_from_slice(&g_eff);
                } else {
                    buf.iter_mut()
                        .zip(&g_eff)
                        .for_each(|(b, &g)| *b = c.momentum * *b + (1.0 - c.dampening) * g);
                }
                if c.nesterov {
                    g_eff.iter_mut().zip(buf.iter()).for_each(|(g, &b)| *g += c.momentum * b);
                } else {
                    g_eff.copy_from_slice(buf);
                }
            }
            p.data_mut().iter_mut().zip(&g_eff).for_each(|(p, &g)| *p -= c.lr * g);
        }
        Ok(())
    }

    fn lr(&self) -> f32 {
        self.config.lr
    }

    fn set_lr(&mut self, lr: f32) {
        self.config.lr = lr;
    }
}
