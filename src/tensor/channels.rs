//! Concatenation and splitting along the channel axis (dim 1) of `[N, C, …]` tensors.

use super::Tensor;
use crate::{Error, Result};

/// Concatenates `parts` along dim 1; all must agree on every other dimension.
pub fn concat_channels(parts: &[&Tensor]) -> Result<Tensor> {
    let mut out = Tensor::zeros(&[0]);
    concat_channels_into(parts, &mut out)?;
    Ok(out)
}

/// [`concat_channels`] into `out`, reusing its buffer.
pub fn concat_channels_into(parts: &[&Tensor], out: &mut Tensor) -> Result<()> {
    const OP: &str = "concat_channels";
    let Some(first) = parts.first() else {
        return Err(Error::shape(OP, "no tensor to concatenate"));
    };
    let fs = first.shape();
    if fs.len() < 2 {
        return Err(Error::shape(OP, format!("rank-{} tensor {fs:?} has no channel axis", fs.len())));
    }
    for p in parts {
        let s = p.shape();
        if s.len() != fs.len() || s[0] != fs[0] || s[2..] != fs[2..] {
            let all: Vec<_> = parts.iter().map(|p| p.shape().to_vec()).collect();
            return Err(Error::shape(OP, format!("shapes {all:?} differ outside dim 1")));
        }
    }
    let channels: usize = parts.iter().map(|p| p.shape()[1]).sum();
    let mut shape = fs.to_vec();
    shape[1] = channels;
    out.resize_to(&shape);
    let batch = fs[0];
    if batch == 0 || out.is_empty() {
        return Ok(());
    }
    let per_sample = out.len() / batch;
    for (n, dst) in out.data_mut().chunks_exact_mut(per_sample).enumerate() {
        let mut at = 0;
        for p in parts {
            let len = p.len() / batch;
            dst[at..at + len].copy_from_slice(&p.data()[n * len..(n + 1) * len]);
            at += len;
        }
    }
    Ok(())
}

/// Splits `t` along dim 1 into pieces of `sizes` channels (which must sum to the count).
pub fn split_channels(t: &Tensor, sizes: &[usize]) -> Result<Vec<Tensor>> {
    const OP: &str = "split_channels";
    let s = t.shape();
    if s.len() < 2 || sizes.iter().sum::<usize>() != s[1] {
        return Err(Error::shape(OP, format!("sizes {sizes:?} for tensor {s:?}")));
    }
    let batch = s[0];
    let inner: usize = s[2..].iter().product();
    let mut out = Vec::with_capacity(sizes.len());
    let mut at = 0;
    for &c in sizes {
        let mut shape = s.to_vec();
        shape[1] = c;
        let mut data = Vec::with_capacity(batch * c * inner);
        for n in 0..batch {
            let base = n * s[1] * inner + at * inner;
            data.extend_from_slice(&t.data()[base..base + c * inner]);
        }
        out.push(Tensor::from_vec(&shape, data)?);
        at += c;
    }
    Ok(out)
}
