//! Group normalization (Wu & He, 2018): statistics per sample and group of channels, so it
//! behaves the same at batch 1 (a click) as in training.
//!
//! For each sample `n` and group `g` of `C/G` channels, over its `m = (C/G)·H·W` values:
//! `μ = mean x`, `σ² = mean (x−μ)²` (biased, as PyTorch), `x̂ = (x−μ)/√(σ²+ε)`,
//! `y = γ_c x̂ + β_c`. Backward, with `d = γ_c · ∂y`:
//! `∂x = (d − mean d − x̂ · mean(d x̂)) / √(σ²+ε)`, `∂γ_c = Σ ∂y x̂`, `∂β_c = Σ ∂y`.

use crate::nn::tape::{Tape, Var};
use crate::tensor::Tensor;
use crate::{Error, Result};
use rayon::prelude::*;

/// Sums of `a` and of `a·b` (in f64 from 16 f32 lanes, which the compiler vectorizes).
fn sums(a: &[f32], b: &[f32]) -> (f64, f64) {
    let (mut s, mut p) = ([0.0f32; 16], [0.0f32; 16]);
    let (ca, cb) = (a.chunks_exact(16), b.chunks_exact(16));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..16 {
            s[k] += x[k];
            p[k] += x[k] * y[k];
        }
    }
    let tail: (f64, f64) =
        ra.iter().zip(rb).fold((0.0, 0.0), |(s, p), (&x, &y)| (s + x as f64, p + (x * y) as f64));
    (s.iter().map(|&v| v as f64).sum::<f64>() + tail.0, p.iter().map(|&v| v as f64).sum::<f64>() + tail.1)
}

/// `Σ a` in f64 from 16 f32 lanes.
fn lane_sum(a: &[f32]) -> f64 {
    let mut s = [0.0f32; 16];
    let chunks = a.chunks_exact(16);
    let tail: f64 = chunks.remainder().iter().map(|&x| x as f64).sum();
    for x in chunks {
        for k in 0..16 {
            s[k] += x[k];
        }
    }
    s.iter().map(|&v| v as f64).sum::<f64>() + tail
}

/// `Σ (a − mean)²` in f64 from 16 f32 lanes.
fn centred_squares(a: &[f32], mean: f32) -> f64 {
    let mut s = [0.0f32; 16];
    let chunks = a.chunks_exact(16);
    let tail: f64 = chunks.remainder().iter().map(|&x| ((x - mean) * (x - mean)) as f64).sum();
    for x in chunks {
        for k in 0..16 {
            s[k] += (x[k] - mean) * (x[k] - mean);
        }
    }
    s.iter().map(|&v| v as f64).sum::<f64>() + tail
}

/// The forward on plain buffers (no tape): writes `y` into `out` (the input's length)
/// and returns `(μ, 1/√(σ²+ε))` per sample and group. Shapes are the caller's to check.
/// Parallel over samples × groups.
pub fn group_norm_forward(
    input: &Tensor,
    gamma: &[f32],
    beta: &[f32],
    groups: usize,
    eps: f32,
    out: &mut [f32],
) -> Vec<(f32, f32)> {
    let s = input.shape();
    let m = s[1] / groups * s[2] * s[3];
    debug_assert_eq!(out.len(), input.len());
    if m == 0 {
        return vec![(0.0, 1.0 / eps.sqrt()); s[0] * groups];
    }
    let affine = Affine { gamma, beta, groups, eps, hw: s[2] * s[3] };
    input
        .data()
        .par_chunks(m)
        .zip(out.par_chunks_mut(m))
        .enumerate()
        .map(|(ng, (block, out))| affine.block(ng, block, out, Then::Store))
        .collect()
}

/// What the inference forward does with each normalized value `v` on its way into `out`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Then {
    /// `out = v`.
    Store,
    /// `out = max(v, 0)`.
    Relu,
    /// `out = max(out + v, 0)`: a residual block's sum and activation.
    AddRelu,
}

/// [`group_norm_forward`] with the activation (and residual sum) `then` fused into its
/// last pass, and no statistics returned, so it allocates nothing. The values are
/// those of [`group_norm_forward`] followed by the separate element-wise steps, bit for bit.
pub fn group_norm_infer(
    input: &Tensor,
    gamma: &[f32],
    beta: &[f32],
    groups: usize,
    eps: f32,
    then: Then,
    out: &mut [f32],
) {
    let s = input.shape();
    let m = s[1] / groups * s[2] * s[3];
    debug_assert_eq!(out.len(), input.len());
    if m == 0 {
        return;
    }
    let affine = Affine { gamma, beta, groups, eps, hw: s[2] * s[3] };
    input.data().par_chunks(m).zip(out.par_chunks_mut(m)).enumerate().for_each(|(ng, (block, out))| {
        affine.block(ng, block, out, then);
    });
}

/// The affine parameters and sizes of one normalization.
struct Affine<'a> {
    gamma: &'a [f32],
    beta: &'a [f32],
    groups: usize,
    eps: f32,
    hw: usize,
}

impl Affine<'_> {
    /// Normalizes one sample-group block (`cg` planes of `hw`; `ng` = sample · groups +
    /// group) into `out`, and returns its `(μ, 1/√(σ²+ε))`.
    fn block(&self, ng: usize, block: &[f32], out: &mut [f32], then: Then) -> (f32, f32) {
        let (hw, m) = (self.hw, block.len());
        let cg = m / hw;
        let mean = (block.chunks(hw).map(lane_sum).sum::<f64>() / m as f64) as f32;
        let var = block.chunks(hw).map(|plane| centred_squares(plane, mean)).sum::<f64>() / m as f64;
        let rstd = (1.0 / (var + self.eps as f64).sqrt()) as f32;
        for (j, (plane, o)) in block.chunks(hw).zip(out.chunks_mut(hw)).enumerate() {
            let ch = (ng % self.groups) * cg + j;
            let scale = self.gamma[ch] * rstd;
            let shift = self.beta[ch] - mean * scale;
            let pairs = o.iter_mut().zip(plane);
            match then {
                Then::Store => pairs.for_each(|(o, &x)| *o = x * scale + shift),
                Then::Relu => pairs.for_each(|(o, &x)| *o = (x * scale + shift).max(0.0)),
                Then::AddRelu => pairs.for_each(|(o, &x)| *o = (*o + (x * scale + shift)).max(0.0)),
            }
        }
        (mean, rstd)
    }
}

/// The backward of one sample-group block (`cg` planes of `hw`): writes `∂x` into `dx` and
/// returns `(∂γ, ∂β)` of its channels.
fn group_norm_block_backward(
    x: &[f32],
    gy: &[f32],
    gamma: &[f32],
    (mean, rstd): (f32, f32),
    hw: usize,
    dx: &mut [f32],
) -> (Vec<f32>, Vec<f32>) {
    let m = x.len() as f64;
    let (mut dgamma, mut dbeta) = (Vec::with_capacity(gamma.len()), Vec::with_capacity(gamma.len()));
    let (mut sum_d, mut sum_dxhat) = (0.0f64, 0.0f64);
    for ((xp, gp), &g) in x.chunks(hw).zip(gy.chunks(hw)).zip(gamma) {
        let (sg, sgx) = sums(gp, xp);
        // Σ ∂y·x̂ = rstd · (Σ ∂y·x − μ Σ ∂y).
        let dg = rstd as f64 * (sgx - mean as f64 * sg);
        dbeta.push(sg as f32);
        dgamma.push(dg as f32);
        sum_d += g as f64 * sg;
        sum_dxhat += g as f64 * dg;
    }
    let (mean_d, mean_dxhat) = ((sum_d / m) as f32, (sum_dxhat / m) as f32);
    // ∂x = (γ ∂y − mean_d − x̂ mean_dxhat) · rstd = a ∂y + b x + k.
    let b = -mean_dxhat * rstd * rstd;
    let k = (mean * mean_dxhat * rstd - mean_d) * rstd;
    for (((xp, gp), o), &g) in x.chunks(hw).zip(gy.chunks(hw)).zip(dx.chunks_mut(hw)).zip(gamma) {
        let a = g * rstd;
        for ((o, &xv), &gv) in o.iter_mut().zip(xp).zip(gp) {
            *o = a * gv + b * xv + k;
        }
    }
    (dgamma, dbeta)
}

/// Normalizes `[N, C, H, W]` input over `groups` groups of channels; `gamma`, `beta`: `[C]`.
pub fn group_norm(
    tape: &mut Tape<'_>,
    x: Var,
    gamma: Var,
    beta: Var,
    groups: usize,
    eps: f32,
) -> Result<Var> {
    let input = tape.value(x);
    let s = input.shape().to_vec();
    let (gs, bs) = (tape.value(gamma).shape(), tape.value(beta).shape());
    if s.len() != 4 || groups == 0 || s[1] % groups != 0 || gs != [s[1]] || bs != [s[1]] {
        return Err(Error::shape(
            "group_norm",
            format!("input {s:?}, gamma {gs:?}, beta {bs:?}, {groups} groups: need [N, C, H, W], C % groups == 0, [C] affine"),
        ));
    }
    let (c, hw) = (s[1], s[2] * s[3]);
    let cg = c / groups;
    let m = cg * hw;
    // every value is written by group_norm_forward
    let mut out = crate::tensor::recycle::overwritten(input.len());
    let stats =
        group_norm_forward(input, tape.value(gamma).data(), tape.value(beta).data(), groups, eps, &mut out);
    let out = Tensor::from_vec(&s, out)?;
    Ok(tape.record(&[x, gamma, beta], out, move |v, g, sink| {
        let (input, gv) = (v.get(x).data(), v.get(gamma).data());
        // every value is written by group_norm_block_backward
        let mut dx = crate::tensor::recycle::overwritten(input.len());
        let partials: Vec<(Vec<f32>, Vec<f32>)> = input
            .par_chunks(m.max(1))
            .zip(g.data().par_chunks(m.max(1)))
            .zip(dx.par_chunks_mut(m.max(1)))
            .enumerate()
            .map(|(ng, ((xb, gb), db))| {
                let ch = (ng % groups) * cg;
                group_norm_block_backward(xb, gb, &gv[ch..ch + cg], stats[ng], hw, db)
            })
            .collect();
        let (mut dgamma, mut dbeta) = (vec![0.0f32; c], vec![0.0f32; c]);
        for (ng, (pg, pb)) in partials.iter().enumerate() {
            let ch = (ng % groups) * cg;
            dgamma[ch..ch + cg].iter_mut().zip(pg).for_each(|(d, &v)| *d += v);
            dbeta[ch..ch + cg].iter_mut().zip(pb).for_each(|(d, &v)| *d += v);
        }
        if sink.needs(x) {
            sink.add(x, Tensor::from_vec(&s, dx)?);
        }
        sink.add(gamma, Tensor::from_vec(&[c], dgamma)?);
        sink.add(beta, Tensor::from_vec(&[c], dbeta)?);
        Ok(())
    }))
}
