//! Helpers shared by the model tests.
#![allow(dead_code)]

use pileseg::model::{FcnDol, TrainEvent, TrainScene, Trainer};
use pileseg::nn::Tape;
use pileseg::tensor::Tensor;

/// Runs `trainer` on `train` (no validation) and returns the mean loss of every epoch.
pub fn epoch_losses(trainer: &mut Trainer, train: &[TrainScene]) -> Vec<f32> {
    let mut losses = Vec::new();
    trainer
        .run(train, &[], &mut |e| {
            if let TrainEvent::Epoch(r) = e {
                losses.push(r.train_loss)
            }
        })
        .unwrap();
    losses
}

/// The logits of the taped forward of `x`.
pub fn taped_forward(model: &FcnDol, x: &Tensor) -> Tensor {
    let mut tape = Tape::new(&model.store);
    let v = tape.input_ref(x);
    let y = model.forward(&mut tape, v).unwrap();
    tape.value(y).clone()
}

/// Every parameter of `model`, in registration order.
pub fn weights(model: &FcnDol) -> Vec<f32> {
    model.store.iter().flat_map(|(_, _, t)| t.data().to_vec()).collect()
}
