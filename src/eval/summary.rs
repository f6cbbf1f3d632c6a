//! Dataset scores of the contour benchmark (`collect_eval_bdry.m`): ODS, OIS and AP.

use crate::eval::contours::{Counts, ImageCounts};
use crate::{Error, Result};

/// Precision, recall and F-measure.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Prf {
    /// Precision in [0, 1].
    pub precision: f64,
    /// Recall in [0, 1].
    pub recall: f64,
    /// F-measure 2PR / (P + R), 0 when P + R = 0.
    pub f: f64,
}

/// The optimal dataset scale: the best F along the dataset P/R curve.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ods {
    /// The (interpolated) threshold of the best F.
    pub threshold: f64,
    /// Precision at that point.
    pub precision: f64,
    /// Recall at that point.
    pub recall: f64,
    /// The best F.
    pub f: f64,
}

/// The benchmark's three dataset scores.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContourSummary {
    /// Optimal dataset scale.
    pub ods: Ods,
    /// Optimal image scale.
    pub ois: Prf,
    /// Average precision: area under the dataset P/R curve.
    pub ap: f64,
}

/// F-measure 2PR / (P + R), 0 when P + R = 0.
pub fn f_measure(precision: f64, recall: f64) -> f64 {
    if precision + recall == 0.0 {
        0.0
    } else {
        2.0 * precision * recall / (precision + recall)
    }
}

/// ODS, OIS and AP of a dataset, as `collect_eval_bdry.m` computes them. Every image must
/// have been scored at the same thresholds.
///
/// - ODS: counts summed over images per threshold; the best F along the P/R curve
///   linearly interpolated between consecutive thresholds (100 points per segment, the
///   first best kept), with its interpolated threshold, P and R.
/// - OIS: per image the threshold of best F (the last among ties); those counts summed.
/// - AP: over the unique dataset recall values (each with the precision of its first,
///   lowest-threshold occurrence), precision interpolated at recall 0, 0.01, …, 1 (0
///   outside the recall range), summed × 0.01; 0 with fewer than two recall values.
pub fn summarize_contours(images: &[ImageCounts]) -> Result<ContourSummary> {
    let Some(first) = images.first() else {
        return Err(Error::invalid("contour evaluation", "no image to summarize"));
    };
    let thresholds = &first.thresholds;
    if let Some(bad) =
        images.iter().find(|im| im.thresholds != *thresholds || im.counts.len() != thresholds.len())
    {
        return Err(Error::invalid(
            "contour evaluation",
            format!(
                "images scored at different thresholds ({} vs {})",
                thresholds.len(),
                bad.thresholds.len()
            ),
        ));
    }
    let mut total = vec![Counts::default(); thresholds.len()];
    let mut best_per_image = Counts::default();
    for image in images {
        for (sum, &c) in total.iter_mut().zip(&image.counts) {
            *sum = *sum + c;
        }
        best_per_image = best_per_image + image.counts[best_index(&image.counts)];
    }
    let precision: Vec<f64> = total.iter().map(|c| c.precision()).collect();
    let recall: Vec<f64> = total.iter().map(|c| c.recall()).collect();
    let ois = Prf {
        precision: best_per_image.precision(),
        recall: best_per_image.recall(),
        f: f_measure(best_per_image.precision(), best_per_image.recall()),
    };
    Ok(ContourSummary {
        ods: max_f(thresholds, &precision, &recall),
        ois,
        ap: average_precision(&precision, &recall),
    })
}

/// The index of the best F (the last among equal ones), as `find(F == max(F))(end)`.
fn best_index(counts: &[Counts]) -> usize {
    let f: Vec<f64> = counts.iter().map(|c| f_measure(c.precision(), c.recall())).collect();
    let best = f.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    f.iter().rposition(|&v| v == best).unwrap_or(0)
}

/// `maxF` of `collect_eval_bdry.m`: the curve sampled at `linspace(0, 1)` (100 points) on
/// each segment, strict improvement only.
fn max_f(thresholds: &[f64], precision: &[f64], recall: &[f64]) -> Ods {
    let mut best = Ods {
        threshold: thresholds[0],
        precision: precision[0],
        recall: recall[0],
        f: f_measure(precision[0], recall[0]),
    };
    for i in 1..thresholds.len() {
        for step in 0..100 {
            let d = step as f64 / 99.0;
            let t = thresholds[i] * d + thresholds[i - 1] * (1.0 - d);
            let r = recall[i] * d + recall[i - 1] * (1.0 - d);
            let p = precision[i] * d + precision[i - 1] * (1.0 - d);
            let f = f_measure(p, r);
            if f > best.f {
                best = Ods { threshold: t, precision: p, recall: r, f };
            }
        }
    }
    best
}

/// Area under the P/R curve as `collect_eval_bdry.m` computes `Area_PR`.
fn average_precision(precision: &[f64], recall: &[f64]) -> f64 {
    // unique(R): sorted distinct recalls, each with the precision of its first occurrence.
    let mut order: Vec<usize> = (0..recall.len()).collect();
    order.sort_by(|&a, &b| recall[a].total_cmp(&recall[b]).then(a.cmp(&b)));
    let mut curve: Vec<(f64, f64)> = Vec::new();
    for k in order {
        if curve.last().is_none_or(|&(r, _)| r != recall[k]) {
            curve.push((recall[k], precision[k]));
        }
    }
    if curve.len() < 2 {
        return 0.0;
    }
    let mut area = 0.0;
    for step in 0..=100 {
        let r = step as f64 / 100.0;
        area += interpolate(&curve, r);
    }
    area * 0.01
}

/// MATLAB `interp1` (linear) on a strictly increasing curve; 0 outside its range.
fn interpolate(curve: &[(f64, f64)], x: f64) -> f64 {
    let (first, last) = (curve[0].0, curve[curve.len() - 1].0);
    if !(x >= first && x <= last) {
        return 0.0;
    }
    let k = curve.partition_point(|&(r, _)| r <= x).clamp(1, curve.len() - 1);
    let ((x0, y0), (x1, y1)) = (curve[k - 1], curve[k]);
    if x == x1 {
        return y1;
    }
    y0 + (x - x0) * (y1 - y0) / (x1 - x0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(counts: &[[u64; 4]]) -> ImageCounts {
        let thresholds = crate::eval::contours::thresholds(counts.len());
        let counts = counts
            .iter()
            .map(|c| Counts { matched_pred: c[0], total_pred: c[1], matched_gt: c[2], total_gt: c[3] })
            .collect();
        ImageCounts { thresholds, counts }
    }

    #[test]
    fn f_measure_has_no_division_by_zero() {
        assert_eq!(f_measure(0.0, 0.0), 0.0);
        assert_eq!(f_measure(1.0, 1.0), 1.0);
        assert!((f_measure(0.5, 1.0) - 2.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn ods_interpolates_between_thresholds() {
        // P/R at two thresholds: (P, R) = (0.5, 1.0) then (1.0, 0.5). Along the segment
        // F = 2PR/(P+R) peaks at the midpoint (0.75, 0.75) — which linspace(0, 1) does not
        // sample — so the best is at d = 49/99 or 50/99, both F = 0.74997…
        let s = summarize_contours(&[image(&[[50, 100, 100, 100], [50, 50, 50, 100]])]).unwrap();
        let d: f64 = 50.0 / 99.0;
        let p = 0.5 + 0.5 * d;
        let r = 1.0 - 0.5 * d;
        assert!((s.ods.f - f_measure(p, r)).abs() < 1e-12, "{:?}", s.ods);
        assert!(s.ods.f > 2.0 / 3.0 && s.ods.f < 0.75);
        // OIS: both thresholds have F = 2/3; the last is taken.
        assert_eq!(s.ois.precision, 1.0);
        assert_eq!(s.ois.recall, 0.5);
    }

    #[test]
    fn ap_of_a_flat_curve_is_its_recall_span() {
        // Precision 1 at recalls 0.2 .. 0.6: area = 1 × 0.41 (41 sample points of 0.01).
        let s =
            summarize_contours(&[image(&[[60, 60, 60, 100], [40, 40, 40, 100], [20, 20, 20, 100]])]).unwrap();
        assert!((s.ap - 0.41).abs() < 1e-12, "{}", s.ap);
        // A single recall value gives 0.
        let s = summarize_contours(&[image(&[[5, 10, 5, 10], [5, 10, 5, 10]])]).unwrap();
        assert_eq!(s.ap, 0.0);
    }

    #[test]
    fn empty_prediction_and_empty_gt_score_zero() {
        let s = summarize_contours(&[image(&[[0, 0, 0, 0], [0, 0, 0, 0]])]).unwrap();
        assert_eq!(s.ods.f, 0.0);
        assert_eq!(s.ois, Prf::default());
        assert!(summarize_contours(&[]).is_err());
    }
}
