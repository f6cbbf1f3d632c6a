//! Optimizers with PyTorch's update formulas (`torch.optim.SGD`, `Adam`, `AdamW`, single-
//! tensor CPU path), gradient clipping by global norm, and learning-rate schedules.

mod adam;
mod clip;
mod schedule;
mod sgd;

pub use adam::{Adam, AdamConfig};
pub use clip::clip_grad_norm;
pub use schedule::{ConstantLr, CosineLr, LrSchedule, StepLr};
pub use sgd::{Sgd, SgdConfig};

use super::store::ParamStore;
use super::tape::Gradients;
use crate::{Error, Result};

/// Something that updates parameters from their gradients.
pub trait Optimizer {
    /// One update of every parameter that has a gradient (others are left alone, as
    /// PyTorch skips parameters whose `.grad` is `None`).
    fn step(&mut self, store: &mut ParamStore, grads: &Gradients) -> Result<()>;
    /// The current learning rate.
    fn lr(&self) -> f32;
    /// Sets the learning rate (the schedule hook: call before [`Optimizer::step`]).
    fn set_lr(&mut self, lr: f32);
}

/// Sets the learning rate from `schedule` at `step` (0-based), then steps.
pub fn step_scheduled(
    opt: &mut dyn Optimizer,
    schedule: &dyn LrSchedule,
    step: usize,
    store: &mut ParamStore,
    grads: &Gradients,
) -> Result<()> {
    opt.set_lr(schedule.lr_at(step));
    opt.step(store, grads)
}

/// Errors unless the gradients were computed for a store of `store`'s size and shapes.
fn check_grads(op: &'static str, store: &ParamStore, grads: &Gradients) -> Result<()> {
    if grads.params().len() != store.len() {
        return Err(Error::shape(
            op,
            format!("{} gradients for {} parameters", grads.params().len(), store.len()),
        ));
    }
    for ((_, name, p), g) in store.iter().zip(grads.params()) {
        if let Some(g) = g {
            if g.shape() != p.shape() {
                return Err(Error::shape(
                    op,
                    format!("gradient {:?} for `{name}` {:?}", g.shape(), p.shape()),
                ));
            }
        }
    }
    Ok(())
}

/// Per-parameter state buffers, created as zeros on first use.
fn state_for(state: &mut Vec<Option<Vec<f32>>>, i: usize, len: usize) -> (&mut Vec<f32>, bool) {
    if state.len() <= i {
        state.resize(i + 1, None);
    }
    let fresh = state[i].is_none();
    (state[i].get_or_insert_with(|| vec![0.0; len]), fresh)
}
