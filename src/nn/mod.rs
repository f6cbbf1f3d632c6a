//! Neural networks: a tape for reverse-mode automatic differentiation over
//! [`crate::tensor`] kernels, layers, the weighted logistic loss of the paper, optimizers,
//! a named parameter store and safetensors weights files.
//!
//! Training records ops on a [`Tape`] (parameters borrowed from a [`ParamStore`]), calls
//! [`Tape::backward`] on the scalar loss and hands the [`Gradients`] to an
//! [`optim::Optimizer`]. Inference calls a layer's `infer_into` methods instead: no tape,
//! buffers reused across calls.
//!
//! ```
//! use pileseg::nn::unet::{Unet, UnetBuffers, UnetConfig};
//! use pileseg::nn::optim::{clip_grad_norm, Adam, AdamConfig, Optimizer};
//! use pileseg::nn::{ops, ParamStore, Tape};
//! use pileseg::tensor::{Tensor, Workspace};
//!
//! let mut store = ParamStore::new();
//! let config = UnetConfig { in_channels: 2, out_channels: 2, widths: vec![4, 8] };
//! let net = Unet::new(&mut store, config, 42)?; // seeded Kaiming/He init
//! let (input, targets) = (Tensor::full(&[1, 2, 8, 8], 0.5), Tensor::zeros(&[1, 2, 8, 8]));
//! let mut adam = Adam::new(AdamConfig::adam(1e-3));
//! let mut ws = Workspace::new(); // convolution scratch kept across steps
//! // One training step, spelled out (`Unet::train_step` does the same).
//! let mut grads = {
//!     let mut tape = Tape::with_workspace(&store, &mut ws);
//!     let x = tape.input_ref(&input);
//!     let logits = net.forward(&mut tape, x)?;
//!     let loss = ops::dual_objective(&mut tape, logits, &targets, ops::DualLossWeights::default(), None)?;
//!     tape.backward(loss)?
//! };
//! clip_grad_norm(&mut grads, 10.0)?;
//! adam.step(&mut store, &grads)?;
//! // Inference: no tape, buffers reused from call to call.
//! let mut buffers = UnetBuffers::default();
//! let logits = net.infer(&store, &input, &mut buffers)?;
//! assert_eq!(logits.shape(), &[1, 2, 8, 8]);
//! # Ok::<(), pileseg::Error>(())
//! ```

pub mod init;
pub mod layers;
pub mod ops;
pub mod optim;
mod store;
mod tape;
pub mod unet;
mod weights;

pub use store::{ParamId, ParamStore};
pub use tape::{GradSink, Gradients, Tape, Values, Var};
pub(crate) use weights::{finite_floats, open as open_safetensors, read_header, serialize_sorted};
pub use weights::{load_weights, read_weights, save_weights, WeightsFile, CONFIG_KEY};
