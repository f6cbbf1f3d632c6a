//! Max pooling with argmax indices, and max-unpooling that puts values back at them.
//! Pool backward routes each gradient to its argmax; unpool backward gathers from it.

use crate::nn::tape::{Tape, Var};
use crate::tensor::{self, Tensor};
use crate::{Error, Result};
use std::rc::Rc;

/// The argmax positions of a [`max_pool2d`] (PyTorch convention: flat `h·W + w` inside
/// each input plane), for [`max_unpool2d`].
#[derive(Clone, Debug)]
pub struct PoolIndices {
    indices: Rc<Vec<u32>>,
    input_shape: Vec<usize>,
}

impl PoolIndices {
    /// The pooled input's `[N, C, H, W]`.
    pub fn input_shape(&self) -> &[usize] {
        &self.input_shape
    }

    /// One index per pooled output element.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }
}

/// Max pooling of `[N, C, H, W]` with a square `kernel` and `stride`, no padding.
pub fn max_pool2d(tape: &mut Tape<'_>, x: Var, kernel: usize, stride: usize) -> Result<(Var, PoolIndices)> {
    let input_shape = tape.value(x).shape().to_vec();
    let (out, indices) = tensor::max_pool2d(tape.value(x), kernel, stride)?;
    let pool = PoolIndices { indices: Rc::new(indices), input_shape };
    let saved = pool.clone();
    let y = tape.record(&[x], out, move |_, g, sink| {
        sink.add(x, tensor::max_pool2d_backward(&g, &saved.indices, &saved.input_shape)?);
        Ok(())
    });
    Ok((y, pool))
}

/// Max-unpooling of `x` (the pooled shape) to the pooled input's size, at `pool`'s indices.
pub fn max_unpool2d(tape: &mut Tape<'_>, x: Var, pool: &PoolIndices) -> Result<Var> {
    let [n, c, h, w] = tape.value(x).dims4("max_unpool2d")?;
    let s = &pool.input_shape;
    if pool.indices.len() != n * c * h * w || (s[0], s[1]) != (n, c) {
        return Err(Error::shape(
            "max_unpool2d",
            format!("input {:?} vs indices of a pooling of {s:?}", tape.value(x).shape()),
        ));
    }
    let out = tensor::max_unpool2d(tape.value(x), &pool.indices, (s[2], s[3]))?;
    let (indices, plane_in, plane_out) = (pool.indices.clone(), h * w, s[2] * s[3]);
    Ok(tape.record(&[x], out, move |_, g, sink| {
        // ∂x[i] = ∂y[plane(i), indices[i]] for the value the forward kept there: the last
        // of its plane written to that index (overlapping windows can pick one position
        // several times); the others did not reach the output.
        let mut data = crate::tensor::recycle::zeroed(indices.len());
        let mut taken = vec![false; plane_out];
        for (p, (d, idx)) in data.chunks_mut(plane_in).zip(indices.chunks(plane_in)).enumerate() {
            taken.fill(false);
            let gp = &g.data()[p * plane_out..(p + 1) * plane_out];
            for (d, &j) in d.iter_mut().zip(idx).rev() {
                if !std::mem::replace(&mut taken[j as usize], true) {
                    *d = gp[j as usize];
                }
            }
        }
        sink.add(x, Tensor::from_vec(&[n, c, h, w], data)?);
        Ok(())
    }))
}
