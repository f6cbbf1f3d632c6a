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

/// The forward on plain buffers (no tape): writes `y` into `out` (the input's length)
/// and returns `(μ, 1/√(σ²+ε))` per sample and group. Shapes are the caller's to check.
pub fn group_norm_forward(
    input: &Tensor,
    gamma: &[f32],
    beta: &[f32],
    groups: usize,
    eps: f32,
    out: &mut [f32],
) -> Vec<(f32, f32)> {
    let s = input.shape();
    let (n, c, hw) = (s[0], s[1], s[2] * s[3]);
    let cg = c / groups;
    let m = cg * hw;
    debug_assert_eq!(out.len(), input.len());
    let mut stats = Vec::with_capacity(n * groups);
    for ng in 0..n * groups {
        let block = &input.data()[ng * m..(ng + 1) * m];
        let mean = block.iter().map(|&v| v as f64).sum::<f64>() / m as f64;
        let var = block.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / m as f64;
        let rstd = 1.0 / (var + eps as f64).sqrt();
        stats.push((mean as f32, rstd as f32));
        for (j, (&xv, o)) in block.iter().zip(&mut out[ng * m..(ng + 1) * m]).enumerate() {
            let ch = (ng % groups) * cg + j / hw;
            *o = gamma[ch] * (xv - mean as f32) * rstd as f32 + beta[ch];
        }
    }
    stats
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
    let mut out = vec![0.0f32; input.len()];
    let stats =
        group_norm_forward(input, tape.value(gamma).data(), tape.value(beta).data(), groups, eps, &mut out);
    let out = Tensor::from_vec(&s, out)?;
    Ok(tape.record(&[x, gamma, beta], out, move |v, g, sink| {
        let (input, gv) = (v.get(x).data(), v.get(gamma).data());
        let mut dx = vec![0.0f32; input.len()];
        let (mut dgamma, mut dbeta) = (vec![0.0f32; c], vec![0.0f32; c]);
        for (ng, &(mean, rstd)) in stats.iter().enumerate() {
            let range = ng * m..(ng + 1) * m;
            let (xb, gb) = (&input[range.clone()], &g.data()[range.clone()]);
            let channel = |j: usize| (ng % groups) * cg + j / hw;
            let (mut mean_d, mut mean_dxhat) = (0.0f64, 0.0f64);
            for (j, (&xv, &gy)) in xb.iter().zip(gb).enumerate() {
                let xhat = (xv - mean) * rstd;
                let d = gy * gv[channel(j)];
                mean_d += d as f64;
                mean_dxhat += (d * xhat) as f64;
                dgamma[channel(j)] += gy * xhat;
                dbeta[channel(j)] += gy;
            }
            let (mean_d, mean_dxhat) = ((mean_d / m as f64) as f32, (mean_dxhat / m as f64) as f32);
            for (j, ((&xv, &gy), o)) in xb.iter().zip(gb).zip(&mut dx[range.clone()]).enumerate() {
                let xhat = (xv - mean) * rstd;
                *o = (gy * gv[channel(j)] - mean_d - xhat * mean_dxhat) * rstd;
            }
        }
        if sink.needs(x) {
            sink.add(x, Tensor::from_vec(&s, dx)?);
        }
        sink.add(gamma, Tensor::from_vec(&[c], dgamma)?);
        sink.add(beta, Tensor::from_vec(&[c], dbeta)?);
        Ok(())
    }))
}
