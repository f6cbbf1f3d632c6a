//! The network as ONNX nodes ([`crate::onnx`]): the same layers as [`Network::infer`], in
//! the same order, parameters as initializers under their own names.

use super::{ConvNorm, Network, ResBlock};
use crate::nn::layers::{Conv2d, ConvTranspose2d};
use crate::nn::{ParamId, ParamStore};
use crate::onnx::{GraphBuilder, Kernel};

impl ConvNorm {
    fn onnx(&self, s: &ParamStore, b: &mut GraphBuilder, x: &str, relu: bool) -> String {
        let h = conv(s, b, &self.conv, x);
        let (g, beta) = (self.norm.weight, self.norm.bias);
        let names = (s.name(g), s.name(beta));
        let h = b.group_norm(&h, s.get(g), s.get(beta), names, self.norm.groups, self.norm.eps);
        if relu {
            b.relu(&h)
        } else {
            h
        }
    }
}

impl ResBlock {
    fn onnx(&self, s: &ParamStore, b: &mut GraphBuilder, x: &str) -> String {
        let h = self.a.onnx(s, b, x, true);
        let h = self.b.onnx(s, b, &h, false);
        let sum = b.add(x, &h);
        b.relu(&sum)
    }
}

/// Adds the initializers of a convolution's `weight` and `bias`; their names and kernel side.
fn initializers(
    s: &ParamStore,
    b: &mut GraphBuilder,
    weight: ParamId,
    bias: Option<ParamId>,
) -> (String, Option<String>, i64) {
    let w = b.tensor(s.name(weight), s.get(weight));
    let bias = bias.map(|id| b.tensor(s.name(id), s.get(id)));
    (w, bias, s.get(weight).shape()[2] as i64)
}

fn conv(s: &ParamStore, b: &mut GraphBuilder, c: &Conv2d, x: &str) -> String {
    let (weight, bias, size) = initializers(s, b, c.weight, c.bias);
    let k = Kernel { weight: &weight, bias: bias.as_deref(), size };
    b.conv(x, k, c.params.stride.0 as i64, c.params.padding.0 as i64)
}

fn conv_transpose(s: &ParamStore, b: &mut GraphBuilder, c: &ConvTranspose2d, x: &str) -> String {
    let (weight, bias, size) = initializers(s, b, c.weight, c.bias);
    let k = Kernel { weight: &weight, bias: bias.as_deref(), size };
    b.conv_transpose(x, k, c.params.stride.0 as i64)
}

impl Network {
    /// Appends the network applied to the value `input` (`[N, in_channels, H, W]`) to `b`;
    /// returns the name of the logits `[N, 2, H, W]` (contours, mask).
    pub fn onnx(&self, s: &ParamStore, b: &mut GraphBuilder, input: &str) -> String {
        let mut h = if self.fine.is_some() { b.strided(input, 1, 2) } else { input.to_string() };
        let mut skips = Vec::with_capacity(self.levels.len());
        for level in &self.levels {
            h = level.entry.onnx(s, b, &h, true);
            for block in &level.blocks {
                h = block.onnx(s, b, &h);
            }
            skips.push(h.clone());
        }
        for (k, up) in self.ups.iter().enumerate() {
            let u = conv_transpose(s, b, &up.up, &h);
            let sum = b.add(&u, &skips[skips.len() - 2 - k]);
            h = up.fuse.onnx(s, b, &sum, true);
        }
        let coarse = conv(s, b, &self.head, &h);
        let Some(fine) = &self.fine else { return coarse };
        let e = fine.entry.onnx(s, b, input, true);
        let u = conv_transpose(s, b, &fine.up, &h);
        let sum = b.add(&e, &u);
        let f = fine.fuse.onnx(s, b, &sum, true);
        let f = fine.block.onnx(s, b, &f);
        let correction = conv(s, b, &fine.head, &f);
        let up = b.upsample_bilinear2x(&coarse);
        b.add(&up, &correction)
    }
}

/// The ONNX model of `net` with parameters `store` (see [`crate::model::FcnDol::to_onnx`]).
pub fn model(net: &Network, store: &ParamStore, config_json: &str) -> crate::onnx::Model {
    use crate::onnx::Dim;
    let c = net.config.in_channels() as i64;
    let mut b = GraphBuilder::new("fcn_dol");
    let nchw = |ch: i64| vec![Dim::Param("N"), Dim::Value(ch), Dim::Param("H"), Dim::Param("W")];
    let input = b.input("input", nchw(c));
    let logits = net.onnx(store, &mut b, &input);
    let mask = b.channels(&logits, 1, 2);
    let contours = b.channels(&logits, 0, 1);
    b.output(&mask, "mask", nchw(1));
    b.output(&contours, "contours", nchw(1));
    let m = b.model_mut();
    m.doc = format!(
        "pileseg FCN-DOL: input [N, {c}, H, W] as the segmenter encodes it (H and W multiples \
         of {}), outputs mask and contours logits [N, 1, H, W]",
        net.config.size_multiple()
    );
    m.metadata.push(("pileseg.config".into(), config_json.into()));
    b.finish()
}
