//! Learning test: a small U-Net overfits a toy two-channel task — the contour and the
//! blob mask of random rectangles — until the dual loss falls by 10×, in seconds.

use pileseg::nn::ops::{sigmoid_f32, DualLossWeights};
use pileseg::nn::optim::{Adam, AdamConfig};
use pileseg::nn::unet::{Unet, UnetBuffers, UnetConfig};
use pileseg::nn::ParamStore;
use pileseg::tensor::{Tensor, Workspace};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const SIZE: usize = 16;

/// `count` samples of two rectangles, one in each half of the image: input channel 0 is
/// a height map (the rectangles raised to random heights), channel 1 a click map (1 at the
/// centre of one of them); targets are the borders of both (contours) and the inside of
/// the clicked one (mask).
fn toy_batch(count: usize, seed: u64) -> (Tensor, Tensor) {
    let mut rng = StdRng::seed_from_u64(seed);
    let plane = SIZE * SIZE;
    let (mut input, mut targets) = (vec![0.0f32; count * 2 * plane], vec![0.0f32; count * 2 * plane]);
    for n in 0..count {
        let base = n * 2 * plane;
        let clicked = rng.random_range(0..2);
        for half in 0..2 {
            let left = half * SIZE / 2;
            let (x0, y0) = (rng.random_range(left + 1..left + 3), rng.random_range(1..SIZE / 2));
            let (x1, y1) =
                (rng.random_range(x0 + 3..left + SIZE / 2 - 1), rng.random_range(y0 + 3..SIZE - 1));
            let height = rng.random_range(0.5f32..1.5);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let border = x == x0 || x == x1 || y == y0 || y == y1;
                    input[base + y * SIZE + x] = height;
                    targets[base + y * SIZE + x] = border as u8 as f32;
                    targets[base + plane + y * SIZE + x] = (half == clicked) as u8 as f32;
                }
            }
            if half == clicked {
                input[base + plane + (y0 + y1) / 2 * SIZE + (x0 + x1) / 2] = 1.0;
            }
        }
    }
    let shape = [count, 2, SIZE, SIZE];
    (Tensor::from_vec(&shape, input).unwrap(), Tensor::from_vec(&shape, targets).unwrap())
}

#[test]
fn small_unet_overfits_rectangles() {
    let (input, targets) = toy_batch(8, 5);
    let mut store = ParamStore::new();
    let config = UnetConfig { in_channels: 2, out_channels: 2, widths: vec![8, 16] };
    let net = Unet::new(&mut store, config, 11).unwrap();
    let mut adam = Adam::new(AdamConfig::adam(1e-2));
    let mut ws = Workspace::new();
    let weights = DualLossWeights::default();
    let first = net.train_step(&mut store, &mut adam, &input, &targets, weights, &mut ws).unwrap();
    let (mut last, mut tenfold_at) = (first, None);
    for step in 1..200 {
        last = net.train_step(&mut store, &mut adam, &input, &targets, weights, &mut ws).unwrap();
        if last < first / 10.0 && tenfold_at.is_none() {
            tenfold_at = Some(step);
        }
    }
    eprintln!("loss {first} → {last}; 10× lower at step {tenfold_at:?}");
    assert!(tenfold_at.is_some(), "loss {first} → {last}");
    // The tape-free path predicts the masks: most pixels on the right side of 0.5.
    let mut buffers = UnetBuffers::default();
    let logits = net.infer(&store, &input, &mut buffers).unwrap();
    let plane = SIZE * SIZE;
    let (mut right, mut total) = (0, 0);
    for n in 0..8 {
        for p in 0..plane {
            let i = n * 2 * plane + plane + p;
            right += ((sigmoid_f32(logits.data()[i]) > 0.5) == (targets.data()[i] > 0.5)) as usize;
            total += 1;
        }
    }
    assert!(right as f64 > 0.95 * total as f64, "{right}/{total} mask pixels right");
}
