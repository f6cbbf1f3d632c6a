//! The fine level (`FcnDolConfig::fine`): added to a model it starts as that model
//! upsampled, its taped and tape-free forwards agree, its files round-trip while files
//! without one keep their bytes, and training moves it.

mod model_util;

use model_util::{epoch_losses, taped_forward};
use pileseg::model::synthetic::box_piles;
use pileseg::model::{FcnDol, FcnDolConfig, NetworkBuffers, Phase, TrainOptions, Trainer};
use pileseg::tensor::{subsample2x, upsample_bilinear2x, Tensor};

fn input(config: &FcnDolConfig, n: usize, seed: usize) -> Tensor {
    let c = config.in_channels();
    let len = n * c * config.height * config.width;
    let data = (0..len).map(|i| (((i + seed) * 7919) % 101) as f32 / 50.0 - 1.0).collect();
    Tensor::from_vec(&[n, c, config.height, config.width], data).unwrap()
}

fn close(a: &Tensor, b: &Tensor, tol: f32) {
    assert_eq!(a.shape(), b.shape());
    for (x, y) in a.data().iter().zip(b.data()) {
        assert!((x - y).abs() <= tol * (1.0 + x.abs()), "{x} vs {y}");
    }
}

#[test]
fn an_added_fine_level_starts_as_its_base_upsampled() {
    let base = FcnDol::new(&FcnDolConfig::tiny(), 3).unwrap();
    let fine = FcnDol::with_fine(&base, 4, 7).unwrap();
    let (b, f) = (base.config(), fine.config());
    assert_eq!((f.fine, f.width, f.height), (4, 2 * b.width, 2 * b.height));
    assert_eq!(f.coarse_size(), (b.width, b.height));
    assert!(fine.store.num_scalars() > base.store.num_scalars());
    let x = input(f, 2, 1);
    let mut buffers = NetworkBuffers::default();
    let expected = upsample_bilinear2x(base.infer(&subsample2x(&x).unwrap(), &mut buffers).unwrap()).unwrap();
    let got = fine.infer(&x, &mut NetworkBuffers::default()).unwrap().clone();
    close(&got, &expected, 1e-5);
    // A second fine level, or none, is refused.
    assert!(FcnDol::with_fine(&fine, 4, 7).is_err());
    assert!(FcnDol::with_fine(&base, 0, 7).is_err());
}

#[test]
fn taped_and_tape_free_forwards_agree_with_a_fine_level() {
    let config = FcnDolConfig { fine: 4, width: 64, height: 48, ..FcnDolConfig::tiny() };
    let mut model = FcnDol::new(&config, 4).unwrap();
    // The head starts at zero, which would hide the fine path: give it weights.
    let id = model.store.id("fine.head.weight").unwrap();
    let w = model.store.get_mut(id);
    w.data_mut().iter_mut().enumerate().for_each(|(i, v)| *v = ((i * 37) % 11) as f32 / 10.0 - 0.5);
    let x = input(&config, 2, 5);
    let taped = taped_forward(&model, &x);
    let mut buffers = NetworkBuffers::default();
    let free = model.infer(&x, &mut buffers).unwrap().clone();
    assert_eq!(free.shape(), &[2, 2, 48, 64]);
    close(&taped, &free, 1e-4);
    // The correction is not zero any more, and a second call with the same buffers agrees.
    let id = model.store.id("fine.head.weight").unwrap();
    model.store.get_mut(id).data_mut().fill(0.0);
    let without = model.infer(&x, &mut buffers).unwrap().clone();
    assert!(free.data().iter().zip(without.data()).any(|(a, b)| (a - b).abs() > 1e-3));
}

#[test]
fn fine_configs_validate_and_files_round_trip() {
    // A file without a fine level keeps its JSON (no `fine` key), and reads back as 0.
    let tiny = FcnDolConfig::tiny();
    assert!(!tiny.to_json().contains("fine"));
    assert_eq!(FcnDolConfig::from_json(&tiny.to_json()).unwrap().fine, 0);
    let fine = FcnDolConfig { fine: 4, ..tiny.clone() };
    assert_eq!(FcnDolConfig::from_json(&fine.to_json()).unwrap(), fine);
    // The groups must divide it, and the size must allow one more halving (tiny: 4 → 8).
    assert!(FcnDolConfig { fine: 3, ..tiny.clone() }.validate().is_err());
    assert!(FcnDolConfig { fine: 4, width: 36, height: 48, ..tiny.clone() }.validate().is_err());
    assert_eq!(fine.size_multiple(), 2 * tiny.size_multiple());
    let model = FcnDol::with_fine(&FcnDol::new(&tiny, 1).unwrap(), 4, 2).unwrap();
    let path = std::env::temp_dir().join(format!("pileseg_fine_{}.safetensors", std::process::id()));
    model.save(&path).unwrap();
    let back = FcnDol::load(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!(back.config(), model.config());
    let x = input(model.config(), 1, 2);
    let (a, b) = (
        model.infer(&x, &mut NetworkBuffers::default()).unwrap().clone(),
        back.infer(&x, &mut NetworkBuffers::default()).unwrap().clone(),
    );
    assert_eq!(a.data(), b.data());
}

#[test]
fn training_moves_the_fine_level_and_lowers_the_loss() {
    // With border weights on the mask term, as the shipped fine level was trained.
    let base = FcnDol::new(&FcnDolConfig::tiny(), 1).unwrap();
    let model = FcnDol::with_fine(&base, 4, 2).unwrap();
    let train = box_piles(6, 300, model.config()).unwrap();
    let opts = TrainOptions {
        phase: Phase::Dual,
        epochs: 4,
        lr: 1e-2,
        batch: 4,
        seed: 3,
        checkpoint_every: 0,
        boundary_weight: 5.0,
        ..TrainOptions::default()
    };
    let mut trainer = Trainer::new(model, opts).unwrap();
    let losses = epoch_losses(&mut trainer, &train);
    assert!(losses.last().unwrap() < &(losses[0] * 0.9), "loss did not drop: {losses:?}");
    let store = &trainer.model.store;
    let head = store.get(store.id("fine.head.weight").unwrap());
    assert!(head.data().iter().any(|&v| v.abs() > 1e-4), "the fine head did not move");
}
