//! Scene folders with synthetic rasters: written files read back identical and
//! validate; every kind of corruption is an error naming the folder and the file.

use pileseg::data::{edge_map, read_scene, write_scene, ObjectMeta, PoseMeta, Scene, SceneKind, SceneMeta};
use pileseg::stereo::StereoRig;
use pileseg::Raster;
use std::path::{Path, PathBuf};

fn synthetic_scene(w: usize, h: usize) -> Scene {
    let rig = StereoRig {
        intrinsics: pileseg::stereo::Intrinsics::from_hfov(w, h, 45.0).unwrap(),
        ..StereoRig::default()
    };
    let mut labels = Raster::filled(w, h, 0u16);
    for y in 10..30 {
        for x in 5..w.min(40) {
            *labels.get_mut(x, y) = if x < 20 { 1 } else { 2 };
        }
    }
    let count = |id| labels.data.iter().filter(|&&l| l == id).count() as u64;
    let object = |id: u16| ObjectMeta {
        id,
        name: "box_cube".into(),
        scale: [1.0, 1.1, 0.9],
        pose: PoseMeta { position: [0.01 * f64::from(id), 0.0, 0.03], quaternion: [1.0, 0.0, 0.0, 0.0] },
        visible_px: count(id),
        visible_fraction: 1.0,
        one_piece: true,
        graspable: true,
        albedo: 0.5,
        at_rest: true,
        inside_bin: true,
    };
    let meta = SceneMeta {
        intrinsics: rig.intrinsics,
        baseline_m: rig.baseline_m,
        projector: rig.projector,
        depth_scale_mm: 0.1,
        seed: 42,
        kind: SceneKind::Multi,
        camera_pose: rig.pose.into(),
        objects: vec![object(1), object(2)],
        setup: None,
    };
    let ramp =
        |k: usize| Raster::from_vec(w, h, (0..w * h).map(|i| ((i * k) % 251) as u8).collect()).unwrap();
    let depth =
        Raster::from_vec(w, h, (0..w * h).map(|i| if i % 7 == 0 { 0 } else { 9000 + i as u16 }).collect())
            .unwrap();
    let disparity = Raster::from_vec(
        w,
        h,
        (0..w * h).map(|i| if i % 5 == 0 { f32::INFINITY } else { i as f32 * 0.25 }).collect(),
    )
    .unwrap();
    Scene {
        meta,
        left: ramp(3),
        right: ramp(5),
        depth: depth.clone(),
        depth_gt: depth.map(|&d| d.saturating_add(3)),
        disparity,
        edges: edge_map(&labels),
        labels,
    }
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pileseg-folder-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn expect_error(dir: &Path, file: &str) {
    let msg = read_scene(dir).unwrap_err().to_string();
    assert!(msg.contains(&dir.join(file).display().to_string()), "error does not name {file}: {msg}");
}

#[test]
fn a_written_scene_reads_back_identical_and_validates() {
    let dir = temp("roundtrip").join("scene_000007");
    let scene = synthetic_scene(48, 36);
    write_scene(&dir, &scene).unwrap();
    let back = read_scene(&dir).unwrap();
    assert_eq!(back, scene);
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let expected = [
        "depth.png",
        "depth_gt.png",
        "disparity.pfm",
        "edges.png",
        "labels.png",
        "left.png",
        "right.png",
        "scene.json",
    ];
    assert_eq!(names, expected);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("scene.json")).unwrap()).unwrap();
    for key in ["intrinsics", "baseline_m", "projector", "depth_scale_mm", "seed", "objects"] {
        assert!(json.get(key).is_some(), "scene.json lacks {key}");
    }
    for key in ["id", "name", "scale", "pose", "visible_px", "visible_fraction", "graspable"] {
        assert!(json["objects"][0].get(key).is_some(), "object lacks {key}");
    }
    for key in ["fx", "fy", "cx", "cy", "width", "height"] {
        assert!(json["intrinsics"].get(key).is_some());
    }
    let edges = pileseg::io::read_gray8(dir.join("edges.png")).unwrap();
    assert!(edges.data.iter().all(|&e| e == 0 || e == 255) && edges.data.contains(&255));
    let depth_m = back.depth_m();
    assert!(depth_m.data[0].is_infinite() && (depth_m.data[1] - 0.9001).abs() < 1e-6);
    std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();
}

#[test]
fn corrupt_folders_are_reported_by_name() {
    let root = temp("corrupt");
    let scene = synthetic_scene(32, 40);
    let fresh = |name: &str| {
        let dir = root.join(name);
        write_scene(&dir, &scene).unwrap();
        dir
    };
    // A truncated PNG.
    let dir = fresh("truncated");
    let bytes = std::fs::read(dir.join("labels.png")).unwrap();
    std::fs::write(dir.join("labels.png"), &bytes[..bytes.len() / 2]).unwrap();
    expect_error(&dir, "labels.png");
    // A missing file.
    let dir = fresh("missing");
    std::fs::remove_file(dir.join("depth.png")).unwrap();
    expect_error(&dir, "depth.png");
    // Bad JSON.
    let dir = fresh("json");
    std::fs::write(dir.join("scene.json"), "{\"intrinsics\": ").unwrap();
    expect_error(&dir, "scene.json");
    // A raster of the wrong size.
    let dir = fresh("size");
    pileseg::io::write_gray8(dir.join("right.png"), &Raster::filled(31, 40, 0u8)).unwrap();
    expect_error(&dir, "right.png");
    // Labels that disagree with scene.json.
    let dir = fresh("labels");
    let mut labels = scene.labels.clone();
    labels.data[0] = 9;
    pileseg::io::write_gray16(dir.join("labels.png"), &labels).unwrap();
    expect_error(&dir, "labels.png");
    // visible_px that disagrees with labels.png.
    let dir = fresh("count");
    let mut bad = scene.clone();
    bad.meta.objects[1].visible_px += 1;
    write_scene(&dir, &bad).unwrap();
    expect_error(&dir, "labels.png");
    // Edges that do not follow the 3x3 rule.
    let dir = fresh("edges");
    pileseg::io::write_gray8(dir.join("edges.png"), &Raster::filled(32, 40, 0u8)).unwrap();
    expect_error(&dir, "edges.png");
    // A truncated PFM.
    let dir = fresh("pfm");
    let bytes = std::fs::read(dir.join("disparity.pfm")).unwrap();
    std::fs::write(dir.join("disparity.pfm"), &bytes[..bytes.len() - 4]).unwrap();
    expect_error(&dir, "disparity.pfm");
    std::fs::remove_dir_all(&root).unwrap();
}
