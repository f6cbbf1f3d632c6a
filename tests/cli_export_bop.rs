//! `pileseg export bop` on a small generated data set: the files BOP names, visible masks
//! equal to our labels inside amodal masks, models in millimetres, and poses that take a
//! model's vertices to where our scene puts the object in the camera frame.

mod cli_util;
use cli_util::{arg, pileseg, scratch};
use pileseg::data::folder::read_scene;
use pileseg::geom::{load_mesh, Transform, Vec3};
use pileseg::stereo::Camera;
use serde_json::Value;

fn json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_bop_export_holds_our_scenes_masks_models_and_poses() {
    let dir = scratch("export_bop", "small");
    let (data, bop) = (dir.join("data"), dir.join("bop"));
    let o = pileseg(&[
        "--quiet",
        "generate",
        "--out",
        arg(&data),
        "--scenes",
        "2",
        "--seed",
        "3",
        "--width",
        "128",
        "--height",
        "96",
        "--objects",
        "4",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = pileseg(&["--quiet", "export", "bop", "--data", arg(&data), "--out", arg(&bop)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let camera = json(&bop.join("camera.json"));
    assert_eq!((camera["width"].as_u64(), camera["height"].as_u64()), (Some(128), Some(96)));
    let scene_dir = bop.join("train_pbr/000000");
    let (cams, gts, infos) = (
        json(&scene_dir.join("scene_camera.json")),
        json(&scene_dir.join("scene_gt.json")),
        json(&scene_dir.join("scene_gt_info.json")),
    );
    let models_info = json(&bop.join("models/models_info.json"));
    let mut next_obj = 1;
    for j in 0..2usize {
        let ours = read_scene(&data.join(format!("scene_{j:06}"))).unwrap();
        let im = j.to_string();
        assert_eq!(cams[&im]["depth_scale"].as_f64(), Some(ours.meta.depth_scale_mm));
        let depth = std::fs::read(scene_dir.join(format!("depth/{j:06}.png"))).unwrap();
        assert!(depth == std::fs::read(data.join(format!("scene_{j:06}/depth.png"))).unwrap());
        let gt = gts[&im].as_array().unwrap();
        assert_eq!(gt.len(), ours.meta.objects.len());
        let cam = Camera { intrinsics: ours.meta.intrinsics, pose: ours.meta.camera_pose.into() };
        for (n, (g, o)) in gt.iter().zip(&ours.meta.objects).enumerate() {
            assert_eq!(g["obj_id"].as_u64(), Some(next_obj));
            let visib =
                pileseg::io::read_gray8(scene_dir.join(format!("mask_visib/{j:06}_{n:06}.png"))).unwrap();
            let amodal = pileseg::io::read_gray8(scene_dir.join(format!("mask/{j:06}_{n:06}.png"))).unwrap();
            for ((&v, &a), &l) in visib.data.iter().zip(&amodal.data).zip(&ours.labels.data) {
                assert_eq!(v != 0, l == o.id);
                assert!(v == 0 || a != 0, "a visible pixel outside the amodal mask");
            }
            let info = &infos[&im][n];
            assert_eq!(info["px_count_visib"].as_u64(), Some(o.visible_px));
            // Our visible fraction is the visible pixels over the object rendered alone.
            let all = info["px_count_all"].as_u64().unwrap();
            assert!(all == 0 || (o.visible_px as f64 / all as f64 - o.visible_fraction).abs() < 1e-9);
            // Model vertex (mm) posed by BOP's pose = our world vertex in the camera frame.
            let mesh = load_mesh(bop.join(format!("models/obj_{next_obj:06}.ply"))).unwrap().mesh;
            let r: Vec<f64> =
                g["cam_R_m2c"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            let t: Vec<f64> =
                g["cam_t_m2c"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            let pose: Transform = o.pose.into();
            for &v in mesh.vertices.iter().step_by(7) {
                let bop_c = Vec3::new(
                    r[0] * v.x + r[1] * v.y + r[2] * v.z + t[0],
                    r[3] * v.x + r[4] * v.y + r[5] * v.z + t[1],
                    r[6] * v.x + r[7] * v.y + r[8] * v.z + t[2],
                );
                let ours_c = cam.to_camera(pose.apply_point(v * 1e-3)) * 1000.0;
                assert!((bop_c - ours_c).length() < 0.05, "{bop_c:?} against {ours_c:?}");
            }
            let size_x = models_info[next_obj.to_string()]["size_x"].as_f64().unwrap();
            assert!(size_x > 5.0 && size_x < 500.0, "size_x {size_x} mm");
            next_obj += 1;
        }
    }
    // The output may not be inside the data set.
    let o = pileseg(&["export", "bop", "--data", arg(&data), "--out", arg(&data.join("bop"))]);
    assert_eq!(o.status.code(), Some(2));
}
