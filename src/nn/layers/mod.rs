//! Layers with parameters: each registers its tensors in a [`crate::nn::ParamStore`] and
//! offers a taped `forward` and a tape-free `infer_into`. Parameter-free layers (ReLU,
//! sigmoid, pooling, concat, residual add) are the functions of [`crate::nn::ops`].

mod conv;
mod norm;

pub use conv::{Conv2d, ConvTranspose2d};
pub use norm::GroupNorm;
