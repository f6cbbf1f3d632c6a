//! 2-D convolution (cross-correlation, as PyTorch) with stride, padding and dilation,
//! by im2col + GEMM (Winograd for stride-1 3×3 layers), and its backward.

use super::batch::{for_sample_chunks, sum_partials};
use super::direct3x3;
use super::gemm::{gemm, Parallelism};
use super::im2col::{col2im_add, im2col, ColGeom};
use super::winograd::{self, Epilogue, Problem, WinogradVariant};
use super::winograd_wgrad;
use super::workspace::{with_thread_workspace, Workspace};
use super::Tensor;
use crate::{Error, Result};

/// Stride, padding and dilation of a convolution, as `(vertical, horizontal)` pairs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Conv2dParams {
    /// Step between output pixels, in input pixels.
    pub stride: (usize, usize),
    /// Zero padding added on each side, in input pixels.
    pub padding: (usize, usize),
    /// Spacing between kernel taps, in input pixels.
    pub dilation: (usize, usize),
}

impl Default for Conv2dParams {
    /// Stride 1, no padding, dilation 1.
    fn default() -> Self {
        Conv2dParams { stride: (1, 1), padding: (0, 0), dilation: (1, 1) }
    }
}

impl Conv2dParams {
    /// Stride 1, padding 1, dilation 1: a 3×3 convolution that keeps the image size.
    pub fn same3x3() -> Self {
        Conv2dParams { padding: (1, 1), ..Conv2dParams::default() }
    }
}

/// Gradients of a convolution with respect to its input (if asked), weight and bias (if asked).
#[derive(Clone, Debug, PartialEq)]
pub struct Conv2dGrads {
    /// `dL/dinput`, same shape as the input.
    pub input: Option<Tensor>,
    /// `dL/dweight`, same shape as the weight.
    pub weight: Tensor,
    /// `dL/dbias`, `[Cout]`.
    pub bias: Option<Tensor>,
}

/// Output length along one axis, or `None` if the kernel does not fit.
pub(crate) fn conv_out_len(size: usize, k: usize, stride: usize, pad: usize, dil: usize) -> Option<usize> {
    let span = dil * (k - 1) + 1;
    (size + 2 * pad >= span).then(|| (size + 2 * pad - span) / stride + 1)
}

/// Validated shapes of a convolution.
pub(crate) struct ConvShape {
    pub batch: usize,
    pub cin: usize,
    pub cout: usize,
    pub geom: ColGeom,
}

impl ConvShape {
    fn problem(&self) -> Problem {
        let g = &self.geom;
        Problem { batch: self.batch, cin: self.cin, cout: self.cout, h: g.h, w: g.w, padding: g.padding }
    }

    fn is_pointwise(&self) -> bool {
        let g = &self.geom;
        g.kh == 1 && g.kw == 1 && g.stride == (1, 1) && g.padding == (0, 0)
    }
}

fn check_params(op: &'static str, stride: (usize, usize), dilation: (usize, usize)) -> Result<()> {
    if stride.0 == 0 || stride.1 == 0 || dilation.0 == 0 || dilation.1 == 0 {
        return Err(Error::invalid(
            op,
            format!("stride {stride:?} and dilation {dilation:?} must be positive"),
        ));
    }
    Ok(())
}

pub(crate) fn check_bias(op: &'static str, bias: Option<&Tensor>, channels: usize) -> Result<()> {
    match bias {
        Some(b) if b.shape() != [channels] => {
            Err(Error::shape(op, format!("bias {:?} for {channels} output channels", b.shape())))
        }
        _ => Ok(()),
    }
}

fn conv_shape(op: &'static str, input: &Tensor, weight: &Tensor, p: Conv2dParams) -> Result<ConvShape> {
    check_params(op, p.stride, p.dilation)?;
    let [batch, cin, h, w] = input.dims4(op)?;
    let [cout, wcin, kh, kw] = weight.dims4(op)?;
    if wcin != cin || kh == 0 || kw == 0 {
        return Err(Error::shape(op, format!("input {:?} vs weight {:?}", input.shape(), weight.shape())));
    }
    let sizes = (
        conv_out_len(h, kh, p.stride.0, p.padding.0, p.dilation.0),
        conv_out_len(w, kw, p.stride.1, p.padding.1, p.dilation.1),
    );
    let (Some(ho), Some(wo)) = sizes else {
        return Err(Error::shape(
            op,
            format!("kernel {:?} does not fit input {:?} with {p:?}", weight.shape(), input.shape()),
        ));
    };
    let geom = ColGeom {
        channels: cin,
        h,
        w,
        kh,
        kw,
        ho,
        wo,
        stride: p.stride,
        padding: p.padding,
        dilation: p.dilation,
    };
    Ok(ConvShape { batch, cin, cout, geom })
}

/// Adds the bias per channel plane and applies ReLU if asked.
pub(crate) fn bias_relu(out: &mut [f32], plane: usize, bias: Option<&[f32]>, relu: bool) {
    for (c, o) in out.chunks_mut(plane).enumerate() {
        let b = bias.map_or(0.0, |b| b[c]);
        match (b != 0.0, relu) {
            (true, true) => o.iter_mut().for_each(|v| *v = (*v + b).max(0.0)),
            (true, false) => o.iter_mut().for_each(|v| *v += b),
            (false, true) => o.iter_mut().for_each(|v| *v = v.max(0.0)),
            (false, false) => {}
        }
    }
}

/// Convolution of `input` `[N, Cin, H, W]` with `weight` `[Cout, Cin, kh, kw]` plus an
/// optional `bias` `[Cout]`: `[N, Cout, Ho, Wo]` with `Ho = (H + 2p − d(kh − 1) − 1)/s + 1`.
pub fn conv2d(input: &Tensor, weight: &Tensor, bias: Option<&Tensor>, p: Conv2dParams) -> Result<Tensor> {
    let mut out = Tensor::zeros(&[0]);
    with_thread_workspace(|ws| conv2d_into(input, weight, bias, p, &mut out, ws, false))?;
    Ok(out)
}

/// [`conv2d`] into `out` (resized in place, reusing its buffer), with scratch from `ws`
/// and an optional fused ReLU. Allocates nothing once `out` and `ws` are large enough.
pub fn conv2d_into(
    input: &Tensor,
    weight: &Tensor,
    bias: Option<&Tensor>,
    p: Conv2dParams,
    out: &mut Tensor,
    ws: &mut Workspace,
    fuse_relu: bool,
) -> Result<()> {
    conv2d_into_with(input, weight, bias, p, out, ws, fuse_relu, ConvAlgo::Auto)
}

/// How [`conv2d_into_with`] computes a convolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConvAlgo {
    /// [`ConvAlgo::Direct`] for stride-1, padding-1 3×3 layers with at most 8 channels in
    /// or out; Winograd for other stride-1 3×3 layers with ≥ 8 channels in and out: F(4×4)
    /// when an image has ≥ 32 output tiles of 4×4 and the batch ≥ 128, else F(2×2) when an
    /// image has ≥ 32 tiles of 2×2 and the batch ≥ 512; otherwise im2col + GEMM (so small
    /// batch-1 maps, e.g. 1×64×32×32, use im2col with a GEMM over both cores).
    Auto,
    /// Direct loops over the input rows (stride-1, padding-1 3×3 layers only), vectorised
    /// along the rows: exact up to f32 rounding, and faster than Winograd's 16-channel
    /// lanes when a side has 8 channels or fewer.
    Direct,
    /// im2col + GEMM (a 1×1 stride-1 layer is a plain GEMM).
    Im2col,
    /// Winograd F(2×2, 3×3): max relative error about 1e-6 of direct f32 conv.
    WinogradF2,
    /// Winograd F(4×4, 3×3): about 4× fewer multiplications, error about 1e-5.
    WinogradF4,
}

/// [`conv2d_into`] with an explicit algorithm. Errors if a Winograd variant is asked
/// for a layer that is not a stride-1, dilation-1 3×3 convolution with padding ≤ 2.
#[allow(clippy::too_many_arguments)] // reason: conv2d_into's arguments plus the algorithm
pub fn conv2d_into_with(
    input: &Tensor,
    weight: &Tensor,
    bias: Option<&Tensor>,
    p: Conv2dParams,
    out: &mut Tensor,
    ws: &mut Workspace,
    fuse_relu: bool,
    algo: ConvAlgo,
) -> Result<()> {
    let s = conv_shape("conv2d", input, weight, p)?;
    check_bias("conv2d", bias, s.cout)?;
    let g = s.geom;
    let direct = match algo {
        ConvAlgo::Auto => direct3x3::choose(&g, s.cin, s.cout),
        ConvAlgo::Direct if !direct3x3::fits(&g) => {
            return Err(Error::invalid(
                "conv2d algorithm",
                format!("Direct needs a stride-1, padding-1 3x3 conv, got {p:?}"),
            ));
        }
        algo => algo == ConvAlgo::Direct,
    };
    let winograd = match algo {
        _ if direct => None,
        ConvAlgo::Auto => winograd::choose(&g, s.batch, s.cin, s.cout),
        ConvAlgo::Im2col | ConvAlgo::Direct => None,
        ConvAlgo::WinogradF2 | ConvAlgo::WinogradF4 => {
            if !winograd::fits(&g) {
                return Err(Error::invalid(
                    "conv2d algorithm",
                    format!("{algo:?} needs a stride-1 3x3 conv, got {p:?}"),
                ));
            }
            Some(if algo == ConvAlgo::WinogradF2 { WinogradVariant::F2 } else { WinogradVariant::F4 })
        }
    };
    out.resize_to(&[s.batch, s.cout, g.ho, g.wo]);
    let bias = bias.map(Tensor::data);
    if direct {
        let epilogue = Epilogue { bias, relu: fuse_relu };
        direct3x3::conv3x3(input.data(), weight.data(), s.problem(), out.data_mut(), ws, epilogue);
        return Ok(());
    }
    if let Some(variant) = winograd {
        let epilogue = Epilogue { bias, relu: fuse_relu };
        winograd::conv3x3(input.data(), weight.data(), s.problem(), out.data_mut(), ws, variant, epilogue);
        return Ok(());
    }
    let (in_per, out_per) = (s.cin * g.h * g.w, s.cout * g.cols());
    let pointwise = s.is_pointwise();
    let scratch = if pointwise { 0 } else { g.rows() * g.cols() };
    let (x, wt) = (input.data(), weight.data());
    for_sample_chunks(s.batch, Some(out.data_mut()), out_per, ws, scratch, |samples, o, col, par| {
        let o = o.expect("an output chunk per sample chunk");
        for (n, o) in samples.zip(o.chunks_mut(out_per)) {
            let image = &x[n * in_per..(n + 1) * in_per];
            let col: &[f32] = if pointwise {
                image
            } else {
                im2col(&g, image, col, par == Parallelism::Rayon);
                col
            };
            gemm(s.cout, g.cols(), g.rows(), wt, false, col, false, o, false, par);
            bias_relu(o, g.cols(), bias, fuse_relu);
        }
    });
    Ok(())
}

/// Sum over batch and pixels of `grad_output` `[N, C, H, W]`: the bias gradient `[C]`.
pub(crate) fn bias_grad(grad_output: &[f32], batch: usize, channels: usize, plane: usize) -> Tensor {
    use rayon::prelude::*;
    let gb = (0..channels)
        .into_par_iter()
        .map(|c| {
            let planes = (0..batch).map(|n| &grad_output[(n * channels + c) * plane..][..plane]);
            // runs of 256 summed in f32 with 16 independent partial sums (so the adds
            // vectorise: a plain `sum()` is one serial chain); the runs added in f64
            let sum: f64 = planes.flat_map(|p| p.chunks(256)).map(|ch| f64::from(sum_f32(ch))).sum();
            sum as f32
        })
        .collect();
    Tensor::from_vec(&[channels], gb).expect("bias gradient has one value per channel")
}

/// Sum of `v` with 16 lane-wise partial sums.
fn sum_f32(v: &[f32]) -> f32 {
    let mut acc = [0.0f32; 16];
    let mut lanes = v.chunks_exact(16);
    for ch in &mut lanes {
        acc.iter_mut().zip(ch).for_each(|(a, x)| *a += x);
    }
    acc.iter().sum::<f32>() + lanes.remainder().iter().sum::<f32>()
}

/// Backward of [`conv2d`]: gradients with respect to the input (if `need_input_grad`),
/// the weight, and the bias (if `need_bias_grad`), given `grad_output` `[N, Cout, Ho, Wo]`.
pub fn conv2d_backward(
    input: &Tensor,
    weight: &Tensor,
    grad_output: &Tensor,
    p: Conv2dParams,
    need_input_grad: bool,
    need_bias_grad: bool,
) -> Result<Conv2dGrads> {
    with_thread_workspace(|ws| {
        backward_with(input, weight, grad_output, p, (need_input_grad, need_bias_grad), ws)
    })
}

/// [`conv2d_backward`] with the workspace `ws` (and so its instruction-set path).
pub(crate) fn backward_with(
    input: &Tensor,
    weight: &Tensor,
    grad_output: &Tensor,
    p: Conv2dParams,
    (need_input_grad, need_bias_grad): (bool, bool),
    ws: &mut Workspace,
) -> Result<Conv2dGrads> {
    let s = conv_shape("conv2d_backward", input, weight, p)?;
    let g = s.geom;
    let expected = [s.batch, s.cout, g.ho, g.wo];
    if grad_output.shape() != expected {
        return Err(Error::shape(
            "conv2d_backward",
            format!(
                "grad_output {:?}, expected {expected:?} for input {:?}",
                grad_output.shape(),
                input.shape()
            ),
        ));
    }
    let bias = need_bias_grad.then(|| bias_grad(grad_output.data(), s.batch, s.cout, g.cols()));
    if direct3x3::choose(&g, s.cin, s.cout) {
        let (go, x, wt) = (grad_output.data(), input.data(), weight.data());
        let mut grad_weight = Tensor::zeros(weight.shape());
        direct3x3::weight_grad(x, go, s.problem(), grad_weight.data_mut(), ws);
        let grad_input = need_input_grad.then(|| {
            // every value is written by input_grad
            let mut gi = super::recycle::overwritten(input.len());
            direct3x3::input_grad(go, wt, s.problem(), &mut gi, ws);
            Tensor::from_vec(input.shape(), gi).expect("the input's shape and length")
        });
        return Ok(Conv2dGrads { input: grad_input, weight: grad_weight, bias });
    }
    let mut grad_input = need_input_grad.then(|| Tensor::zeros(input.shape()));
    if let Some(variant) = winograd::choose(&g, s.batch, s.cin, s.cout) {
        let mut grad_weight = Tensor::zeros(weight.shape());
        if s.batch > 0 {
            let (go, x) = (grad_output.data(), input.data());
            let gi = grad_input.as_mut().map(Tensor::data_mut);
            let (dw, wt) = (grad_weight.data_mut(), weight.data());
            winograd_wgrad::conv3x3_backward(x, wt, go, s.problem(), dw, gi, ws, variant);
        }
        return Ok(Conv2dGrads { input: grad_input, weight: grad_weight, bias });
    }
    let (in_per, out_per) = (s.cin * g.h * g.w, s.cout * g.cols());
    let pointwise = s.is_pointwise();
    let col_len = if pointwise { 0 } else { g.rows() * g.cols() };
    let dw_len = s.cout * g.rows();
    let scratch = dw_len + 2 * col_len;
    let (x, wt, go) = (input.data(), weight.data(), grad_output.data());
    let gi_slice = grad_input.as_mut().map(Tensor::data_mut);
    let chunks = for_sample_chunks(s.batch, gi_slice, in_per, ws, scratch, |samples, gi, buf, par| {
        let (dw, rest) = buf.split_at_mut(dw_len);
        let (col, colg) = rest.split_at_mut(col_len);
        let mut gi = gi.map(|gi| gi.chunks_mut(in_per));
        for (i, n) in samples.enumerate() {
            let image = &x[n * in_per..(n + 1) * in_per];
            let gout = &go[n * out_per..(n + 1) * out_per];
            let col: &[f32] = if pointwise {
                image
            } else {
                im2col(&g, image, col, par == Parallelism::Rayon);
                col
            };
            // dWᵀ = col · goutᵀ: faer runs this orientation about twice as fast
            gemm(g.rows(), s.cout, g.cols(), col, false, gout, true, dw, i > 0, par);
            let Some(gi_n) = gi.as_mut().and_then(Iterator::next) else { continue };
            if pointwise {
                gemm(s.cin, g.cols(), s.cout, wt, true, gout, false, gi_n, false, par);
            } else {
                gemm(g.rows(), g.cols(), s.cout, wt, true, gout, false, colg, false, par);
                gi_n.fill(0.0);
                col2im_add(&g, colg, gi_n, par == Parallelism::Rayon);
            }
        }
    });
    let mut grad_weight = Tensor::zeros(weight.shape());
    if s.batch > 0 {
        let mut dwt = crate::tensor::recycle::zeroed(dw_len);
        sum_partials(ws, chunks, scratch, dw_len, &mut dwt);
        transpose_into(&dwt, g.rows(), s.cout, grad_weight.data_mut());
    }
    Ok(Conv2dGrads { input: grad_input, weight: grad_weight, bias })
}

/// `dst` (`cols × rows`) = transpose of `src` (`rows × cols`), both row-major.
pub(crate) fn transpose_into(src: &[f32], rows: usize, cols: usize, dst: &mut [f32]) {
    for (r, row) in src.chunks_exact(cols).enumerate().take(rows) {
        for (c, &v) in row.iter().enumerate() {
            dst[c * rows + r] = v;
        }
    }
}
