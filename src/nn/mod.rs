//! Neural networks: a tape for reverse-mode automatic differentiation over
//! [`crate::tensor`] kernels, layers, the weighted logistic loss of the paper, optimizers,
//! a named parameter store and safetensors weights files.
//!
//! Training records ops on a [`Tape`] (parameters borrowed from a [`ParamStore`]), calls
//! [`Tape::backward`] on the scalar loss and hands the [`Gradients`] to an
//! [`optim::Optimizer`]. Inference calls a layer's `infer_into` methods instead: no tape,
//! buffers reused across calls.

pub mod bench_unet;
pub mod init;
pub mod layers;
pub mod ops;
pub mod optim;
mod store;
mod tape;
mod weights;

pub use store::{ParamId, ParamStore};
pub use tape::{GradSink, Gradients, Tape, Values, Var};
pub use weights::{load_weights, read_weights, save_weights, WeightsFile, CONFIG_KEY};
