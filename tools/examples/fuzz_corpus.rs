//! Writes the seed corpora of the fuzz targets (`fuzz/`): a few small valid inputs per
//! target, made with the library's own writers, as `DIR/TARGET/NAME`:
//! `cargo run --release --example fuzz_corpus -- fuzz/corpus`.
//!
//! The same arguments give the same bytes. Every file stays well under 100 KB.

use pileseg::data::{CameraFile, DatasetSettings, GeneratorConfig, SceneGenerator, Setup};
use pileseg::geom::{cuboid, format_obj, TriMesh, Vec3};
use pileseg::io::{encode_gray16, encode_gray8, encode_rgb8};
use pileseg::model::{save_checkpoint, ClickEncoding, FcnDol, FcnDolConfig, TrainOptions, TrainState};
use pileseg::nn::optim::{Adam, AdamConfig};
use pileseg::stereo::pfm::encode_pfm;
use pileseg::{Error, Raster, Result};
use std::path::{Path, PathBuf};

fn write(dir: &Path, target: &str, name: &str, bytes: &[u8]) -> Result<()> {
    let folder = dir.join(target);
    std::fs::create_dir_all(&folder).map_err(|e| Error::io(&folder, e))?;
    let path = folder.join(name);
    std::fs::write(&path, bytes).map_err(|e| Error::io(&path, e))
}

/// Binary STL bytes of `mesh`.
fn binary_stl(mesh: &TriMesh) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for t in &mesh.triangles {
        b.extend_from_slice(&[0u8; 12]);
        for &i in t {
            for c in mesh.vertices[i as usize].to_array() {
                b.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        b.extend_from_slice(&[0, 0]);
    }
    b
}

/// ASCII STL text of `mesh`.
fn ascii_stl(mesh: &TriMesh) -> String {
    let mut s = String::from("solid box\n");
    for t in &mesh.triangles {
        s.push_str(" facet normal 0 0 0\n  outer loop\n");
        for &i in t {
            let [x, y, z] = mesh.vertices[i as usize].to_array();
            s.push_str(&format!("   vertex {x} {y} {z}\n"));
        }
        s.push_str("  endloop\n endfacet\n");
    }
    s + "endsolid box\n"
}

/// PLY bytes of `mesh`: ASCII, or binary in either byte order, with an extra property
/// and an extra element for the parser to skip.
fn ply(mesh: &TriMesh, format: &str) -> Vec<u8> {
    let header = format!(
        "ply\nformat {format} 1.0\ncomment fuzz seed\nelement vertex {}\nproperty float x\nproperty float y\n\
         property float z\nproperty uchar red\nelement face {}\nproperty list uchar int vertex_indices\n\
         element extra 1\nproperty list uchar float stuff\nend_header\n",
        mesh.vertices.len(),
        mesh.triangles.len()
    );
    let mut b = header.into_bytes();
    let little = format == "binary_little_endian";
    let f = |v: f32| if little { v.to_le_bytes() } else { v.to_be_bytes() };
    let i = |v: u32| if little { v.to_le_bytes() } else { v.to_be_bytes() };
    if format == "ascii" {
        for v in &mesh.vertices {
            // Each coordinate as the f32 the binary files hold, so all three read the same.
            let [x, y, z] = v.to_array().map(|c| f64::from(c as f32));
            b.extend(format!("{x} {y} {z} 7\n").bytes());
        }
        for t in &mesh.triangles {
            b.extend(format!("3 {} {} {}\n", t[0], t[1], t[2]).bytes());
        }
        b.extend(b"2 0.5 0.25\n");
        return b;
    }
    for v in &mesh.vertices {
        v.to_array().iter().for_each(|&c| b.extend_from_slice(&f(c as f32)));
        b.push(7);
    }
    for t in &mesh.triangles {
        b.push(3);
        t.iter().for_each(|&k| b.extend_from_slice(&i(k)));
    }
    b.push(2);
    b.extend_from_slice(&f(0.5));
    b.extend_from_slice(&f(0.25));
    b
}

fn meshes(dir: &Path) -> Result<()> {
    let box_mesh = cuboid(Vec3::new(0.05, 0.03, 0.02))?;
    let moved = TriMesh::new(
        box_mesh.vertices.iter().map(|&v| v + Vec3::splat(0.1)).collect(),
        box_mesh.triangles.clone(),
    );
    write(dir, "obj", "box.obj", format_obj(&[("box", &box_mesh)]).as_bytes())?;
    write(dir, "obj", "two_parts.obj", format_obj(&[("a", &box_mesh), ("part b", &moved)]).as_bytes())?;
    let quads = "# quads, texture and normal indices, negative indices, a continued line\n\
                 v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\no first\n\
                 f 1/1/1 2/1/1 3//1 4\nv 0 0 1\ng second part\nf -5 -4 \\\n -1\n";
    write(dir, "obj", "quads.obj", quads.as_bytes())?;
    write(dir, "stl", "box_binary.stl", &binary_stl(&box_mesh))?;
    write(dir, "stl", "box_ascii.stl", ascii_stl(&box_mesh).as_bytes())?;
    for (name, format) in
        [("ascii", "ascii"), ("little", "binary_little_endian"), ("big", "binary_big_endian")]
    {
        write(dir, "ply", &format!("box_{name}.ply"), &ply(&box_mesh, format))?;
    }
    Ok(())
}

/// The smallest network: two levels of two channels, no block, 4×4 working pixels.
fn micro(click: ClickEncoding, fine: usize) -> FcnDolConfig {
    let side = if fine > 0 { 8 } else { 4 };
    FcnDolConfig {
        widths: vec![2, 2],
        blocks: 0,
        groups: 1,
        click,
        fine,
        width: side,
        height: side,
        pixel_mm: 0.0,
    }
}

fn models(dir: &Path) -> Result<()> {
    let tmp = std::env::temp_dir().join(format!("pileseg-fuzz-corpus-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))?;
    let configs = [
        ("disk", micro(ClickEncoding::Disk, 0)),
        ("clicks_fine", FcnDolConfig { pixel_mm: 2.4, ..micro(ClickEncoding::Clicks, 2) }),
        ("translated", micro(ClickEncoding::Translated, 0)),
    ];
    for (name, config) in &configs {
        let model = FcnDol::new(config, 1)?;
        let path = tmp.join(format!("{name}.safetensors"));
        model.save(&path)?;
        let bytes = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
        write(dir, "weights", &format!("{name}.safetensors"), &bytes)?;
    }
    let model = FcnDol::new(&configs[0].1, 2)?;
    let steps = 3;
    let moments: Vec<Option<Vec<f32>>> =
        model.store.iter().map(|(_, _, t)| Some(vec![0.001; t.len()])).collect();
    let mut opt = Adam::new(AdamConfig::adam(1e-3));
    opt.set_state(moments.clone(), moments, vec![steps; model.store.len()]);
    let state = TrainState {
        options: TrainOptions { epochs: 2, ..TrainOptions::default() },
        epoch: 0,
        batch: 3,
        step: 3,
        epoch_loss: (2.5, 12),
        history: Vec::new(),
        adam_steps: Vec::new(),
    };
    let path = tmp.join("run.ckpt.safetensors");
    save_checkpoint(&path, &model, &opt, &state)?;
    let bytes = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
    write(dir, "checkpoint", "run.ckpt.safetensors", &bytes)?;
    let fresh = Adam::new(AdamConfig::adam(1e-3));
    let start = TrainState { batch: 0, step: 0, epoch_loss: (0.0, 0), ..state };
    save_checkpoint(&path, &model, &fresh, &start)?;
    let bytes = std::fs::read(&path).map_err(|e| Error::io(&path, e))?;
    write(dir, "checkpoint", "start.ckpt.safetensors", &bytes)?;
    std::fs::remove_dir_all(&tmp).map_err(|e| Error::io(&tmp, e))
}

fn scenes(dir: &Path) -> Result<()> {
    let config = GeneratorConfig { width: 64, height: 48, objects: [3, 3], ..GeneratorConfig::default() };
    let generator = SceneGenerator::new(&config)?;
    let (scene, _) = generator.generate(7)?;
    write(dir, "scene_json", "scene.json", json(&scene.meta).as_bytes())?;
    let settings = DatasetSettings::new(&generator, 7, 2);
    write(dir, "dataset_json", "dataset.json", json(&settings).as_bytes())?;
    write(dir, "depth_png", "depth16.png", &encode_gray16(&scene.depth)?)?;
    write(dir, "depth_png", "ir8.png", &encode_gray8(&scene.left)?)?;
    let rgb = scene.left.map(|&v| [v, v / 2, 255 - v]);
    write(dir, "depth_png", "rgb8.png", &encode_rgb8(&rgb)?)?;
    write(dir, "pfm", "disparity.pfm", &encode_pfm(&scene.disparity))?;
    let small = Raster::from_vec(3, 2, vec![1.0, f32::INFINITY, 0.5, -2.0, 0.0, 1e-3])?;
    write(dir, "pfm", "small.pfm", &encode_pfm(&small))?;
    let camera = CameraFile { intrinsics: scene.meta.intrinsics, depth_scale_mm: Some(0.1) };
    write(dir, "camera_json", "camera.json", camera.to_json().as_bytes())?;
    write(dir, "camera_json", "scene.json", json(&scene.meta).as_bytes())?;
    let bop = r#"{"cx": 320.5, "cy": 240.5, "depth_scale": 0.1, "fx": 572.4, "fy": 573.6, "height": 480, "width": 640}"#;
    write(dir, "camera_json", "bop_camera.json", bop.as_bytes())?;
    let bop_scene = r#"{"0": {"cam_K": [572.4, 0, 325.3, 0, 573.6, 242.0, 0, 0, 1], "depth_scale": 0.1},
        "3": {"cam_K": [500, 0, 320, 0, 500, 240, 0, 0, 1], "depth_scale": 1.0}}"#;
    write(dir, "camera_json", "bop_scene_camera.json", bop_scene.as_bytes())?;
    let setup = Setup::default();
    write(dir, "setup", "default.json", setup.to_json_pretty().as_bytes())?;
    let ranged = setup.with_range("camera_height_m", 0.9, 1.4)?.with(
        &serde_json::json!({"bin_inner_m": [[0.3, 0.8], 0.4], "render": {"read_noise_dn": [0.5, 2.0]}}),
    )?;
    write(dir, "setup", "ranges.json", ranged.to_json_pretty().as_bytes())?;
    write(dir, "setup", "partial.json", br#"{"objects": [5, 9], "width": 320, "height": 240}"#)?;
    // serve_request: the target on the first line, the JSON body after.
    let mask = Raster::filled(64, 48, 0u8);
    let b64 = base64_of(&encode_gray8(&mask)?);
    let segment = format!(
        "/api/segment?image=0&threshold=0.8\n{{\"image\": 0, \"clicks\": [{{\"x\": 10, \"y\": 12.5}}, \
         {{\"x\": 30, \"y\": 20, \"positive\": false}}], \"prev_mask_png\": \"{b64}\", \"threshold\": 0.7}}"
    );
    write(dir, "serve_request", "segment.txt", segment.as_bytes())?;
    write(
        dir,
        "serve_request",
        "escapes.txt",
        b"/api/images/0/depth%2Epng?a=b+c&d=%C3%A9\n{\"clicks\": []}",
    )?;
    Ok(())
}

/// Standard base64 (the serve feature's encoder is not a dependency of examples).
fn base64_of(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let n = chunk.iter().enumerate().fold(0u32, |n, (i, &b)| n | u32::from(b) << (16 - 8 * i));
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Pretty JSON text of `value`.
fn json<T: serde::Serialize>(value: &T) -> String {
    serde_json::to_string_pretty(value).expect("the value serialises")
}

fn main() -> Result<()> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "fuzz/corpus".into()));
    meshes(&dir)?;
    models(&dir)?;
    scenes(&dir)?;
    println!("corpora written under {}", dir.display());
    Ok(())
}
