//! Concatenation along channels (dim 1), as in a U-Net skip connection; the backward
//! splits the gradient back into the parts.

use crate::nn::tape::{Tape, Var};
use crate::tensor;
use crate::Result;

/// `[a | b | …]` along dim 1.
pub fn concat_channels(tape: &mut Tape<'_>, parts: &[Var]) -> Result<Var> {
    let values: Vec<_> = parts.iter().map(|&p| tape.value(p)).collect();
    let out = tensor::concat_channels(&values)?;
    let sizes: Vec<usize> = values.iter().map(|v| v.shape()[1]).collect();
    let parts = parts.to_vec();
    Ok(tape.record(&parts.clone(), out, move |_, g, sink| {
        for (p, gp) in parts.iter().zip(tensor::split_channels(&g, &sizes)?) {
            sink.add(*p, gp);
        }
        Ok(())
    }))
}
