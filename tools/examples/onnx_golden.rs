//! Writes the inputs of the ONNX golden test (`tests/onnx_export.rs`): a tiny
//! corrective-click FCN-DOL with a fine level and every parameter perturbed from a fixed
//! seed (so that no path is zero, such as the fine head, which starts at zero), its ONNX
//! export, and an input batch. `tools/onnx_golden.py` then runs ONNX Runtime on them.
//!
//! `cargo run --release --example onnx_golden -- tests/golden/onnx`

use pileseg::model::{ClickEncoding, FcnDol, FcnDolConfig};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::path::Path;

/// The input batch: `[N, C, H, W]`, two samples, not square.
pub const SHAPE: [usize; 4] = [2, 7, 24, 40];

fn main() -> pileseg::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [dir] = &args[..] else {
        return Err(pileseg::Error::invalid("usage", "onnx_golden DIR"));
    };
    let dir = Path::new(dir);
    let config = FcnDolConfig {
        widths: vec![4, 8, 8],
        blocks: 1,
        groups: 2,
        click: ClickEncoding::Clicks,
        fine: 4,
        width: 40,
        height: 24,
        pixel_mm: 2.4,
    };
    let mut model = FcnDol::new(&config, 7)?;
    let mut rng = StdRng::seed_from_u64(11);
    for t in model.store.tensors_mut() {
        t.data_mut().iter_mut().for_each(|v| *v += rng.random_range(-0.2f32..0.2));
    }
    model.save(dir.join("tiny.safetensors"))?;
    pileseg::io::write_atomic(dir.join("tiny.onnx"), &model.to_onnx())?;
    let n: usize = SHAPE.iter().product();
    let input: Vec<u8> = (0..n).flat_map(|_| rng.random_range(-1.5f32..1.5).to_le_bytes()).collect();
    pileseg::io::write_atomic(dir.join("input.f32"), &input)?;
    println!("wrote {}: tiny.safetensors, tiny.onnx, input.f32 {SHAPE:?}", dir.display());
    Ok(())
}
