//! [`GraphBuilder`]: the layers of a network as ONNX nodes, one call per layer, with value
//! names made unique by a counter and constants shared.

use super::graph::{Attr, Data, Dim, Initializer, Model, Node, Value};
use crate::tensor::Tensor;

/// The initializers of a convolution: its weight, its bias if any, its square kernel size.
#[derive(Clone, Copy, Debug)]
pub struct Kernel<'a> {
    /// The weight's initializer.
    pub weight: &'a str,
    /// The bias's initializer.
    pub bias: Option<&'a str>,
    /// The kernel's side.
    pub size: i64,
}

impl Kernel<'_> {
    fn operands(&self, x: &str) -> Vec<String> {
        let mut inputs = vec![x.to_string(), self.weight.to_string()];
        inputs.extend(self.bias.map(str::to_string));
        inputs
    }
}

/// Builds a [`Model`] node by node. Values are named `{prefix}:{n}`; initializers keep the
/// names they are given (the network's parameter names).
#[derive(Debug, Default)]
pub struct GraphBuilder {
    model: Model,
    next: usize,
}

impl GraphBuilder {
    /// An empty graph named `name`.
    pub fn new(name: &str) -> Self {
        GraphBuilder { model: Model { name: name.to_string(), ..Model::default() }, next: 0 }
    }

    /// The finished model.
    pub fn finish(self) -> Model {
        self.model
    }

    /// The model so far (metadata and description are set on it directly).
    pub fn model_mut(&mut self) -> &mut Model {
        &mut self.model
    }

    /// Declares a float32 graph input.
    pub fn input(&mut self, name: &str, dims: Vec<Dim>) -> String {
        self.model.inputs.push(Value { name: name.to_string(), dims });
        name.to_string()
    }

    /// Declares `value` a graph output under `name` (an `Identity` node renames it).
    pub fn output(&mut self, value: &str, name: &str, dims: Vec<Dim>) {
        self.node("Identity", vec![value.to_string()], vec![], Some(name));
        self.model.outputs.push(Value { name: name.to_string(), dims });
    }

    /// A float32 initializer named `name` holding `t` (shape and data); returns its name.
    pub fn tensor(&mut self, name: &str, t: &Tensor) -> String {
        let dims = t.shape().iter().map(|&d| d as i64).collect();
        self.constant(name, dims, Data::F32(t.data().to_vec()))
    }

    /// A float32 initializer of `values` with shape `dims`, added once per name.
    pub fn floats(&mut self, name: &str, dims: Vec<i64>, values: Vec<f32>) -> String {
        self.constant(name, dims, Data::F32(values))
    }

    /// A 1-D int64 initializer, added once per name.
    pub fn ints(&mut self, name: &str, values: Vec<i64>) -> String {
        self.constant(name, vec![values.len() as i64], Data::I64(values))
    }

    fn constant(&mut self, name: &str, dims: Vec<i64>, data: Data) -> String {
        if !self.model.initializers.iter().any(|i| i.name == name) {
            self.model.initializers.push(Initializer { name: name.to_string(), dims, data });
        }
        name.to_string()
    }

    /// Appends a node of `op` and returns its (first) output's name, `output` if given.
    pub fn node(
        &mut self,
        op: &'static str,
        inputs: Vec<String>,
        attrs: Vec<(&'static str, Attr)>,
        output: Option<&str>,
    ) -> String {
        self.next += 1;
        let name = format!("{op}_{}", self.next);
        let out = output.map_or_else(|| format!("{name}:0"), str::to_string);
        self.model.nodes.push(Node { op, name, inputs, outputs: vec![out.clone()], attrs });
        out
    }

    /// `Conv` of `w` with stride `stride` and `pad` zeros on every side.
    pub fn conv(&mut self, x: &str, w: Kernel<'_>, stride: i64, pad: i64) -> String {
        let attrs = vec![
            ("kernel_shape", Attr::Ints(vec![w.size, w.size])),
            ("strides", Attr::Ints(vec![stride, stride])),
            ("pads", Attr::Ints(vec![pad; 4])),
            ("dilations", Attr::Ints(vec![1, 1])),
        ];
        self.node("Conv", w.operands(x), attrs, None)
    }

    /// `ConvTranspose` of `w` with stride `stride`, no padding.
    pub fn conv_transpose(&mut self, x: &str, w: Kernel<'_>, stride: i64) -> String {
        let attrs = vec![
            ("kernel_shape", Attr::Ints(vec![w.size, w.size])),
            ("strides", Attr::Ints(vec![stride, stride])),
        ];
        self.node("ConvTranspose", w.operands(x), attrs, None)
    }

    /// GroupNorm of `channels` channels in `groups` groups with affine `gamma`, `beta`
    /// (1-D initializers of `channels`): Reshape to `[N, G, −1]` → InstanceNormalization
    /// (unit scale, zero bias) → Reshape back → Mul γ → Add β. (GroupNormalization-18 is
    /// deprecated, and 21 is not in every runtime.)
    pub fn group_norm(
        &mut self,
        x: &str,
        gamma: &Tensor,
        beta: &Tensor,
        names: (&str, &str),
        groups: usize,
        eps: f32,
    ) -> String {
        let g = groups as i64;
        let c = gamma.len() as i64;
        let grouped = self.ints(&format!("group_norm.shape_{g}"), vec![0, g, -1]);
        let ones = self.floats(&format!("group_norm.ones_{g}"), vec![g], vec![1.0; groups]);
        let zeros = self.floats(&format!("group_norm.zeros_{g}"), vec![g], vec![0.0; groups]);
        let shape = self.node("Shape", vec![x.to_string()], vec![], None);
        let r = self.node("Reshape", vec![x.to_string(), grouped], vec![], None);
        let n = self.node(
            "InstanceNormalization",
            vec![r, ones, zeros],
            vec![("epsilon", Attr::Float(eps))],
            None,
        );
        let back = self.node("Reshape", vec![n, shape], vec![], None);
        let gamma = self.floats(names.0, vec![c, 1, 1], gamma.data().to_vec());
        let beta = self.floats(names.1, vec![c, 1, 1], beta.data().to_vec());
        let scaled = self.node("Mul", vec![back, gamma], vec![], None);
        self.node("Add", vec![scaled, beta], vec![], None)
    }

    /// `Relu`.
    pub fn relu(&mut self, x: &str) -> String {
        self.node("Relu", vec![x.to_string()], vec![], None)
    }

    /// `Add`.
    pub fn add(&mut self, a: &str, b: &str) -> String {
        self.node("Add", vec![a.to_string(), b.to_string()], vec![], None)
    }

    /// Every `step`-th element of axes 2 and 3 from index `start` (`Slice`).
    pub fn strided(&mut self, x: &str, start: i64, step: i64) -> String {
        let starts = self.ints(&format!("slice.starts_{start}_{start}"), vec![start, start]);
        let ends = self.ints("slice.ends_max_max", vec![i64::MAX, i64::MAX]);
        let axes = self.ints("slice.axes_2_3", vec![2, 3]);
        let steps = self.ints(&format!("slice.steps_{step}_{step}"), vec![step, step]);
        self.node("Slice", vec![x.to_string(), starts, ends, axes, steps], vec![], None)
    }

    /// Channels `from..to` of an NCHW value (`Slice` on axis 1).
    pub fn channels(&mut self, x: &str, from: i64, to: i64) -> String {
        let starts = self.ints(&format!("slice.start_{from}"), vec![from]);
        let ends = self.ints(&format!("slice.end_{to}"), vec![to]);
        let axes = self.ints("slice.axes_1", vec![1]);
        self.node("Slice", vec![x.to_string(), starts, ends, axes], vec![], None)
    }

    /// Bilinear ×2 with half-pixel centres (PyTorch's `align_corners = false`): `Resize`.
    pub fn upsample_bilinear2x(&mut self, x: &str) -> String {
        let scales = self.floats("resize.scales_1_1_2_2", vec![4], vec![1.0, 1.0, 2.0, 2.0]);
        let attrs = vec![
            ("mode", Attr::Str("linear".into())),
            ("coordinate_transformation_mode", Attr::Str("half_pixel".into())),
        ];
        self.node("Resize", vec![x.to_string(), String::new(), scales], attrs, None)
    }
}
