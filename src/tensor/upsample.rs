//! ×2 upsampling, nearest and bilinear (`align_corners = false`, as PyTorch), and ×2
//! subsampling (the odd pixels), each with its backward.

use rayon::prelude::*;

use super::Tensor;
use crate::Result;

/// Nearest-neighbour ×2: `[N, C, H, W]` to `[N, C, 2H, 2W]`, each pixel copied to a 2×2 block.
pub fn upsample_nearest2x(input: &Tensor) -> Result<Tensor> {
    let [n, c, h, w] = input.dims4("upsample_nearest2x")?;
    let mut out = Tensor::zeros(&[n, c, 2 * h, 2 * w]);
    if out.is_empty() {
        return Ok(out);
    }
    out.data_mut().par_chunks_mut(4 * w).zip(input.data().par_chunks(w)).for_each(|(o, row)| {
        let (top, bottom) = o.split_at_mut(2 * w);
        for (x, &v) in row.iter().enumerate() {
            top[2 * x] = v;
            top[2 * x + 1] = v;
        }
        bottom.copy_from_slice(top);
    });
    Ok(out)
}

/// Backward of [`upsample_nearest2x`]: sums each 2×2 block of `grad_output` `[N, C, 2H, 2W]`.
pub fn upsample_nearest2x_backward(grad_output: &Tensor) -> Result<Tensor> {
    const OP: &str = "upsample_nearest2x_backward";
    let [n, c, h2, w2] = grad_output.dims4(OP)?;
    if h2 % 2 != 0 || w2 % 2 != 0 {
        return Err(crate::Error::shape(
            OP,
            format!("grad_output {:?} has odd height or width", grad_output.shape()),
        ));
    }
    let (h, w) = (h2 / 2, w2 / 2);
    let mut grad = Tensor::zeros(&[n, c, h, w]);
    if grad.is_empty() {
        return Ok(grad);
    }
    grad.data_mut().par_chunks_mut(w).zip(grad_output.data().par_chunks(4 * w)).for_each(|(g, o)| {
        let (top, bottom) = o.split_at(2 * w);
        for (x, gv) in g.iter_mut().enumerate() {
            *gv = top[2 * x] + top[2 * x + 1] + bottom[2 * x] + bottom[2 * x + 1];
        }
    });
    Ok(grad)
}

/// The two source taps and their weights for output coordinate `o` of a ×2 bilinear
/// resize of a length-`len` axis: source `(o + 0.5)/2 − 0.5`, clamped at 0 (PyTorch).
#[inline]
fn taps(o: usize, len: usize) -> (usize, usize, f32) {
    let src = ((o as f32 + 0.5) * 0.5 - 0.5).max(0.0);
    let i0 = (src as usize).min(len - 1);
    let i1 = (i0 + 1).min(len - 1);
    (i0, i1, src - i0 as f32)
}

/// Bilinear ×2 with `align_corners = false`: `[N, C, H, W]` to `[N, C, 2H, 2W]`.
pub fn upsample_bilinear2x(input: &Tensor) -> Result<Tensor> {
    let mut out = Tensor::zeros(&[0]);
    upsample_bilinear2x_into(input, &mut out)?;
    Ok(out)
}

/// [`upsample_bilinear2x`] into `out` (resized, its buffer reused).
pub fn upsample_bilinear2x_into(input: &Tensor, out: &mut Tensor) -> Result<()> {
    let [n, c, h, w] = input.dims4("upsample_bilinear2x")?;
    out.resize_to(&[n, c, 2 * h, 2 * w]);
    if out.is_empty() {
        return Ok(());
    }
    out.data_mut().par_chunks_mut(4 * h * w).zip(input.data().par_chunks(h * w)).for_each(|(o, plane)| {
        for (y, orow) in o.chunks_exact_mut(2 * w).enumerate() {
            let (y0, y1, ly) = taps(y, h);
            let (r0, r1) = (&plane[y0 * w..(y0 + 1) * w], &plane[y1 * w..(y1 + 1) * w]);
            for (x, v) in orow.iter_mut().enumerate() {
                let (x0, x1, lx) = taps(x, w);
                let top = r0[x0] * (1.0 - lx) + r0[x1] * lx;
                let bottom = r1[x0] * (1.0 - lx) + r1[x1] * lx;
                *v = top * (1.0 - ly) + bottom * ly;
            }
        }
    });
    Ok(())
}

/// Backward of [`upsample_bilinear2x`]: each output gradient is spread back onto its four
/// source taps with the forward weights.
pub fn upsample_bilinear2x_backward(grad_output: &Tensor) -> Result<Tensor> {
    const OP: &str = "upsample_bilinear2x_backward";
    let [n, c, h2, w2] = grad_output.dims4(OP)?;
    if h2 % 2 != 0 || w2 % 2 != 0 {
        return Err(crate::Error::shape(
            OP,
            format!("grad_output {:?} has odd height or width", grad_output.shape()),
        ));
    }
    let (h, w) = (h2 / 2, w2 / 2);
    let mut grad = Tensor::zeros(&[n, c, h, w]);
    if grad.is_empty() {
        return Ok(grad);
    }
    let xt: Vec<_> = (0..w2).map(|x| taps(x, w)).collect();
    grad.data_mut().par_chunks_mut(h * w).zip(grad_output.data().par_chunks(h2 * w2)).for_each(|(g, o)| {
        for (y, orow) in o.chunks_exact(w2).enumerate() {
            let (y0, y1, ly) = taps(y, h);
            for (&v, &(x0, x1, lx)) in orow.iter().zip(&xt) {
                g[y0 * w + x0] += v * (1.0 - ly) * (1.0 - lx);
                g[y0 * w + x1] += v * (1.0 - ly) * lx;
                g[y1 * w + x0] += v * ly * (1.0 - lx);
                g[y1 * w + x1] += v * ly * lx;
            }
        }
    });
    Ok(grad)
}

/// ×2 subsampling: `[N, C, H, W]` (`H`, `W` even) to `[N, C, H/2, W/2]`, output `(y, x)`
/// = input `(2y + 1, 2x + 1)`. The odd pixels are what a nearest-neighbour resize to half
/// the size reads (`⌊(2x + 1)·W / (2 · W/2)⌋ = 2x + 1`), so a network fed the subsampled
/// input sees what it would see at half the resolution.
pub fn subsample2x(input: &Tensor) -> Result<Tensor> {
    let mut out = Tensor::zeros(&[0]);
    subsample2x_into(input, &mut out)?;
    Ok(out)
}

/// [`subsample2x`] into `out` (resized, its buffer reused).
pub fn subsample2x_into(input: &Tensor, out: &mut Tensor) -> Result<()> {
    const OP: &str = "subsample2x";
    let [n, c, h2, w2] = input.dims4(OP)?;
    if h2 % 2 != 0 || w2 % 2 != 0 {
        return Err(crate::Error::shape(OP, format!("input {:?} has odd height or width", input.shape())));
    }
    let (h, w) = (h2 / 2, w2 / 2);
    out.resize_to(&[n, c, h, w]);
    if out.is_empty() {
        return Ok(());
    }
    out.data_mut().par_chunks_mut(w).zip(input.data().par_chunks(2 * w2)).for_each(|(o, rows)| {
        let odd = &rows[w2..];
        o.iter_mut().enumerate().for_each(|(x, v)| *v = odd[2 * x + 1]);
    });
    Ok(())
}

/// Backward of [`subsample2x`]: `grad_output` `[N, C, H, W]` scattered onto the odd pixels
/// of a zero `[N, C, 2H, 2W]`.
pub fn subsample2x_backward(grad_output: &Tensor) -> Result<Tensor> {
    let [n, c, h, w] = grad_output.dims4("subsample2x_backward")?;
    let mut grad = Tensor::zeros(&[n, c, 2 * h, 2 * w]);
    if grad.is_empty() {
        return Ok(grad);
    }
    grad.data_mut().par_chunks_mut(4 * w).zip(grad_output.data().par_chunks(w)).for_each(|(rows, g)| {
        let odd = &mut rows[2 * w..];
        g.iter().enumerate().for_each(|(x, &v)| odd[2 * x + 1] = v);
    });
    Ok(grad)
}
