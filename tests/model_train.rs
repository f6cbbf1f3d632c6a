//! Training end to end on synthetic box piles: a tiny model trained for seconds beats a
//! constant predictor, the same seed gives the same weights, and a resumed run equals an
//! uninterrupted one.

mod model_util;

use model_util::{epoch_losses, weights};
use pileseg::model::synthetic::box_piles;
use pileseg::model::{iou, FcnDol, FcnDolConfig, Phase, Segmenter, TrainOptions, Trainer};

fn options(epochs: usize, seed: u64) -> TrainOptions {
    TrainOptions {
        phase: Phase::Dual,
        epochs,
        lr: 1e-2,
        batch: 4,
        seed,
        checkpoint_every: 0,
        ..TrainOptions::default()
    }
}

#[test]
fn tiny_model_beats_a_constant_predictor() {
    let config = FcnDolConfig::tiny();
    let train = box_piles(16, 100, &config).unwrap();
    let test = box_piles(6, 9000, &config).unwrap();
    let opts = TrainOptions { phase: Phase::Mask, ..options(6, 7) };
    let mut trainer = Trainer::new(FcnDol::new(&config, 1).unwrap(), opts).unwrap();
    let losses = epoch_losses(&mut trainer, &train);
    assert!(losses.last().unwrap() < &(losses[0] * 0.8), "loss did not drop: {losses:?}");
    let mut seg = Segmenter::new(trainer.model.clone());
    seg.set_threshold(0.5).unwrap();
    let (mut model_iou, mut constant_iou, mut n) = (0.0, 0.0, 0);
    for scene in &test {
        for (id, click) in scene.interior_clicks() {
            let gt = scene.mask(id);
            model_iou += iou(&seg.segment(&scene.depth, click).unwrap(), &gt);
            // The best constant mask is all-ones: IoU = object area / image area.
            constant_iou += iou(&gt.map(|_| 1u8), &gt);
            n += 1;
        }
    }
    let (model_iou, constant_iou) = (model_iou / n as f64, constant_iou / n as f64);
    eprintln!("model IoU {model_iou:.3}, constant {constant_iou:.3}, losses {losses:?}");
    assert!(model_iou > constant_iou + 0.05, "model {model_iou} vs constant {constant_iou}");
}

fn train_quick(epochs: usize, checkpoint: Option<std::path::PathBuf>, resume: bool) -> FcnDol {
    let config = FcnDolConfig::tiny();
    let train = box_piles(3, 500, &config).unwrap();
    let mut trainer = if resume {
        Trainer::resume(checkpoint.as_ref().unwrap(), Some(epochs)).unwrap()
    } else {
        let opts = TrainOptions { checkpoint, checkpoint_every: 2, ..options(epochs, 3) };
        Trainer::new(FcnDol::new(&config, 5).unwrap(), opts).unwrap()
    };
    trainer.run(&train, &train[..1], &mut |_| {}).unwrap();
    trainer.model
}

#[test]
fn same_seed_same_weights_and_resume_continues_exactly() {
    let dir = std::env::temp_dir().join(format!("pileseg_model_resume_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ckpt = dir.join("run.ckpt.safetensors");
    let straight = train_quick(2, None, false);
    let again = train_quick(2, None, false);
    let first_half = train_quick(1, Some(ckpt.clone()), false);
    let resumed = train_quick(2, Some(ckpt.clone()), true);
    assert_eq!(weights(&straight), weights(&again), "same seed, different weights");
    assert_ne!(weights(&first_half), weights(&straight));
    assert_eq!(weights(&resumed), weights(&straight), "resumed run differs from the uninterrupted one");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_run_stopped_early_and_resumed_equals_the_whole_run() {
    // With a cosine schedule the learning rate of every step depends on the total epochs:
    // stopping after epoch 1 of 2 must keep the schedule of 2, so that resuming ends
    // exactly where the whole run does.
    let dir = std::env::temp_dir().join(format!("pileseg_model_stop_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ckpt = dir.join("run.ckpt.safetensors");
    let config = FcnDolConfig::tiny();
    let train = box_piles(3, 500, &config).unwrap();
    let opts = |checkpoint| TrainOptions {
        checkpoint,
        lr_schedule: pileseg::model::LrScheduleKind::Cosine,
        ..options(2, 3)
    };
    let mut whole = Trainer::new(FcnDol::new(&config, 5).unwrap(), opts(None)).unwrap();
    whole.run(&train, &[], &mut |_| {}).unwrap();
    let mut stopped = Trainer::new(FcnDol::new(&config, 5).unwrap(), opts(Some(ckpt.clone()))).unwrap();
    stopped.stop_after = Some(1);
    stopped.run(&train, &[], &mut |_| {}).unwrap();
    assert_eq!((stopped.state.epoch, stopped.state.options.epochs), (1, 2));
    let mut resumed = Trainer::resume(&ckpt, None).unwrap();
    resumed.run(&train, &[], &mut |_| {}).unwrap();
    assert_ne!(weights(&stopped.model), weights(&whole.model));
    assert_eq!(
        weights(&resumed.model),
        weights(&whole.model),
        "stopped and resumed differs from the whole run"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
