//! ONNX export: a small protobuf encoder of our own ([`proto`]; ONNX needs a handful of
//! message types, written once, and no parsing), the model as plain values ([`graph`]), and a
//! layer-by-layer [`GraphBuilder`]. [`crate::model::FcnDol::to_onnx`] uses them.
//!
//! The graphs use opset 17 and IR version 8, which ONNX Runtime, TensorRT and OpenVINO
//! read; GroupNorm is written as Reshape → InstanceNormalization → Reshape → Mul → Add.

mod builder;
pub mod graph;
pub mod proto;

pub use builder::{GraphBuilder, Kernel};
pub use graph::{Attr, Data, Dim, Initializer, Model, Node, Value, IR_VERSION, OPSET};
