//! A scene folder on disk, exactly as `DESIGN.md` lays it out: `left.png`, `right.png`
//! (8-bit IR), `depth.png`, `depth_gt.png` (16-bit codes), `disparity.pfm`, `labels.png`
//! (16-bit ids), `edges.png` (0/255) and `scene.json`. Every file is written atomically
//! and `scene.json` last, so its presence marks a complete scene.

use super::depth_code::decode_depth;
use super::{edge_map, SceneMeta};
use crate::io::{read_gray16, read_gray8, write_atomic, write_gray16, write_gray8};
use crate::stereo::pfm::{read_pfm, write_pfm};
use crate::{Error, Raster, Result};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The file that marks a scene folder complete.
pub const SCENE_JSON: &str = "scene.json";

/// One scene in memory, as its folder holds it.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// `scene.json`.
    pub meta: SceneMeta,
    /// Left (reference) IR image.
    pub left: Raster<u8>,
    /// Right IR image.
    pub right: Raster<u8>,
    /// SGM depth as 16-bit codes (× `meta.depth_scale_mm` = mm, 0 = invalid).
    pub depth: Raster<u16>,
    /// Exact depth, same encoding.
    pub depth_gt: Raster<u16>,
    /// SGM disparity in pixels, `inf` = invalid.
    pub disparity: Raster<f32>,
    /// Instance ids: 0 = bin and floor, 1..K = the objects of `meta.objects`.
    pub labels: Raster<u16>,
    /// Inter-instance contours by the 3×3 rule, 0 or 1 (written 0/255).
    pub edges: Raster<u8>,
}

impl Scene {
    /// SGM depth in metres along the optical axis, `inf` where invalid.
    pub fn depth_m(&self) -> Raster<f32> {
        decode_depth(&self.depth, self.meta.depth_scale_mm)
    }

    /// Exact depth in metres, `inf` where nothing was hit.
    pub fn depth_gt_m(&self) -> Raster<f32> {
        decode_depth(&self.depth_gt, self.meta.depth_scale_mm)
    }

    /// The mask (0/1) of object `id`.
    pub fn mask(&self, id: u16) -> Raster<u8> {
        self.labels.map(|&l| u8::from(l == id))
    }

    /// Checks that every raster has the camera's size, the edges follow the 3×3 rule, and
    /// the labels agree with `meta.objects` (ids unique, every label listed, pixel counts
    /// equal to `visible_px`). `dir` names the folder in errors.
    pub fn validate(&self, dir: &Path) -> Result<()> {
        let (w, h) = (self.meta.intrinsics.width, self.meta.intrinsics.height);
        let sizes = [
            ("left.png", self.left.size()),
            ("right.png", self.right.size()),
            ("depth.png", self.depth.size()),
            ("depth_gt.png", self.depth_gt.size()),
            ("disparity.pfm", self.disparity.size()),
            ("labels.png", self.labels.size()),
            ("edges.png", self.edges.size()),
        ];
        for (file, (fw, fh)) in sizes {
            if (fw, fh) != (w, h) {
                return Err(Error::format(dir.join(file), format!("is {fw}x{fh}, scene.json says {w}x{h}")));
            }
        }
        if !(self.meta.depth_scale_mm.is_finite() && self.meta.depth_scale_mm > 0.0) {
            return Err(Error::format(dir.join(SCENE_JSON), "depth_scale_mm must be > 0"));
        }
        let mut counts: HashMap<u16, u64> = HashMap::new();
        for &l in &self.labels.data {
            *counts.entry(l).or_default() += 1;
        }
        let mut listed = HashMap::new();
        for o in &self.meta.objects {
            if o.id == 0 || listed.insert(o.id, ()).is_some() {
                return Err(Error::format(
                    dir.join(SCENE_JSON),
                    format!("object id {} is 0 or repeated", o.id),
                ));
            }
            let found = counts.get(&o.id).copied().unwrap_or(0);
            if found != o.visible_px {
                return Err(Error::format(
                    dir.join("labels.png"),
                    format!(
                        "object {} has {found} pixels, scene.json says visible_px {}",
                        o.id, o.visible_px
                    ),
                ));
            }
        }
        if let Some(&stray) = counts.keys().find(|&&l| l != 0 && !listed.contains_key(&l)) {
            return Err(Error::format(
                dir.join("labels.png"),
                format!("label {stray} is not an object of scene.json"),
            ));
        }
        if self.edges != edge_map(&self.labels) {
            return Err(Error::format(dir.join("edges.png"), "does not match the 3x3 rule on labels.png"));
        }
        Ok(())
    }
}

/// The folder name of scene `index` under a dataset root: `scene_NNNNNN`.
pub fn scene_dir(root: &Path, index: u64) -> PathBuf {
    root.join(format!("scene_{index:06}"))
}

/// Whether `dir` holds a complete scene: its `scene.json` exists and reads (a corrupt
/// one, say from a disk that filled up, marks a scene to make again).
pub fn is_complete(dir: &Path) -> bool {
    dir.join(SCENE_JSON).is_file() && read_meta(dir).is_ok()
}

/// The complete scene folders directly under `root` ([`is_complete`]), sorted by name.
/// Errors if `root` cannot be read; an empty list is not an error here.
pub fn scene_dirs(root: &Path) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(root).map_err(|e| Error::io(root, e))?;
    let mut dirs: Vec<PathBuf> =
        entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| is_complete(p)).collect();
    dirs.sort();
    Ok(dirs)
}

/// Writes `scene` into `dir` (created if needed), every file atomically, `scene.json` last.
pub fn write_scene(dir: &Path, scene: &Scene) -> Result<()> {
    write_gray8(dir.join("left.png"), &scene.left)?;
    write_gray8(dir.join("right.png"), &scene.right)?;
    write_gray16(dir.join("depth.png"), &scene.depth)?;
    write_gray16(dir.join("depth_gt.png"), &scene.depth_gt)?;
    write_pfm(dir.join("disparity.pfm"), &scene.disparity)?;
    write_gray16(dir.join("labels.png"), &scene.labels)?;
    write_gray8(dir.join("edges.png"), &scene.edges.map(|&e| if e != 0 { 255 } else { 0 }))?;
    let mut json = serde_json::to_vec_pretty(&scene.meta)
        .map_err(|e| Error::format(dir.join(SCENE_JSON), format!("cannot encode: {e}")))?;
    json.push(b'\n');
    write_atomic(dir.join(SCENE_JSON), &json)
}

/// Reads the scene in `dir` and validates it ([`Scene::validate`]). Any missing, corrupt
/// or inconsistent file is an error naming that file inside `dir`.
pub fn read_scene(dir: &Path) -> Result<Scene> {
    let meta = read_meta(dir)?;
    let edges_path = dir.join("edges.png");
    let edges = read_exact8(dir, "edges.png")?;
    if edges.data.iter().any(|&e| e != 0 && e != 255) {
        return Err(Error::format(edges_path, "holds values other than 0 and 255"));
    }
    let scene = Scene {
        meta,
        left: read_exact8(dir, "left.png")?,
        right: read_exact8(dir, "right.png")?,
        depth: read_exact16(dir, "depth.png")?,
        depth_gt: read_exact16(dir, "depth_gt.png")?,
        disparity: read_pfm(dir.join("disparity.pfm"))?,
        labels: read_exact16(dir, "labels.png")?,
        edges: edges.map(|&e| u8::from(e != 0)),
    };
    scene.validate(dir)?;
    Ok(scene)
}

/// Checks that `path` is a grayscale PNG of `bits` bits, as a scene folder's files are
/// written (another layout is a file put there by hand, and read as is would be silently
/// wrong).
fn check_layout(path: &Path, bits: u8) -> Result<()> {
    let header = crate::io::read_png_header(path)?;
    if header.colour != crate::io::PngColour::Gray || header.bit_depth != bits {
        return Err(Error::format(
            path,
            format!("is {}, a scene folder's is {bits}-bit grayscale", header.describe()),
        ));
    }
    Ok(())
}

fn read_exact8(dir: &Path, name: &str) -> Result<Raster<u8>> {
    check_layout(&dir.join(name), 8)?;
    read_gray8(dir.join(name))
}

fn read_exact16(dir: &Path, name: &str) -> Result<Raster<u16>> {
    check_layout(&dir.join(name), 16)?;
    read_gray16(dir.join(name))
}

/// Reads only `scene.json` of `dir`.
pub fn read_meta(dir: &Path) -> Result<SceneMeta> {
    let path = dir.join(SCENE_JSON);
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::format_at(&path, e.line(), format!("bad scene.json: {e}")))
}
