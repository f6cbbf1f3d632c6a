//! Differentiable ops, one family per file, each forward next to its backward.

mod activation;
mod arith;
mod concat;
mod conv;
mod group_norm;
mod loss;
mod pool;
mod shape;
mod upsample;

pub use activation::{relu, relu_mask_in_place, sigmoid, sigmoid_f32};
pub use arith::{add, dot_const, mean, mul, scale, sum};
pub use concat::concat_channels;
pub use conv::{conv2d, conv_transpose2d};
pub use group_norm::{group_norm, group_norm_forward, group_norm_infer, Then};
pub use loss::{
    dual_objective, softplus_f32, weighted_logistic, weighted_logistic_channels, DualLossWeights,
};
pub use pool::{max_pool2d, max_unpool2d, PoolIndices};
pub use shape::reshape;
pub use upsample::{subsample2x, upsample_bilinear2x, upsample_nearest2x};
