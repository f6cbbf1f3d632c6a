//! Looks inside a model's mask head on a dataset: for one most-interior click per
//! graspable instance, the mean mask probability inside and outside the true mask, and the
//! IoU at thresholds 0.3, 0.5 and 0.8. Tells an under-confident head (good ranking, nothing
//! above 0.8) from one that has not learned the clicked object.
//!
//! `cargo run --release --example model_probe -- MODEL.safetensors DATASET [SCENES]`

use pileseg::data::read_scene;
use pileseg::model::{iou, FcnDol, Segmenter, TrainScene};

fn main() -> pileseg::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 3 {
        eprintln!("usage: model_probe MODEL DATASET [SCENES]");
        std::process::exit(2);
    }
    let model = FcnDol::load(std::path::Path::new(&args[1]))?;
    let max: usize = args.get(3).map_or(Ok(5), |s| s.parse()).unwrap_or(5);
    let mut dirs: Vec<_> = std::fs::read_dir(&args[2])
        .map_err(|e| pileseg::Error::io(&args[2], e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("scene.json").exists())
        .collect();
    dirs.sort();
    let mut seg = Segmenter::new(model);
    let thresholds = [0.3f32, 0.5, 0.8];
    let (mut inside, mut outside, mut ious, mut n) = (0.0, 0.0, [0.0; 3], 0usize);
    for dir in dirs.iter().take(max) {
        let scene = TrainScene::at_input_size(&read_scene(dir)?);
        for (id, click) in scene.interior_clicks() {
            seg.run(&scene.depth, click)?;
            let p = seg.mask_probability();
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
            for (k, &t) in thresholds.iter().enumerate() {
                ious[k] += iou(&p.map(|&v| u8::from(v >= t)), &gt);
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
