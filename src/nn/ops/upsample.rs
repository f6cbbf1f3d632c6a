//! ×2 upsampling, nearest and bilinear (`align_corners = false`, as PyTorch), and ×2
//! subsampling; the backward of each is its adjoint, from the tensor kernels.

use crate::nn::tape::{Tape, Var};
use crate::tensor;
use crate::Result;

/// Nearest-neighbour ×2 upsampling of `[N, C, H, W]` to `[N, C, 2H, 2W]`.
pub fn upsample_nearest2x(tape: &mut Tape<'_>, x: Var) -> Result<Var> {
    let out = tensor::upsample_nearest2x(tape.value(x))?;
    Ok(tape.record(&[x], out, move |_, g, sink| {
        sink.add(x, tensor::upsample_nearest2x_backward(&g)?);
        Ok(())
    }))
}

/// Bilinear ×2 upsampling of `[N, C, H, W]` to `[N, C, 2H, 2W]`.
pub fn upsample_bilinear2x(tape: &mut Tape<'_>, x: Var) -> Result<Var> {
    let out = tensor::upsample_bilinear2x(tape.value(x))?;
    Ok(tape.record(&[x], out, move |_, g, sink| {
        sink.add(x, tensor::upsample_bilinear2x_backward(&g)?);
        Ok(())
    }))
}

/// ×2 subsampling of `[N, C, H, W]` (even sizes) to its odd pixels `[N, C, H/2, W/2]`.
pub fn subsample2x(tape: &mut Tape<'_>, x: Var) -> Result<Var> {
    let out = tensor::subsample2x(tape.value(x))?;
    Ok(tape.record(&[x], out, move |_, g, sink| {
        sink.add(x, tensor::subsample2x_backward(&g)?);
        Ok(())
    }))
}
