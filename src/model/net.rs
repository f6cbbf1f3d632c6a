//! The FCN-DOL network: a compact residual encoder-decoder.
//!
//! - stem: 3×3 conv → GroupNorm → ReLU (`in_channels → widths[0]`);
//! - each lower level `l`: a stride-2 3×3 conv → GroupNorm → ReLU (`widths[l−1] → widths[l]`);
//! - every level: `blocks` residual blocks `y = relu(x + gn(conv(relu(gn(conv(x))))))`;
//! - decoder, bottom up: 2×2 stride-2 transposed conv to the level above, added to that
//!   level's encoder output (an additive skip), then 3×3 conv → GroupNorm → ReLU;
//! - head: 1×1 conv to 2 channels, channel 0 the contour logits, 1 the mask logits.
//!
//! With a fine level (`FcnDolConfig::fine` channels), the levels above see the input
//! subsampled ×2 (its odd pixels: what a nearest resize to half the size reads), and the
//! fine level works at the input's full size:
//! - `relu(gn(conv3×3(input)))` plus the 2×2 stride-2 transposed conv of the top decoder
//!   features, then 3×3 conv → GroupNorm → ReLU and one residual block;
//! - a 1×1 head, initialised to zero, whose output *corrects* the coarse logits upsampled
//!   bilinearly: `logits = up2(coarse) + head(fine)`.
//!
//! So a fine level added to a trained model starts as that model upsampled, and learns
//! the boundaries that half the resolution cannot place (`docs/research-log.md`, finding 11).
//!
//! Convolutions followed by a GroupNorm have no bias (β plays its part). Parameter names
//! follow PyTorch conventions (`enc0.entry.conv.weight`, `enc1.block0.b.norm.bias`,
//! `dec0.up.weight`, `head.weight`; the fine level's under `fine.`).

mod onnx;
pub use onnx::model as onnx_model;

use super::FcnDolConfig;
use crate::nn::layers::{Conv2d, ConvTranspose2d, GroupNorm};
use crate::nn::ops::{self, Then};
use crate::nn::{ParamStore, Tape, Var};
use crate::tensor::{self, Conv2dParams, ConvTranspose2dParams, Tensor, Workspace};
use crate::{Error, Result};
use rand::rngs::StdRng;
use rand::SeedableRng;

/// Output channels: contour logits and mask logits.
pub const OUT_CHANNELS: usize = 2;

/// Conv (no bias) → GroupNorm → optional ReLU.
#[derive(Clone, Debug)]
struct ConvNorm {
    conv: Conv2d,
    norm: GroupNorm,
}

impl ConvNorm {
    fn new(
        store: &mut ParamStore,
        prefix: &str,
        (cin, cout): (usize, usize),
        params: Conv2dParams,
        groups: usize,
        rng: &mut StdRng,
    ) -> Result<Self> {
        let conv = Conv2d::new(store, &format!("{prefix}.conv"), (cin, cout, 3), params, false, rng)?;
        let norm = GroupNorm::new(store, &format!("{prefix}.norm"), groups, cout)?;
        Ok(ConvNorm { conv, norm })
    }

    fn forward(&self, tape: &mut Tape<'_>, x: Var, relu: bool) -> Result<Var> {
        let h = self.conv.forward(tape, x, false)?;
        let h = self.norm.forward(tape, h)?;
        if relu {
            ops::relu(tape, h)
        } else {
            Ok(h)
        }
    }

    /// `out = then(gn(conv(x)))` with the convolution's output in `tmp`; with
    /// [`Then::AddRelu`], `out` holds the residual on entry.
    fn infer(
        &self,
        s: &ParamStore,
        x: &Tensor,
        out: &mut Tensor,
        tmp: &mut Tensor,
        ws: &mut Workspace,
        then: Then,
    ) -> Result<()> {
        self.conv.infer_into(s, x, tmp, ws, false)?;
        self.norm.infer_then(s, tmp, then, out)
    }
}

/// `y = relu(x + b(relu(a(x))))`.
#[derive(Clone, Debug)]
struct ResBlock {
    a: ConvNorm,
    b: ConvNorm,
}

impl ResBlock {
    fn forward(&self, tape: &mut Tape<'_>, x: Var) -> Result<Var> {
        let h = self.a.forward(tape, x, true)?;
        let h = self.b.forward(tape, h, false)?;
        let sum = ops::add(tape, x, h)?;
        ops::relu(tape, sum)
    }

    /// In place on `x`, with two scratch tensors (which end with `x`'s shape).
    fn infer(
        &self,
        s: &ParamStore,
        x: &mut Tensor,
        [t0, t1]: [&mut Tensor; 2],
        ws: &mut Workspace,
    ) -> Result<()> {
        self.a.infer(s, x, t1, t0, ws, Then::Relu)?;
        self.b.infer(s, t1, x, t0, ws, Then::AddRelu)
    }
}

#[derive(Clone, Debug)]
struct Level {
    entry: ConvNorm,
    blocks: Vec<ResBlock>,
}

#[derive(Clone, Debug)]
struct Up {
    up: ConvTranspose2d,
    fuse: ConvNorm,
}

/// The full-resolution level (module documentation).
#[derive(Clone, Debug)]
struct Fine {
    entry: ConvNorm,
    up: ConvTranspose2d,
    fuse: ConvNorm,
    block: ResBlock,
    head: Conv2d,
}

impl Fine {
    fn new(store: &mut ParamStore, config: &FcnDolConfig, rng: &mut StdRng) -> Result<Self> {
        let (f, g, s) = (config.fine, config.groups, Conv2dParams::same3x3());
        let entry = ConvNorm::new(store, "fine.entry", (config.in_channels(), f), s, g, rng)?;
        let up_shape = (config.widths[0], f, 2);
        let up =
            ConvTranspose2d::new(store, "fine.up", up_shape, ConvTranspose2dParams::stride(2), true, rng)?;
        let fuse = ConvNorm::new(store, "fine.fuse", (f, f), s, g, rng)?;
        let a = ConvNorm::new(store, "fine.block.a", (f, f), s, g, rng)?;
        let b = ConvNorm::new(store, "fine.block.b", (f, f), s, g, rng)?;
        let head = Conv2d::new(store, "fine.head", (f, OUT_CHANNELS, 1), Conv2dParams::default(), true, rng)?;
        store.get_mut(head.weight).data_mut().fill(0.0);
        if let Some(bias) = head.bias {
            store.get_mut(bias).data_mut().fill(0.0);
        }
        Ok(Fine { entry, up, fuse, block: ResBlock { a, b }, head })
    }

    /// The logits at the input's size from the input `x`, the coarse top features `top`
    /// and the coarse logits `coarse`.
    fn forward(&self, tape: &mut Tape<'_>, x: Var, top: Var, coarse: Var) -> Result<Var> {
        let e = self.entry.forward(tape, x, true)?;
        let u = self.up.forward(tape, top, false)?;
        let h = ops::add(tape, e, u)?;
        let h = self.fuse.forward(tape, h, true)?;
        let h = self.block.forward(tape, h)?;
        let correction = self.head.forward(tape, h, false)?;
        let up = ops::upsample_bilinear2x(tape, coarse)?;
        ops::add(tape, up, correction)
    }
}

/// The network's layers; parameters live in the [`ParamStore`] it was built with.
#[derive(Clone, Debug)]
pub struct Network {
    config: FcnDolConfig,
    levels: Vec<Level>,
    ups: Vec<Up>,
    head: Conv2d,
    fine: Option<Fine>,
}

/// Reusable buffers of [`Network::infer`]: after the first call at a size, none allocates.
/// Each tensor keeps one shape from call to call (so scratch is per level, not shared),
/// since a tensor that grows back zero-fills what it regains.
#[derive(Debug, Default)]
pub struct NetworkBuffers {
    ws: Workspace,
    skips: Vec<Tensor>,
    /// Per encoder level: two scratch tensors.
    enc: Vec<[Tensor; 2]>,
    /// Per decoder step: the up-convolution plus the skip, the fused output, a scratch.
    dec: Vec<[Tensor; 3]>,
    out: Tensor,
    half: Tensor,
    /// The fine level: its features, two scratch tensors, the correction, the logits.
    fine: [Tensor; 5],
}

impl Network {
    /// Builds the layers of `config`, registering Kaiming/He-uniform weights from `seed`.
    pub fn new(store: &mut ParamStore, config: &FcnDolConfig, seed: u64) -> Result<Self> {
        config.validate()?;
        let mut rng = StdRng::seed_from_u64(seed);
        let (w, g) = (&config.widths, config.groups);
        let mut levels = Vec::with_capacity(w.len());
        for l in 0..w.len() {
            let (cin, params) = if l == 0 {
                (config.in_channels(), Conv2dParams::same3x3())
            } else {
                (w[l - 1], Conv2dParams { stride: (2, 2), ..Conv2dParams::same3x3() })
            };
            let entry = ConvNorm::new(store, &format!("enc{l}.entry"), (cin, w[l]), params, g, &mut rng)?;
            let mut blocks = Vec::with_capacity(config.blocks);
            for b in 0..config.blocks {
                let p = format!("enc{l}.block{b}");
                let s = Conv2dParams::same3x3();
                let a = ConvNorm::new(store, &format!("{p}.a"), (w[l], w[l]), s, g, &mut rng)?;
                let b = ConvNorm::new(store, &format!("{p}.b"), (w[l], w[l]), s, g, &mut rng)?;
                blocks.push(ResBlock { a, b });
            }
            levels.push(Level { entry, blocks });
        }
        let mut ups = Vec::new();
        for l in (0..w.len() - 1).rev() {
            let up = ConvTranspose2d::new(
                store,
                &format!("dec{l}.up"),
                (w[l + 1], w[l], 2),
                ConvTranspose2dParams::stride(2),
                true,
                &mut rng,
            )?;
            let fuse = ConvNorm::new(
                store,
                &format!("dec{l}.fuse"),
                (w[l], w[l]),
                Conv2dParams::same3x3(),
                g,
                &mut rng,
            )?;
            ups.push(Up { up, fuse });
        }
        let head =
            Conv2d::new(store, "head", (w[0], OUT_CHANNELS, 1), Conv2dParams::default(), true, &mut rng)?;
        let fine = if config.fine > 0 { Some(Fine::new(store, config, &mut rng)?) } else { None };
        Ok(Network { config: config.clone(), levels, ups, head, fine })
    }

    /// The configuration.
    pub fn config(&self) -> &FcnDolConfig {
        &self.config
    }

    /// Errors unless `shape` is `[N, in_channels, H, W]` with `H, W` multiples of
    /// [`FcnDolConfig::size_multiple`].
    pub fn check_input(&self, shape: &[usize]) -> Result<()> {
        let (f, c) = (self.config.size_multiple(), self.config.in_channels());
        match *shape {
            [n, ch, h, w] if n > 0 && ch == c && h > 0 && w > 0 && h % f == 0 && w % f == 0 => Ok(()),
            _ => Err(Error::shape(
                "fcn-dol",
                format!("input {shape:?}: need [N, {c}, H, W], H and W multiples of {f}"),
            )),
        }
    }

    /// The taped forward: logits `[N, 2, H, W]` of input `[N, in_channels, H, W]`.
    pub fn forward(&self, tape: &mut Tape<'_>, x: Var) -> Result<Var> {
        self.check_input(tape.value(x).shape())?;
        let mut skips = Vec::with_capacity(self.levels.len());
        let mut h = if self.fine.is_some() { ops::subsample2x(tape, x)? } else { x };
        for level in &self.levels {
            h = level.entry.forward(tape, h, true)?;
            for block in &level.blocks {
                h = block.forward(tape, h)?;
            }
            skips.push(h);
        }
        for (k, up) in self.ups.iter().enumerate() {
            let skip = skips[skips.len() - 2 - k];
            let u = up.up.forward(tape, h, false)?;
            let sum = ops::add(tape, u, skip)?;
            h = up.fuse.forward(tape, sum, true)?;
        }
        let coarse = self.head.forward(tape, h, false)?;
        match &self.fine {
            Some(fine) => fine.forward(tape, x, h, coarse),
            None => Ok(coarse),
        }
    }

    /// The forward with no tape into reused `buffers`: logits `[N, 2, H, W]`.
    pub fn infer<'b>(
        &self,
        store: &ParamStore,
        x: &Tensor,
        buffers: &'b mut NetworkBuffers,
    ) -> Result<&'b Tensor> {
        self.check_input(x.shape())?;
        let NetworkBuffers { ws, skips, enc, dec, out, half, fine: fine_buffers } = buffers;
        let (levels, steps) = (self.levels.len(), self.ups.len());
        skips.resize_with(levels, Tensor::default);
        enc.resize_with(levels, Default::default);
        dec.resize_with(steps, Default::default);
        let coarse_input = match self.fine {
            Some(_) => {
                tensor::subsample2x_into(x, half)?;
                &*half
            }
            None => x,
        };
        for (l, (level, [t0, t1])) in self.levels.iter().zip(enc.iter_mut()).enumerate() {
            let (done, rest) = skips.split_at_mut(l);
            let src = if l == 0 { coarse_input } else { &done[l - 1] };
            level.entry.infer(store, src, &mut rest[0], t0, ws, Then::Relu)?;
            for block in &level.blocks {
                block.infer(store, &mut rest[0], [&mut *t0, &mut *t1], ws)?;
            }
        }
        for (k, up) in self.ups.iter().enumerate() {
            let (before, after) = dec.split_at_mut(k);
            let src = if k == 0 { &skips[levels - 1] } else { &before[k - 1][1] };
            let [sum, fused, tmp] = &mut after[0];
            up.up.infer_into(store, src, sum, ws, false)?;
            let skip = &skips[levels - 2 - k];
            sum.data_mut().iter_mut().zip(skip.data()).for_each(|(v, &s)| *v += s);
            up.fuse.infer(store, sum, fused, tmp, ws, Then::Relu)?;
        }
        let last = if steps == 0 { &skips[0] } else { &dec[steps - 1][1] };
        self.head.infer_into(store, last, out, ws, false)?;
        let Some(fine) = &self.fine else { return Ok(out) };
        let [h, t0, t1, correction, logits] = fine_buffers;
        fine.entry.infer(store, x, h, t0, ws, Then::Relu)?;
        fine.up.infer_into(store, last, t0, ws, false)?;
        h.data_mut().iter_mut().zip(t0.data()).for_each(|(v, &u)| *v += u);
        fine.fuse.infer(store, h, t1, t0, ws, Then::Relu)?;
        fine.block.infer(store, t1, [t0, h], ws)?;
        fine.head.infer_into(store, t1, correction, ws, false)?;
        tensor::upsample_bilinear2x_into(out, logits)?;
        logits.data_mut().iter_mut().zip(correction.data()).for_each(|(v, &c)| *v += c);
        Ok(logits)
    }
}
