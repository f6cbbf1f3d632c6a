//! The contour benchmark on cases with known answers, and its ranges.

mod eval_common;

use pileseg::eval::{
    contour_counts, contours_from_labels, summarize_contours, thin, thresholds, ContourOptions, Counts,
};
use pileseg::Raster;
use proptest::prelude::*;

/// A 200×150 label map (diagonal 250 px, so the default tolerance is 1.875 px) with a
/// rectangle inside a background.
fn rectangle_scene() -> (Raster<u16>, Raster<bool>) {
    let mut labels = Raster::filled(200, 150, 0u16);
    for y in 40..110 {
        for x in 50..150 {
            *labels.get_mut(x, y) = 1;
        }
    }
    let gt = thin(&contours_from_labels(&labels));
    (labels, gt)
}

fn options() -> ContourOptions {
    ContourOptions::default()
}

#[test]
fn thresholds_are_bsds_linspace() {
    let t = thresholds(99);
    assert_eq!(t.len(), 99);
    assert!((t[0] - 0.01).abs() < 1e-15 && (t[98] - 0.99).abs() < 1e-15);
    assert_eq!(thresholds(1), vec![0.5]);
    assert_eq!(thresholds(3), vec![0.25, 0.5, 0.75]);
}

#[test]
fn a_perfect_prediction_scores_one() {
    let (_, gt) = rectangle_scene();
    let n = gt.data.iter().filter(|&&b| b).count() as u64;
    let prob = gt.map(|&b| if b { 1.0 } else { 0.0 });
    let counts = contour_counts(&prob, std::slice::from_ref(&gt), &options()).unwrap();
    assert!(counts.counts.iter().all(|c| c.to_array() == [n, n, n, n]));
    let s = summarize_contours(&[counts]).unwrap();
    assert_eq!((s.ods.f, s.ois.f), (1.0, 1.0));
    assert_eq!((s.ods.precision, s.ods.recall), (1.0, 1.0));
    // Recall is 1 at every threshold: a single recall value, so AP is 0 by the benchmark's rule.
    assert_eq!(s.ap, 0.0);
}

#[test]
fn one_pixel_shift_inside_and_beyond_the_tolerance() {
    let (_, gt) = rectangle_scene();
    let n = gt.data.iter().filter(|&&b| b).count() as u64;
    // The GT contour moved one pixel right and one down: every pixel has a partner at
    // distance 1, within 1.875 px.
    let shifted = Raster::from_vec(
        200,
        150,
        (0..200 * 150).map(|p| p % 200 > 0 && p > 200 && gt.data[p - 201]).collect(),
    )
    .unwrap();
    let prob = shifted.map(|&b| if b { 0.8 } else { 0.0 });
    let near = contour_counts(&prob, std::slice::from_ref(&gt), &options()).unwrap();
    assert_eq!(near.counts[10].to_array(), [n, n, n, n]);
    // Beyond the tolerance: 1 px is more than 0.003 × 250 = 0.75 px; only the few
    // pixels that the shift lays on the contour itself (near the corners) still match.
    let strict = ContourOptions { max_dist: 0.003, ..options() };
    let far = contour_counts(&prob, std::slice::from_ref(&gt), &strict).unwrap();
    let overlap = (0..gt.data.len()).filter(|&p| gt.data[p] && shifted.data[p]).count() as u64;
    assert_eq!(far.counts[10].to_array(), [overlap, n, overlap, n]);
    assert!(overlap < n / 10, "{overlap} of {n}");
}

#[test]
fn a_thick_edge_is_thinned_before_matching() {
    let (labels, gt) = rectangle_scene();
    let n = gt.data.iter().filter(|&&b| b).count() as u64;
    // The raw 3×3 contours are two pixels thick; predicted as such they are thinned to a
    // one-pixel curve, all of it within the tolerance.
    let thick = contours_from_labels(&labels);
    let thick_n = thick.data.iter().filter(|&&b| b).count() as u64;
    let prob = thick.map(|&b| if b { 0.7 } else { 0.0 });
    let c = contour_counts(&prob, std::slice::from_ref(&gt), &options()).unwrap().counts[20];
    assert!(c.total_pred < thick_n * 2 / 3, "{c:?} from {thick_n} thick pixels");
    assert_eq!(c.total_pred, thin(&thick).data.iter().filter(|&&b| b).count() as u64);
    assert_eq!((c.matched_gt, c.total_gt), (n, n));
    assert_eq!(c.matched_pred, c.total_pred.min(n));
}

#[test]
fn empty_prediction_and_empty_gt_have_no_division_by_zero() {
    let (_, gt) = rectangle_scene();
    let n = gt.data.iter().filter(|&&b| b).count() as u64;
    let nothing = Raster::filled(200, 150, 0.0f64);
    let c = contour_counts(&nothing, std::slice::from_ref(&gt), &options()).unwrap();
    assert!(c.counts.iter().all(|c| c.to_array() == [0, 0, 0, n]));
    let s = summarize_contours(&[c]).unwrap();
    assert_eq!((s.ods.f, s.ois.f, s.ap), (0.0, 0.0, 0.0));
    let no_gt = Raster::filled(200, 150, false);
    let prob = gt.map(|&b| if b { 1.0 } else { 0.0 });
    let c = contour_counts(&prob, &[no_gt], &options()).unwrap();
    assert!(c.counts.iter().all(|c| c.to_array() == [0, n, 0, 0]));
    let s = summarize_contours(&[c]).unwrap();
    assert!(s.ods.f == 0.0 && s.ods.precision == 0.0 && s.ods.recall == 0.0);
}

#[test]
fn two_annotators_sum_gt_and_unite_matched_predictions() {
    // Annotator A drew the top edge of a box, annotator B its bottom edge; the prediction
    // has both, so each predicted pixel is matched by one annotator.
    let line = |y: usize| {
        Raster::from_vec(60, 40, (0..60 * 40).map(|p| p / 60 == y && (10..50).contains(&(p % 60))).collect())
            .unwrap()
    };
    let (a, b) = (line(10), line(30));
    let both = Raster::from_vec(60, 40, a.data.iter().zip(&b.data).map(|(&x, &y)| x || y).collect()).unwrap();
    let prob = both.map(|&p| if p { 0.9f32 } else { 0.0 });
    let c = contour_counts(&prob, &[a.clone(), b.clone()], &options()).unwrap().counts[0];
    assert_eq!(c, Counts { matched_pred: 80, total_pred: 80, matched_gt: 80, total_gt: 80 });
    // The same prediction against A twice: GT counted twice, predictions once.
    let c = contour_counts(&prob, &[a.clone(), a], &options()).unwrap().counts[0];
    assert_eq!(c, Counts { matched_pred: 40, total_pred: 80, matched_gt: 80, total_gt: 80 });
}

#[test]
fn mismatched_sizes_and_nan_are_errors() {
    let prob = Raster::filled(10, 10, 0.5f64);
    let msg = contour_counts(&prob, &[Raster::filled(10, 11, false)], &options()).unwrap_err().to_string();
    assert!(msg.contains("10x10") && msg.contains("10x11"), "{msg}");
    let mut nan = prob.clone();
    nan.data[13] = f64::NAN;
    let msg = contour_counts(&nan, &[Raster::filled(10, 10, false)], &options()).unwrap_err().to_string();
    assert!(msg.contains("NaN at (3, 1)"), "{msg}");
    let none = ContourOptions { thresholds: 0, ..options() };
    assert!(contour_counts(&prob, &[Raster::filled(10, 10, false)], &none).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn precision_recall_f_stay_in_unit_range(seed in any::<u64>(), cells in 2usize..8, noise in 0.0f64..0.6) {
        let labels = eval_common::voronoi_labels(48, 36, cells, seed);
        let contours = contours_from_labels(&labels);
        let gt = thin(&contours);
        let prob = eval_common::soft_contour_map(&contours, 1.2, noise, (1, 0), seed ^ 1);
        let options = ContourOptions { thresholds: 9, max_dist: 0.03 };
        let counts = contour_counts(&prob, &[gt], &options).unwrap();
        for c in &counts.counts {
            prop_assert!(c.matched_pred <= c.total_pred && c.matched_gt <= c.total_gt);
            for v in [c.precision(), c.recall()] {
                prop_assert!((0.0..=1.0).contains(&v));
            }
        }
        let s = summarize_contours(&[counts]).unwrap();
        for v in [s.ods.precision, s.ods.recall, s.ods.f, s.ois.precision, s.ois.recall, s.ois.f, s.ap] {
            prop_assert!((0.0..=1.0).contains(&v), "{:?}", s);
        }
    }
}
