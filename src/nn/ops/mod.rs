//! Differentiable ops, one family per file, each forward next to its backward.

mod activation;
mod arith;
mod group_norm;
mod loss;

pub use activation::{relu, relu_mask_in_place, sigmoid, sigmoid_f32};
pub use arith::{add, dot_const, mean, mul, scale, sum};
pub use group_norm::group_norm;
pub use loss::{
    dual_objective, softplus_f32, weighted_logistic, weighted_logistic_channels, DualLossWeights,
};
