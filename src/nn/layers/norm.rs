//! [`GroupNorm`]: normalization that works at batch 1, with PyTorch's parameter names
//! (`{prefix}.weight` = γ, initialised to 1; `{prefix}.bias` = β, initialised to 0).

use crate::nn::ops::{group_norm, group_norm_forward, group_norm_infer, Then};
use crate::nn::{ParamId, ParamStore, Tape, Var};
use crate::tensor::Tensor;
use crate::{Error, Result};

/// Group normalization of `channels` channels in `groups` groups.
#[derive(Clone, Debug)]
pub struct GroupNorm {
    /// γ `[C]`.
    pub weight: ParamId,
    /// β `[C]`.
    pub bias: ParamId,
    /// Number of groups (divides the channel count).
    pub groups: usize,
    /// ε added to the variance (PyTorch default 1e-5).
    pub eps: f32,
}

impl GroupNorm {
    /// Registers γ = 1, β = 0 under `prefix`; errors unless `groups` divides `channels`.
    pub fn new(store: &mut ParamStore, prefix: &str, groups: usize, channels: usize) -> Result<Self> {
        if groups == 0 || channels % groups != 0 {
            return Err(Error::invalid(
                "groups",
                format!("{groups} groups do not divide {channels} channels"),
            ));
        }
        let weight = store.add(format!("{prefix}.weight"), Tensor::full(&[channels], 1.0))?;
        let bias = store.add(format!("{prefix}.bias"), Tensor::zeros(&[channels]))?;
        Ok(GroupNorm { weight, bias, groups, eps: 1e-5 })
    }

    /// The normalization on the tape.
    pub fn forward(&self, tape: &mut Tape<'_>, x: Var) -> Result<Var> {
        let (g, b) = (tape.param(self.weight), tape.param(self.bias));
        group_norm(tape, x, g, b, self.groups, self.eps)
    }

    /// The normalization into `out`, no tape.
    pub fn infer_into(&self, store: &ParamStore, x: &Tensor, out: &mut Tensor) -> Result<()> {
        let c = store.get(self.weight).len();
        let [_, xc, _, _] = x.dims4("group_norm")?;
        if xc != c {
            return Err(Error::shape("group_norm", format!("input {:?} for {c} channels", x.shape())));
        }
        out.resize_to(x.shape());
        let (g, b) = (store.get(self.weight).data(), store.get(self.bias).data());
        group_norm_forward(x, g, b, self.groups, self.eps, out.data_mut());
        Ok(())
    }

    /// The normalization into `out` with `then` fused ([`group_norm_infer`]), no tape.
    /// With [`Then::AddRelu`], `out` must already hold the residual (the input's shape).
    pub fn infer_then(&self, store: &ParamStore, x: &Tensor, then: Then, out: &mut Tensor) -> Result<()> {
        let c = store.get(self.weight).len();
        let [_, xc, _, _] = x.dims4("group_norm")?;
        if xc != c {
            return Err(Error::shape("group_norm", format!("input {:?} for {c} channels", x.shape())));
        }
        if then == Then::AddRelu && out.shape() != x.shape() {
            let msg = format!("residual {:?} for input {:?}", out.shape(), x.shape());
            return Err(Error::shape("group_norm", msg));
        }
        out.resize_to(x.shape());
        let (g, b) = (store.get(self.weight).data(), store.get(self.bias).data());
        group_norm_infer(x, g, b, self.groups, self.eps, then, out.data_mut());
        Ok(())
    }
}
