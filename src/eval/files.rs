//! The benchmark over folders of PNG files, as `pileseg eval contours` and `pileseg eval
//! instances` read them (layout in the project's DESIGN.md). Errors name the file.

use crate::eval::contours::{contour_counts, ContourOptions, ImageCounts};
use crate::eval::instances::{
    instance_labels, score_instances, summarize_instances, ImageInstances, InstanceSummary,
};
use crate::eval::labels::gt_contours;
use crate::eval::summary::{summarize_contours, ContourSummary};
use crate::io::read_gray16;
use crate::{Error, Raster, Result};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Reads a contour-map PNG (8 or 16-bit grayscale) as probabilities: value / the maximum
/// of its type (255 or 65535).
pub fn read_contour_map(path: impl AsRef<Path>) -> Result<Raster<f64>> {
    // 8-bit files come back scaled by 257, and v·257 / 65535 rounds to the same f64 as
    // v / 255 (the exact quotients are equal).
    Ok(read_gray16(path)?.map(|&v| v as f64 / 65535.0))
}

/// Reads a binary PNG (a GT boundary map or a proposal mask): nonzero is `true`.
pub fn read_binary(path: impl AsRef<Path>) -> Result<Raster<bool>> {
    Ok(read_gray16(path)?.map(|&v| v != 0))
}

/// The PNG files of a folder, sorted by name.
pub fn list_pngs(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let path = entry.map_err(|e| Error::io(dir, e))?.path();
        if path.is_file() && path.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

fn stem(path: &Path) -> String {
    path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

fn check_size<T: Clone, U: Clone>(
    file: &Path,
    raster: &Raster<T>,
    reference_file: &Path,
    reference: &Raster<U>,
) -> Result<()> {
    if raster.size() != reference.size() {
        return Err(Error::format(
            file,
            format!(
                "is {}x{} but {} is {}x{}",
                raster.width,
                raster.height,
                reference_file.display(),
                reference.width,
                reference.height
            ),
        ));
    }
    Ok(())
}

/// A dataset's contour scores with the per-image counts.
#[derive(Clone, Debug, PartialEq)]
pub struct ContourEvaluation {
    /// ODS, OIS, AP.
    pub summary: ContourSummary,
    /// Per image (file stem, sorted): the counts at each threshold.
    pub per_image: Vec<(String, ImageCounts)>,
}

/// The ground-truth files of prediction `name`: `gt/NAME.png`, or every PNG of `gt/NAME/`.
fn gt_files(gt_dir: &Path, name: &str, pred_file: &Path) -> Result<Vec<PathBuf>> {
    let file = gt_dir.join(format!("{name}.png"));
    if file.is_file() {
        return Ok(vec![file]);
    }
    let folder = gt_dir.join(name);
    if folder.is_dir() {
        let files = list_pngs(&folder)?;
        if files.is_empty() {
            return Err(Error::format(&folder, "ground-truth folder holds no PNG"));
        }
        return Ok(files);
    }
    Err(Error::io(
        &file,
        std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!("no ground truth for {} (nor a folder {})", pred_file.display(), folder.display()),
        ),
    ))
}

/// Scores every `pred/NAME.png` against `gt/NAME.png` or the annotators of `gt/NAME/`
/// (with `gt_labels`, GT files are label maps whose 3×3-rule contours are thinned), in
/// parallel over images; `progress` is called once per finished image.
pub fn evaluate_contour_dirs(
    pred_dir: &Path,
    gt_dir: &Path,
    gt_labels: bool,
    options: &ContourOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<ContourEvaluation> {
    let preds = list_pngs(pred_dir)?;
    if preds.is_empty() {
        return Err(Error::format(pred_dir, "holds no PNG prediction"));
    }
    if !gt_dir.is_dir() {
        return Err(Error::io(gt_dir, std::io::Error::new(std::io::ErrorKind::NotFound, "no such folder")));
    }
    let per_image = preds
        .par_iter()
        .map(|pred_file| {
            let name = stem(pred_file);
            let prob = read_contour_map(pred_file)?;
            let mut gts = Vec::new();
            for gt_file in gt_files(gt_dir, &name, pred_file)? {
                let gt =
                    if gt_labels { gt_contours(&read_gray16(&gt_file)?) } else { read_binary(&gt_file)? };
                check_size(&gt_file, &gt, pred_file, &prob)?;
                gts.push(gt);
            }
            let counts = contour_counts(&prob, &gts, options)?;
            progress();
            Ok((name, counts))
        })
        .collect::<Result<Vec<_>>>()?;
    let images: Vec<ImageCounts> = per_image.iter().map(|(_, c)| c.clone()).collect();
    Ok(ContourEvaluation { summary: summarize_contours(&images)?, per_image })
}

/// One image of the instance evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct InstanceImage {
    /// File stem of the image.
    pub name: String,
    /// The proposal file names, in the order their indices refer to.
    pub proposals: Vec<String>,
    /// The scores of the GT instances.
    pub scores: ImageInstances,
}

/// A dataset's instance scores.
#[derive(Clone, Debug, PartialEq)]
pub struct InstanceEvaluation {
    /// Pooled scores.
    pub summary: InstanceSummary,
    /// Per image, sorted by name.
    pub per_image: Vec<InstanceImage>,
}

/// Scores the proposals of every folder `pred/NAME/` (binary PNGs, sorted by file name)
/// against the label map `gt/NAME.png`, in parallel over images.
pub fn evaluate_instance_dirs(
    pred_dir: &Path,
    gt_dir: &Path,
    max_dist: f64,
    progress: &(dyn Fn() + Sync),
) -> Result<InstanceEvaluation> {
    let mut folders = Vec::new();
    for entry in std::fs::read_dir(pred_dir).map_err(|e| Error::io(pred_dir, e))? {
        let path = entry.map_err(|e| Error::io(pred_dir, e))?.path();
        if path.is_dir() {
            folders.push(path);
        }
    }
    folders.sort();
    if folders.is_empty() {
        return Err(Error::format(pred_dir, "holds no proposal folder (expected pred/NAME/*.png)"));
    }
    let per_image = folders
        .par_iter()
        .map(|folder| {
            let name = folder.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
            let gt_file = gt_dir.join(format!("{name}.png"));
            let gt = read_gray16(&gt_file)?;
            let files = list_pngs(folder)?;
            let mut proposals = Vec::with_capacity(files.len());
            for file in &files {
                let mask = read_binary(file)?;
                check_size(file, &mask, &gt_file, &gt)?;
                proposals.push(mask);
            }
            let scores = score_instances(&gt, &instance_labels(&gt), &proposals, max_dist)?;
            progress();
            let proposals = files
                .iter()
                .map(|f| f.file_name().unwrap_or_default().to_string_lossy().into_owned())
                .collect();
            Ok(InstanceImage { name, proposals, scores })
        })
        .collect::<Result<Vec<_>>>()?;
    let scores: Vec<ImageInstances> = per_image.iter().map(|im| im.scores.clone()).collect();
    Ok(InstanceEvaluation { summary: summarize_instances(&scores), per_image })
}
