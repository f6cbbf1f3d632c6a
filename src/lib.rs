//! # pileseg
//!
//! One-click instance segmentation of objects piled in bulk, from depth maps, with a fully
//! convolutional network (FCN-DOL, after Grard et al., 2018) trained only on synthetic
//! data that the crate generates itself: rigid-body drops into a bin, ray-traced active
//! stereo, semi-global matching. Everything is written from scratch in Rust; faer provides
//! the matrix products.
//!
//! Modules, each one concept (see `DESIGN.md` of the project):
//! - [`tensor`]: `f32` tensors and the kernels (GEMM, convolutions, pooling).
//! - [`nn`]: autodiff tape, layers, loss, optimizers, safetensors weights.
//! - [`geom`]: vectors, quaternions, transforms, meshes.
//! - [`io`]: atomic writes, PNG files.
//! - [`raster`]: 2-D image buffers shared by stereo, data and evaluation.
//! - [`stereo`]: cameras and the stereo rig, the BVH ray tracer, the IR renderer,
//!   semi-global matching, PFM disparity files.
//! - [`eval`]: the BSDS contour benchmark and the instance metrics.
//! - [`model`]: FCN-DOL, the click segmentation network: training and inference.
//! - [`onnx`]: ONNX export of the network (a protobuf encoder of its own).
//! - `serve` (feature `serve`, on by default): the operator's click tool, a local HTTP
//!   server with its page, and the CVAT and Label Studio endpoints.
//!
//! Every fallible function returns [`Result`] with the one [`Error`] type. Most programs
//! need only [`prelude`]: `use pileseg::prelude::*;` (its documentation is a complete
//! click-and-correct example with the shipped weights, [`model::FcnDol::shipped`]).
//!
//! Units: depth crossing the API is in metres as `f32` (`depth_m` in names; invalid =
//! non-finite or ≤ 0); depth PNG files hold 16-bit codes with a scale in millimetres
//! (`depth_scale_mm`), decoded by [`data::read_depth_m`]. Pixels are `(x, y)` = (column,
//! row) from the top-left corner.
//!
//! Determinism: the same inputs and seeds give the same bytes on one instruction-set path
//! ([`tensor::simd::Isa`]) whatever the thread count; the AVX2 and generic paths differ in
//! the last bits of floating-point results.

#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod click;
pub mod colour;
pub mod data;
pub mod error;
pub mod eval;
pub mod forest;
pub mod geom;
pub mod io;
pub mod model;
pub mod nn;
pub mod onnx;
pub mod parallel;
pub mod prelude;
pub mod raster;
#[cfg(feature = "serve")]
pub mod serve;
pub mod sim;
pub mod stereo;
pub mod tensor;

pub use click::Click;
pub use error::{Error, Result};
pub use raster::Raster;

/// A binary mask the size of its image: nonzero = inside (masks made by the crate hold 0
/// and 1). The segmenter returns one, previous and exclusion masks are given as one, and
/// [`eval::score_instances`] scores them.
pub type Mask = Raster<u8>;
