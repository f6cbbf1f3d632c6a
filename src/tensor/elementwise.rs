//! Element-wise operations: unary maps, and binary ops with NumPy-style broadcasting
//! (shapes aligned on the right; a dimension of 1 stretches to the other's size).

use rayon::prelude::*;

use super::{recycle, Tensor};
use crate::{Error, Result};

/// Above this many elements, element-wise maps run on the rayon pool.
const PAR_MIN: usize = 1 << 15;

/// The broadcast shape of `a` and `b`, or an error naming `op`.
pub fn broadcast_shape(op: &'static str, a: &[usize], b: &[usize]) -> Result<Vec<usize>> {
    let rank = a.len().max(b.len());
    let dim = |s: &[usize], i: usize| if i + s.len() >= rank { s[i + s.len() - rank] } else { 1 };
    (0..rank)
        .map(|i| match (dim(a, i), dim(b, i)) {
            (x, y) if x == y => Ok(x),
            (1, y) => Ok(y),
            (x, 1) => Ok(x),
            _ => Err(Error::shape(op, format!("cannot broadcast {a:?} with {b:?}"))),
        })
        .collect()
}

/// Row-major strides of `shape` seen from the `out` shape: 0 along broadcast axes.
pub(crate) fn broadcast_strides(shape: &[usize], out: &[usize]) -> Vec<usize> {
    let mut strides = vec![0; out.len()];
    let mut step = 1;
    for i in (0..shape.len()).rev() {
        let o = i + out.len() - shape.len();
        strides[o] = if shape[i] == 1 { 0 } else { step };
        step *= shape[i];
    }
    strides
}

fn zip_broadcast(
    op: &'static str,
    a: &Tensor,
    b: &Tensor,
    f: impl Fn(f32, f32) -> f32 + Sync + Send,
) -> Result<Tensor> {
    if a.shape() == b.shape() {
        return Ok(a.zip_map(b, f));
    }
    let shape = broadcast_shape(op, a.shape(), b.shape())?;
    let (sa, sb) = (broadcast_strides(a.shape(), &shape), broadcast_strides(b.shape(), &shape));
    let total: usize = shape.iter().product();
    let mut data = Vec::with_capacity(total);
    let rank = shape.len();
    if total > 0 {
        let inner = shape[rank - 1];
        let (ia, ib) = (sa[rank - 1], sb[rank - 1]);
        let mut index = vec![0usize; rank];
        loop {
            let oa: usize = index.iter().zip(&sa).map(|(i, s)| i * s).sum();
            let ob: usize = index.iter().zip(&sb).map(|(i, s)| i * s).sum();
            data.extend((0..inner).map(|k| f(a.data()[oa + k * ia], b.data()[ob + k * ib])));
            // advance the multi-index over all axes but the last
            let mut axis = rank - 1;
            loop {
                if axis == 0 {
                    return Tensor::from_vec(&shape, data);
                }
                axis -= 1;
                index[axis] += 1;
                if index[axis] < shape[axis] {
                    break;
                }
                index[axis] = 0;
            }
        }
    }
    Tensor::from_vec(&shape, data)
}

impl Tensor {
    /// A new tensor with `f` applied to every element.
    pub fn map(&self, f: impl Fn(f32) -> f32 + Sync + Send) -> Tensor {
        let mut data = recycle::with_capacity(self.len());
        if self.len() >= PAR_MIN {
            data.par_extend(self.data().par_iter().map(|&v| f(v)));
        } else {
            data.extend(self.data().iter().map(|&v| f(v)));
        }
        Tensor::from_vec(self.shape(), data).expect("map keeps the element count")
    }

    /// `f(self, other)` element by element, in `self`'s shape. The caller guarantees
    /// equal lengths (shorter `other` truncates).
    pub(crate) fn zip_map(&self, other: &Tensor, f: impl Fn(f32, f32) -> f32 + Sync + Send) -> Tensor {
        let mut data = recycle::with_capacity(self.len());
        if self.len() >= PAR_MIN {
            data.par_extend(self.data().par_iter().zip(other.data()).map(|(&x, &y)| f(x, y)));
        } else {
            data.extend(self.data().iter().zip(other.data()).map(|(&x, &y)| f(x, y)));
        }
        Tensor::from_vec(self.shape(), data).expect("equal lengths")
    }

    /// `self ← f(self, other)` element by element (equal lengths; shorter `other` stops early).
    pub(crate) fn zip_map_inplace(&mut self, other: &[f32], f: impl Fn(f32, f32) -> f32 + Sync + Send) {
        if self.len() >= PAR_MIN {
            self.data_mut().par_iter_mut().zip(other).for_each(|(v, &y)| *v = f(*v, y));
        } else {
            self.data_mut().iter_mut().zip(other).for_each(|(v, &y)| *v = f(*v, y));
        }
    }

    /// Applies `f` to every element in place.
    pub fn map_inplace(&mut self, f: impl Fn(f32) -> f32 + Sync + Send) {
        if self.len() >= PAR_MIN {
            self.data_mut().par_iter_mut().for_each(|v| *v = f(*v));
        } else {
            self.data_mut().iter_mut().for_each(|v| *v = f(*v));
        }
    }

    /// `self + other`, broadcasting.
    pub fn add(&self, other: &Tensor) -> Result<Tensor> {
        zip_broadcast("add", self, other, |a, b| a + b)
    }

    /// `self − other`, broadcasting.
    pub fn sub(&self, other: &Tensor) -> Result<Tensor> {
        zip_broadcast("sub", self, other, |a, b| a - b)
    }

    /// `self · other` element-wise, broadcasting.
    pub fn mul(&self, other: &Tensor) -> Result<Tensor> {
        zip_broadcast("mul", self, other, |a, b| a * b)
    }

    /// `self / other` element-wise, broadcasting.
    pub fn div(&self, other: &Tensor) -> Result<Tensor> {
        zip_broadcast("div", self, other, |a, b| a / b)
    }

    /// `self += alpha · other` for tensors of the same shape (gradient accumulation).
    pub fn add_scaled_inplace(&mut self, other: &Tensor, alpha: f32) -> Result<()> {
        if self.shape() != other.shape() {
            return Err(Error::shape(
                "add_scaled_inplace",
                format!("{:?} += {:?}", self.shape(), other.shape()),
            ));
        }
        self.data_mut().iter_mut().zip(other.data()).for_each(|(a, &b)| *a += alpha * b);
        Ok(())
    }

    /// Every element times `factor`.
    pub fn scale(&self, factor: f32) -> Tensor {
        self.map(|v| v * factor)
    }

    /// Every element plus `value`.
    pub fn add_scalar(&self, value: f32) -> Tensor {
        self.map(|v| v + value)
    }

    /// `max(x, 0)`.
    pub fn relu(&self) -> Tensor {
        self.map(|v| v.max(0.0))
    }

    /// `1 / (1 + e^−x)`, computed without overflow.
    pub fn sigmoid(&self) -> Tensor {
        self.map(sigmoid)
    }

    /// `e^x`.
    pub fn exp(&self) -> Tensor {
        self.map(f32::exp)
    }

    /// Natural logarithm.
    pub fn log(&self) -> Tensor {
        self.map(f32::ln)
    }

    /// `ln(1 + e^x)`, computed without overflow.
    pub fn softplus(&self) -> Tensor {
        self.map(softplus)
    }
}

/// `1 / (1 + e^−x)`, stable for large `|x|`.
#[inline]
pub fn sigmoid(x: f32) -> f32 {
    if x >= 0.0 {
        1.0 / (1.0 + (-x).exp())
    } else {
        let e = x.exp();
        e / (1.0 + e)
    }
}

/// `ln(1 + e^x) = max(x, 0) + ln(1 + e^−|x|)`, stable for large `|x|`.
#[inline]
pub fn softplus(x: f32) -> f32 {
    x.max(0.0) + (-x.abs()).exp().ln_1p()
}
