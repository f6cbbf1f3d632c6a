//! Max pooling with argmax indices, its backward, and max-unpooling.
//!
//! Indices follow PyTorch: per output element, the flat index `h·W + w` of its maximum
//! inside its own input plane (first maximum in row-major order on ties).

use rayon::prelude::*;

use super::Tensor;
use crate::{Error, Result};

fn pooled_len(op: &'static str, size: usize, kernel: usize, stride: usize) -> Result<usize> {
    if kernel == 0 || stride == 0 || size < kernel {
        return Err(Error::shape(op, format!("kernel {kernel}, stride {stride} on size {size}")));
    }
    Ok((size - kernel) / stride + 1)
}

/// Max pooling of `input` `[N, C, H, W]` with a square `kernel` and `stride`, no padding:
/// `[N, C, (H − k)/s + 1, (W − k)/s + 1]` and the argmax index of every output element.
pub fn max_pool2d(input: &Tensor, kernel: usize, stride: usize) -> Result<(Tensor, Vec<u32>)> {
    let mut out = Tensor::zeros(&[0]);
    let mut indices = Vec::new();
    max_pool2d_into(input, kernel, stride, &mut out, &mut indices)?;
    Ok((out, indices))
}

/// [`max_pool2d`] into `out` and `indices`, reusing their buffers.
pub fn max_pool2d_into(
    input: &Tensor,
    kernel: usize,
    stride: usize,
    out: &mut Tensor,
    indices: &mut Vec<u32>,
) -> Result<()> {
    const OP: &str = "max_pool2d";
    let [n, c, h, w] = input.dims4(OP)?;
    let ho = pooled_len(OP, h, kernel, stride)?;
    let wo = pooled_len(OP, w, kernel, stride)?;
    if h * w > u32::MAX as usize {
        return Err(Error::shape(OP, format!("plane {h}x{w} too large for u32 indices")));
    }
    out.resize_to(&[n, c, ho, wo]);
    indices.resize(n * c * ho * wo, 0);
    if out.is_empty() {
        return Ok(());
    }
    let planes = input.data().par_chunks(h * w);
    let outs = out.data_mut().par_chunks_mut(ho * wo).zip(indices.par_chunks_mut(ho * wo));
    planes.zip(outs).for_each(|(plane, (o, idx))| {
        if kernel == 2 && stride == 2 {
            return pool_2x2(plane, w, (ho, wo), o, idx);
        }
        for oy in 0..ho {
            for ox in 0..wo {
                let (mut best, mut arg) = (f32::NEG_INFINITY, oy * stride * w + ox * stride);
                for ky in 0..kernel {
                    let row = (oy * stride + ky) * w + ox * stride;
                    for (kx, &v) in plane[row..row + kernel].iter().enumerate() {
                        if v > best || v.is_nan() {
                            best = v;
                            arg = row + kx;
                        }
                    }
                }
                o[oy * wo + ox] = best;
                idx[oy * wo + ox] = arg as u32;
            }
        }
    });
    Ok(())
}

/// The 2×2 stride-2 window of [`max_pool2d_into`] on one plane, unrolled: the same
/// comparisons in the same order as the general loop (row by row, first maximum wins, a NaN
/// wins and the last NaN is kept).
fn pool_2x2(plane: &[f32], w: usize, (ho, wo): (usize, usize), o: &mut [f32], idx: &mut [u32]) {
    for oy in 0..ho {
        let (r0, r1) = (2 * oy * w, (2 * oy + 1) * w);
        let (top, bottom) = (&plane[r0..r0 + 2 * wo], &plane[r1..r1 + 2 * wo]);
        let (orow, irow) = (&mut o[oy * wo..(oy + 1) * wo], &mut idx[oy * wo..(oy + 1) * wo]);
        for (ox, (ov, iv)) in orow.iter_mut().zip(irow.iter_mut()).enumerate() {
            let x = 2 * ox;
            let (mut best, mut arg) = (top[x], r0 + x);
            for (v, at) in [(top[x + 1], r0 + x + 1), (bottom[x], r1 + x), (bottom[x + 1], r1 + x + 1)] {
                if v > best || v.is_nan() {
                    best = v;
                    arg = at;
                }
            }
            *ov = best;
            *iv = arg as u32;
        }
    }
}

fn check_indices(op: &'static str, t: &Tensor, indices: &[u32], plane_out: usize) -> Result<[usize; 4]> {
    let dims = t.dims4(op)?;
    if indices.len() != t.len() {
        return Err(Error::shape(op, format!("{} indices for tensor {:?}", indices.len(), t.shape())));
    }
    if let Some(&bad) = indices.iter().find(|&&i| i as usize >= plane_out) {
        return Err(Error::shape(op, format!("index {bad} outside an output plane of {plane_out} pixels")));
    }
    Ok(dims)
}

/// Per plane, `out[indices[i]] += values[i]` (`accumulate`, a gradient) or `= values[i]`
/// (unpooling, as PyTorch's `max_unpool2d`: a position picked by several overlapping
/// windows holds the value once).
fn scatter(
    values: &[f32],
    indices: &[u32],
    plane_in: usize,
    out: &mut [f32],
    plane_out: usize,
    accumulate: bool,
) {
    let src = values.par_chunks(plane_in).zip(indices.par_chunks(plane_in));
    out.par_chunks_mut(plane_out).zip(src).for_each(|(o, (v, idx))| {
        for (&v, &i) in v.iter().zip(idx) {
            if accumulate {
                o[i as usize] += v;
            } else {
                o[i as usize] = v;
            }
        }
    });
}

/// Backward of [`max_pool2d`]: routes each output gradient to its argmax; `input_shape`
/// is the pooled input's `[N, C, H, W]`.
pub fn max_pool2d_backward(grad_output: &Tensor, indices: &[u32], input_shape: &[usize]) -> Result<Tensor> {
    const OP: &str = "max_pool2d_backward";
    let &[n, c, h, w] = input_shape else {
        return Err(Error::shape(OP, format!("input shape {input_shape:?} is not NCHW")));
    };
    let [gn, gc, gh, gw] = check_indices(OP, grad_output, indices, h * w)?;
    if (gn, gc) != (n, c) {
        return Err(Error::shape(
            OP,
            format!("grad_output {:?} vs input {input_shape:?}", grad_output.shape()),
        ));
    }
    let mut grad = Tensor::zeros(input_shape);
    if !grad.is_empty() && gh * gw > 0 {
        scatter(grad_output.data(), indices, gh * gw, grad.data_mut(), h * w, true);
    }
    Ok(grad)
}

/// Max-unpooling: places each value of `input` `[N, C, h, w]` at its index inside a
/// zero plane of `output_hw`; `[N, C, output_hw.0, output_hw.1]`.
pub fn max_unpool2d(input: &Tensor, indices: &[u32], output_hw: (usize, usize)) -> Result<Tensor> {
    const OP: &str = "max_unpool2d";
    let plane_out = output_hw.0 * output_hw.1;
    let [n, c, h, w] = check_indices(OP, input, indices, plane_out)?;
    let mut out = Tensor::zeros(&[n, c, output_hw.0, output_hw.1]);
    if !out.is_empty() && h * w > 0 {
        scatter(input.data(), indices, h * w, out.data_mut(), plane_out, false);
    }
    Ok(out)
}
