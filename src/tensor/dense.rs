//! [`Tensor`]: an owned, contiguous, row-major `f32` buffer with a shape.

use super::recycle;
use crate::{Error, Result};

/// An owned `f32` tensor: contiguous row-major data and a shape of any rank.
/// Images and feature maps are NCHW: `[batch, channels, height, width]`.
///
/// Large buffers are recycled: a dropped tensor hands its buffer to
/// [`crate::tensor::recycle`], and [`Tensor::zeros`], [`Tensor::full`] and `clone` take
/// from there first.
#[derive(Debug, PartialEq)]
pub struct Tensor {
    shape: Vec<usize>,
    data: Vec<f32>,
}

impl Drop for Tensor {
    fn drop(&mut self) {
        recycle::recycle(std::mem::take(&mut self.data));
    }
}

impl Clone for Tensor {
    fn clone(&self) -> Self {
        let mut data = recycle::with_capacity(self.data.len());
        data.extend_from_slice(&self.data);
        Tensor { shape: self.shape.clone(), data }
    }
}

impl Default for Tensor {
    /// The empty tensor of shape `[0]` (a buffer for the `_into` kernels to resize).
    fn default() -> Self {
        Tensor::zeros(&[0])
    }
}

impl Tensor {
    /// Wraps `data` with `shape`; errors unless the element counts agree.
    pub fn from_vec(shape: &[usize], data: Vec<f32>) -> Result<Self> {
        let n: usize = shape.iter().product();
        if n != data.len() {
            return Err(Error::shape("tensor", format!("{} values for shape {:?}", data.len(), shape)));
        }
        Ok(Tensor { shape: shape.to_vec(), data })
    }

    /// A tensor of zeros.
    pub fn zeros(shape: &[usize]) -> Self {
        Tensor { shape: shape.to_vec(), data: recycle::zeroed(shape.iter().product()) }
    }

    /// A tensor filled with `value`.
    pub fn full(shape: &[usize], value: f32) -> Self {
        let n = shape.iter().product();
        let mut data = recycle::with_capacity(n);
        data.resize(n, value);
        Tensor { shape: shape.to_vec(), data }
    }

    /// A rank-0 tensor (a scalar).
    pub fn scalar(value: f32) -> Self {
        Tensor { shape: Vec::new(), data: vec![value] }
    }

    /// The shape.
    #[inline]
    pub fn shape(&self) -> &[usize] {
        &self.shape
    }

    /// Number of dimensions.
    #[inline]
    pub fn rank(&self) -> usize {
        self.shape.len()
    }

    /// Number of elements.
    #[inline]
    pub fn len(&self) -> usize {
        self.data.len()
    }

    /// Whether the tensor holds no element.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// The elements, row-major.
    #[inline]
    pub fn data(&self) -> &[f32] {
        &self.data
    }

    /// The elements, row-major, mutable.
    #[inline]
    pub fn data_mut(&mut self) -> &mut [f32] {
        &mut self.data
    }

    /// Consumes the tensor, returning its elements.
    pub fn into_vec(mut self) -> Vec<f32> {
        std::mem::take(&mut self.data)
    }

    /// The same data with another shape of equal element count (no copy).
    pub fn reshape(mut self, shape: &[usize]) -> Result<Self> {
        let n: usize = shape.iter().product();
        if n != self.data.len() {
            return Err(Error::shape("reshape", format!("{:?} to {:?}", self.shape, shape)));
        }
        self.shape.clear();
        self.shape.extend_from_slice(shape);
        Ok(self)
    }

    /// A borrowed view of the shape and data (no copy).
    #[inline]
    pub fn view(&self) -> TensorView<'_> {
        TensorView { shape: &self.shape, data: &self.data }
    }

    /// Changes the shape in place, reusing the buffer: no allocation when the capacity
    /// suffices. The contents afterwards are unspecified (kernels writing into the tensor
    /// overwrite them); new elements are zero.
    pub fn resize_to(&mut self, shape: &[usize]) {
        let n: usize = shape.iter().product();
        self.data.resize(n, 0.0);
        self.shape.clear();
        self.shape.extend_from_slice(shape);
    }

    /// The four dimensions of an NCHW tensor, or an error naming `op`.
    pub fn dims4(&self, op: &'static str) -> Result<[usize; 4]> {
        match self.shape[..] {
            [n, c, h, w] => Ok([n, c, h, w]),
            _ => Err(Error::shape(op, format!("expected an NCHW tensor, got shape {:?}", self.shape))),
        }
    }
}

/// A borrowed view of a tensor: its shape and its contiguous row-major data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TensorView<'a> {
    /// The shape.
    pub shape: &'a [usize],
    /// The elements, row-major.
    pub data: &'a [f32],
}

impl TensorView<'_> {
    /// Copies the view into an owned tensor.
    pub fn to_tensor(&self) -> Tensor {
        let mut data = recycle::with_capacity(self.data.len());
        data.extend_from_slice(self.data);
        Tensor { shape: self.shape.to_vec(), data }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_checked() {
        assert!(Tensor::from_vec(&[2, 3], vec![0.0; 5]).is_err());
        let t = Tensor::from_vec(&[2, 3], (0..6).map(|v| v as f32).collect()).unwrap();
        let r = t.reshape(&[3, 2]).unwrap();
        assert_eq!(r.shape(), &[3, 2]);
        assert!(r.reshape(&[4]).is_err());
        assert_eq!(Tensor::scalar(2.0).len(), 1);
    }

    #[test]
    fn resize_reuses_the_buffer() {
        let mut t = Tensor::zeros(&[2, 3, 4, 5]);
        let ptr = t.data().as_ptr();
        t.resize_to(&[1, 3, 4, 5]);
        assert_eq!(t.shape(), &[1, 3, 4, 5]);
        assert_eq!(t.len(), 60);
        assert_eq!(t.data().as_ptr(), ptr);
        assert_eq!(t.dims4("x").unwrap(), [1, 3, 4, 5]);
        assert!(Tensor::zeros(&[3]).dims4("x").is_err());
        assert_eq!(t.view().to_tensor(), t);
    }
}
