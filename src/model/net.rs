//! The FCN-DOL network: a compact residual encoder-decoder.
//!
//! - stem: 3×3 conv → GroupNorm → ReLU (`in_channels → widths[0]`);
//! - each lower level `l`: a stride-2 3×3 conv → GroupNorm → ReLU (`widths[l−1] → widths[l]`);
//! - every level: `blocks` residual blocks `y = relu(x + gn(conv(relu(gn(conv(x))))))`;
//! - decoder, bottom up: 2×2 stride-2 transposed conv to the level above, added to that
//!   level's encoder output (an additive skip), then 3×3 conv → GroupNorm → ReLU;
//! - head: 1×1 conv to 2 channels, channel 0 the contour logits, 1 the mask logits.
//!
//! Convolutions followed by a GroupNorm have no bias (β plays its part). Parameter names
//! follow PyTorch conventions (`enc0.entry.conv.weight`, `enc1.block0.b.norm.bias`,
//! `dec0.up.weight`, `head.weight`).

use super::FcnDolConfig;
use crate::nn::layers::{Conv2d, ConvTranspose2d, GroupNorm};
use crate::nn::{ops, ParamStore, Tape, Var};
use crate::tensor::{Conv2dParams, ConvTranspose2dParams, Tensor, Workspace};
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

    fn infer(
        &self,
        s: &ParamStore,
        x: &Tensor,
        out: &mut Tensor,
        tmp: &mut Tensor,
        ws: &mut Workspace,
        relu: bool,
    ) -> Result<()> {
        self.conv.infer_into(s, x, tmp, ws, false)?;
        self.norm.infer_into(s, tmp, out)?;
        if relu {
            out.data_mut().iter_mut().for_each(|v| *v = v.max(0.0));
        }
        Ok(())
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

    /// In place on `x`, with three scratch tensors.
    fn infer(
        &self,
        s: &ParamStore,
        x: &mut Tensor,
        scratch: &mut [Tensor; 3],
        ws: &mut Workspace,
    ) -> Result<()> {
        let [t0, t1, t2] = scratch;
        self.a.infer(s, x, t1, t0, ws, true)?;
        self.b.infer(s, t1, t2, t0, ws, false)?;
        x.data_mut().iter_mut().zip(t2.data()).for_each(|(v, &r)| *v = (*v + r).max(0.0));
        Ok(())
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

/// The network's layers; parameters live in the [`ParamStore`] it was built with.
#[derive(Clone, Debug)]
pub struct Network {
    config: FcnDolConfig,
    levels: Vec<Level>,
    ups: Vec<Up>,
    head: Conv2d,
}

/// Reusable buffers of [`Network::infer`]: after the first call at a size, none allocates.
#[derive(Debug)]
pub struct NetworkBuffers {
    ws: Workspace,
    skips: Vec<Tensor>,
    scratch: [Tensor; 3],
    dec: Tensor,
    out: Tensor,
}

impl Default for NetworkBuffers {
    fn default() -> Self {
        let e = || Tensor::zeros(&[0]);
        NetworkBuffers {
            ws: Workspace::new(),
            skips: Vec::new(),
            scratch: [e(), e(), e()],
            dec: e(),
            out: e(),
        }
    }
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
        Ok(Network { config: config.clone(), levels, ups, head })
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
        let mut h = x;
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
        self.head.forward(tape, h, false)
    }

    /// The forward with no tape into reused `buffers`: logits `[N, 2, H, W]`.
    pub fn infer<'b>(
        &self,
        store: &ParamStore,
        x: &Tensor,
        buffers: &'b mut NetworkBuffers,
    ) -> Result<&'b Tensor> {
        self.check_input(x.shape())?;
        let NetworkBuffers { ws, skips, scratch, dec, out } = buffers;
        let levels = self.levels.len();
        skips.resize_with(levels, || Tensor::zeros(&[0]));
        for (l, level) in self.levels.iter().enumerate() {
            let (done, rest) = skips.split_at_mut(l);
            let src = if l == 0 { x } else { &done[l - 1] };
            level.entry.infer(store, src, &mut rest[0], &mut scratch[0], ws, true)?;
            for block in &level.blocks {
                block.infer(store, &mut rest[0], scratch, ws)?;
            }
        }
        for (k, up) in self.ups.iter().enumerate() {
            let src = if k == 0 { &skips[levels - 1] } else { &*dec };
            up.up.infer_into(store, src, &mut scratch[0], ws, false)?;
            let skip = &skips[levels - 2 - k];
            scratch[0].data_mut().iter_mut().zip(skip.data()).for_each(|(v, &s)| *v += s);
            let [s0, s1, _] = scratch;
            up.fuse.infer(store, s0, dec, s1, ws, true)?;
        }
        let last = if levels == 1 { &skips[0] } else { &*dec };
        self.head.infer_into(store, last, out, ws, false)?;
        Ok(out)
    }
}
