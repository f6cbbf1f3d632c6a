//! `pileseg demo`: generates one scene with a fixed seed, clicks the most graspable object
//! (the graspable instance whose most interior pixel is deepest inside it), segments it
//! with the shipped weights (embedded in the binary), writes PNGs and prints the IoU
//! against the exact mask and the click latency.

use super::Global;
use clap::Args;
use pileseg::data::{GeneratorConfig, SceneGenerator, SceneKind};
use pileseg::model::{iou, FcnDol, Segmenter, TrainScene};
use pileseg::Result;
use std::path::PathBuf;
use std::time::Instant;

/// The demo scene's seed (never used by the training sets, whose seeds are mixed from 1).
pub const DEMO_SEED: u64 = 2018;

/// Arguments of `pileseg demo`.
#[derive(Args)]
pub struct DemoArgs {
    /// Where the PNGs go.
    #[arg(long, default_value = "demo")]
    out: PathBuf,
}

/// Runs `pileseg demo`.
pub fn run(_global: &Global, args: DemoArgs) -> Result<()> {
    let total = Instant::now();
    let config = GeneratorConfig {
        width: 320,
        height: 240,
        kind: SceneKind::Multi,
        objects: [15, 15],
        ..GeneratorConfig::default()
    };
    let (scene, _) = SceneGenerator::new(&config)?.generate(DEMO_SEED)?;
    let generated_s = total.elapsed().as_secs_f64();
    let view = TrainScene::at_input_size(&scene);
    let dt_depth = |id: u16| {
        let dt = pileseg::data::seeds::distance_transform(&view.mask(id));
        dt.data.iter().copied().fold(0.0f32, f32::max)
    };
    let clicks = view.interior_clicks();
    let &(id, click) = clicks
        .iter()
        .max_by(|a, b| dt_depth(a.0).total_cmp(&dt_depth(b.0)))
        .ok_or_else(|| pileseg::Error::invalid("demo scene", "no graspable object"))?;
    // The scene's camera: a metric model sees the object at the pixel size it learnt.
    let mut seg = Segmenter::builder(FcnDol::shipped()).camera(view.intrinsics).build()?;
    // Warm-up: buffers are sized on the first click. Then the median of a few clicks: one
    // alone is at the mercy of whatever else the machine does.
    let mut mask = seg.segment(&view.depth, click)?;
    let mut times_ms: Vec<f64> = (0..5)
        .map(|_| {
            let start = Instant::now();
            seg.segment_into(&view.depth, click, &mut mask).map(|()| start.elapsed().as_secs_f64() * 1e3)
        })
        .collect::<pileseg::Result<_>>()?;
    times_ms.sort_by(f64::total_cmp);
    let latency_ms = times_ms[times_ms.len() / 2];
    let score = iou(&mask, &view.mask(id));
    std::fs::create_dir_all(&args.out).map_err(|e| pileseg::Error::io(&args.out, e))?;
    let out = |name: &str| args.out.join(name);
    pileseg::io::write_gray8(out("ir.png"), &scene.left)?;
    pileseg::io::write_rgb8(out("depth.png"), &pileseg::colour::depth_colours(&view.depth))?;
    pileseg::io::write_gray8(
        out("contours.png"),
        &seg.contour_probability().map(|&p| (p * 255.0).round() as u8),
    )?;
    pileseg::io::write_rgb8(
        out("overlay.png"),
        &super::segment::overlay(&view.depth, &mask, &[pileseg::Click::positive(click.0, click.1)]),
    )?;
    pileseg::io::write_gray8(out("mask.png"), &mask.map(|&m| m * 255))?;
    let name = scene.meta.objects.iter().find(|o| o.id == id).map_or("?", |o| o.name.as_str());
    println!(
        "scene seed {DEMO_SEED}: {} objects, {} graspable, generated in {generated_s:.1} s",
        scene.meta.objects.len(),
        view.graspable.len()
    );
    println!("clicked object {id} ({name}) at ({}, {})", click.0, click.1);
    println!("IoU vs exact mask: {score:.3}");
    println!(
        "click latency: {latency_ms:.1} ms (median of 5, {}x{} input)",
        view.depth.width, view.depth.height
    );
    println!(
        "wrote {}/{{ir,depth,contours,overlay,mask}}.png in {:.1} s total",
        args.out.display(),
        total.elapsed().as_secs_f64()
    );
    Ok(())
}
