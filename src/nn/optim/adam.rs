//! Adam (Kingma & Ba) and AdamW (Loshchilov & Hutter), as `torch.optim.Adam` / `AdamW`:
//! AdamW first decays `p ← p (1 − lr·wd)`; Adam instead adds `wd·p` to the gradient. Then
//! `m ← m + (1−β1)(g − m)`, `v ← β2 v + (1−β2) g²`, and with `t` the step count,
//! `p ← p − (lr / (1−β1ᵗ)) · m / (√v / √(1−β2ᵗ) + ε)`.

use super::{check_grads, state_for, Optimizer};
use crate::nn::store::ParamStore;
use crate::nn::tape::Gradients;
use crate::Result;

/// Hyper-parameters of [`Adam`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdamConfig {
    /// Learning rate.
    pub lr: f32,
    /// β1, the decay of the first moment.
    pub beta1: f32,
    /// β2, the decay of the second moment.
    pub beta2: f32,
    /// ε added to the denominator.
    pub eps: f32,
    /// Weight decay: L2 in the gradient (Adam) or decoupled (AdamW).
    pub weight_decay: f32,
    /// Decoupled weight decay: AdamW.
    pub decoupled: bool,
}

impl AdamConfig {
    /// Adam with PyTorch's defaults and learning rate `lr`.
    pub fn adam(lr: f32) -> Self {
        AdamConfig { lr, beta1: 0.9, beta2: 0.999, eps: 1e-8, weight_decay: 0.0, decoupled: false }
    }

    /// AdamW with PyTorch's defaults (weight decay 0.01) and learning rate `lr`.
    pub fn adamw(lr: f32) -> Self {
        AdamConfig { weight_decay: 0.01, decoupled: true, ..AdamConfig::adam(lr) }
    }
}

/// Adam or AdamW (see the module doc).
#[derive(Clone, Debug)]
pub struct Adam {
    /// Hyper-parameters; `lr` is what a schedule changes.
    pub config: AdamConfig,
    first: Vec<Option<Vec<f32>>>,
    second: Vec<Option<Vec<f32>>>,
    steps: Vec<u64>,
}

impl Adam {
    /// A new optimizer with no state.
    pub fn new(config: AdamConfig) -> Self {
        Adam { config, first: Vec::new(), second: Vec::new(), steps: Vec::new() }
    }
}

impl Optimizer for Adam {
    fn step(&mut self, store: &mut ParamStore, grads: &Gradients) -> Result<()> {
        check_grads("adam", store, grads)?;
        let c = self.config;
        self.steps.resize(store.len(), 0);
        for (i, (p, g)) in store.tensors_mut().iter_mut().zip(grads.params()).enumerate() {
            let Some(g) = g else { continue };
            self.steps[i] += 1;
            let t = self.steps[i] as i32;
            let step_size = (c.lr as f64 / (1.0 - (c.beta1 as f64).powi(t))) as f32;
            let bc2_sqrt = (1.0 - (c.beta2 as f64).powi(t)).sqrt() as f32;
            let (m, _) = state_for(&mut self.first, i, p.len());
            let (v, _) = state_for(&mut self.second, i, p.len());
            let (l2, decay) =
                if c.decoupled { (0.0, 1.0 - c.lr * c.weight_decay) } else { (c.weight_decay, 1.0) };
            for (((p, &g), m), v) in p.data_mut().iter_mut().zip(g.data()).zip(m.iter_mut()).zip(v.iter_mut())
            {
                *p *= decay;
                let g = g + l2 * *p;
                *m += (1.0 - c.beta1) * (g - *m);
                *v = c.beta2 * *v + (1.0 - c.beta2) * g * g;
                *p -= step_size * *m / (v.sqrt() / bc2_sqrt + c.eps);
            }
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

/// Adam's state per parameter: first moments, second moments, step counts.
pub type AdamStateRef<'a> = (&'a [Option<Vec<f32>>], &'a [Option<Vec<f32>>], &'a [u64]);

impl Adam {
    /// The state for a checkpoint: per parameter (store order) the first and second
    /// moments (`None` before its first step) and its step count.
    pub fn state(&self) -> AdamStateRef<'_> {
        (&self.first, &self.second, &self.steps)
    }

    /// Restores a state taken by [`Adam::state`] (resuming a run).
    pub fn set_state(
        &mut self,
        first: Vec<Option<Vec<f32>>>,
        second: Vec<Option<Vec<f32>>>,
        steps: Vec<u64>,
    ) {
        self.first = first;
        self.second = second;
        self.steps = steps;
    }
}
