//! ONNX models as plain values, encoded to the `ModelProto` bytes of `onnx.proto`
//! (field numbers from onnx/onnx.proto, IR version 8).

use super::proto::Message;

/// The IR version written (ONNX 1.10 and later read it).
pub const IR_VERSION: i64 = 8;
/// The opset of the default domain the graphs use.
pub const OPSET: i64 = 17;

/// `TensorProto.DataType` values.
const FLOAT: i64 = 1;
const INT64: i64 = 7;

/// A node attribute value.
#[derive(Clone, Debug, PartialEq)]
pub enum Attr {
    /// `AttributeProto.FLOAT`.
    Float(f32),
    /// `AttributeProto.INT`.
    Int(i64),
    /// `AttributeProto.INTS`.
    Ints(Vec<i64>),
    /// `AttributeProto.STRING`.
    Str(String),
}

/// One operator application.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// The operator (`Conv`, `Relu`, ...), default domain.
    pub op: &'static str,
    /// Unique node name.
    pub name: String,
    /// Input value names (`""` for an omitted optional input).
    pub inputs: Vec<String>,
    /// Output value names.
    pub outputs: Vec<String>,
    /// Attributes, in the order written.
    pub attrs: Vec<(&'static str, Attr)>,
}

/// A constant tensor of the graph (an initializer), little-endian raw data.
#[derive(Clone, Debug, PartialEq)]
pub enum Data {
    /// float32 values.
    F32(Vec<f32>),
    /// int64 values.
    I64(Vec<i64>),
}

/// A named initializer.
#[derive(Clone, Debug, PartialEq)]
pub struct Initializer {
    /// Its value name.
    pub name: String,
    /// Its dimensions.
    pub dims: Vec<i64>,
    /// Its values (as many as the dimensions' product).
    pub data: Data,
}

/// A dimension of a graph input or output: fixed or symbolic.
#[derive(Clone, Debug, PartialEq)]
pub enum Dim {
    /// A fixed size.
    Value(i64),
    /// A named, free size (`N`, `H`, `W`).
    Param(&'static str),
}

/// A float32 graph input or output.
#[derive(Clone, Debug, PartialEq)]
pub struct Value {
    /// Its name.
    pub name: String,
    /// Its shape.
    pub dims: Vec<Dim>,
}

/// A model: one graph, its metadata.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Model {
    /// The graph's name.
    pub name: String,
    /// A description of the model (`ModelProto.doc_string`).
    pub doc: String,
    /// Key-value metadata (`metadata_props`).
    pub metadata: Vec<(String, String)>,
    /// Nodes in topological order.
    pub nodes: Vec<Node>,
    /// Constants.
    pub initializers: Vec<Initializer>,
    /// Graph inputs.
    pub inputs: Vec<Value>,
    /// Graph outputs.
    pub outputs: Vec<Value>,
}

impl Model {
    /// The `ModelProto` bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut graph = Message::new();
        for node in &self.nodes {
            graph.message(1, &encode_node(node));
        }
        graph.string(2, &self.name);
        for init in &self.initializers {
            graph.message(5, &encode_initializer(init));
        }
        for v in &self.inputs {
            graph.message(11, &encode_value(v));
        }
        for v in &self.outputs {
            graph.message(12, &encode_value(v));
        }
        let mut opset = Message::new();
        opset.string(1, "").int(2, OPSET);
        let mut model = Message::new();
        model
            .int(1, IR_VERSION)
            .string(2, "pileseg")
            .string(6, &self.doc)
            .message(7, &graph)
            .message(8, &opset);
        for (k, v) in &self.metadata {
            let mut entry = Message::new();
            entry.string(1, k).string(2, v);
            model.message(14, &entry);
        }
        model.into_bytes()
    }
}

fn encode_node(node: &Node) -> Message {
    let mut m = Message::new();
    for i in &node.inputs {
        m.string(1, i);
    }
    for o in &node.outputs {
        m.string(2, o);
    }
    m.string(3, &node.name).string(4, node.op);
    for (name, attr) in &node.attrs {
        let mut a = Message::new();
        a.string(1, name);
        match attr {
            Attr::Float(f) => a.float(2, *f).int(20, 1),
            Attr::Int(i) => a.int(3, *i).int(20, 2),
            Attr::Str(s) => a.string(4, s).int(20, 3),
            Attr::Ints(v) => {
                for &i in v {
                    a.int(8, i);
                }
                a.int(20, 7)
            }
        };
        m.message(5, &a);
    }
    m
}

fn encode_initializer(init: &Initializer) -> Message {
    let mut m = Message::new();
    for &d in &init.dims {
        m.int(1, d);
    }
    let (kind, raw): (i64, Vec<u8>) = match &init.data {
        Data::F32(v) => (FLOAT, v.iter().flat_map(|x| x.to_le_bytes()).collect()),
        Data::I64(v) => (INT64, v.iter().flat_map(|x| x.to_le_bytes()).collect()),
    };
    m.int(2, kind).string(8, &init.name).bytes_field(9, &raw);
    m
}

fn encode_value(v: &Value) -> Message {
    let mut shape = Message::new();
    for d in &v.dims {
        let mut dim = Message::new();
        match d {
            Dim::Value(n) => dim.int(1, *n),
            Dim::Param(p) => dim.string(2, p),
        };
        shape.message(1, &dim);
    }
    let mut tensor = Message::new();
    tensor.int(1, FLOAT).message(2, &shape);
    let mut ty = Message::new();
    ty.message(1, &tensor);
    let mut m = Message::new();
    m.string(1, &v.name).message(2, &ty);
    m
}
