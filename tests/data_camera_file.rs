//! Camera files and sensor depth frames: every accepted camera layout parses to the
//! intrinsics it spells out, ours round-trips, bad files give one-line errors naming the
//! file and the field; depth PNGs in different units give the same metres, non-16-bit-gray
//! PNGs are refused unless lossy input is allowed, and the depth scale is resolved by the
//! documented rule.

use pileseg::data::camera_file::{BOP_SCENE_CAMERA_JSON, CAMERA_JSON};
use pileseg::data::{
    read_depth_m, resolve_depth_scale, CameraFile, CameraQuery, SceneKind, SceneMeta, DEFAULT_DEPTH_SCALE_MM,
};
use pileseg::io::write_gray16;
use pileseg::stereo::pfm::write_pfm;
use pileseg::stereo::{Intrinsics, StereoRig};
use pileseg::Raster;
use std::path::{Path, PathBuf};

/// A fresh, empty folder unique to this test process and `name`.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pileseg-camera-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

/// A PNG of any colour type and bit depth, through the reference `png` encoder.
fn write_png(path: &Path, (w, h): (u32, u32), colour: png::ColorType, depth: png::BitDepth, data: &[u8]) {
    write_png_with(path, (w, h), colour, depth, None, data);
}

fn write_png_with(
    path: &Path,
    (w, h): (u32, u32),
    colour: png::ColorType,
    depth: png::BitDepth,
    palette: Option<Vec<u8>>,
    data: &[u8],
) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut enc = png::Encoder::new(file, w, h);
    enc.set_color(colour);
    enc.set_depth(depth);
    if let Some(p) = palette {
        enc.set_palette(p);
    }
    enc.write_header().unwrap().write_image_data(data).unwrap();
}

fn assert_one_line_naming(msg: &str, file: &str, field: &str) {
    assert!(!msg.contains('\n'), "not one line: {msg}");
    assert!(msg.contains(file), "does not name {file}: {msg}");
    assert!(msg.contains(&format!("`{field}`")), "does not name `{field}`: {msg}");
}

#[test]
fn our_camera_file_round_trips_exactly() {
    let dir = temp_dir("ours");
    let k = Intrinsics {
        fx: 615.123456789,
        fy: 614.987654321,
        cx: 318.25,
        cy: 242.0625,
        width: 640,
        height: 480,
    };
    for scale in [None, Some(0.1), Some(1.0 / 3.0)] {
        let cam = CameraFile { intrinsics: k, depth_scale_mm: scale };
        let path = dir.join(CAMERA_JSON);
        cam.write(&path).unwrap();
        assert_eq!(CameraFile::read(&path).unwrap(), cam);
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text.contains("depth_scale_mm"), scale.is_some(), "{text}");
    }
    // A hand-written file with integer numbers.
    let path = dir.join("hand.json");
    write(&path, r#"{"width": 1280, "height": 720, "fx": 910, "fy": 910, "cx": 640, "cy": 360}"#);
    let cam = CameraFile::read(&path).unwrap();
    assert_eq!(
        cam.intrinsics,
        Intrinsics { fx: 910.0, fy: 910.0, cx: 640.0, cy: 360.0, width: 1280, height: 720 }
    );
    // Writing what could not be read back is refused.
    let bad = CameraFile { intrinsics: Intrinsics { fx: -1.0, ..k }, depth_scale_mm: None };
    let msg = bad.write(dir.join("bad.json")).unwrap_err().to_string();
    assert_one_line_naming(&msg, "bad.json", "fx");
    assert!(!dir.join("bad.json").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_scene_folders_scene_json_gives_its_camera_and_depth_scale() {
    let dir = temp_dir("scene");
    let rig = StereoRig::default();
    let meta = SceneMeta {
        intrinsics: rig.intrinsics,
        baseline_m: rig.baseline_m,
        projector: rig.projector,
        depth_scale_mm: 0.1,
        seed: 7,
        kind: SceneKind::Mono,
        camera_pose: rig.pose.into(),
        objects: vec![],
        setup: None,
    };
    let path = dir.join("scene.json");
    write(&path, &serde_json::to_string_pretty(&meta).unwrap());
    let cam = CameraFile::read(&path).unwrap();
    assert_eq!(cam.intrinsics, rig.intrinsics);
    assert_eq!(cam.depth_scale_mm, Some(0.1));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bop_camera_and_scene_camera_files_parse() {
    let dir = temp_dir("bop");
    // A dataset-level camera.json as BOP ships it (keys sorted, extra keys allowed).
    let path = dir.join("camera.json");
    write(
        &path,
        r#"{"cx": 325.2611, "cy": 242.04899, "depth_scale": 0.1, "fx": 572.4114, "fy": 573.57043,
            "height": 480, "width": 640, "note": "ignored"}"#,
    );
    let cam = CameraFile::read(&path).unwrap();
    let lm = Intrinsics { fx: 572.4114, fy: 573.57043, cx: 325.2611, cy: 242.04899, width: 640, height: 480 };
    assert_eq!(cam, CameraFile { intrinsics: lm, depth_scale_mm: Some(0.1) });

    // Per-image scene_camera.json: cam_K row-major, extra keys per image.
    let path = dir.join(BOP_SCENE_CAMERA_JSON);
    let entry = |f: f64, s: f64| {
        format!(
            r#"{{"cam_K": [{f}, 0.0, 320.5, 0.0, {}, 240.25, 0.0, 0.0, 1.0], "cam_R_w2c": [1, 0, 0, 0, 1, 0, 0, 0, 1],
                "cam_t_w2c": [0, 0, 0], "depth_scale": {s}}}"#,
            f + 1.0
        )
    };
    write(
        &path,
        &format!(
            r#"{{"0": {}, "1": {}, "12": {}}}"#,
            entry(1075.6, 0.1),
            entry(1076.0, 0.1),
            entry(1080.0, 1.0)
        ),
    );
    let at = |id: Option<u64>| {
        CameraFile::read_with(&path, &CameraQuery { image_id: id, image_size: Some((720, 540)) }).unwrap()
    };
    let first = at(None);
    assert_eq!(first, at(Some(0)));
    assert_eq!(
        first.intrinsics,
        Intrinsics { fx: 1075.6, fy: 1076.6, cx: 320.5, cy: 240.25, width: 720, height: 540 }
    );
    let twelve = at(Some(12));
    assert_eq!(
        (twelve.intrinsics.fx, twelve.intrinsics.fy, twelve.depth_scale_mm),
        (1080.0, 1081.0, Some(1.0))
    );
    // Without the image size the file cannot give intrinsics.
    let msg = CameraFile::read(&path).unwrap_err().to_string();
    assert!(msg.contains(BOP_SCENE_CAMERA_JSON) && msg.contains("image size"), "{msg}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_camera_files_give_one_line_errors_naming_file_and_field() {
    let dir = temp_dir("bad");
    let ok = r#"{"fx": 600, "fy": 600, "cx": 320, "cy": 240, "width": 640, "height": 480"#;
    let cases = [
        (
            "missing.json",
            r#"{"fx": 600, "fy": 600, "cx": 320, "width": 640, "height": 480}"#.to_string(),
            "cy",
        ),
        ("negative.json", format!("{}}}", ok.replace(r#""fy": 600"#, r#""fy": -600"#)), "fy"),
        ("type.json", format!("{}}}", ok.replace(r#""width": 640"#, r#""width": "640""#)), "width"),
        ("scale.json", format!(r#"{ok}, "depth_scale_mm": 0}}"#), "depth_scale_mm"),
        ("bop_scale.json", format!(r#"{ok}, "depth_scale": -0.1}}"#), "depth_scale"),
        ("typo.json", format!(r#"{ok}, "depth_scale_m": 0.1}}"#), "depth_scale_m"),
        ("far.json", format!("{}}}", ok.replace(r#""cx": 320"#, r#""cx": 3200"#)), "cx"),
        (
            "scene.json",
            r#"{"intrinsics": {"fx": 600, "fy": "x", "cx": 1, "cy": 1, "width": 4, "height": 4}}"#
                .to_string(),
            "intrinsics.fy",
        ),
        (
            "scene_camera.json",
            r#"{"3": {"cam_K": [600, 0, 320, 0, null, 240, 0, 0, 1]}}"#.to_string(),
            "3.cam_K",
        ),
    ];
    let query = CameraQuery { image_id: None, image_size: Some((640, 480)) };
    for (name, text, field) in &cases {
        let path = dir.join(name);
        write(&path, text);
        let msg = CameraFile::read_with(&path, &query).unwrap_err().to_string();
        assert_one_line_naming(&msg, name, field);
    }
    // Truncated JSON: the file and the line.
    let path = dir.join("truncated.json");
    write(&path, "{\n  \"fx\": 600,\n  \"fy\": 600,\n  \"cx\"");
    let msg = CameraFile::read(&path).unwrap_err().to_string();
    assert!(
        msg.contains("truncated.json:4:") && msg.contains("not valid JSON") && !msg.contains('\n'),
        "{msg}"
    );
    let msg = CameraFile::read(dir.join("absent.json")).unwrap_err().to_string();
    assert!(msg.contains("absent.json"), "{msg}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn next_to_prefers_camera_json_then_scene_json_then_bop_layout() {
    let dir = temp_dir("next");
    let depth = dir.join("frame.png");
    assert!(CameraFile::next_to(&depth).unwrap().is_none());
    let scene = CameraFile { intrinsics: Intrinsics::centred(64, 48, 50.0), depth_scale_mm: Some(0.1) };
    write(
        &dir.join("scene.json"),
        &format!(
            r#"{{"intrinsics": {}, "depth_scale_mm": 0.1, "seed": 3}}"#,
            serde_json::to_string(&scene.intrinsics).unwrap()
        ),
    );
    let (path, found) = CameraFile::next_to(&depth).unwrap().unwrap();
    assert_eq!((path.file_name().unwrap().to_str().unwrap(), found), ("scene.json", scene));
    let ours = CameraFile { intrinsics: Intrinsics::centred(64, 48, 55.0), depth_scale_mm: None };
    ours.write(dir.join(CAMERA_JSON)).unwrap();
    let (path, found) = CameraFile::next_to(&depth).unwrap().unwrap();
    assert_eq!((path, found), (dir.join(CAMERA_JSON), ours));
    // A camera file that is there but bad is an error, not "no camera".
    write(&dir.join(CAMERA_JSON), r#"{"fx": 1}"#);
    assert!(CameraFile::next_to(&depth).is_err());

    // BOP: <scene>/depth/000012.png with <scene>/scene_camera.json; the size is the PNG's.
    let bop = dir.join("000001");
    let depth = bop.join("depth/000012.png");
    write_gray16(&depth, &Raster::filled(40, 30, 1000u16)).unwrap();
    write(
        &bop.join(BOP_SCENE_CAMERA_JSON),
        r#"{"0": {"cam_K": [30, 0, 19.5, 0, 31, 14.5, 0, 0, 1], "depth_scale": 1.0},
            "12": {"cam_K": [32, 0, 20, 0, 33, 15, 0, 0, 1], "depth_scale": 0.1}}"#,
    );
    let (path, found) = CameraFile::next_to(&depth).unwrap().unwrap();
    assert_eq!(path, bop.join(BOP_SCENE_CAMERA_JSON));
    let k = Intrinsics { fx: 32.0, fy: 33.0, cx: 20.0, cy: 15.0, width: 40, height: 30 };
    assert_eq!(found, CameraFile { intrinsics: k, depth_scale_mm: Some(0.1) });
    found.check_matches(40, 30).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn depth_in_millimetres_and_tenths_gives_the_same_metres_and_zero_is_invalid() {
    let dir = temp_dir("depth");
    let (w, h) = (13, 7);
    // Millimetres 300..=~1500, with a hole every 5th pixel.
    let mm: Vec<u16> = (0..w * h).map(|i| if i % 5 == 0 { 0 } else { 300 + 13 * i as u16 }).collect();
    write_gray16(dir.join("mm.png"), &Raster::from_vec(w, h, mm.clone()).unwrap()).unwrap();
    let tenths: Vec<u16> = mm.iter().map(|&v| v * 10).collect();
    write_gray16(dir.join("tenths.png"), &Raster::from_vec(w, h, tenths).unwrap()).unwrap();
    let a = read_depth_m(dir.join("mm.png"), 1.0, false).unwrap();
    let b = read_depth_m(dir.join("tenths.png"), 0.1, false).unwrap();
    assert_eq!(a.size(), (w, h));
    for (i, (&x, &y)) in a.data.iter().zip(&b.data).enumerate() {
        if mm[i] == 0 {
            assert!(x == f32::INFINITY && y == f32::INFINITY, "pixel {i}: {x} {y}");
        } else {
            let want = f64::from(mm[i]) / 1000.0;
            assert!((f64::from(x) - want).abs() < 1e-6 && (f64::from(y) - want).abs() < 1e-6, "{i}: {x} {y}");
        }
    }
    // Beyond 100 m, or a bad scale: errors naming the flag.
    let msg = read_depth_m(dir.join("mm.png"), 100.0, false).unwrap_err().to_string();
    assert!(
        msg.contains("mm.png") && msg.contains("beyond 100 m") && msg.contains("--depth-scale-mm"),
        "{msg}"
    );
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let msg = read_depth_m(dir.join("mm.png"), bad, false).unwrap_err().to_string();
        assert!(msg.contains("--depth-scale-mm"), "{msg}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn colour_palette_and_8_bit_pngs_are_refused_unless_lossy() {
    use png::{BitDepth, ColorType};
    let dir = temp_dir("lossy");
    // 2x1 images whose pixels are gray 100 and 0: luma 100 → 0.1 m at 1 mm per unit.
    let files = [
        ("gray8.png", ColorType::Grayscale, BitDepth::Eight, vec![100, 0], None, "8-bit grayscale PNG"),
        ("rgb8.png", ColorType::Rgb, BitDepth::Eight, vec![100, 100, 100, 0, 0, 0], None, "8-bit RGB PNG"),
        (
            "rgba8.png",
            ColorType::Rgba,
            BitDepth::Eight,
            vec![100, 100, 100, 255, 0, 0, 0, 255],
            None,
            "8-bit RGBA PNG",
        ),
        (
            "rgb16.png",
            ColorType::Rgb,
            BitDepth::Sixteen,
            [0u8, 100].repeat(3).into_iter().chain([0; 6]).collect(),
            None,
            "16-bit RGB PNG",
        ),
        (
            "palette.png",
            ColorType::Indexed,
            BitDepth::Eight,
            vec![1, 0],
            Some(vec![0, 0, 0, 100, 100, 100]),
            "palette PNG",
        ),
    ];
    for (name, colour, depth, data, palette, found) in files {
        let path = dir.join(name);
        write_png_with(&path, (2, 1), colour, depth, palette, &data);
        let msg = read_depth_m(&path, 1.0, false).unwrap_err().to_string();
        assert!(msg.contains(name) && msg.contains(found) && msg.contains("16-bit grayscale"), "{msg}");
        assert!(msg.contains("allow_lossy"), "{msg}");
        let lossy = read_depth_m(&path, 1.0, true).unwrap();
        assert_eq!(lossy.data, vec![0.1, f32::INFINITY], "{name}");
    }
    // 16-bit grayscale through the reference encoder (big-endian samples) reads as-is.
    let path = dir.join("gray16.png");
    write_png(&path, (2, 1), ColorType::Grayscale, BitDepth::Sixteen, &[0x03, 0xe8, 0x27, 0x10]);
    assert_eq!(read_depth_m(&path, 1.0, false).unwrap().data, vec![1.0, 10.0]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pfm_depth_is_metres() {
    let dir = temp_dir("pfm");
    let path = dir.join("depth.pfm");
    write_pfm(&path, &Raster::from_vec(4, 1, vec![0.75f32, 0.0, f32::NAN, -2.0]).unwrap()).unwrap();
    let d = read_depth_m(&path, 0.1, false).unwrap();
    assert_eq!(d.data, vec![0.75, f32::INFINITY, f32::INFINITY, f32::INFINITY]);
    write_pfm(&path, &Raster::from_vec(2, 1, vec![1.0f32, 250.0]).unwrap()).unwrap();
    let msg = read_depth_m(&path, 1.0, false).unwrap_err().to_string();
    assert!(msg.contains("pixel (1, 0)") && msg.contains("metres"), "{msg}");
    let disparity = dir.join("disparity.pfm");
    write_pfm(&disparity, &Raster::filled(2, 1, 40.0f32)).unwrap();
    assert!(read_depth_m(&disparity, 1.0, false).unwrap_err().to_string().contains("disparity"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn depth_scale_flag_beats_the_camera_file_which_beats_the_default() {
    let k = Intrinsics::centred(8, 6, 10.0);
    let scene = CameraFile { intrinsics: k, depth_scale_mm: Some(0.1) };
    let plain = CameraFile { intrinsics: k, depth_scale_mm: None };
    assert_eq!(resolve_depth_scale(Some(1.0), Some(&scene)), (1.0, "--depth-scale-mm"));
    assert_eq!(resolve_depth_scale(Some(0.25), None), (0.25, "--depth-scale-mm"));
    assert_eq!(resolve_depth_scale(None, Some(&scene)), (0.1, "the camera file"));
    let (s, from) = resolve_depth_scale(None, Some(&plain));
    assert_eq!(s, DEFAULT_DEPTH_SCALE_MM);
    assert_eq!(s, 1.0);
    assert!(from.contains("default"));
    assert_eq!(resolve_depth_scale(None, None).0, 1.0);
}
