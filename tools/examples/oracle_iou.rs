//! The IoU ceiling of a working resolution: every graspable instance's true mask is
//! resampled to `W×H` exactly as training targets are (nearest neighbour), brought back to
//! the input size (bilinear), and cut at each threshold. The mean IoU against the true mask
//! is what a *perfect* network at that size would score. Cut at 0.5 this is exactly what
//! [`pileseg::model::Segmenter`] does with a perfect 0/1 map (it binarizes at the working
//! resolution, then resamples and cuts at ½); cut at 0.8 it is what cutting the resampled
//! probability would do.
//!
//! `cargo run --release --example oracle_iou -- DATASET W H [THRESHOLD...]`
//!
//! On the held-out multi-object set: 160×120 gives 0.924 at 0.5 and 0.884 at 0.8 (below
//! the 0.89 target, the reason for the Segmenter's order); the shipped 160×128 gives 0.936
//! and 0.889; 320×256 gives 1.000 and 0.974 (`docs/research-log.md`).

use pileseg::data::folder::scene_dirs;
use pileseg::data::read_scene;
use pileseg::model::encode::{resize_bilinear, resize_nearest};
use pileseg::model::{iou, TrainScene};
use pileseg::Raster;

fn main() -> pileseg::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let parse = |s: &String| s.parse::<f64>().ok();
    let (Some(w), Some(h)) = (args.get(2).and_then(parse), args.get(3).and_then(parse)) else {
        eprintln!("usage: oracle_iou DATASET W H [THRESHOLD...]");
        std::process::exit(2);
    };
    let (w, h) = (w as usize, h as usize);
    let mut thresholds: Vec<f32> = args[4..].iter().filter_map(parse).map(|t| t as f32).collect();
    if thresholds.is_empty() {
        thresholds = vec![0.5, 0.8];
    }
    let dirs = scene_dirs(std::path::Path::new(&args[1]))?;
    let mut sums = vec![0.0f64; thresholds.len()];
    let mut worst = vec![1.0f64; thresholds.len()];
    let mut n = 0usize;
    let mut small = Vec::new();
    for dir in &dirs {
        let scene = TrainScene::at_input_size(&read_scene(dir)?);
        for &id in &scene.graspable {
            let gt = scene.mask(id);
            resize_nearest(&gt, w, h, &mut small);
            let plane: Vec<f32> = small.iter().map(|&v| f32::from(v)).collect();
            let mut back = Raster { width: gt.width, height: gt.height, data: vec![0.0f32; gt.data.len()] };
            resize_bilinear(&plane, (w, h), &mut back);
            for (k, &t) in thresholds.iter().enumerate() {
                let v = iou(&back.map(|&p| u8::from(p >= t)), &gt);
                sums[k] += v;
                worst[k] = worst[k].min(v);
            }
            n += 1;
        }
    }
    println!("{} instances in {} scenes, working size {w}x{h}", n, dirs.len());
    for (k, t) in thresholds.iter().enumerate() {
        println!("threshold {t}: mean IoU {:.4}, worst {:.3}", sums[k] / n.max(1) as f64, worst[k]);
    }
    Ok(())
}
