//! Average best IoU and boundary precision on known cases, and their properties.

mod eval_common;

use pileseg::eval::{instance_labels, score_instances, summarize_instances};
use pileseg::Raster;
use proptest::prelude::*;

fn rect(w: usize, h: usize, x0: usize, y0: usize, x1: usize, y1: usize) -> Raster<bool> {
    Raster::from_vec(
        w,
        h,
        (0..w * h).map(|p| (x0..x1).contains(&(p % w)) && (y0..y1).contains(&(p / w))).collect(),
    )
    .unwrap()
}

/// Two objects side by side on a 100×60 image (diagonal 116.6 px, tolerance 0.87 px).
fn two_objects() -> Raster<u16> {
    let mut labels = Raster::filled(100, 60, 0u16);
    for y in 10..50 {
        for x in 10..45 {
            *labels.get_mut(x, y) = 1;
        }
        for x in 55..90 {
            *labels.get_mut(x, y) = 2;
        }
    }
    labels
}

#[test]
fn exact_proposals_score_one() {
    let labels = two_objects();
    let proposals = vec![labels.map(|&l| l == 2), labels.map(|&l| l == 1)];
    let scores = score_instances(&labels, &instance_labels(&labels), &proposals, 0.0075).unwrap();
    let best: Vec<_> =
        scores.instances.iter().map(|s| (s.label, s.best_proposal, s.best_iou, s.matched)).collect();
    assert_eq!(best, vec![(1, Some(1), 1.0, true), (2, Some(0), 1.0, true)]);
    let s = summarize_instances(&[scores]);
    assert_eq!((s.avg_best_iou, s.boundary_precision, s.matched, s.gt_instances), (1.0, 1.0, 2, 2));
}

#[test]
fn iou_threshold_ties_and_boundary_precision() {
    let labels = two_objects();
    // Object 1 is 35×40 = 1400 px. A proposal covering its left 20 columns: IoU 800/1400.
    let partial = rect(100, 60, 10, 10, 30, 50);
    // A proposal shifted by 5 px beyond the tolerance: IoU 30×40 / (2×1400 − 1200).
    let shifted = rect(100, 60, 60, 10, 95, 50);
    let proposals = vec![partial.clone(), shifted, partial];
    let scores = score_instances(&labels, &[1, 2], &proposals, 0.0075).unwrap();
    let one = &scores.instances[0];
    assert_eq!(one.best_proposal, Some(0), "the lowest index wins a tie");
    assert!((one.best_iou - 800.0 / 1400.0).abs() < 1e-12 && one.matched);
    // Its boundary: the 3×3 rule marks the inner and outer rings of the 20×40 rectangle.
    // Shared with the object's boundary: the top, bottom and left sides; the right side
    // (x = 29, 30) lies 15 px inside the object, far from its boundary.
    let bp = one.boundary_precision.unwrap();
    let proposal_boundary = 2 * 22 + 2 * 20 + 2 * 40 + 2 * 42 - 4; // both rings
    let unmatched = 2 * 40 + 2; // the right inner and outer columns, minus corners shared
    assert!(bp > 0.5 && bp < 1.0, "{bp}");
    assert!((bp - (proposal_boundary - unmatched) as f64 / proposal_boundary as f64).abs() < 0.05, "{bp}");
    let two = &scores.instances[1];
    assert!((two.best_iou - 1200.0 / 1600.0).abs() < 1e-12 && two.matched);
    // Shifted 5 px: the vertical sides are out of reach, the horizontal ones partly in.
    assert!(two.boundary_precision.unwrap() < 0.7);
    let s = summarize_instances(&[scores]);
    assert_eq!((s.matched, s.gt_instances), (2, 2));
    assert!((s.avg_best_iou - (800.0 / 1400.0 + 0.75) / 2.0).abs() < 1e-12);
}

#[test]
fn below_half_is_not_matched_and_empty_sets_score_zero() {
    let labels = two_objects();
    let small = rect(100, 60, 10, 10, 20, 50); // IoU 400/1400
    let scores = score_instances(&labels, &[1, 2], &[small], 0.0075).unwrap();
    assert!(!scores.instances[0].matched && scores.instances[0].boundary_precision.is_none());
    assert_eq!(scores.instances[1].best_iou, 0.0);
    let none = score_instances(&labels, &[1, 2], &[] as &[pileseg::Mask], 0.0075).unwrap();
    assert!(none.instances.iter().all(|s| s.best_proposal.is_none() && !s.matched));
    let s = summarize_instances(&[scores, none]);
    assert_eq!((s.avg_best_iou, s.boundary_precision, s.matched, s.gt_instances), (0.0, 0.0, 0, 4));
    // Over all GT instances, unmatched ones count with their best IoU: 400/1400 once.
    assert!((s.avg_best_iou_all - 400.0 / 1400.0 / 4.0).abs() < 1e-12);
    // With object 2 found exactly: matched-only mean 1, all-instances mean (1 + 2/7) / 2.
    let exact2 = rect(100, 60, 55, 10, 90, 50);
    let both = score_instances(&labels, &[1, 2], &[rect(100, 60, 10, 10, 20, 50), exact2], 0.0075).unwrap();
    let s = summarize_instances(&[both]);
    assert_eq!((s.avg_best_iou, s.matched), (1.0, 1));
    assert!((s.avg_best_iou_all - (1.0 + 400.0 / 1400.0) / 2.0).abs() < 1e-12);
    assert_eq!(summarize_instances(&[]).gt_instances, 0);
}

#[test]
fn bad_labels_and_sizes_are_errors() {
    let labels = two_objects();
    assert!(score_instances(&labels, &[0], &[] as &[pileseg::Mask], 0.0075).is_err());
    assert!(score_instances(&labels, &[1, 1], &[] as &[pileseg::Mask], 0.0075).is_err());
    let msg =
        score_instances(&labels, &[1], &[Raster::filled(10, 10, false)], 0.0075).unwrap_err().to_string();
    assert!(msg.contains("10x10") && msg.contains("100x60"), "{msg}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    #[test]
    fn adding_a_proposal_never_lowers_a_best_iou(seed in any::<u64>(), cells in 2usize..7) {
        use rand::{rngs::StdRng, Rng, SeedableRng};
        let labels = eval_common::voronoi_labels(40, 30, cells, seed);
        let ids = instance_labels(&labels);
        let mut rng = StdRng::seed_from_u64(seed ^ 7);
        let mut proposals = Vec::new();
        let mut previous: Option<Vec<f64>> = None;
        for _ in 0..5 {
            let (x0, y0) = (rng.random_range(0..40), rng.random_range(0..30));
            let (x1, y1) = (rng.random_range(x0..=40), rng.random_range(y0..=30));
            proposals.push(rect(40, 30, x0, y0, x1, y1));
            let scores = score_instances(&labels, &ids, &proposals, 0.05).unwrap();
            let best: Vec<f64> = scores.instances.iter().map(|s| s.best_iou).collect();
            for s in &scores.instances {
                prop_assert!((0.0..=1.0).contains(&s.best_iou));
                if let Some(bp) = s.boundary_precision {
                    prop_assert!((0.0..=1.0).contains(&bp));
                }
            }
            if let Some(prev) = &previous {
                for (a, b) in prev.iter().zip(&best) {
                    prop_assert!(b >= a, "best IoU fell from {} to {}", a, b);
                }
            }
            previous = Some(best);
        }
    }
}
