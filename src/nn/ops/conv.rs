//! 2-D convolution and transposed convolution, with the bias and an optional ReLU fused
//! into the forward kernel (only the activated output is kept: relu′ = [y > 0]).
//! The backward calls the tensor kernels `conv2d_backward` / `conv_transpose2d_backward`.

use super::activation::relu_mask_in_place;
use crate::nn::tape::{GradSink, Tape, Values, Var};
use crate::tensor::{self, Conv2dGrads, Conv2dParams, ConvTranspose2dParams, Tensor};
use crate::Result;

/// The upstream gradient, masked in place by `[y > 0]` when the ReLU was fused.
fn pre_activation_grad(v: &Values<'_, '_>, mut g: Tensor, relu: bool) -> Tensor {
    if relu {
        relu_mask_in_place(g.data_mut(), v.output().data());
    }
    g
}

fn route(grads: Conv2dGrads, x: Var, w: Var, b: Option<Var>, sink: &mut GradSink<'_>) {
    if let Some(gx) = grads.input {
        sink.add(x, gx);
    }
    sink.add(w, grads.weight);
    if let (Some(b), Some(gb)) = (b, grads.bias) {
        sink.add(b, gb);
    }
}

/// `relu?(conv2d(x, w) + b)`: `x` `[N, Cin, H, W]`, `w` `[Cout, Cin, kh, kw]`, `b` `[Cout]`.
pub fn conv2d(
    tape: &mut Tape<'_>,
    x: Var,
    w: Var,
    b: Option<Var>,
    p: Conv2dParams,
    relu: bool,
) -> Result<Var> {
    let mut ws = tape.take_workspace();
    let mut out = Tensor::zeros(&[0]);
    let result = tensor::conv2d_into(
        tape.value(x),
        tape.value(w),
        b.map(|b| tape.value(b)),
        p,
        &mut out,
        &mut ws,
        relu,
    );
    tape.put_workspace(ws);
    result?;
    let inputs: Vec<Var> = [x, w].into_iter().chain(b).collect();
    Ok(tape.record(&inputs, out, move |v, g, sink| {
        let g = pre_activation_grad(v, g, relu);
        let grads = tensor::conv2d_backward(v.get(x), v.get(w), &g, p, sink.needs(x), b.is_some())?;
        route(grads, x, w, b, sink);
        Ok(())
    }))
}

/// `relu?(conv_transpose2d(x, w) + b)`: `x` `[N, Cin, H, W]`, `w` `[Cin, Cout, kh, kw]`
/// (PyTorch's layout), `b` `[Cout]`.
pub fn conv_transpose2d(
    tape: &mut Tape<'_>,
    x: Var,
    w: Var,
    b: Option<Var>,
    p: ConvTranspose2dParams,
    relu: bool,
) -> Result<Var> {
    let mut ws = tape.take_workspace();
    let mut out = Tensor::zeros(&[0]);
    let result = tensor::conv_transpose2d_into(
        tape.value(x),
        tape.value(w),
        b.map(|b| tape.value(b)),
        p,
        &mut out,
        &mut ws,
        relu,
    );
    tape.put_workspace(ws);
    result?;
    let inputs: Vec<Var> = [x, w].into_iter().chain(b).collect();
    Ok(tape.record(&inputs, out, move |v, g, sink| {
        let g = pre_activation_grad(v, g, relu);
        let grads = tensor::conv_transpose2d_backward(v.get(x), v.get(w), &g, p, sink.needs(x), b.is_some())?;
        route(grads, x, w, b, sink);
        Ok(())
    }))
}
