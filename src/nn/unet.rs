//! A U-Net of any depth and widths, by default the network of the `bench_unet/*`
//! benchmarks (`benches/README.md`, "bench-unet"): per level two 3×3 convolutions with
//! ReLU, 2×2 max-pooling down, 2×2 stride-2 transposed convolutions up with skip
//! concatenation, and a 1×1 head (channel 0 contour logits, channel 1 mask logits). The
//! default config is exactly the benchmark network.
//!
//! Parameter names match the PyTorch module of `tools/golden_unet.py`:
//! `enc{l}.0/.2` (the two convolutions of encoder level `l`, 1-based), `up{l}.up` (the
//! transposed convolution into level `l`), `up{l}.conv.0/.2`, `head`.

use super::layers::{Conv2d, ConvTranspose2d};
use super::optim::Optimizer;
use super::{ops, ParamStore, Tape, Var};
use crate::tensor::{self, Conv2dParams, ConvTranspose2dParams, Tensor, Workspace};
use crate::{Error, Result};
use rand::rngs::StdRng;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

/// The architecture: input and output channels and the width of each level.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct UnetConfig {
    /// Input channels (2: depth and click-centred depth).
    pub in_channels: usize,
    /// Output channels (2: contour and mask logits).
    pub out_channels: usize,
    /// Channels per level, top to bottom (bench-unet: 16, 32, 64, 128).
    pub widths: Vec<usize>,
}

impl Default for UnetConfig {
    fn default() -> Self {
        UnetConfig { in_channels: 2, out_channels: 2, widths: vec![16, 32, 64, 128] }
    }
}

/// Two 3×3 convolutions with ReLU (PyTorch `Sequential(conv, ReLU, conv, ReLU)`).
#[derive(Clone, Debug)]
struct DoubleConv {
    first: Conv2d,
    second: Conv2d,
}

impl DoubleConv {
    fn new(store: &mut ParamStore, prefix: &str, cin: usize, cout: usize, rng: &mut StdRng) -> Result<Self> {
        let p = Conv2dParams::same3x3();
        Ok(DoubleConv {
            first: Conv2d::new(store, &format!("{prefix}.0"), (cin, cout, 3), p, true, rng)?,
            second: Conv2d::new(store, &format!("{prefix}.2"), (cout, cout, 3), p, true, rng)?,
        })
    }

    fn forward(&self, tape: &mut Tape<'_>, x: Var) -> Result<Var> {
        let h = self.first.forward(tape, x, true)?;
        self.second.forward(tape, h, true)
    }

    fn infer_into(
        &self,
        s: &ParamStore,
        x: &Tensor,
        mid: &mut Tensor,
        out: &mut Tensor,
        ws: &mut Workspace,
    ) -> Result<()> {
        self.first.infer_into(s, x, mid, ws, true)?;
        self.second.infer_into(s, mid, out, ws, true)
    }
}

/// The U-Net; its parameters live in the [`ParamStore`] given at construction.
#[derive(Clone, Debug)]
pub struct Unet {
    config: UnetConfig,
    encoders: Vec<DoubleConv>,
    ups: Vec<ConvTranspose2d>,
    decoders: Vec<DoubleConv>,
    head: Conv2d,
}

/// Reusable buffers of [`Unet::infer`]: after the first call at a size, inference at that
/// size allocates nothing.
#[derive(Debug, Default)]
pub struct UnetBuffers {
    ws: Workspace,
    skips: Vec<Tensor>,
    mid: Tensor0,
    pooled: Tensor0,
    indices: Vec<u32>,
    up: Tensor0,
    cat: Tensor0,
    dec: Tensor0,
    out: Tensor0,
}

/// A tensor that starts empty (for `Default`).
#[derive(Debug)]
struct Tensor0(Tensor);

impl Default for Tensor0 {
    fn default() -> Self {
        Tensor0(Tensor::zeros(&[0]))
    }
}

impl Unet {
    /// Builds the network, registering its parameters in `store` (Kaiming/He-uniform
    /// weights from `seed`, zero biases).
    pub fn new(store: &mut ParamStore, config: UnetConfig, seed: u64) -> Result<Self> {
        if config.widths.is_empty() || config.in_channels == 0 || config.out_channels == 0 {
            return Err(Error::invalid("unet config", format!("{config:?} needs channels and a level")));
        }
        let mut rng = StdRng::seed_from_u64(seed);
        let w = &config.widths;
        let mut encoders = Vec::new();
        for (l, &width) in w.iter().enumerate() {
            let cin = if l == 0 { config.in_channels } else { w[l - 1] };
            encoders.push(DoubleConv::new(store, &format!("enc{}", l + 1), cin, width, &mut rng)?);
        }
        let (mut ups, mut decoders) = (Vec::new(), Vec::new());
        for l in (0..w.len() - 1).rev() {
            let prefix = format!("up{}", l + 1);
            let p = ConvTranspose2dParams::stride(2);
            ups.push(ConvTranspose2d::new(
                store,
                &format!("{prefix}.up"),
                (w[l + 1], w[l], 2),
                p,
                true,
                &mut rng,
            )?);
            decoders.push(DoubleConv::new(store, &format!("{prefix}.conv"), 2 * w[l], w[l], &mut rng)?);
        }
        let head = Conv2d::new(
            store,
            "head",
            (w[0], config.out_channels, 1),
            Conv2dParams::default(),
            true,
            &mut rng,
        )?;
        Ok(Unet { config, encoders, ups, decoders, head })
    }

    /// The architecture.
    pub fn config(&self) -> &UnetConfig {
        &self.config
    }

    /// The architecture as the JSON stored in weights files.
    pub fn config_json(&self) -> String {
        serde_json::to_string(&self.config).expect("config serializes")
    }

    fn check_input(&self, shape: &[usize]) -> Result<()> {
        let f = 1usize << (self.config.widths.len() - 1);
        match shape {
            &[_, c, h, w] if c == self.config.in_channels && h % f == 0 && w % f == 0 && h > 0 && w > 0 => {
                Ok(())
            }
            _ => Err(Error::shape(
                "unet",
                format!(
                    "input {shape:?}: need [N, {}, H, W] with H, W multiples of {f}",
                    self.config.in_channels
                ),
            )),
        }
    }

    /// The taped forward: logits `[N, out_channels, H, W]`.
    pub fn forward(&self, tape: &mut Tape<'_>, x: Var) -> Result<Var> {
        self.check_input(tape.value(x).shape())?;
        let mut skips = Vec::with_capacity(self.encoders.len());
        let mut h = x;
        for (l, enc) in self.encoders.iter().enumerate() {
            if l > 0 {
                h = ops::max_pool2d(tape, h, 2, 2)?.0;
            }
            h = enc.forward(tape, h)?;
            skips.push(h);
        }
        for (k, (up, dec)) in self.ups.iter().zip(&self.decoders).enumerate() {
            let skip = skips[skips.len() - 2 - k];
            let u = up.forward(tape, h, false)?;
            let cat = ops::concat_channels(tape, &[u, skip])?;
            h = dec.forward(tape, cat)?;
        }
        self.head.forward(tape, h, false)
    }

    /// Forward, dual loss (channel 0 weighted `weights.contour`, the others
    /// `weights.mask`), backward and one optimizer step; returns the loss. Keep `ws` (the
    /// convolution scratch) across steps to avoid re-allocating it.
    pub fn train_step(
        &self,
        store: &mut ParamStore,
        opt: &mut dyn Optimizer,
        input: &Tensor,
        targets: &Tensor,
        weights: ops::DualLossWeights,
        ws: &mut Workspace,
    ) -> Result<f32> {
        let (loss, grads) = {
            let mut tape = Tape::with_workspace(store, ws);
            let x = tape.input_ref(input);
            let logits = self.forward(&mut tape, x)?;
            let loss = ops::dual_objective(&mut tape, logits, targets, weights, None)?;
            let value = tape.value(loss).data()[0];
            (value, tape.backward(loss)?)
        };
        opt.step(store, &grads)?;
        Ok(loss)
    }

    /// The forward with no tape, into reused `buffers`: logits `[N, out_channels, H, W]`.
    pub fn infer<'b>(
        &self,
        store: &ParamStore,
        x: &Tensor,
        buffers: &'b mut UnetBuffers,
    ) -> Result<&'b Tensor> {
        self.check_input(x.shape())?;
        let UnetBuffers { ws, skips, mid, pooled, indices, up, cat, dec, out } = buffers;
        let levels = self.encoders.len();
        skips.resize_with(levels, || Tensor::zeros(&[0]));
        for (l, enc) in self.encoders.iter().enumerate() {
            let (done, rest) = skips.split_at_mut(l);
            let src = if l == 0 {
                x
            } else {
                tensor::max_pool2d_into(&done[l - 1], 2, 2, &mut pooled.0, indices)?;
                &pooled.0
            };
            enc.infer_into(store, src, &mut mid.0, &mut rest[0], ws)?;
        }
        for (k, (upc, decc)) in self.ups.iter().zip(&self.decoders).enumerate() {
            let src = if k == 0 { &skips[levels - 1] } else { &dec.0 };
            upc.infer_into(store, src, &mut up.0, ws, false)?;
            tensor::concat_channels_into(&[&up.0, &skips[levels - 2 - k]], &mut cat.0)?;
            decc.infer_into(store, &cat.0, &mut mid.0, &mut dec.0, ws)?;
        }
        let last = if levels == 1 { &skips[0] } else { &dec.0 };
        self.head.infer_into(store, last, &mut out.0, ws, false)?;
        Ok(&out.0)
    }
}
