//! Reductions: over all elements, along one axis, and back to a broadcast operand's shape.

use super::elementwise::broadcast_shape;
use super::Tensor;
use crate::{Error, Result};

/// Splits `shape` around `axis` into (outer, axis length, inner) element counts.
fn around(op: &'static str, shape: &[usize], axis: usize) -> Result<(usize, usize, usize)> {
    if axis >= shape.len() {
        return Err(Error::shape(op, format!("axis {axis} of a rank-{} tensor {shape:?}", shape.len())));
    }
    Ok((shape[..axis].iter().product(), shape[axis], shape[axis + 1..].iter().product()))
}

fn reduce_axis(
    op: &'static str,
    t: &Tensor,
    axis: usize,
    init: f32,
    f: impl Fn(f32, f32) -> f32,
) -> Result<Tensor> {
    let (outer, len, inner) = around(op, t.shape(), axis)?;
    let mut out = vec![init; outer * inner];
    for o in 0..outer {
        let dst = &mut out[o * inner..(o + 1) * inner];
        for a in 0..len {
            let src = &t.data()[(o * len + a) * inner..(o * len + a + 1) * inner];
            dst.iter_mut().zip(src).for_each(|(d, &v)| *d = f(*d, v));
        }
    }
    let mut shape = t.shape().to_vec();
    shape.remove(axis);
    Tensor::from_vec(&shape, out)
}

impl Tensor {
    /// Sum of all elements (accumulated in f64).
    pub fn sum(&self) -> f32 {
        self.data().iter().map(|&v| f64::from(v)).sum::<f64>() as f32
    }

    /// Mean of all elements (NaN for an empty tensor).
    pub fn mean(&self) -> f32 {
        (self.data().iter().map(|&v| f64::from(v)).sum::<f64>() / self.len() as f64) as f32
    }

    /// Largest element (−∞ for an empty tensor).
    pub fn max(&self) -> f32 {
        self.data().iter().copied().fold(f32::NEG_INFINITY, f32::max)
    }

    /// Sum along `axis`, which is removed from the shape.
    pub fn sum_axis(&self, axis: usize) -> Result<Tensor> {
        reduce_axis("sum_axis", self, axis, 0.0, |a, b| a + b)
    }

    /// Mean along `axis`, which is removed from the shape.
    pub fn mean_axis(&self, axis: usize) -> Result<Tensor> {
        let len = around("mean_axis", self.shape(), axis)?.1;
        Ok(self.sum_axis(axis)?.scale(1.0 / len as f32))
    }

    /// Maximum along `axis`, which is removed from the shape.
    pub fn max_axis(&self, axis: usize) -> Result<Tensor> {
        reduce_axis("max_axis", self, axis, f32::NEG_INFINITY, f32::max)
    }

    /// Sums `self` down to `shape`, the shape of an operand that was broadcast to
    /// `self.shape()` (the backward of broadcasting).
    pub fn sum_to_shape(&self, shape: &[usize]) -> Result<Tensor> {
        const OP: &str = "sum_to_shape";
        if broadcast_shape(OP, self.shape(), shape)? != self.shape() {
            return Err(Error::shape(OP, format!("{shape:?} does not broadcast to {:?}", self.shape())));
        }
        let mut t = self.clone();
        while t.rank() > shape.len() {
            t = t.sum_axis(0)?;
        }
        for (axis, &d) in shape.iter().enumerate() {
            if d == 1 && t.shape()[axis] != 1 {
                let mut keep = t.shape().to_vec();
                keep[axis] = 1;
                t = t.sum_axis(axis)?.reshape(&keep)?;
            }
        }
        Ok(t)
    }
}
