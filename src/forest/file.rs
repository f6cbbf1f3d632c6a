//! Forest files: safetensors, per tree `tree.T.{fid, thr, child, leaf}` (one entry a node),
//! `tree.T.nsegs` (segments of each leaf) and `tree.T.segs` (each leaf's segmentation with
//! ⌈log₂ nsegs⌉ bits a pixel, least significant bit first; nothing for one segment), the
//! options as JSON under the metadata key `forest` and `architecture` =
//! [`FOREST_ARCHITECTURE`].

use super::tree::{Tree, NOT_A_LEAF};
use super::{ForestOptions, StructuredForest};
use crate::{Error, Result};
use safetensors::tensor::{Dtype, TensorView};
use std::collections::HashMap;
use std::path::Path;

/// The metadata value of `architecture` in a forest file.
pub const FOREST_ARCHITECTURE: &str = "structured_edge_forest";

/// Bits a pixel for a leaf of `nsegs` segments.
fn bits(nsegs: u8) -> usize {
    (usize::BITS - (nsegs.max(1) as usize - 1).leading_zeros()) as usize
}

/// Packs `labels` with `b` bits each, least significant bit first.
fn pack(labels: &[u8], b: usize, out: &mut Vec<u8>) {
    let start = out.len();
    out.resize(start + (labels.len() * b).div_ceil(8), 0);
    for (i, &l) in labels.iter().enumerate() {
        for k in 0..b {
            if (l >> k) & 1 == 1 {
                let bit = i * b + k;
                out[start + bit / 8] |= 1 << (bit % 8);
            }
        }
    }
}

fn unpack(bytes: &[u8], b: usize, n: usize) -> Vec<u8> {
    match b {
        0 => return vec![0; n],
        1 => return (0..n).map(|i| (bytes[i / 8] >> (i % 8)) & 1).collect(),
        _ => {}
    }
    (0..n)
        .map(|i| (0..b).fold(0u8, |acc, k| acc | (((bytes[(i * b + k) / 8] >> ((i * b + k) % 8)) & 1) << k)))
        .collect()
}

impl StructuredForest {
    /// The file's bytes ([`StructuredForest::save`]).
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        let g2 = self.options.label * self.options.label;
        let mut owned: Vec<(String, Dtype, Vec<usize>, Vec<u8>)> = Vec::new();
        for (t, (tree, prep)) in self.trees.iter().zip(&self.prepared).enumerate() {
            let n = tree.fid.len();
            let le32 = |v: &[u32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
            owned.push((format!("tree.{t}.fid"), Dtype::U32, vec![n], le32(&tree.fid)));
            owned.push((
                format!("tree.{t}.thr"),
                Dtype::F32,
                vec![n],
                tree.thr.iter().flat_map(|x| x.to_le_bytes()).collect(),
            ));
            owned.push((format!("tree.{t}.child"), Dtype::U32, vec![n], le32(&tree.child)));
            owned.push((format!("tree.{t}.leaf"), Dtype::U32, vec![n], le32(&tree.leaf)));
            owned.push((format!("tree.{t}.nsegs"), Dtype::U8, vec![prep.nsegs.len()], prep.nsegs.clone()));
            let mut packed = Vec::new();
            for (seg, &m) in tree.segs.chunks(g2).zip(&prep.nsegs) {
                pack(seg, bits(m), &mut packed);
            }
            owned.push((format!("tree.{t}.segs"), Dtype::U8, vec![packed.len()], packed));
        }
        let mut views = Vec::with_capacity(owned.len());
        for (name, dtype, shape, data) in &owned {
            let view = TensorView::new(*dtype, shape.clone(), data)
                .map_err(|e| Error::invalid("forest", format!("tensor `{name}`: {e}")))?;
            views.push((name.clone(), view));
        }
        let options =
            serde_json::to_string(&self.options).map_err(|e| Error::invalid("forest", e.to_string()))?;
        let metadata = HashMap::from([
            ("architecture".to_string(), FOREST_ARCHITECTURE.to_string()),
            ("forest".to_string(), options),
            ("format".to_string(), "pileseg".to_string()),
        ]);
        crate::nn::serialize_sorted(Path::new("forest"), views, metadata)
    }

    /// Writes the forest to `path` atomically.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        crate::io::write_atomic(path.as_ref(), &self.to_bytes()?)
    }

    /// Loads a forest written by [`StructuredForest::save`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        Self::from_bytes(&bytes, path)
    }

    /// Parses a forest file's bytes (`origin` names it in errors): the options, then
    /// every tensor of every tree with its type and length, the packed segmentations
    /// against the leaves' segment counts, and the trees' structure. Every problem is an
    /// [`Error::Format`] naming `origin`.
    pub fn from_bytes(bytes: &[u8], origin: impl AsRef<Path>) -> Result<Self> {
        let origin = origin.as_ref();
        let fmt = |msg: String| Error::format(origin, msg);
        let (header, _) = crate::nn::read_header(origin, bytes)?;
        let meta = header.metadata().clone().unwrap_or_default();
        if meta.get("architecture").map(String::as_str) != Some(FOREST_ARCHITECTURE) {
            return Err(fmt(format!(
                "no `architecture: {FOREST_ARCHITECTURE}` in the metadata: not a forest file"
            )));
        }
        let json = meta.get("forest").ok_or_else(|| fmt("no `forest` options in the metadata".into()))?;
        let options: ForestOptions =
            serde_json::from_str(json).map_err(|e| fmt(format!("forest options: {e}")))?;
        options.validate().map_err(|e| fmt(e.to_string()))?;
        let file = crate::nn::open_safetensors(origin, bytes)?;
        let g2 = options.label * options.label;
        let mut trees = Vec::with_capacity(options.trees);
        for t in 0..options.trees {
            let get = |what: &str, dtype: Dtype| -> Result<Vec<u8>> {
                let name = format!("tree.{t}.{what}");
                let view = file.tensor(&name).map_err(|_| fmt(format!("tensor `{name}` is missing")))?;
                if view.dtype() != dtype || view.shape().len() != 1 {
                    return Err(fmt(format!(
                        "tensor `{name}` is {:?} {:?}, expected {dtype:?} of one axis",
                        view.dtype(),
                        view.shape()
                    )));
                }
                Ok(view.data().to_vec())
            };
            let u32s = |b: Vec<u8>| -> Vec<u32> {
                b.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect()
            };
            let fid = u32s(get("fid", Dtype::U32)?);
            let thr: Vec<f32> = get("thr", Dtype::F32)?
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                .collect();
            let child = u32s(get("child", Dtype::U32)?);
            let leaf = u32s(get("leaf", Dtype::U32)?);
            let nsegs = get("nsegs", Dtype::U8)?;
            let packed = get("segs", Dtype::U8)?;
            let need: usize = nsegs.iter().map(|&m| (g2 * bits(m)).div_ceil(8)).sum();
            if packed.len() != need {
                return Err(fmt(format!(
                    "tree {t}: {} bytes of segmentations, its {} leaves need {need}",
                    packed.len(),
                    nsegs.len()
                )));
            }
            let leaves = leaf.iter().filter(|&&l| l != NOT_A_LEAF).count();
            if leaves != nsegs.len() {
                return Err(fmt(format!("tree {t}: {leaves} leaves but {} segment counts", nsegs.len())));
            }
            let mut segs = Vec::with_capacity(nsegs.len() * g2);
            let mut at = 0;
            for (i, &m) in nsegs.iter().enumerate() {
                let b = bits(m);
                let len = (g2 * b).div_ceil(8);
                let seg = unpack(&packed[at..at + len], b, g2);
                if m == 0 || seg.iter().any(|&s| s >= m) || seg.iter().max().map_or(0, |&s| s + 1) != m {
                    return Err(fmt(format!("tree {t}: leaf {i} does not hold its {m} segments")));
                }
                segs.extend(seg);
                at += len;
            }
            trees.push(Tree { fid, thr, child, leaf, segs });
        }
        if file.tensors().len() != 6 * options.trees {
            return Err(fmt(format!(
                "{} tensors, a forest of {} trees has {}",
                file.tensors().len(),
                options.trees,
                6 * options.trees
            )));
        }
        StructuredForest::new(options, trees).map_err(|e| fmt(e.to_string()))
    }
}

/// Whether the safetensors file `bytes` says it holds a forest (its metadata's
/// `architecture`); false for anything unreadable.
pub fn is_forest(bytes: &[u8]) -> bool {
    safetensors::SafeTensors::read_metadata(bytes)
        .ok()
        .and_then(|(_, m)| m.metadata().as_ref().and_then(|m| m.get("architecture").cloned()))
        .is_some_and(|a| a == FOREST_ARCHITECTURE)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packing_round_trips_at_every_width() {
        for m in 1u8..=9 {
            let labels: Vec<u8> = (0..256).map(|i| (i * 7 % m as usize) as u8).collect();
            let mut out = Vec::new();
            pack(&labels, bits(m), &mut out);
            assert_eq!(out.len(), (256 * bits(m)).div_ceil(8));
            assert_eq!(unpack(&out, bits(m), 256), labels);
        }
        assert_eq!((bits(1), bits(2), bits(3), bits(4), bits(5)), (0, 1, 2, 2, 3));
    }
}
