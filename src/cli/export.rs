//! `pileseg export`: the network for other engines (`onnx`), a data set for other tools
//! (`bop`).

use super::Global;
use clap::{Args, Subcommand};
use indicatif::ProgressBar;
use pileseg::model::FcnDol;
use pileseg::Result;
use std::path::{Path, PathBuf};

/// What to export.
#[derive(Args)]
pub struct ExportArgs {
    #[command(subcommand)]
    what: ExportCommand,
}

#[derive(Subcommand)]
enum ExportCommand {
    /// The network as an ONNX model (opset 17): input `input` [N, C, H, W] as the segmenter
    /// encodes it, outputs `mask` and `contours` (logits). tools/onnx_segment.py runs it.
    Onnx(OnnxArgs),
    /// A data set as a BOP scene-wise data set (camera files, scene_gt, scene_gt_info,
    /// depth, amodal and visible masks, models in millimetres), for bop_toolkit and
    /// BlenderProc users.
    Bop(BopArgs),
}

/// `export bop`.
#[derive(Args)]
pub struct BopArgs {
    /// The data set (dataset.json and scene folders).
    #[arg(long)]
    data: PathBuf,
    /// The BOP data set's root (created; files in it are overwritten).
    #[arg(long)]
    out: PathBuf,
}

/// `export onnx`.
#[derive(Args)]
pub struct OnnxArgs {
    /// FCN-DOL weights (safetensors); the shipped ones if omitted.
    #[arg(long)]
    model: Option<PathBuf>,
    /// The ONNX file to write.
    #[arg(long)]
    out: PathBuf,
}

/// Runs `export`.
pub fn run(global: &Global, args: ExportArgs) -> Result<()> {
    match args.what {
        ExportCommand::Onnx(a) => onnx(global, &a),
        ExportCommand::Bop(a) => bop(global, &a),
    }
}

fn bop(global: &Global, args: &BopArgs) -> Result<()> {
    super::paths::outside("--out", &args.out, "--data", &args.data)?;
    let bar = if global.quiet { ProgressBar::hidden() } else { ProgressBar::new(0) };
    let report = pileseg::data::bop::export_bop(&args.data, &args.out, &|done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    })?;
    bar.finish_and_clear();
    if !global.quiet {
        eprintln!(
            "wrote {}: {} images in {} scene folders, {} models",
            args.out.display(),
            report.images,
            report.scenes,
            report.models
        );
    }
    Ok(())
}

fn onnx(global: &Global, args: &OnnxArgs) -> Result<()> {
    let inputs: Vec<(&str, &Path)> = args.model.as_deref().map(|m| ("--model", m)).into_iter().collect();
    super::paths::distinct(&[("--out", args.out.as_path())], &inputs)?;
    let model = match &args.model {
        Some(path) => FcnDol::load(path)?,
        None => FcnDol::shipped(),
    };
    let bytes = model.to_onnx();
    pileseg::io::write_atomic(&args.out, &bytes)?;
    if !global.quiet {
        let c = model.config();
        eprintln!(
            "wrote {} ({} bytes): input [N, {}, H, W], H and W multiples of {} (working size {}x{})",
            args.out.display(),
            bytes.len(),
            c.in_channels(),
            c.size_multiple(),
            c.width,
            c.height
        );
    }
    Ok(())
}
