//! [`FcnDol`]: a network with its parameters and configuration, saved to and loaded from
//! safetensors (the configuration as JSON under the metadata key `config`).

use super::net::{Network, NetworkBuffers};
use super::{ClickEncoding, FcnDolConfig};
use crate::nn::{
    finite_floats, open_safetensors, read_header, save_weights, ParamStore, Tape, Var, CONFIG_KEY,
};
use crate::tensor::Tensor;
use crate::{Error, Result};
use safetensors::tensor::{Dtype, Metadata};
use std::path::Path;

/// The bytes of the shipped weights (`assets/fcn_dol.safetensors`), embedded at build time.
pub const SHIPPED_WEIGHTS: &[u8] = include_bytes!("../../assets/fcn_dol.safetensors");

/// The name errors give the embedded weights.
const SHIPPED_ORIGIN: &str = "assets/fcn_dol.safetensors (embedded)";

/// The FCN-DOL model: architecture, parameters and layers.
#[derive(Clone, Debug)]
pub struct FcnDol {
    /// The parameters, in registration order.
    pub store: ParamStore,
    net: Network,
}

impl FcnDol {
    /// A freshly initialised model (Kaiming/He-uniform weights from `seed`).
    pub fn new(config: &FcnDolConfig, seed: u64) -> Result<Self> {
        let mut store = ParamStore::new();
        let net = Network::new(&mut store, config, seed)?;
        Ok(FcnDol { store, net })
    }

    /// `base` with a fine level of `channels` added ([`FcnDolConfig::fine`]): the working
    /// size doubles, every parameter of `base` is copied and the fine level is fresh from
    /// `seed`. Its head starts at zero, so the new model's logits are at first exactly
    /// `base`'s on the subsampled input, upsampled bilinearly.
    pub fn with_fine(base: &FcnDol, channels: usize, seed: u64) -> Result<Self> {
        let c = base.config();
        if c.fine > 0 || channels == 0 {
            return Err(Error::invalid(
                "fine level",
                format!("cannot add {channels} fine channels to a model with {} already", c.fine),
            ));
        }
        let config = FcnDolConfig { fine: channels, width: 2 * c.width, height: 2 * c.height, ..c.clone() };
        let mut model = FcnDol::new(&config, seed)?;
        for (_, name, tensor) in base.store.iter() {
            let id = model.store.id(name).ok_or_else(|| {
                Error::invalid("fine level", format!("the new model lacks the base's tensor `{name}`"))
            })?;
            *model.store.get_mut(id) = tensor.clone();
        }
        Ok(model)
    }

    /// `base` (a [`ClickEncoding::Disk`] model) turned into a [`ClickEncoding::Clicks`]
    /// model working at `pixel_mm` millimetres per working pixel (0: whole images): the
    /// layers that read the input get zero weights on the new channels, so the new model
    /// gives exactly `base`'s logits until it is trained on corrections.
    pub fn with_clicks(base: &FcnDol, pixel_mm: f32) -> Result<Self> {
        let c = base.config();
        if c.click != ClickEncoding::Disk {
            return Err(Error::invalid(
                "click encoding",
                format!("corrective clicks extend a disk-encoded model, not {:?}", c.click),
            ));
        }
        let config = FcnDolConfig { click: ClickEncoding::Clicks, pixel_mm, ..c.clone() };
        config.validate()?;
        let mut model = FcnDol::new(&config, 0)?;
        let (old_in, new_in) = (c.in_channels(), config.in_channels());
        for (_, name, tensor) in base.store.iter() {
            let id = model.store.id(name).ok_or_else(|| {
                Error::invalid("click encoding", format!("the new model lacks the base's tensor `{name}`"))
            })?;
            let dst = model.store.get_mut(id);
            if dst.shape() == tensor.shape() {
                *dst = tensor.clone();
                continue;
            }
            // An input layer: [out, in, kh, kw] with more inputs.
            let (s_old, s_new) = (tensor.shape().to_vec(), dst.shape().to_vec());
            if s_old.len() != 4 || s_new[0] != s_old[0] || s_old[1] != old_in || s_new[1] != new_in {
                return Err(Error::shape("with_clicks", format!("`{name}`: {s_old:?} into {s_new:?}")));
            }
            let k = s_old[2] * s_old[3];
            let data = dst.data_mut();
            data.fill(0.0);
            for o in 0..s_old[0] {
                for i in 0..old_in {
                    let from = &tensor.data()[(o * old_in + i) * k..(o * old_in + i + 1) * k];
                    data[(o * new_in + i) * k..(o * new_in + i + 1) * k].copy_from_slice(from);
                }
            }
        }
        Ok(model)
    }

    /// The network as an ONNX model (opset 17, IR version 8; [`crate::onnx`]): input
    /// `input` `[N, C, H, W]` float32 exactly as the segmenter encodes it (`C` =
    /// [`FcnDolConfig::in_channels`], `H` and `W` multiples of
    /// [`FcnDolConfig::size_multiple`]), outputs `mask` and `contours`, the logits
    /// `[N, 1, H, W]`. Initializers keep the parameter names of the safetensors file; the
    /// configuration JSON is in the metadata under `pileseg.config`.
    pub fn to_onnx(&self) -> Vec<u8> {
        super::net::onnx_model(&self.net, &self.store, &self.config().to_json()).encode()
    }

    /// The configuration.
    pub fn config(&self) -> &FcnDolConfig {
        self.net.config()
    }

    /// The layers.
    pub fn network(&self) -> &Network {
        &self.net
    }

    /// The taped forward of input `x` `[N, C, H, W]`: logits `[N, 2, H, W]`.
    pub fn forward(&self, tape: &mut Tape<'_>, x: Var) -> Result<Var> {
        self.net.forward(tape, x)
    }

    /// The tape-free forward into reused buffers: logits `[N, 2, H, W]`.
    pub fn infer<'b>(&self, x: &Tensor, buffers: &'b mut NetworkBuffers) -> Result<&'b Tensor> {
        self.net.infer(&self.store, x, buffers)
    }

    /// Writes the weights (safetensors, config in the metadata) atomically to `path`.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        save_weights(&self.store, path, &self.config().to_json())
    }

    /// The shipped weights, embedded in the library ([`SHIPPED_WEIGHTS`]; how they were
    /// trained and what they score: `docs/training.md`): a corrective-click model with
    /// metric windows, so give the [`super::Segmenter`] the camera's intrinsics.
    ///
    /// ```
    /// use pileseg::prelude::*;
    /// let model = FcnDol::shipped();
    /// assert_eq!(model.config().click, pileseg::model::ClickEncoding::Clicks);
    /// ```
    pub fn shipped() -> FcnDol {
        Self::from_bytes(SHIPPED_WEIGHTS, SHIPPED_ORIGIN)
            .expect("the embedded weights load (a test checks it)")
    }

    /// Loads a weights file written by [`FcnDol::save`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        Self::from_bytes(&bytes, path)
    }

    /// Parses the bytes of a weights file (`origin` names it in errors): the config from
    /// the metadata, validated ([`FcnDolConfig::validate`]); the file's tensor count and
    /// data size against the parameters that config has, before the model is built; then
    /// every tensor of the architecture with its shape, nothing else, and only finite
    /// values. Every problem is an [`Error::Format`] naming `origin`.
    pub fn from_bytes(bytes: &[u8], origin: impl AsRef<Path>) -> Result<Self> {
        let origin = origin.as_ref();
        let fmt = |msg: String| Error::format(origin, msg);
        let (header, data_bytes) = read_header(origin, bytes)?;
        let config = config_in(&header, origin)?;
        let tensors = header.tensors().len();
        if tensors != config.param_tensors() {
            return Err(fmt(format!(
                "{tensors} tensors, the configured model has {}",
                config.param_tensors()
            )));
        }
        let need = param_bytes(&config, origin)?;
        if data_bytes != need {
            return Err(fmt(format!(
                "the file holds {data_bytes} bytes of tensor data, the configured model needs {need} \
                 ({} f32 parameters)",
                need / 4
            )));
        }
        let file = open_safetensors(origin, bytes)?;
        let mut model = FcnDol::new(&config, 0).map_err(|e| fmt(e.to_string()))?;
        let names: Vec<String> = model.store.iter().map(|(_, n, _)| n.to_string()).collect();
        for (name, tensor) in names.iter().zip(model.store.tensors_mut()) {
            let view = file.tensor(name).map_err(|_| fmt(format!("tensor `{name}` is missing")))?;
            if view.dtype() != Dtype::F32 || view.shape() != tensor.shape() {
                return Err(fmt(format!(
                    "tensor `{name}` is {:?} {:?}, the model expects F32 {:?}",
                    view.dtype(),
                    view.shape(),
                    tensor.shape()
                )));
            }
            *tensor = Tensor::from_vec(tensor.shape(), finite_floats(origin, name, &view)?)?;
        }
        Ok(model)
    }
}

/// The model configuration in the metadata of a weights or checkpoint file, validated;
/// errors name `origin`.
pub(crate) fn config_in(header: &Metadata, origin: &Path) -> Result<FcnDolConfig> {
    let json = header.metadata().as_ref().and_then(|m| m.get(CONFIG_KEY)).ok_or_else(|| {
        Error::format(origin, format!("no `{CONFIG_KEY}` in the metadata: not an FCN-DOL weights file"))
    })?;
    FcnDolConfig::from_json(json).map_err(|e| Error::format(origin, e.to_string()))
}

/// The bytes of the parameters of a validated `config` as `F32` (checked arithmetic).
pub(crate) fn param_bytes(config: &FcnDolConfig, origin: &Path) -> Result<usize> {
    config
        .param_count()
        .and_then(|n| n.checked_mul(4))
        .ok_or_else(|| Error::format(origin, "the configured model's parameter count overflows".to_string()))
}
