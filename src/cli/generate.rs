//! `pileseg generate`: a synthetic dataset of piles (scene folders plus `dataset.json`),
//! resumable and shardable; optionally a COCO file and preview contact sheets.

use super::Global;
use pileseg::data::coco::{write_coco, RleFormat};
use pileseg::data::preview::write_preview;
use pileseg::data::{
    generate_dataset, scene_dir, Dataset, GeneratorConfig, SceneGenerator, SceneKind, Shard,
};
use pileseg::{Error, Result};
use std::path::PathBuf;

/// Arguments of `pileseg generate`.
#[derive(clap::Args)]
pub struct GenerateArgs {
    /// Dataset root (created if needed; an existing one is resumed).
    #[arg(long)]
    out: PathBuf,
    /// Number of scenes in the dataset.
    #[arg(long)]
    scenes: u64,
    /// Dataset seed: scene i is made from a seed derived from it and i.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// multi (many types per scene) or mono (one type per scene).
    #[arg(long, default_value = "multi", value_parser = ["multi", "mono"])]
    kind: String,
    /// Image width, pixels.
    #[arg(long, default_value_t = 640)]
    width: usize,
    /// Image height, pixels.
    #[arg(long, default_value_t = 480)]
    height: usize,
    /// Objects per scene (default: uniform in 10..=30).
    #[arg(long)]
    objects: Option<usize>,
    /// Folder of OBJ/STL/PLY meshes added to the catalogue.
    #[arg(long)]
    mesh_dir: Option<PathBuf>,
    /// Fraction in [0, 1] of the drops that are random objects (convex hulls,
    /// superquadrics, compounds, plates, sheets, sticks, discs) instead of catalogue types.
    #[arg(long, value_name = "F", default_value_t = 0.0)]
    random_shapes: f64,
    /// Generate only shard I of N (0-based), a contiguous range of scene indices.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Also write DIR/coco.json (instances as compressed RLE masks) over the complete scenes.
    #[arg(long)]
    coco: bool,
    /// Also write a contact sheet DIR/previews/scene_NNNNNN.png per scene of the shard.
    #[arg(long)]
    preview: bool,
}

pub fn run(args: &GenerateArgs, global: &Global) -> Result<()> {
    let kind: SceneKind = args.kind.parse()?;
    let shard: Shard = match &args.shard {
        Some(s) => s.parse()?,
        None => Shard::ALL,
    };
    let mut config = GeneratorConfig {
        kind,
        mesh_dir: args.mesh_dir.clone(),
        random_shapes: args.random_shapes,
        ..GeneratorConfig::with_size(args.width, args.height)
    };
    if let Some(n) = args.objects {
        config.objects = [n, n];
    }
    let generator = SceneGenerator::new(&config)?;
    let range = shard.range(args.scenes);
    let bar = if global.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let bar = indicatif::ProgressBar::new(range.end - range.start);
        let style = indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} scenes, {per_sec}, ETA {eta}",
        )
        .map_err(|e| Error::invalid("progress bar", e.to_string()))?
        .progress_chars("=> ");
        bar.set_style(style);
        bar
    };
    let started = std::time::Instant::now();
    let report = generate_dataset(&args.out, &generator, args.seed, args.scenes, shard, &|done, _| {
        bar.set_position(done)
    })?;
    bar.finish_and_clear();
    if args.preview {
        for index in range.clone() {
            let scene = pileseg::data::read_scene(&scene_dir(&args.out, index))?;
            let name = format!("scene_{index:06}.png");
            write_preview(&args.out.join("previews").join(name), &scene)?;
        }
    }
    if args.coco {
        let dataset = Dataset::open(&args.out)?;
        let path = args.out.join("coco.json");
        write_coco(&args.out, &dataset.indices, &dataset.settings.categories, RleFormat::Compressed, &path)?;
    }
    if !global.quiet {
        let t = report.times;
        let n = report.generated.max(1) as f64;
        eprintln!(
            "{} scenes generated, {} already complete, in {:.1} s; per scene: drop {:.2} s, render {:.2} s, sgm {:.2} s, labels {:.2} s",
            report.generated,
            report.skipped,
            started.elapsed().as_secs_f64(),
            t.drop_s / n,
            t.render_s / n,
            t.sgm_s / n,
            t.labels_s / n
        );
    }
    Ok(())
}
