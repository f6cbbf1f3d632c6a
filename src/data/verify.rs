//! `pileseg dataset verify`: every scene of a dataset root complete and readable, its
//! settings those of `dataset.json`, and a content hash per scene, so that shards made on
//! different machines (`generate --shard I/N`) can be compared with one run made at once.

use super::dataset::{read_settings, scene_seed, DatasetSettings};
use super::folder::{read_scene, scene_dir, SCENE_JSON};
use crate::io::sha256::{hex, Sha256};
use crate::{Error, Result};
use rayon::prelude::*;
use std::path::Path;

/// Scenes checked per parallel batch (reports come in index order, batch by batch).
const BATCH: u64 = 64;

/// What [`verify_scene`] found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SceneStatus {
    /// Complete, readable, consistent; its content hash (hex SHA-256).
    Ok(String),
    /// No complete scene folder (`scene.json` absent).
    Missing,
    /// Present but unreadable or inconsistent: why, in one line.
    Bad(String),
}

/// The result of [`verify_dataset`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct VerifyReport {
    /// Scenes `dataset.json` declares.
    pub scenes: u64,
    /// Complete and consistent ones.
    pub ok: u64,
    /// Missing ones.
    pub missing: u64,
    /// Bad ones.
    pub bad: u64,
    /// SHA-256 of the scene hashes in index order (hex; `missing` and `bad` scenes count
    /// as the empty string): equal for equal datasets.
    pub hash: String,
}

/// The content hash of a scene folder: SHA-256 over its files in name order (hidden
/// files, such as an interrupted write's temporary ones, skipped), each as its name, a 0
/// byte, its length (u64 little-endian) and its bytes.
pub fn scene_hash(dir: &Path) -> Result<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.'))
        .collect();
    names.sort();
    let mut h = Sha256::new();
    for name in names {
        let path = dir.join(&name);
        let bytes = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
        h.update(name.as_bytes());
        h.update(&[0]);
        h.update(&(bytes.len() as u64).to_le_bytes());
        h.update(&bytes);
    }
    Ok(hex(&h.finish()))
}

/// Checks scene `index` of the dataset at `root` with settings `settings`: complete,
/// every file readable and consistent ([`super::Scene::validate`]), made from its seed,
/// of the dataset's kind, and (without setup ranges) with its camera and depth scale.
pub fn verify_scene(root: &Path, settings: &DatasetSettings, index: u64) -> SceneStatus {
    let dir = scene_dir(root, index);
    if !dir.join(SCENE_JSON).is_file() {
        return SceneStatus::Missing;
    }
    match check_scene(&dir, settings, index) {
        Ok(hash) => SceneStatus::Ok(hash),
        Err(e) => SceneStatus::Bad(e.to_string()),
    }
}

fn check_scene(dir: &Path, settings: &DatasetSettings, index: u64) -> Result<String> {
    let scene = read_scene(dir)?;
    scene.validate(dir)?;
    let meta = &scene.meta;
    let json = dir.join(SCENE_JSON);
    let seed = scene_seed(settings.seed, index);
    if meta.seed != seed {
        return Err(Error::format(
            &json,
            format!("seed {} but scene {index} of this dataset has {seed}", meta.seed),
        ));
    }
    let c = &settings.config;
    if meta.kind != c.kind {
        return Err(Error::format(&json, format!("kind {:?} but dataset.json says {:?}", meta.kind, c.kind)));
    }
    match (&settings.setup, &meta.setup) {
        (None, _) => {
            let k = &meta.intrinsics;
            if (k.width, k.height) != (c.width, c.height) {
                let msg = format!("{}x{} but dataset.json says {}x{}", k.width, k.height, c.width, c.height);
                return Err(Error::format(&json, msg));
            }
            if meta.depth_scale_mm != c.depth_scale_mm || meta.baseline_m != c.baseline_m {
                return Err(Error::format(&json, "depth_scale_mm or baseline_m differ from dataset.json"));
            }
        }
        (Some(_), None) => {
            return Err(Error::format(&json, "no drawn `setup`, but dataset.json has setup ranges"));
        }
        (Some(_), Some(drawn)) => {
            if (drawn.width, drawn.height) != (meta.intrinsics.width, meta.intrinsics.height) {
                return Err(Error::format(&json, "the drawn setup's image size is not the camera's"));
            }
        }
    }
    scene_hash(dir)
}

/// Verifies every scene `0..scenes` of the dataset at `root`, in parallel, calling
/// `on_scene(index, status)` in index order; errors only if `dataset.json` cannot be read.
pub fn verify_dataset(root: &Path, on_scene: &mut dyn FnMut(u64, &SceneStatus)) -> Result<VerifyReport> {
    let settings = read_settings(root)?;
    let mut report = VerifyReport { scenes: settings.scenes, ..VerifyReport::default() };
    let mut all = Sha256::new();
    let mut start = 0;
    while start < settings.scenes {
        let end = (start + BATCH).min(settings.scenes);
        let statuses: Vec<SceneStatus> =
            (start..end).into_par_iter().map(|i| verify_scene(root, &settings, i)).collect();
        for (i, status) in (start..end).zip(&statuses) {
            match status {
                SceneStatus::Ok(hash) => {
                    report.ok += 1;
                    all.update(hash.as_bytes());
                }
                SceneStatus::Missing => report.missing += 1,
                SceneStatus::Bad(_) => report.bad += 1,
            }
            all.update(b"\n");
            on_scene(i, status);
        }
        start = end;
    }
    report.hash = hex(&all.finish());
    Ok(report)
}
