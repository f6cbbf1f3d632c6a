//! `pileseg export`: the network for other engines (`onnx`).

use super::Global;
use clap::{Args, Subcommand};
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
    }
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
