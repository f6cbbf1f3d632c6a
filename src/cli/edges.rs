//! `pileseg edges`: a depth map → an 8-bit contour probability map, from a structured edge
//! forest (`pileseg forest`) or any network weights with a contour head.

use super::segment::parse_scale;
use super::Global;
use clap::Args;
use pileseg::data::{read_depth_m, resolve_depth_scale, CameraFile};
use pileseg::forest::{is_forest, StructuredForest};
use pileseg::model::{FcnDol, Segmenter};
use pileseg::{Error, Raster, Result};
use std::path::{Path, PathBuf};

/// Arguments of `pileseg edges`.
#[derive(Args)]
pub struct EdgesArgs {
    /// A forest file (`pileseg forest`) or network weights (`pileseg train`).
    #[arg(long)]
    model: PathBuf,
    /// Depth: a 16-bit PNG (value × --depth-scale-mm = millimetres, 0 = invalid) or a PFM
    /// in metres.
    #[arg(long)]
    depth: PathBuf,
    /// Millimetres per depth PNG unit (default: the camera file's beside the depth, else 1).
    #[arg(long, value_parser = parse_scale)]
    depth_scale_mm: Option<f64>,
    /// Accept a depth PNG that is not 16-bit grayscale (its luma is taken as the value).
    #[arg(long)]
    allow_lossy: bool,
    /// The contour map: an 8-bit grayscale PNG, probability × 255.
    #[arg(long)]
    out: PathBuf,
}

/// A contour model of either kind.
pub enum ContourModel {
    /// A structured edge forest.
    Forest(Box<StructuredForest>),
    /// Network weights; their contour head is read with the whole image in view.
    Network(Box<Segmenter>),
}

impl ContourModel {
    /// Loads `path`: a forest if its metadata says so, else network weights.
    pub fn load(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        if is_forest(&bytes) {
            Ok(ContourModel::Forest(Box::new(StructuredForest::from_bytes(&bytes, path)?)))
        } else {
            Ok(ContourModel::Network(Box::new(Segmenter::new(FcnDol::from_bytes(&bytes, path)?))))
        }
    }

    /// The contour probability map of `depth` (metres). A network is clicked at the valid
    /// pixel nearest the image centre, as `eval model` reads its contour head.
    pub fn contours(&mut self, depth: &Raster<f32>) -> Result<Raster<f32>> {
        match self {
            ContourModel::Forest(f) => f.detect(depth),
            ContourModel::Network(seg) => {
                let click = central_valid(depth)
                    .ok_or_else(|| Error::invalid("depth", "holds no valid depth to click"))?;
                seg.run(depth, click)?;
                Ok(seg.contour_probability().clone())
            }
        }
    }
}

/// The valid pixel nearest the centre (first in raster order among equals).
fn central_valid(depth: &Raster<f32>) -> Option<(usize, usize)> {
    let (cx, cy) = (depth.width as f64 / 2.0, depth.height as f64 / 2.0);
    let mut best: Option<((usize, usize), f64)> = None;
    for y in 0..depth.height {
        for x in 0..depth.width {
            let d = *depth.get(x, y);
            if !(d.is_finite() && d > 0.0) {
                continue;
            }
            let r = (x as f64 + 0.5 - cx).powi(2) + (y as f64 + 0.5 - cy).powi(2);
            if best.is_none_or(|(_, b)| r < b) {
                best = Some(((x, y), r));
            }
        }
    }
    best.map(|b| b.0)
}

/// Runs `pileseg edges`.
pub fn run(_global: &Global, args: EdgesArgs) -> Result<()> {
    super::paths::distinct(
        &[("--out", args.out.as_path())],
        &[("--depth", args.depth.as_path()), ("--model", args.model.as_path())],
    )?;
    let camera = CameraFile::next_to(&args.depth)?;
    let (scale, _) = resolve_depth_scale(args.depth_scale_mm, camera.as_ref().map(|(_, c)| c));
    let depth = read_depth_m(&args.depth, scale, args.allow_lossy)?;
    let mut model = ContourModel::load(&args.model)?;
    let e = model.contours(&depth)?;
    pileseg::io::write_gray8(&args.out, &e.map(|&p| (p.clamp(0.0, 1.0) * 255.0).round() as u8))?;
    eprintln!("contours of {} written to {}", args.depth.display(), args.out.display());
    Ok(())
}
