//! Training checkpoints: one safetensors file with the parameters (`param.NAME`), Adam's
//! moments (`adam.m.NAME`, `adam.v.NAME`) and, in the metadata, the model config and the
//! [`TrainState`] (options, position in the run, history, Adam step counts). Written
//! atomically, so a kill leaves the previous checkpoint intact.

use super::train::TrainState;
use super::{FcnDol, FcnDolConfig};
use crate::nn::optim::Adam;
use crate::nn::CONFIG_KEY;
use crate::tensor::Tensor;
use crate::{Error, Result};
use safetensors::tensor::{Dtype, SafeTensors, TensorView};
use std::collections::HashMap;
use std::path::Path;

const STATE_KEY: &str = "train_state";

/// Writes model, optimizer and state to `path` atomically.
pub fn save_checkpoint(path: &Path, model: &FcnDol, opt: &Adam, state: &TrainState) -> Result<()> {
    let (first, second, steps) = opt.state();
    let mut state = state.clone();
    state.adam_steps = steps.to_vec();
    let mut named: Vec<(String, Vec<usize>, Vec<u8>)> = Vec::new();
    for (i, (_, name, t)) in model.store.iter().enumerate() {
        named.push((format!("param.{name}"), t.shape().to_vec(), bytemuck::cast_slice(t.data()).to_vec()));
        for (tag, moments) in [("m", first), ("v", second)] {
            if let Some(Some(m)) = moments.get(i) {
                named.push((format!("adam.{tag}.{name}"), vec![m.len()], bytemuck::cast_slice(m).to_vec()));
            }
        }
    }
    let mut views = Vec::with_capacity(named.len());
    for (name, shape, bytes) in &named {
        let view = TensorView::new(Dtype::F32, shape.clone(), bytes)
            .map_err(|e| Error::format(path, e.to_string()))?;
        views.push((name.clone(), view));
    }
    let state_json = serde_json::to_string(&state).map_err(|e| Error::format(path, e.to_string()))?;
    let metadata = HashMap::from([
        (CONFIG_KEY.to_string(), model.config().to_json()),
        (STATE_KEY.to_string(), state_json),
    ]);
    crate::io::write_atomic(path, &crate::nn::serialize_sorted(path, views, metadata)?)
}

fn floats(bytes: &[u8]) -> Vec<f32> {
    bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
}

/// Reads a checkpoint written by [`save_checkpoint`]: the model, Adam's state (to pass to
/// [`Adam::set_state`]) and the training state.
pub fn load_checkpoint(path: &Path) -> Result<(FcnDol, AdamState, TrainState)> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let fmt = |msg: String| Error::format(path, msg);
    let (_, header) =
        SafeTensors::read_metadata(&bytes).map_err(|e| fmt(format!("not a checkpoint: {e}")))?;
    let meta = header.metadata().clone().unwrap_or_default();
    let config = FcnDolConfig::from_json(meta.get(CONFIG_KEY).ok_or_else(|| fmt("no model config".into()))?)?;
    let state: TrainState = serde_json::from_str(
        meta.get(STATE_KEY).ok_or_else(|| fmt("no training state: not a checkpoint".into()))?,
    )
    .map_err(|e| fmt(format!("bad training state: {e}")))?;
    let file = SafeTensors::deserialize(&bytes).map_err(|e| fmt(format!("not a checkpoint: {e}")))?;
    let mut model = FcnDol::new(&config, 0)?;
    let names: Vec<String> = model.store.iter().map(|(_, n, _)| n.to_string()).collect();
    let mut adam = AdamState { first: Vec::new(), second: Vec::new(), steps: state.adam_steps.clone() };
    for (name, tensor) in names.iter().zip(model.store.tensors_mut()) {
        let view = file
            .tensor(&format!("param.{name}"))
            .map_err(|_| fmt(format!("tensor `param.{name}` is missing")))?;
        if view.shape() != tensor.shape() || view.dtype() != Dtype::F32 {
            return Err(fmt(format!(
                "tensor `param.{name}` is {:?}, expected {:?}",
                view.shape(),
                tensor.shape()
            )));
        }
        *tensor = Tensor::from_vec(tensor.shape(), floats(view.data()))?;
        let moment = |tag: &str| file.tensor(&format!("adam.{tag}.{name}")).ok().map(|v| floats(v.data()));
        adam.first.push(moment("m"));
        adam.second.push(moment("v"));
    }
    Ok((model, adam, state))
}

/// Adam's moments and step counts as read from a checkpoint.
#[derive(Clone, Debug)]
pub struct AdamState {
    /// First moments per parameter.
    pub first: Vec<Option<Vec<f32>>>,
    /// Second moments per parameter.
    pub second: Vec<Option<Vec<f32>>>,
    /// Step counts per parameter.
    pub steps: Vec<u64>,
}
