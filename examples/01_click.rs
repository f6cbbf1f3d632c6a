//! A tour of the API, step 1: the bin-picking loop with the shipped weights.
//!
//! Generates one pile (drop, stereo render, semi-global matching), then picks objects
//! one after another as an operator would: a positive click at the most interior pixel
//! of an object, a corrective click where the mask is most wrong (the RITM clicker of
//! `eval model --protocol noc`), and the object accepted, so that the next queries
//! exclude it.
//!
//! `cargo run --release --example 01_click [SEED]`

use pileseg::data::{GeneratorConfig, SceneGenerator, SceneKind};
use pileseg::eval::noc::{first_click, next_click};
use pileseg::model::{iou, TrainScene};
use pileseg::prelude::*;

fn main() -> Result<()> {
    let seed = std::env::args()
        .nth(1)
        .map_or(Ok(7), |s| s.parse())
        .map_err(|e| Error::invalid("seed", format!("{e}")))?;
    let config = GeneratorConfig { kind: SceneKind::Multi, objects: [12, 12], ..GeneratorConfig::default() };
    let (scene, _) = SceneGenerator::new(&config)?.generate(seed)?;
    // Depth in metres and the camera that took it (a scene also has labels to score with).
    let view = TrainScene::at_input_size(&scene);
    let mut segmenter = Segmenter::builder(FcnDol::shipped()).camera(view.intrinsics).build()?;
    let mut accepted: Mask = Raster::filled(view.depth.width, view.depth.height, 0);
    for &id in view.graspable.iter().take(5) {
        let truth = view.mask(id);
        let Some(click) = first_click(&truth, None)? else { continue };
        let mut clicks = vec![click];
        let query = Query::new(&view.depth, &clicks).with_exclude(Some(&accepted));
        let mut mask = segmenter.segment_query(&query)?.mask.clone();
        let first = iou(&mask, &truth);
        // One correction where the mask is most wrong, with the previous mask.
        if let Some(click) = next_click(&truth, &mask, None, &clicks)? {
            clicks.push(click);
            let query =
                Query::new(&view.depth, &clicks).with_prev_mask(Some(&mask)).with_exclude(Some(&accepted));
            mask = segmenter.segment_query(&query)?.mask.clone();
        }
        println!(
            "object {id:3}: IoU {first:.3} after one click, {:.3} after {}",
            iou(&mask, &truth),
            clicks.len()
        );
        // Accept it: the next objects' masks never take these pixels.
        accepted.data.iter_mut().zip(&mask.data).for_each(|(a, &m)| *a |= m);
    }
    Ok(())
}
