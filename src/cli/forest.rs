//! `pileseg forest`: trains a structured edge forest on the depth maps of a dataset
//! (the paper's Table 1 baseline; `pileseg edges` runs it).

use super::Global;
use clap::Args;
use pileseg::forest::{ForestOptions, StructuredForest, TrainMap, TrainOptions, MAX_PATCHES};
use pileseg::model::TrainScene;
use pileseg::{Error, Result};
use std::path::PathBuf;

/// Arguments of `pileseg forest`.
#[derive(Args)]
pub struct ForestArgs {
    /// Dataset root (scene folders); its first --maps scenes are the training maps.
    #[arg(long)]
    data: PathBuf,
    /// The forest file to write (safetensors).
    #[arg(long)]
    out: PathBuf,
    /// Training maps (the paper: 100).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=100_000))]
    maps: u64,
    /// Patches per tree, half near contours (the paper: 1000000). Each tree in training
    /// holds 6.1 kB per patch; one tree trains per thread.
    #[arg(long, default_value_t = 1_000_000, value_parser = clap::value_parser!(u64).range(2..=MAX_PATCHES as u64))]
    patches: u64,
    /// Trees (the paper: 4).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u64).range(1..=64))]
    trees: u64,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Also write the training report (patches, nodes, leaves a tree; seconds) as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
}

/// Reads the first `maps` complete scenes under `data` as training maps.
pub fn read_maps(data: &std::path::Path, maps: usize) -> Result<Vec<TrainMap>> {
    let mut dirs = super::train::scene_dirs(data)?;
    dirs.truncate(maps);
    dirs.iter()
        .map(|d| {
            let s = TrainScene::at_input_size(&pileseg::data::read_scene(d)?);
            Ok(TrainMap { depth: s.depth, labels: s.labels })
        })
        .collect()
}

/// Runs `pileseg forest`.
pub fn run(global: &Global, args: ForestArgs) -> Result<()> {
    let mut outputs = vec![("--out", args.out.as_path())];
    outputs.extend(args.json.as_deref().map(|p| ("--json", p)));
    super::paths::distinct(&outputs, &[("--data", args.data.as_path())])?;
    let maps = read_maps(&args.data, args.maps as usize)?;
    let trees = args.trees as usize;
    let options = ForestOptions { trees, trees_eval: trees.min(4), ..ForestOptions::default() };
    let train = TrainOptions { patches: args.patches as usize, seed: args.seed, ..TrainOptions::default() };
    if !global.quiet {
        eprintln!(
            "training {trees} trees on {} patches each from {} maps of {}",
            args.patches,
            maps.len(),
            args.data.display()
        );
    }
    let (forest, report) = StructuredForest::train(&maps, &options, &train)?;
    forest.save(&args.out)?;
    if let Some(path) = &args.json {
        let mut text = serde_json::to_vec_pretty(&report).map_err(|e| Error::format(path, e.to_string()))?;
        text.push(b'\n');
        pileseg::io::write_atomic(path, &text)?;
    }
    eprintln!(
        "forest of {} trees ({} leaves) in {:.1} s, written to {}",
        trees,
        report.leaves.iter().sum::<usize>(),
        report.seconds,
        args.out.display()
    );
    Ok(())
}
