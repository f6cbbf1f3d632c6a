//! Transposed 2-D convolution (PyTorch's `conv_transpose2d`, weight `[Cin, Cout, kh, kw]`)
//! and its backward. The forward is the adjoint of a convolution: a GEMM to the column
//! matrix, then col2im into the output; its input gradient is a plain convolution.

use super::batch::{for_sample_chunks, sum_partials};
use super::conv::{bias_grad, bias_relu, check_bias, transpose_into, Conv2dGrads};
use super::gemm::{gemm, Parallelism};
use super::im2col::{col2im_add, col2im_disjoint, im2col, ColGeom};
use super::workspace::{with_thread_workspace, Workspace};
use super::Tensor;
use crate::{Error, Result};

/// Stride, padding, output padding and dilation of a transposed convolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ConvTranspose2dParams {
    /// Step between input pixels, in output pixels.
    pub stride: (usize, usize),
    /// Rows/columns removed from each side of the full output.
    pub padding: (usize, usize),
    /// Extra rows/columns added at the bottom/right (smaller than stride or dilation).
    pub output_padding: (usize, usize),
    /// Spacing between kernel taps, in output pixels.
    pub dilation: (usize, usize),
}

impl Default for ConvTranspose2dParams {
    /// Stride 1, no padding, no output padding, dilation 1.
    fn default() -> Self {
        ConvTranspose2dParams { stride: (1, 1), padding: (0, 0), output_padding: (0, 0), dilation: (1, 1) }
    }
}

impl ConvTranspose2dParams {
    /// Stride `s`, everything else default: with a kernel `s × s`, the ×s up-convolution.
    pub fn stride(s: usize) -> Self {
        ConvTranspose2dParams { stride: (s, s), ..ConvTranspose2dParams::default() }
    }
}

struct TShape {
    batch: usize,
    cin: usize,
    cout: usize,
    /// Output plane = image side of the geometry; input pixels = column side.
    geom: ColGeom,
}

fn out_len(
    op: &'static str,
    size: usize,
    k: usize,
    s: usize,
    p: usize,
    op_pad: usize,
    d: usize,
) -> Result<usize> {
    if s == 0 || d == 0 || op_pad >= s.max(d) {
        return Err(Error::invalid(
            op,
            format!(
                "stride {s} and dilation {d} must be positive, output padding {op_pad} below one of them"
            ),
        ));
    }
    let full = (size.max(1) - 1) * s + d * (k - 1) + op_pad + 1;
    if size == 0 || full <= 2 * p {
        return Err(Error::shape(op, format!("input size {size}, kernel {k}, padding {p}: empty output")));
    }
    Ok(full - 2 * p)
}

fn tshape(op: &'static str, input: &Tensor, weight: &Tensor, p: ConvTranspose2dParams) -> Result<TShape> {
    let [batch, cin, h, w] = input.dims4(op)?;
    let [wcin, cout, kh, kw] = weight.dims4(op)?;
    if wcin != cin || kh == 0 || kw == 0 {
        return Err(Error::shape(
            op,
            format!("input {:?} vs weight {:?} ([Cin, Cout, kh, kw])", input.shape(), weight.shape()),
        ));
    }
    let ho = out_len(op, h, kh, p.stride.0, p.padding.0, p.output_padding.0, p.dilation.0)?;
    let wo = out_len(op, w, kw, p.stride.1, p.padding.1, p.output_padding.1, p.dilation.1)?;
    let geom = ColGeom {
        channels: cout,
        h: ho,
        w: wo,
        kh,
        kw,
        ho: h,
        wo: w,
        stride: p.stride,
        padding: p.padding,
        dilation: p.dilation,
    };
    Ok(TShape { batch, cin, cout, geom })
}

/// Transposed convolution of `input` `[N, Cin, H, W]` with `weight` `[Cin, Cout, kh, kw]`
/// plus an optional `bias` `[Cout]`: `[N, Cout, Ho, Wo]` with
/// `Ho = (H − 1)·s − 2p + d(kh − 1) + output_padding + 1`.
pub fn conv_transpose2d(
    input: &Tensor,
    weight: &Tensor,
    bias: Option<&Tensor>,
    p: ConvTranspose2dParams,
) -> Result<Tensor> {
    let mut out = Tensor::zeros(&[0]);
    with_thread_workspace(|ws| conv_transpose2d_into(input, weight, bias, p, &mut out, ws, false))?;
    Ok(out)
}

/// [`conv_transpose2d`] into `out` (resized in place), scratch from `ws`, optional fused ReLU.
pub fn conv_transpose2d_into(
    input: &Tensor,
    weight: &Tensor,
    bias: Option<&Tensor>,
    p: ConvTranspose2dParams,
    out: &mut Tensor,
    ws: &mut Workspace,
    fuse_relu: bool,
) -> Result<()> {
    const OP: &str = "conv_transpose2d";
    let s = tshape(OP, input, weight, p)?;
    check_bias(OP, bias, s.cout)?;
    let g = s.geom;
    out.resize_to(&[s.batch, s.cout, g.h, g.w]);
    let (in_per, out_per) = (s.cin * g.cols(), s.cout * g.h * g.w);
    let (x, wt) = (input.data(), weight.data());
    let bias = bias.map(Tensor::data);
    for_sample_chunks(
        s.batch,
        Some(out.data_mut()),
        out_per,
        ws,
        g.rows() * g.cols(),
        |samples, o, col, par| {
            let o = o.expect("an output chunk per sample chunk");
            for (n, o) in samples.zip(o.chunks_mut(out_per)) {
                gemm(
                    g.rows(),
                    g.cols(),
                    s.cin,
                    wt,
                    true,
                    &x[n * in_per..(n + 1) * in_per],
                    false,
                    col,
                    false,
                    par,
                );
                let parallel = par == Parallelism::Rayon;
                if g.disjoint() {
                    col2im_disjoint(&g, col, o, bias, fuse_relu, parallel);
                } else {
                    o.fill(0.0);
                    col2im_add(&g, col, o, parallel);
                    bias_relu(o, g.h * g.w, bias, fuse_relu);
                }
            }
        },
    );
    Ok(())
}

/// Backward of [`conv_transpose2d`], given `grad_output` `[N, Cout, Ho, Wo]`.
pub fn conv_transpose2d_backward(
    input: &Tensor,
    weight: &Tensor,
    grad_output: &Tensor,
    p: ConvTranspose2dParams,
    need_input_grad: bool,
    need_bias_grad: bool,
) -> Result<Conv2dGrads> {
    with_thread_workspace(|ws| {
        backward_with(input, weight, grad_output, p, (need_input_grad, need_bias_grad), ws)
    })
}

fn backward_with(
    input: &Tensor,
    weight: &Tensor,
    grad_output: &Tensor,
    p: ConvTranspose2dParams,
    (need_input_grad, need_bias_grad): (bool, bool),
    ws: &mut Workspace,
) -> Result<Conv2dGrads> {
    const OP: &str = "conv_transpose2d_backward";
    let s = tshape(OP, input, weight, p)?;
    let g = s.geom;
    let expected = [s.batch, s.cout, g.h, g.w];
    if grad_output.shape() != expected {
        return Err(Error::shape(
            OP,
            format!("grad_output {:?}, expected {expected:?}", grad_output.shape()),
        ));
    }
    let (in_per, out_per) = (s.cin * g.cols(), s.cout * g.h * g.w);
    let col_len = g.rows() * g.cols();
    let dw_len = s.cin * g.rows();
    let scratch = dw_len + col_len;
    let (x, wt, go) = (input.data(), weight.data(), grad_output.data());
    let mut grad_input = need_input_grad.then(|| Tensor::zeros(input.shape()));
    let gi_slice = grad_input.as_mut().map(Tensor::data_mut);
    let chunks = for_sample_chunks(s.batch, gi_slice, in_per, ws, scratch, |samples, gi, buf, par| {
        let (dw, col) = buf.split_at_mut(dw_len);
        let mut gi = gi.map(|gi| gi.chunks_mut(in_per));
        for (i, n) in samples.enumerate() {
            im2col(&g, &go[n * out_per..(n + 1) * out_per], col, par == Parallelism::Rayon);
            let image = &x[n * in_per..(n + 1) * in_per];
            gemm(g.rows(), s.cin, g.cols(), col, false, image, true, dw, i > 0, par);
            if let Some(gi_n) = gi.as_mut().and_then(Iterator::next) {
                gemm(s.cin, g.cols(), g.rows(), wt, false, col, false, gi_n, false, par);
            }
        }
    });
    let mut grad_weight = Tensor::zeros(weight.shape());
    if s.batch > 0 {
        let mut dwt = crate::tensor::recycle::zeroed(dw_len);
        sum_partials(ws, chunks, scratch, dw_len, &mut dwt);
        transpose_into(&dwt, g.rows(), s.cin, grad_weight.data_mut());
    }
    let bias = need_bias_grad.then(|| bias_grad(go, s.batch, s.cout, g.h * g.w));
    Ok(Conv2dGrads { input: grad_input, weight: grad_weight, bias })
}
