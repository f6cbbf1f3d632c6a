//! Cross-check against the independent Python reference `tools/eval_reference.py`
//! (scikit-image `thin`, SciPy `linear_sum_assignment` on a dense cost matrix with outlier
//! nodes, `collect_eval_bdry.m` transcribed), whose output is committed under
//! `tests/golden/eval/`.

use pileseg::eval::{
    contour_counts, contours_from_labels, instance_labels, read_binary, read_contour_map, score_instances,
    summarize_contours, thin, ContourOptions,
};
use pileseg::io::read_gray16;
use serde_json::Value;
use std::path::PathBuf;

fn golden() -> (PathBuf, Value) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden/eval");
    let text = std::fs::read_to_string(dir.join("reference.json")).unwrap();
    (dir, serde_json::from_str(&text).unwrap())
}

fn close(a: f64, b: &Value, tol: f64) -> bool {
    (a - b.as_f64().unwrap()).abs() <= tol
}

#[test]
fn thinning_equals_scikit_image() {
    let (dir, doc) = golden();
    for case in doc["thinning"].as_array().unwrap() {
        let input = read_binary(dir.join("thinning").join(case["image"].as_str().unwrap())).unwrap();
        let expected = read_binary(dir.join("thinning").join(case["thinned"].as_str().unwrap())).unwrap();
        assert_eq!(thin(&input), expected, "{}", case["image"]);
    }
}

#[test]
fn contour_counts_and_scores_equal_the_reference() {
    let (dir, doc) = golden();
    for case in doc["contours"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let folder = dir.join("contours").join(name);
        let prob = read_contour_map(folder.join(case["pred"].as_str().unwrap())).unwrap();
        let labels = case["gt_kind"] == "labels";
        let gts: Vec<_> = case["gt"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| {
                let path = folder.join(f.as_str().unwrap());
                if labels {
                    thin(&contours_from_labels(&read_gray16(path).unwrap()))
                } else {
                    read_binary(path).unwrap()
                }
            })
            .collect();
        // Strings, parsed by Rust's correctly rounded parser (serde_json's is not exact).
        let expected_t: Vec<f64> = case["thresholds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t.as_str().unwrap().parse().unwrap())
            .collect();
        let options =
            ContourOptions { thresholds: expected_t.len(), max_dist: case["max_dist"].as_f64().unwrap() };
        let counts = contour_counts(&prob, &gts, &options).unwrap();
        assert_eq!(counts.thresholds, expected_t, "{name}: thresholds differ from numpy.linspace");
        let expected = case["counts"].as_array().unwrap();
        let mut pred_gap = 0u64;
        for (k, (got, want)) in counts.counts.iter().zip(expected).enumerate() {
            let want: Vec<u64> = want.as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
            let got = got.to_array();
            if gts.len() == 1 {
                assert_eq!(got.to_vec(), want, "{name}, threshold {k}");
            } else {
                // With several annotators the matched predicted pixels are a union over
                // matchings, which depends on how equal-cost optima are broken; the rest is
                // determined.
                assert_eq!([got[1], got[2], got[3]], [want[1], want[2], want[3]], "{name}, threshold {k}");
                pred_gap = pred_gap.max(got[0].abs_diff(want[0]));
                assert!(
                    got[0].abs_diff(want[0]) * 20 <= want[1].max(1),
                    "{name}, threshold {k}: {got:?} vs {want:?}"
                );
            }
        }
        let summary = summarize_contours(&[counts]).unwrap();
        let want = &case["summary"];
        let tol = if gts.len() == 1 { 1e-12 } else { 0.01 };
        assert!(
            close(summary.ods.f, &want["ods"]["f"], tol),
            "{name}: ODS {:?} vs {}",
            summary.ods,
            want["ods"]
        );
        assert!(close(
            summary.ods.threshold,
            &want["ods"]["threshold"],
            if tol < 0.01 { 1e-12 } else { 0.05 }
        ));
        assert!(
            close(summary.ois.f, &want["ois"]["f"], tol),
            "{name}: OIS {:?} vs {}",
            summary.ois,
            want["ois"]
        );
        assert!(close(summary.ap, &want["ap"], tol), "{name}: AP {} vs {}", summary.ap, want["ap"]);
        eprintln!(
            "{name}: ODS F {:.6} (reference {}), max matched-pred gap {pred_gap}",
            summary.ods.f, want["ods"]["f"]
        );
    }
}

#[test]
fn instance_scores_equal_the_reference() {
    let (dir, doc) = golden();
    for case in doc["instances"].as_array().unwrap() {
        let folder = dir.join("instances").join(case["folder"].as_str().unwrap());
        let gt = read_gray16(folder.join(case["labels"].as_str().unwrap())).unwrap();
        let proposals: Vec<_> = case["proposals"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| read_binary(folder.join(f.as_str().unwrap())).unwrap())
            .collect();
        let scores =
            score_instances(&gt, &instance_labels(&gt), &proposals, case["max_dist"].as_f64().unwrap())
                .unwrap();
        let expected = case["scores"].as_array().unwrap();
        assert_eq!(scores.instances.len(), expected.len());
        for (got, want) in scores.instances.iter().zip(expected) {
            assert_eq!(got.label as u64, want["label"].as_u64().unwrap());
            assert_eq!(
                got.best_proposal.map(|p| p as u64),
                want["best_proposal"].as_u64(),
                "label {}",
                got.label
            );
            assert!(close(got.best_iou, &want["best_iou"], 1e-12));
            assert_eq!(got.matched, want["matched"].as_bool().unwrap());
            match (got.boundary_precision, want["boundary_precision"].as_f64()) {
                (Some(a), Some(b)) => assert!((a - b).abs() < 1e-12, "label {}: {a} vs {b}", got.label),
                (None, None) => {}
                other => panic!("label {}: {other:?}", got.label),
            }
        }
    }
}
