//! The PyTorch twin (`tools/torch/fcn_dol.py`) against this crate: its logits on the tiny
//! model and input batch of `tests/golden/onnx/` (written by `tools/torch/golden.py`), and
//! the same weights saved by the twin, which must load here as the same parameters.

use pileseg::model::{FcnDol, NetworkBuffers};
use pileseg::tensor::Tensor;
mod golden_util;
use golden_util::{floats, golden};

const SHAPE: [usize; 4] = [2, 7, 24, 40];

#[test]
fn our_forward_matches_the_torch_twin() {
    let model = FcnDol::load(golden("onnx/tiny.safetensors")).unwrap();
    let input = Tensor::from_vec(&SHAPE, floats("onnx/input.f32")).unwrap();
    let mut buffers = NetworkBuffers::default();
    let ours = model.infer(&input, &mut buffers).unwrap().data().to_vec();
    let twin = floats("torch/logits.f32");
    assert_eq!(ours.len(), twin.len());
    let worst = ours.iter().zip(&twin).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    assert!(twin.iter().any(|v| v.abs() > 0.5), "the golden logits are too flat to test anything");
    assert!(worst < 1e-4, "largest difference from the twin: {worst}");
}

#[test]
fn weights_saved_by_the_twin_load_as_the_same_parameters() {
    let ours = FcnDol::load(golden("onnx/tiny.safetensors")).unwrap();
    let twin = FcnDol::load(golden("torch/tiny_resaved.safetensors")).unwrap();
    assert_eq!(ours.config(), twin.config());
    for (_, name, t) in ours.store.iter() {
        let id = twin.store.id(name).unwrap_or_else(|| panic!("{name} missing"));
        assert_eq!(twin.store.get(id).shape(), t.shape(), "{name}");
        assert!(twin.store.get(id).data() == t.data(), "{name} differs");
    }
}
