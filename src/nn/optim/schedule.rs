//! Learning-rate schedules: the hook an optimizer's `set_lr` is driven by. Any
//! `Fn(usize) -> f32` is a schedule too.

/// The learning rate at a 0-based optimizer step.
pub trait LrSchedule {
    /// The learning rate to use for step `step`.
    fn lr_at(&self, step: usize) -> f32;
}

impl<F: Fn(usize) -> f32> LrSchedule for F {
    fn lr_at(&self, step: usize) -> f32 {
        self(step)
    }
}

/// A fixed learning rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantLr(pub f32);

impl LrSchedule for ConstantLr {
    fn lr_at(&self, _step: usize) -> f32 {
        self.0
    }
}

/// `base · γ^⌊step / every⌋`, as `torch.optim.lr_scheduler.StepLR`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLr {
    /// The initial learning rate.
    pub base: f32,
    /// The factor applied every `every` steps.
    pub gamma: f32,
    /// The period in steps (≥ 1).
    pub every: usize,
}

impl LrSchedule for StepLr {
    fn lr_at(&self, step: usize) -> f32 {
        self.base * self.gamma.powi((step / self.every.max(1)) as i32)
    }
}

/// Cosine annealing from `base` to `min` over `steps`, then `min`
/// (`torch.optim.lr_scheduler.CosineAnnealingLR` without restarts).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CosineLr {
    /// The initial learning rate.
    pub base: f32,
    /// The final learning rate.
    pub min: f32,
    /// The length of the annealing in steps.
    pub steps: usize,
}

impl LrSchedule for CosineLr {
    fn lr_at(&self, step: usize) -> f32 {
        let t = step.min(self.steps) as f64 / self.steps.max(1) as f64;
        (self.min as f64 + (self.base - self.min) as f64 * 0.5 * (1.0 + (std::f64::consts::PI * t).cos()))
            as f32
    }
}
