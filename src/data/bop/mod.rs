//! `pileseg export bop`: a data set as a BOP scene-wise data set (the format of the BOP
//! challenge, read by bop_toolkit and written by BlenderProc), so that users of those
//! tools can take our piles:
//!
//! ```text
//! OUT/camera.json                          cx, cy, fx, fy, width, height, depth_scale
//! OUT/models/obj_NNNNNN.ply                one model per instance, millimetres
//! OUT/models/models_info.json              diameter and extent per model (mm)
//! OUT/pileseg_objects.json                 obj_id -> our scene, label, type, scale
//! OUT/train_pbr/SSSSSS/scene_camera.json   cam_K, depth_scale, cam_R_w2c, cam_t_w2c (mm)
//! OUT/train_pbr/SSSSSS/scene_gt.json       cam_R_m2c, cam_t_m2c (mm), obj_id
//! OUT/train_pbr/SSSSSS/scene_gt_info.json  bbox_obj, bbox_visib, px_count_*, visib_fract
//! OUT/train_pbr/SSSSSS/depth/IIIIII.png    16-bit; value × depth_scale = mm
//! OUT/train_pbr/SSSSSS/mask/IIIIII_KKKKKK.png        the object rendered alone (amodal)
//! OUT/train_pbr/SSSSSS/mask_visib/IIIIII_KKKKKK.png  its visible pixels (our labels)
//! ```
//!
//! Our scene `i` is image `i mod 1000` of BOP scene `i div 1000` (BlenderProc's 1000
//! images a scene). Poses are in the OpenCV camera frame (x right, y down, z forward),
//! which is our camera frame. A BOP pose is rigid and our instances are scaled per axis,
//! so each instance gets its own model, numbered in scene order; `pileseg_objects.json`
//! says which. The amodal masks come from the renderer: each object is ray-traced alone
//! with the scene's camera, as the generator does to count its visible fraction.

mod models;

pub use models::{model_info, model_mm, ply_bytes, ModelInfo};

use super::dataset::read_settings;
use super::folder::{read_meta, scene_dirs};
use super::{SceneGenerator, SceneMeta};
use crate::geom::Transform;
use crate::io::{read_gray16, write_atomic, write_gray8};
use crate::stereo::render::unoccluded_mask;
use crate::stereo::{Camera, Scene as World};
use crate::{Error, Raster, Result};
use rayon::prelude::*;
use serde_json::{json, Map, Value};
use std::path::Path;

/// Images per BOP scene folder.
pub const IMAGES_PER_SCENE: usize = 1000;

/// What [`export_bop`] wrote.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BopReport {
    /// Images (our scenes).
    pub images: usize,
    /// BOP scene folders.
    pub scenes: usize,
    /// Models (our instances).
    pub models: usize,
}

/// A model written for an image: its obj_id, what it is (`pileseg_objects.json`), its info.
type ModelEntry = (usize, Value, ModelInfo);

/// One image's annotations.
struct Image {
    camera: Value,
    gt: Vec<Value>,
    info: Vec<Value>,
}

/// Writes the BOP data set of the complete scenes under `data` into `out`; `progress(done,
/// total)` after each of our scenes.
pub fn export_bop(data: &Path, out: &Path, progress: &(dyn Fn(usize, usize) + Sync)) -> Result<BopReport> {
    let settings = read_settings(data)?;
    let dirs = scene_dirs(data)?;
    if dirs.is_empty() {
        return Err(Error::invalid(data.display().to_string(), "no complete scene to export"));
    }
    let metas: Vec<SceneMeta> = dirs.iter().map(|d| read_meta(d)).collect::<Result<_>>()?;
    // Object ids in scene order, from 1.
    let mut first_id = Vec::with_capacity(metas.len());
    let mut next = 1usize;
    for m in &metas {
        first_id.push(next);
        next += m.objects.len();
    }
    let k0 = metas[0].intrinsics;
    let camera = json!({"cx": k0.cx, "cy": k0.cy, "fx": k0.fx, "fy": k0.fy,
        "width": k0.width, "height": k0.height, "depth_scale": metas[0].depth_scale_mm});
    write_json(&out.join("camera.json"), &camera)?;
    let models_dir = out.join("models");
    std::fs::create_dir_all(&models_dir).map_err(|e| Error::io(&models_dir, e))?;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let shared = settings.setup.is_none().then(|| SceneGenerator::new(&settings.config)).transpose()?;
    let mut infos = Map::new();
    let mut objects = Map::new();
    for (s, chunk) in dirs.chunks(IMAGES_PER_SCENE).enumerate() {
        let scene_dir = out.join("train_pbr").join(format!("{s:06}"));
        for sub in ["depth", "mask", "mask_visib"] {
            let d = scene_dir.join(sub);
            std::fs::create_dir_all(&d).map_err(|e| Error::io(&d, e))?;
        }
        let start = s * IMAGES_PER_SCENE;
        let results: Vec<(Image, Vec<ModelEntry>)> = chunk
            .par_iter()
            .enumerate()
            .map(|(j, dir)| {
                let i = start + j;
                let r = export_image(dir, &metas[i], shared.as_ref(), &scene_dir, j, first_id[i], out);
                progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, dirs.len());
                r
            })
            .collect::<Result<_>>()?;
        let (mut cams, mut gts, mut gt_infos) = (Map::new(), Map::new(), Map::new());
        for (j, (image, models)) in results.into_iter().enumerate() {
            cams.insert(j.to_string(), image.camera);
            gts.insert(j.to_string(), Value::Array(image.gt));
            gt_infos.insert(j.to_string(), Value::Array(image.info));
            for (obj_id, what, info) in models {
                objects.insert(obj_id.to_string(), what);
                infos.insert(obj_id.to_string(), serde_json::to_value(info).expect("model info serializes"));
            }
        }
        write_json(&scene_dir.join("scene_camera.json"), &Value::Object(cams))?;
        write_json(&scene_dir.join("scene_gt.json"), &Value::Object(gts))?;
        write_json(&scene_dir.join("scene_gt_info.json"), &Value::Object(gt_infos))?;
    }
    write_json(&out.join("models").join("models_info.json"), &Value::Object(infos))?;
    write_json(&out.join("pileseg_objects.json"), &Value::Object(objects))?;
    Ok(BopReport { images: dirs.len(), scenes: dirs.len().div_ceil(IMAGES_PER_SCENE), models: next - 1 })
}

fn write_json(path: &Path, value: &Value) -> Result<()> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
    }
    let mut bytes = serde_json::to_vec_pretty(value).map_err(|e| Error::format(path, e.to_string()))?;
    bytes.push(b'\n');
    write_atomic(path, &bytes)
}

/// A 3×3 matrix row-major as BOP writes rotations.
fn rows(m: [[f64; 3]; 3]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

/// `[x, y, w, h]` of the nonzero pixels of `mask`, `[-1, -1, -1, -1]` if none (BOP).
fn bbox(mask: &Raster<u8>) -> [i64; 4] {
    let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
    for (i, &v) in mask.data.iter().enumerate() {
        if v != 0 {
            let (x, y) = (i % mask.width, i / mask.width);
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
    }
    if x0 == usize::MAX {
        return [-1; 4];
    }
    [x0 as i64, y0 as i64, (x1 - x0 + 1) as i64, (y1 - y0 + 1) as i64]
}

/// Writes image `j` of BOP scene folder `scene_dir` from our scene `dir`; returns its
/// annotations and its models `(obj_id, what, info)` (the PLY files are written here).
#[allow(clippy::too_many_arguments)]
fn export_image(
    dir: &Path,
    meta: &SceneMeta,
    shared: Option<&SceneGenerator>,
    scene_dir: &Path,
    j: usize,
    first_id: usize,
    out: &Path,
) -> Result<(Image, Vec<ModelEntry>)> {
    let own;
    let generator = match (shared, &meta.setup) {
        (Some(g), _) => g,
        (None, Some(config)) => {
            own = SceneGenerator::new(config)?;
            &own
        }
        (None, None) => {
            return Err(Error::format(
                dir.join("scene.json"),
                "no drawn `setup`, but dataset.json has setup ranges",
            ))
        }
    };
    let instances = generator.draw_objects(meta.seed)?;
    let json = dir.join("scene.json");
    if instances.len() != meta.objects.len()
        || instances.iter().zip(&meta.objects).any(|(a, b)| a.name != b.name || a.scale.to_array() != b.scale)
    {
        return Err(Error::format(
            &json,
            "its objects are not those its seed draws with dataset.json's settings (another catalogue or --mesh-dir?)",
        ));
    }
    let codes = read_gray16(dir.join("depth.png"))?;
    let labels = read_gray16(dir.join("labels.png"))?;
    let k = meta.intrinsics;
    if codes.size() != (k.width, k.height) || labels.size() != (k.width, k.height) {
        return Err(Error::format(dir.join("depth.png"), "depth or labels not the camera's size"));
    }
    let cam_pose: Transform = meta.camera_pose.into();
    let camera = Camera { intrinsics: k, pose: cam_pose };
    let mut world = World::new();
    for (inst, o) in instances.iter().zip(&meta.objects) {
        world.add(inst.render_mesh.clone(), o.pose.into(), inst.scale, o.id, o.albedo as f32);
    }
    let w2c = cam_pose.inverse();
    let image_cam = json!({
        "cam_K": [k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
        "depth_scale": meta.depth_scale_mm,
        "cam_R_w2c": rows(w2c.rotation.to_matrix()),
        "cam_t_w2c": (w2c.translation * 1000.0).to_array(),
    });
    let depth_src = dir.join("depth.png");
    let bytes = std::fs::read(&depth_src).map_err(|e| Error::io(&depth_src, e))?;
    write_atomic(scene_dir.join("depth").join(format!("{j:06}.png")), &bytes)?;
    let (mut gt, mut info, mut models) = (Vec::new(), Vec::new(), Vec::new());
    for (n, (inst, o)) in instances.iter().zip(&meta.objects).enumerate() {
        let obj_id = first_id + n;
        let m2c = w2c * Transform::from(o.pose);
        gt.push(json!({
            "cam_R_m2c": rows(m2c.rotation.to_matrix()),
            "cam_t_m2c": (m2c.translation * 1000.0).to_array(),
            "obj_id": obj_id,
        }));
        let amodal = unoccluded_mask(&world, n, &camera)?;
        let visib = labels.map(|&l| u8::from(l == o.id));
        let count = |m: &Raster<u8>| m.data.iter().filter(|&&v| v != 0).count();
        let valid = amodal.data.iter().zip(&codes.data).filter(|&(&a, &c)| a != 0 && c != 0).count();
        let (all, visible) = (count(&amodal), count(&visib));
        info.push(json!({
            "bbox_obj": bbox(&amodal),
            "bbox_visib": bbox(&visib),
            "px_count_all": all,
            "px_count_valid": valid,
            "px_count_visib": visible,
            "visib_fract": if all > 0 { visible as f64 / all as f64 } else { 0.0 },
        }));
        let to_255 = |m: &Raster<u8>| m.map(|&v| if v != 0 { 255 } else { 0 });
        write_gray8(scene_dir.join("mask").join(format!("{j:06}_{n:06}.png")), &to_255(&amodal))?;
        write_gray8(scene_dir.join("mask_visib").join(format!("{j:06}_{n:06}.png")), &to_255(&visib))?;
        let mesh = model_mm(&inst.render_mesh, inst.scale);
        write_atomic(out.join("models").join(format!("obj_{obj_id:06}.ply")), &ply_bytes(&mesh))?;
        let what = json!({"scene": dir.file_name().map(|f| f.to_string_lossy().into_owned()),
            "label": o.id, "name": o.name, "scale": o.scale});
        models.push((obj_id, what, model_info(&mesh)));
    }
    Ok((Image { camera: image_cam, gt, info }, models))
}
