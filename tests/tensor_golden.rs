//! conv2d forward/backward and bilinear ×2 against values PyTorch produced
//! (tests/golden/conv2d_torch.json, written by tools/golden_conv.py).

mod tensor_util;

use pileseg::tensor::{conv2d, conv2d_backward, upsample_bilinear2x, Conv2dParams, Tensor};
use serde::Deserialize;
use tensor_util::rel_err;

#[derive(Deserialize)]
struct ConvCase {
    name: String,
    stride: (usize, usize),
    padding: (usize, usize),
    dilation: (usize, usize),
    input_shape: Vec<usize>,
    weight_shape: Vec<usize>,
    output_shape: Vec<usize>,
    input: Vec<f32>,
    weight: Vec<f32>,
    bias: Vec<f32>,
    output: Vec<f32>,
    grad_output: Vec<f32>,
    grad_input: Vec<f32>,
    grad_weight: Vec<f32>,
    grad_bias: Vec<f32>,
}

#[derive(Deserialize)]
struct Bilinear {
    input_shape: Vec<usize>,
    input: Vec<f32>,
    output: Vec<f32>,
}

#[derive(Deserialize)]
struct Golden {
    conv2d: Vec<ConvCase>,
    bilinear2x: Bilinear,
}

fn golden() -> Golden {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/conv2d_torch.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn t(shape: &[usize], data: &[f32]) -> Tensor {
    Tensor::from_vec(shape, data.to_vec()).unwrap()
}

#[test]
fn conv2d_matches_pytorch() {
    for c in golden().conv2d {
        let p = Conv2dParams { stride: c.stride, padding: c.padding, dilation: c.dilation };
        let x = t(&c.input_shape, &c.input);
        let w = t(&c.weight_shape, &c.weight);
        let b = t(&[c.weight_shape[0]], &c.bias);
        let y = conv2d(&x, &w, Some(&b), p).unwrap();
        assert!(rel_err(&y, &t(&c.output_shape, &c.output)) < 1e-5, "{}: forward", c.name);
        let g = conv2d_backward(&x, &w, &t(&c.output_shape, &c.grad_output), p, true, true).unwrap();
        assert!(rel_err(&g.input.unwrap(), &t(&c.input_shape, &c.grad_input)) < 1e-5, "{}: input", c.name);
        assert!(rel_err(&g.weight, &t(&c.weight_shape, &c.grad_weight)) < 1e-5, "{}: weight", c.name);
        assert!(rel_err(&g.bias.unwrap(), &t(&[c.weight_shape[0]], &c.grad_bias)) < 1e-5, "{}: bias", c.name);
    }
}

#[test]
fn bilinear2x_matches_pytorch() {
    let b = golden().bilinear2x;
    let x = t(&b.input_shape, &b.input);
    let y = upsample_bilinear2x(&x).unwrap();
    let s = &b.input_shape;
    assert!(rel_err(&y, &t(&[s[0], s[1], 2 * s[2], 2 * s[3]], &b.output)) < 1e-6);
}
