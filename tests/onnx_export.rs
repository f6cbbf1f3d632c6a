//! The ONNX export against ONNX Runtime: `tests/golden/onnx/` holds a tiny corrective-click
//! model with a fine level (every parameter perturbed, so that no path is zero), its export,
//! an input batch and the outputs ONNX Runtime computed from that export
//! (`tools/examples/onnx_golden.rs`, then `tools/onnx_golden.py`; the ONNX checker passed
//! with `full_check`).

use pileseg::model::{FcnDol, NetworkBuffers};
use pileseg::tensor::Tensor;
mod golden_util;
use golden_util::{floats, golden};

const SHAPE: [usize; 4] = [2, 7, 24, 40];

#[test]
fn the_export_is_the_file_onnx_runtime_ran() {
    let model = FcnDol::load(golden("onnx/tiny.safetensors")).unwrap();
    let committed = std::fs::read(golden("onnx/tiny.onnx")).unwrap();
    assert!(model.to_onnx() == committed, "the exporter's bytes changed: regenerate tests/golden/onnx");
}

#[test]
fn our_forward_matches_onnx_runtime_on_the_export() {
    let model = FcnDol::load(golden("onnx/tiny.safetensors")).unwrap();
    let input = Tensor::from_vec(&SHAPE, floats("onnx/input.f32")).unwrap();
    let mut buffers = NetworkBuffers::default();
    let logits = model.infer(&input, &mut buffers).unwrap();
    let (mask, contours) = (floats("onnx/mask.f32"), floats("onnx/contours.f32"));
    let hw = SHAPE[2] * SHAPE[3];
    let mut worst = 0.0f32;
    for n in 0..SHAPE[0] {
        let ours = &logits.data()[2 * n * hw..(2 * n + 2) * hw];
        for i in 0..hw {
            worst = worst.max((ours[i] - contours[n * hw + i]).abs());
            worst = worst.max((ours[hw + i] - mask[n * hw + i]).abs());
        }
    }
    let spread = mask.iter().fold(0.0f32, |m, v| m.max(v.abs()));
    assert!(spread > 0.5, "the golden logits are too flat to test anything ({spread})");
    assert!(worst < 1e-4, "largest difference from ONNX Runtime: {worst}");
}

#[test]
fn the_shipped_weights_export_with_every_parameter() {
    let model = FcnDol::shipped();
    let bytes = model.to_onnx();
    // Every parameter's raw data appears once in the file.
    let payload: usize = model.store.iter().map(|(_, _, t)| 4 * t.len()).sum();
    assert!(bytes.len() > payload, "{} bytes for {payload} bytes of parameters", bytes.len());
    for (_, name, _) in model.store.iter() {
        let needle = name.as_bytes();
        assert!(bytes.windows(needle.len()).any(|w| w == needle), "{name} missing");
    }
}
