//! Convolution layers: [`Conv2d`] and [`ConvTranspose2d`], parameters in a store under
//! PyTorch names (`{prefix}.weight`, `{prefix}.bias`), Kaiming/He-uniform weights and zero
//! biases from the caller's seeded generator. Each has a taped `forward` and a tape-free
//! `infer_into` that writes into a reused buffer.

use crate::nn::init::kaiming_uniform;
use crate::nn::{ops, ParamId, ParamStore, Tape, Var};
use crate::tensor::{self, Conv2dParams, ConvTranspose2dParams, Tensor, Workspace};
use crate::Result;
use rand::rngs::StdRng;

fn register(
    store: &mut ParamStore,
    prefix: &str,
    weight: Tensor,
    bias_len: Option<usize>,
) -> Result<(ParamId, Option<ParamId>)> {
    let w = store.add(format!("{prefix}.weight"), weight)?;
    let b = bias_len.map(|n| store.add(format!("{prefix}.bias"), Tensor::zeros(&[n]))).transpose()?;
    Ok((w, b))
}

/// A 2-D convolution `[N, Cin, H, W] → [N, Cout, Ho, Wo]`, weight `[Cout, Cin, k, k]`.
#[derive(Clone, Debug)]
pub struct Conv2d {
    /// The weight `[Cout, Cin, k, k]`.
    pub weight: ParamId,
    /// The bias `[Cout]`, if any.
    pub bias: Option<ParamId>,
    /// Stride, padding, dilation.
    pub params: Conv2dParams,
}

impl Conv2d {
    /// Registers a `k×k` convolution `cin → cout` under `prefix`; He fan-in `cin·k²`.
    pub fn new(
        store: &mut ParamStore,
        prefix: &str,
        (cin, cout, k): (usize, usize, usize),
        params: Conv2dParams,
        bias: bool,
        rng: &mut StdRng,
    ) -> Result<Self> {
        let weight = kaiming_uniform(rng, &[cout, cin, k, k], cin * k * k);
        let (weight, bias) = register(store, prefix, weight, bias.then_some(cout))?;
        Ok(Conv2d { weight, bias, params })
    }

    /// `relu?(conv(x) + b)` on the tape.
    pub fn forward(&self, tape: &mut Tape<'_>, x: Var, relu: bool) -> Result<Var> {
        let (w, b) = (tape.param(self.weight), self.bias.map(|b| tape.param(b)));
        ops::conv2d(tape, x, w, b, self.params, relu)
    }

    /// `relu?(conv(x) + b)` into `out`, no tape, scratch from `ws`.
    pub fn infer_into(
        &self,
        store: &ParamStore,
        x: &Tensor,
        out: &mut Tensor,
        ws: &mut Workspace,
        relu: bool,
    ) -> Result<()> {
        let bias = self.bias.map(|b| store.get(b));
        tensor::conv2d_into(x, store.get(self.weight), bias, self.params, out, ws, relu)
    }
}

/// A transposed convolution (learned upsampling), weight `[Cin, Cout, k, k]` as PyTorch.
#[derive(Clone, Debug)]
pub struct ConvTranspose2d {
    /// The weight `[Cin, Cout, k, k]`.
    pub weight: ParamId,
    /// The bias `[Cout]`, if any.
    pub bias: Option<ParamId>,
    /// Stride, padding, output padding, dilation.
    pub params: ConvTranspose2dParams,
}

impl ConvTranspose2d {
    /// Registers a `k×k` transposed convolution `cin → cout` under `prefix`. Each output
    /// pixel sums `cin·k²/s²` products (stride `s`), the He fan-in used.
    pub fn new(
        store: &mut ParamStore,
        prefix: &str,
        (cin, cout, k): (usize, usize, usize),
        params: ConvTranspose2dParams,
        bias: bool,
        rng: &mut StdRng,
    ) -> Result<Self> {
        let fan_in = cin * k * k / (params.stride.0 * params.stride.1).max(1);
        let weight = kaiming_uniform(rng, &[cin, cout, k, k], fan_in);
        let (weight, bias) = register(store, prefix, weight, bias.then_some(cout))?;
        Ok(ConvTranspose2d { weight, bias, params })
    }

    /// `relu?(conv_transpose(x) + b)` on the tape.
    pub fn forward(&self, tape: &mut Tape<'_>, x: Var, relu: bool) -> Result<Var> {
        let (w, b) = (tape.param(self.weight), self.bias.map(|b| tape.param(b)));
        ops::conv_transpose2d(tape, x, w, b, self.params, relu)
    }

    /// `relu?(conv_transpose(x) + b)` into `out`, no tape, scratch from `ws`.
    pub fn infer_into(
        &self,
        store: &ParamStore,
        x: &Tensor,
        out: &mut Tensor,
        ws: &mut Workspace,
        relu: bool,
    ) -> Result<()> {
        let bias = self.bias.map(|b| store.get(b));
        tensor::conv_transpose2d_into(x, store.get(self.weight), bias, self.params, out, ws, relu)
    }
}
