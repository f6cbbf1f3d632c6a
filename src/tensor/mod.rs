//! Tensors of `f32`: contiguous row-major storage with a shape of any rank (images NCHW),
//! and the kernels the networks need. `mod.rs` only declares and re-exports.

mod batch;
mod channels;
mod conv;
mod conv_transpose;
mod dense;
mod direct3x3;
mod elementwise;
mod gemm;
mod im2col;
mod pool;
pub mod recycle;
mod reduce;
mod row_blocks;
pub mod simd;
mod upsample;
mod winograd;
mod winograd_tiles;
mod winograd_wgrad;
mod workspace;

pub use channels::{concat_channels, concat_channels_into, split_channels};
pub use conv::{conv2d, conv2d_backward, conv2d_into, conv2d_into_with, Conv2dGrads, Conv2dParams, ConvAlgo};
pub use conv_transpose::{
    conv_transpose2d, conv_transpose2d_backward, conv_transpose2d_into, ConvTranspose2dParams,
};
pub use dense::{Tensor, TensorView};
pub use elementwise::{broadcast_shape, sigmoid, softplus};
pub use gemm::{gemm, matmul, Parallelism};
pub use pool::{max_pool2d, max_pool2d_backward, max_pool2d_into, max_unpool2d};
pub use upsample::{
    subsample2x, subsample2x_backward, subsample2x_into, upsample_bilinear2x, upsample_bilinear2x_backward,
    upsample_bilinear2x_into, upsample_nearest2x, upsample_nearest2x_backward,
};
pub use workspace::Workspace;
