//! `pileseg segment`: one click on a depth PNG → the mask PNG (and an overlay to look at).

use super::Global;
use clap::Args;
use pileseg::model::{depth_from_codes, FcnDol, Phases, Segmenter};
use pileseg::{Error, Raster, Result};
use std::path::PathBuf;

/// Arguments of `pileseg segment`.
#[derive(Args)]
pub struct SegmentArgs {
    /// Weights (safetensors written by `pileseg train`).
    #[arg(long)]
    model: PathBuf,
    /// 16-bit depth PNG (0 = invalid); any scale.
    #[arg(long)]
    depth: PathBuf,
    /// The click, pixel `X,Y` of the depth map.
    #[arg(long, value_parser = parse_click)]
    click: (usize, usize),
    /// Mask probability threshold.
    #[arg(long, default_value_t = pileseg::model::DEFAULT_THRESHOLD)]
    threshold: f32,
    /// Test-time augmentation: average over 1, 2 (and the left-right mirror) or 4 (and the
    /// up-down mirrors) views of the input.
    #[arg(long, default_value_t = 1)]
    views: usize,
    /// Sub-pixel phases of an input larger than the model's working size: auto (four when
    /// the input is at least 1.5x the working size along both axes), 1 or 4.
    #[arg(long, default_value = "auto")]
    phases: Phases,
    /// The mask PNG (8-bit, 255 inside).
    #[arg(long)]
    out: PathBuf,
    /// An RGB overlay of the mask on the depth map.
    #[arg(long)]
    overlay: Option<PathBuf>,
}

fn parse_click(s: &str) -> std::result::Result<(usize, usize), String> {
    let (x, y) = s.split_once(',').ok_or_else(|| format!("`{s}` is not X,Y"))?;
    let p = |v: &str| v.trim().parse::<usize>().map_err(|e| format!("`{v}` in `{s}`: {e}"));
    Ok((p(x)?, p(y)?))
}

/// Depth as gray (near = bright, invalid = black), the mask tinted green, the click red.
pub fn overlay(depth: &Raster<f32>, mask: &Raster<u8>, click: Option<(usize, usize)>) -> Raster<[u8; 3]> {
    let valid: Vec<f32> = depth.data.iter().copied().filter(|d| d.is_finite() && *d > 0.0).collect();
    let lo = valid.iter().copied().fold(f32::INFINITY, f32::min);
    let hi = valid.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let span = (hi - lo).max(f32::MIN_POSITIVE);
    let mut out = Raster::filled(depth.width, depth.height, [0u8; 3]);
    for (i, (o, &d)) in out.data.iter_mut().zip(&depth.data).enumerate() {
        let g = if d.is_finite() && d > 0.0 { (40.0 + 215.0 * (hi - d) / span) as u8 } else { 0 };
        *o = if mask.data[i] != 0 { [g / 3, (g / 3).saturating_add(170), g / 3] } else { [g, g, g] };
    }
    if let Some((cx, cy)) = click {
        for y in cy.saturating_sub(2)..(cy + 3).min(depth.height) {
            for x in cx.saturating_sub(2)..(cx + 3).min(depth.width) {
                *out.get_mut(x, y) = [255, 0, 0];
            }
        }
    }
    out
}

/// Runs `pileseg segment`.
pub fn run(_global: &Global, args: SegmentArgs) -> Result<()> {
    if !(0.0..=1.0).contains(&args.threshold) {
        return Err(Error::invalid("--threshold", format!("{} is not in [0, 1]", args.threshold)));
    }
    let depth = depth_from_codes(&pileseg::io::read_gray16(&args.depth)?);
    let mut seg = Segmenter::new(FcnDol::load(&args.model)?);
    seg.set_threshold(args.threshold)?;
    seg.set_views(args.views)?;
    seg.set_phases(args.phases);
    let mask = seg.segment(&depth, args.click).map_err(|e| match e {
        Error::InvalidInput { what, msg } => {
            Error::invalid(format!("{what} on {}", args.depth.display()), msg)
        }
        e => e,
    })?;
    pileseg::io::write_gray8(&args.out, &mask.map(|&m| m * 255))?;
    if let Some(path) = &args.overlay {
        pileseg::io::write_rgb8(path, &overlay(&depth, &mask, Some(args.click)))?;
    }
    let area = mask.data.iter().filter(|&&m| m != 0).count();
    eprintln!("mask: {area} pixels, written to {}", args.out.display());
    Ok(())
}
