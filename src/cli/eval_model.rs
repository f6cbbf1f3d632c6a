//! `pileseg eval model`: runs a model over a dataset and writes the JSON of DESIGN.md.

use super::Global;
use clap::Args;
use indicatif::ProgressBar;
use pileseg::eval::noc::{summarize, NocOptions};
use pileseg::model::noc_eval::noc_scene;
use pileseg::model::{Evaluation, FcnDol, Phases, SeedProtocol, Segmenter, TrainScene};
use pileseg::Result;
use std::path::PathBuf;

/// Arguments of `pileseg eval model`.
#[derive(Args)]
pub struct EvalModelArgs {
    /// Weights to score, or a structured edge forest (`pileseg forest`: its contours alone
    /// are scored).
    #[arg(long)]
    model: PathBuf,
    /// Dataset root (scene folders).
    #[arg(long)]
    data: PathBuf,
    /// centroid (one click per graspable instance) or grid:STEP.
    #[arg(long, default_value = "centroid")]
    seeds: SeedProtocol,
    /// Score at most this many scenes.
    #[arg(long)]
    max_scenes: Option<usize>,
    /// Mask probability threshold of the proposals.
    #[arg(long, default_value_t = pileseg::model::DEFAULT_THRESHOLD, value_parser = super::parse::threshold)]
    threshold: f32,
    /// Test-time augmentation: average over 1, 2 (and the left-right mirror) or 4 (and the
    /// up-down mirrors) views of the input.
    #[arg(long, default_value_t = 1, value_parser = super::parse::views)]
    views: usize,
    /// Sub-pixel phases of an input larger than the model's working size: auto (four when
    /// the input is at least 1.5x the working size along both axes), 1 or 4.
    #[arg(long, default_value = "auto")]
    phases: Phases,
    /// The largest magnification of a corrective click's window around the previous mask
    /// (1: none).
    #[arg(long, default_value_t = pileseg::model::DEFAULT_ZOOM_IN, value_parser = super::parse::zoom_in)]
    zoom_in: f64,
    /// single (one click per instance, the seeds above) or noc (also simulate an
    /// operator's corrective clicks: "noc" in the report).
    #[arg(long, default_value = "single", value_parser = ["single", "noc"])]
    protocol: String,
    /// The NoC protocol's most clicks per instance.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(1..=100))]
    max_clicks: u64,
    /// The NoC protocol's target IoU (a sample stops once it is reached).
    #[arg(long, default_value_t = 0.90, value_parser = super::parse::iou)]
    target_iou: f64,
    /// Realistic clicks: each NoC click displaced at random by up to this many pixels
    /// (seeded by --seed; 0: the exact protocol).
    #[arg(long, default_value_t = 0.0, value_parser = super::parse::jitter)]
    jitter_px: f64,
    /// Also write each NoC sample (scene, label, area, clicks, IoU after each) under
    /// "noc_samples" in the report, to see which instances fail.
    #[arg(long)]
    noc_samples: bool,
    /// Seed of the realistic clicks' displacements.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The report.
    #[arg(long)]
    json: PathBuf,
}

/// Runs `pileseg eval model`.
pub fn run(global: &Global, args: EvalModelArgs) -> Result<()> {
    super::paths::distinct(&[("--json", &args.json)], &[("--model", &args.model)])?;
    super::paths::outside("--json", &args.json, "--data", &args.data)?;
    let mut dirs = super::train::scene_dirs(&args.data)?;
    dirs.truncate(args.max_scenes.unwrap_or(usize::MAX));
    let bytes = std::fs::read(&args.model).map_err(|e| pileseg::Error::io(&args.model, e))?;
    if pileseg::forest::is_forest(&bytes) {
        let forest = pileseg::forest::StructuredForest::from_bytes(&bytes, &args.model)?;
        let json = forest_report(global, &forest, &dirs)?;
        pileseg::eval::write_json(&args.json, &json)?;
        println!("{json}");
        return Ok(());
    }
    let mut seg = Segmenter::new(FcnDol::from_bytes(&bytes, &args.model)?);
    seg.set_threshold(args.threshold)?;
    seg.set_views(args.views)?;
    seg.set_phases(args.phases);
    seg.set_zoom_in(args.zoom_in)?;
    let noc = NocOptions {
        max_clicks: args.max_clicks as usize,
        target_iou: args.target_iou,
        jitter_px: args.jitter_px,
        seed: args.seed,
    };
    noc.validate()?;
    let bar = if global.quiet { ProgressBar::hidden() } else { ProgressBar::new(dirs.len() as u64) };
    let mut evaluation = Evaluation::default();
    let mut traces = Vec::new();
    let mut samples = Vec::new();
    for dir in &dirs {
        let scene = TrainScene::at_input_size(&pileseg::data::read_scene(dir)?);
        evaluation.add_scene(&mut seg, &scene, args.seeds)?;
        if args.protocol == "noc" {
            let first = traces.len() as u64;
            let these = noc_scene(&mut seg, &scene, &noc, first)?;
            if args.noc_samples {
                let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                for (&label, trace) in scene.graspable.iter().zip(&these) {
                    let area = scene.labels.data.iter().filter(|&&l| l == label).count();
                    samples.push(serde_json::json!({
                        "scene": name, "label": label, "area_px": area,
                        "clicks": trace.clicks.len(), "ious": trace.ious,
                    }));
                }
            }
            traces.extend(these);
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let report = evaluation.finish()?;
    let mut json = serde_json::to_value(report).expect("report serializes");
    if args.protocol == "noc" {
        json["noc"] = serde_json::to_value(summarize(&traces, &noc)).expect("summary serializes");
        if args.noc_samples {
            json["noc_samples"] = serde_json::Value::Array(samples);
        }
    }
    pileseg::eval::write_json(&args.json, &json)?;
    println!("{json}");
    Ok(())
}

/// `{"contours": {"ods", "ois", "ap"}, "seconds_per_image"}` of a forest over the scenes
/// `dirs`, their contours scored as for a network.
pub fn forest_report(
    global: &Global,
    forest: &pileseg::forest::StructuredForest,
    dirs: &[PathBuf],
) -> Result<serde_json::Value> {
    let bar = if global.quiet { ProgressBar::hidden() } else { ProgressBar::new(dirs.len() as u64) };
    let mut evaluation = pileseg::model::ContourEvaluation::default();
    for dir in dirs {
        let scene = TrainScene::at_input_size(&pileseg::data::read_scene(dir)?);
        evaluation.add(&scene.labels, || forest.detect(&scene.depth))?;
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(serde_json::to_value(evaluation.finish()?).expect("report serializes"))
}
