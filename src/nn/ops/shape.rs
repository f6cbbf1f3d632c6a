//! `reshape`: the same values under another shape of as many elements (row-major order
//! kept), e.g. a fully connected head's `[N, H·W, 1, 1]` output seen as an `[N, 1, H, W]`
//! map. Its gradient is the upstream gradient under the input's shape.

use crate::nn::tape::{Tape, Var};
use crate::{Error, Result};

/// `a` seen as `shape` (same element count, else an error naming both shapes).
pub fn reshape(tape: &mut Tape<'_>, a: Var, shape: &[usize]) -> Result<Var> {
    let x = tape.value(a);
    let input: Vec<usize> = x.shape().to_vec();
    let count = shape.iter().try_fold(1usize, |n, &d| n.checked_mul(d));
    if count != Some(x.len()) {
        return Err(Error::shape("reshape", format!("{input:?} ({} values) as {shape:?}", x.len())));
    }
    let out = x.clone().reshape(shape)?;
    Ok(tape.record(&[a], out, move |_, g, sink| {
        sink.add(a, g.reshape(&input)?);
        Ok(())
    }))
}
