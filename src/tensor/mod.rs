//! Tensors of `f32`: contiguous row-major storage with a shape of any rank (images NCHW),
//! and the kernels the networks need. `mod.rs` only declares and re-exports.

mod dense;

pub use dense::Tensor;
