//! Looks inside a model's mask head on a dataset: for one most-interior click per
//! graspable instance, the mean mask probability inside and outside the true mask, and the
//! IoU at thresholds 0.3, 0.5 and 0.8. Tells an under-confident head (good ranking, nothing
//! above 0.8) from one that has not learned the clicked object.
//!
//! `cargo run --release --example model_probe -- MODEL.safetensors DATASET [SCENES] [PICTURES_DIR]`
//!
//! With `PICTURES_DIR`, each click also gets `click_K.png`: depth colours with the true
//! mask's pixels tinted, the click in white, and the mask probability beside it.

use pileseg::data::folder::scene_dirs;
use pileseg::data::read_scene;
use pileseg::model::{iou, FcnDol, Segmenter, TrainScene};
use pileseg::Raster;

fn main() -> pileseg::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: model_probe MODEL DATASET [SCENES]");
        std::process::exit(2);
    }
    let model = FcnDol::load(std::path::Path::new(&args[1]))?;
    let max: usize = args.get(3).map_or(Ok(5), |s| s.parse()).unwrap_or(5);
    let dirs = scene_dirs(std::path::Path::new(&args[2]))?;
    let pictures = args.get(4).map(std::path::PathBuf::from);
    if let Some(dir) = &pictures {
        std::fs::create_dir_all(dir).map_err(|e| pileseg::Error::io(dir, e))?;
    }
    let mut seg = Segmenter::new(model);
    let thresholds = [0.3f32, 0.5, 0.8];
    let (mut inside, mut outside, mut ious, mut n) = (0.0, 0.0, [0.0; 3], 0usize);
    for dir in dirs.iter().take(max) {
        let scene = TrainScene::at_input_size(&read_scene(dir)?);
        for (id, click) in scene.interior_clicks() {
            seg.run(&scene.depth, click)?;
            let p = seg.mask_probability().clone();
            let gt = scene.mask(id);
            let (mut si, mut ni, mut so, mut no) = (0.0, 0, 0.0, 0);
            for (&v, &g) in p.data.iter().zip(&gt.data) {
                if g != 0 {
                    si += v as f64;
                    ni += 1;
                } else {
                    so += v as f64;
                    no += 1;
                }
            }
            inside += si / ni.max(1) as f64;
            outside += so / no.max(1) as f64;
            let mut mask = Raster::filled(0, 0, 0u8);
            for (k, &t) in thresholds.iter().enumerate() {
                seg.cut(t, &mut mask);
                ious[k] += iou(&mask, &gt);
            }
            if let Some(dir) = &pictures {
                let colours = pileseg::colour::depth_colours(&scene.depth);
                let (w, h) = (p.width, p.height);
                let mut pic = Raster { width: 2 * w, height: h, data: vec![[0u8; 3]; 2 * w * h] };
                for y in 0..h {
                    for x in 0..w {
                        let i = y * w + x;
                        let c = colours.data[i];
                        let tinted = if gt.data[i] != 0 { [c[0] / 2 + 127, c[1] / 2, c[2] / 2] } else { c };
                        pic.data[y * 2 * w + x] = if (x, y) == click { [255; 3] } else { tinted };
                        let v = (p.data[i] * 255.0) as u8;
                        pic.data[y * 2 * w + w + x] =
                            if gt.data[i] != 0 { [v, v, v.saturating_add(60)] } else { [v; 3] };
                    }
                }
                pileseg::io::write_rgb8(dir.join(format!("click_{n}.png")), &pic)?;
            }
            n += 1;
        }
    }
    let n = n.max(1) as f64;
    println!(
        "{} clicks: mean p inside {:.3}, outside {:.4}; IoU at 0.3 {:.3}, 0.5 {:.3}, 0.8 {:.3}",
        n,
        inside / n,
        outside / n,
        ious[0] / n,
        ious[1] / n,
        ious[2] / n
    );
    Ok(())
}
