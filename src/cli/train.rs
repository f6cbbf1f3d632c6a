//! `pileseg train`: trains FCN-DOL on a dataset folder (phase `contours`, `dual` or
//! `mask`), with checkpoints every N steps and `--resume` after a kill.

use super::Global;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use pileseg::model::synthetic::box_piles;
use pileseg::model::{
    ClickEncoding, FcnDol, FcnDolConfig, LrScheduleKind, Phase, TrainEvent, TrainOptions, TrainScene, Trainer,
};
use pileseg::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Epochs of a new run when --epochs is not given.
const DEFAULT_EPOCHS: usize = 10;

/// Arguments of `pileseg train`.
#[derive(Args)]
pub struct TrainArgs {
    /// Dataset root (scene folders with scene.json). Repeat it to train on several roots:
    /// their scenes in the order given, each root's in name order, so the validation
    /// scenes (the last ones) come from the last root.
    #[arg(long, required_unless_present = "synthetic")]
    data: Vec<PathBuf>,
    /// Where the final weights go (safetensors).
    #[arg(long)]
    out: PathBuf,
    /// contours, dual or mask (the λe = 0 ablation).
    #[arg(long, default_value = "dual")]
    phase: Phase,
    /// Initial weights (phase one's output for phase dual); sets the architecture.
    #[arg(long)]
    init: Option<PathBuf>,
    /// Epochs in total (default 10; with --resume, the checkpoint's total unless given).
    #[arg(long, value_parser = super::parse::epochs)]
    epochs: Option<usize>,
    /// Adam learning rate.
    #[arg(long, default_value_t = 1e-3, allow_hyphen_values = true, value_parser = super::parse::learning_rate)]
    lr: f32,
    /// Learning-rate schedule: constant, or cosine (to lr/100 over all epochs).
    #[arg(long, default_value = "constant")]
    lr_schedule: LrScheduleKind,
    /// λe, the weight of contour pixels in the contour term (paper: 10).
    #[arg(long, default_value_t = 10.0, value_parser = super::parse::weight)]
    lambda_contour: f32,
    /// λm, the weight of mask pixels in the mask term (paper: 1).
    #[arg(long, default_value_t = 1.0, value_parser = super::parse::weight)]
    lambda_mask: f32,
    /// w0 of the border weights of the mask term: pixels near the true boundary weigh up
    /// to 1 + w0 (0: the paper's loss).
    #[arg(long, default_value_t = 0.0, value_parser = super::parse::weight)]
    boundary_weight: f32,
    /// Samples per step.
    #[arg(long, default_value_t = 4, value_parser = super::parse::batch)]
    batch: usize,
    /// Clicks per graspable instance per epoch (the paper: 2).
    #[arg(long, default_value_t = 2, value_parser = super::parse::seeds_per_instance)]
    seeds_per_instance: usize,
    /// Seed of initialisation, order, clicks and augmentation.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Fraction of the scenes (the last ones) kept for validation.
    #[arg(long, default_value_t = 0.1, value_parser = super::parse::fraction)]
    val_fraction: f64,
    /// Checkpoint file (default: OUT with extension .ckpt.safetensors).
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Steps between checkpoints.
    #[arg(long, default_value_t = 50, value_parser = super::parse::steps)]
    checkpoint_every: usize,
    /// Stop after this many epochs in all, the learning-rate schedule still spanning
    /// --epochs (a later --resume goes on).
    #[arg(long)]
    stop_after_epoch: Option<usize>,
    /// Continue the run saved in the checkpoint.
    #[arg(long)]
    resume: bool,
    /// Channels per level of a new model, comma-separated (e.g. 16,32,48,64,64 for five levels).
    #[arg(long, value_delimiter = ',', default_values_t = FcnDolConfig::default().widths)]
    widths: Vec<usize>,
    /// Residual blocks per level of a new model.
    #[arg(long, default_value_t = 1)]
    blocks: usize,
    /// Working width and height of a new model, e.g. 320x256 (a multiple of 2^(levels − 1),
    /// of 2^levels with --fine).
    #[arg(long, value_delimiter = 'x', default_value = "160x128")]
    size: Vec<usize>,
    /// Channels of a fine level at the full working size (0: none). With --init, the fine
    /// level is added to the loaded model, whose working size doubles; without, --size is
    /// the full size and the other levels work at half of it.
    #[arg(long, default_value_t = 0)]
    fine: usize,
    /// Click encoding of a new model: disk (the shipped model's) or translated (the paper's).
    #[arg(long, default_value = "disk")]
    click: String,
    /// With --init: turn the loaded disk-encoded model into a corrective-click model
    /// (positive and negative clicks, previous mask, accepted objects), trained with
    /// simulated corrections.
    #[arg(long)]
    corrections: bool,
    /// Millimetres per working pixel at the clicked object's depth for a metric model
    /// (needs --corrections with --init, or --click clicks): the segmenter then scales
    /// each input by its camera; 0 = whole images.
    #[arg(long, default_value_t = 0.0, value_parser = super::parse::weight)]
    pixel_mm: f32,
    /// Use at most this many scenes.
    #[arg(long)]
    max_scenes: Option<usize>,
    /// Train on N synthetic box piles instead of a dataset (a smoke test).
    #[arg(long)]
    synthetic: Option<usize>,
    /// Append one JSON line per epoch to this file.
    #[arg(long)]
    log: Option<PathBuf>,
}

fn model_config(args: &TrainArgs) -> Result<FcnDolConfig> {
    let click = match args.click.as_str() {
        "translated" => ClickEncoding::Translated,
        "disk" => ClickEncoding::Disk,
        "clicks" => ClickEncoding::Clicks,
        other => {
            return Err(Error::invalid("--click", format!("`{other}` is not translated, disk or clicks")))
        }
    };
    let [width, height] = args.size[..] else {
        return Err(Error::invalid("--size", format!("{:?} is not WxH", args.size)));
    };
    let config = FcnDolConfig {
        widths: args.widths.clone(),
        blocks: args.blocks,
        fine: args.fine,
        click,
        width,
        height,
        pixel_mm: args.pixel_mm,
        ..FcnDolConfig::default()
    };
    config.validate()?;
    Ok(config)
}

/// The scene folders of `root` in name order.
pub fn scene_dirs(root: &Path) -> Result<Vec<PathBuf>> {
    let dirs = pileseg::data::folder::scene_dirs(root)?;
    if dirs.is_empty() {
        return Err(Error::format(root, "holds no scene folder (with scene.json)"));
    }
    Ok(dirs)
}

fn load_scenes(args: &TrainArgs, config: &FcnDolConfig, quiet: bool) -> Result<Vec<TrainScene>> {
    if let Some(n) = args.synthetic {
        return box_piles(n, args.seed.wrapping_add(1_000_000), config);
    }
    let mut dirs = Vec::new();
    for root in &args.data {
        dirs.extend(scene_dirs(root)?);
    }
    dirs.truncate(args.max_scenes.unwrap_or(usize::MAX));
    let bar = if quiet { ProgressBar::hidden() } else { ProgressBar::new(dirs.len() as u64) };
    bar.set_message("loading scenes");
    let scenes = dirs
        .iter()
        .map(|d| {
            bar.inc(1);
            TrainScene::from_scene(&pileseg::data::read_scene(d)?, config)
        })
        .collect();
    bar.finish_and_clear();
    scenes
}

/// Runs `pileseg train`.
pub fn run(global: &Global, args: TrainArgs) -> Result<()> {
    let checkpoint = args.checkpoint.clone().unwrap_or_else(|| args.out.with_extension("ckpt.safetensors"));
    let mut outputs = vec![("--out", args.out.as_path()), ("--checkpoint", checkpoint.as_path())];
    outputs.extend(args.log.as_deref().map(|p| ("--log", p)));
    let inputs: Vec<(&str, &Path)> = args.init.as_deref().map(|p| ("--init", p)).into_iter().collect();
    super::paths::distinct(&outputs, &inputs)?;
    for (flag, out) in &outputs {
        super::paths::not_in_scene(flag, out)?;
    }
    let mut trainer = if args.resume {
        Trainer::resume(&checkpoint, args.epochs)?
    } else {
        let mut model = match &args.init {
            Some(path) if args.fine > 0 => FcnDol::with_fine(&FcnDol::load(path)?, args.fine, args.seed)?,
            Some(path) => FcnDol::load(path)?,
            None => FcnDol::new(&model_config(&args)?, args.seed)?,
        };
        if args.corrections {
            if args.init.is_none() {
                return Err(Error::invalid(
                    "--corrections",
                    "needs --init (a new model takes --click clicks)",
                ));
            }
            model = FcnDol::with_clicks(&model, args.pixel_mm)?;
        }
        let options = TrainOptions {
            phase: args.phase,
            epochs: args.epochs.unwrap_or(DEFAULT_EPOCHS),
            lr: args.lr,
            batch: args.batch,
            seed: args.seed,
            lambda_contour: args.lambda_contour,
            lambda_mask: args.lambda_mask,
            checkpoint_every: args.checkpoint_every,
            checkpoint: Some(checkpoint.clone()),
            lr_schedule: args.lr_schedule,
            boundary_weight: args.boundary_weight,
            seeds_per_instance: args.seeds_per_instance,
        };
        Trainer::new(model, options)?
    };
    trainer.stop_after = args.stop_after_epoch;
    let config = trainer.model.config().clone();
    let scenes = load_scenes(&args, &config, global.quiet)?;
    let n_val =
        ((scenes.len() as f64 * args.val_fraction).ceil() as usize).min(scenes.len().saturating_sub(1));
    let (train, val) = scenes.split_at(scenes.len() - n_val);
    eprintln!(
        "training {} scenes, validating {}, {} parameters, {:?}, from epoch {} step {}",
        train.len(),
        val.len(),
        trainer.model.store.num_scalars(),
        trainer.state.options.phase,
        trainer.state.epoch,
        trainer.state.step
    );
    let bar = if global.quiet { ProgressBar::hidden() } else { ProgressBar::new(0) };
    bar.set_style(
        ProgressStyle::with_template("epoch {prefix} [{bar:30}] {pos}/{len} {msg}").expect("valid template"),
    );
    let mut log = match &args.log {
        Some(p) => {
            Some(std::fs::OpenOptions::new().create(true).append(true).open(p).map_err(|e| Error::io(p, e))?)
        }
        None => None,
    };
    let mut log_error = None;
    trainer.run(train, val, &mut |event| match event {
        TrainEvent::Step { epoch, batch, loss, samples_per_s, eta_s } => {
            bar.set_length(batch.1 as u64);
            bar.set_position(batch.0 as u64);
            bar.set_prefix(format!("{}/{}", epoch.0 + 1, epoch.1));
            bar.set_message(format!(
                "loss {loss:.1} · {samples_per_s:.1} samples/s · ETA {:.0} min",
                eta_s / 60.0
            ));
        }
        TrainEvent::Epoch(report) => {
            let line = serde_json::to_string(report).expect("report serializes");
            bar.println(&line);
            if let (Some(f), Some(p)) = (log.as_mut(), &args.log) {
                if let Err(e) = writeln!(f, "{line}") {
                    log_error = Some(Error::io(p, e));
                }
            }
        }
        TrainEvent::Checkpoint(_) => {}
    })?;
    bar.finish_and_clear();
    if let Some(e) = log_error {
        return Err(e);
    }
    trainer.model.save(&args.out)?;
    eprintln!("wrote {}", args.out.display());
    Ok(())
}
