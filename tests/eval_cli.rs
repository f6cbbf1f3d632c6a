//! `pileseg eval contours` and `pileseg eval instances` run as a user would: JSON layout,
//! exit codes, and errors that name the file.

mod cli_util;

use cli_util::{arg, pileseg};
use pileseg::io::{write_gray16, write_gray8};
use pileseg::Raster;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Output;

fn scratch(name: &str) -> PathBuf {
    cli_util::scratch("eval-cli", name)
}

/// `pileseg --quiet eval KIND --pred P --gt G --json J EXTRA…`.
fn eval(kind: &str, pred: &Path, gt: &Path, json: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["--quiet", "eval", kind, "--pred", arg(pred), "--gt", arg(gt), "--json", arg(json)];
    args.extend_from_slice(extra);
    pileseg(&args)
}

/// A 64×48 label map with two rectangles, and its 3×3-rule contours as 0/255.
fn scene() -> (Raster<u16>, Raster<u8>) {
    let mut labels = Raster::filled(64, 48, 0u16);
    for y in 8..40 {
        for x in 6..30 {
            *labels.get_mut(x, y) = 1;
        }
        for x in 34..58 {
            *labels.get_mut(x, y) = 2;
        }
    }
    let contours = pileseg::eval::contours_from_labels(&labels).map(|&b| if b { 255u8 } else { 0 });
    (labels, contours)
}

fn read_json(path: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn contours_json_layout_annotators_and_gt_labels() {
    let dir = scratch("contours");
    let (labels, contours) = scene();
    write_gray8(dir.join("pred/a.png"), &contours).unwrap();
    write_gray16(dir.join("pred/b.png"), &contours.map(|&v| v as u16 * 200)).unwrap();
    write_gray8(dir.join("gt/a.png"), &contours).unwrap();
    write_gray8(dir.join("gt/b/annotator1.png"), &contours).unwrap();
    write_gray8(dir.join("gt/b/annotator2.png"), &Raster::filled(64, 48, 0u8)).unwrap();
    let out = dir.join("out/contours.json");
    let run = eval("contours", &dir.join("pred"), &dir.join("gt"), &out, &["--thresholds", "9"]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let json = read_json(&out);
    let keys = |v: &Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(&json), ["ap", "ods", "ois", "per_image"]);
    assert_eq!(keys(&json["ods"]), ["f", "precision", "recall", "threshold"]);
    assert_eq!(keys(&json["ois"]), ["f", "precision", "recall"]);
    assert_eq!(keys(&json["per_image"]), ["a", "b"]);
    let a = &json["per_image"]["a"];
    assert_eq!(a["thresholds"].as_array().unwrap().len(), 9);
    let n = contours.data.iter().filter(|&&v| v > 0).count() as u64;
    let counts: Vec<Vec<u64>> = serde_json::from_value(a["counts"].clone()).unwrap();
    // The raw contours are thinned before matching, so fewer predicted pixels than GT.
    assert!(counts.iter().all(|c| c.len() == 4 && c[0] == c[1] && c[3] == n && c[1] < n));
    // Image b: 16-bit 0 / 51000 (0.78) — found below 0.78, not above; GT of both
    // annotators summed.
    let b: Vec<Vec<u64>> = serde_json::from_value(json["per_image"]["b"]["counts"].clone()).unwrap();
    assert!(b[..7].iter().all(|c| c[3] == n && c[1] > 0) && b[7][1] == 0 && b[8][1] == 0, "{b:?}");
    // --gt-labels: the label maps' thinned contours; a thinned prediction recalls all.
    write_gray16(dir.join("labels/a.png"), &labels).unwrap();
    write_gray16(dir.join("labels/b.png"), &labels).unwrap();
    let run = eval("contours", &dir.join("pred"), &dir.join("labels"), &out, &["--gt-labels"]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let json = read_json(&out);
    assert_eq!(json["ods"]["f"].as_f64().unwrap(), 1.0);
    assert_eq!(json["per_image"]["a"]["counts"].as_array().unwrap().len(), 99);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn contour_errors_name_the_file_and_exit_1() {
    let dir = scratch("errors");
    let (_, contours) = scene();
    let (pred, gt, out) = (dir.join("pred"), dir.join("gt"), dir.join("out.json"));
    write_gray8(pred.join("a.png"), &contours).unwrap();
    let run = |gt: &Path| eval("contours", &pred, gt, &out, &[]);
    std::fs::create_dir_all(&gt).unwrap();
    let missing = run(&gt);
    let msg = String::from_utf8_lossy(&missing.stderr).to_string();
    assert_eq!(missing.status.code(), Some(1));
    assert!(msg.contains("a.png") && msg.contains("no ground truth"), "{msg}");
    assert_eq!(msg.trim().lines().count(), 1, "one line: {msg}");
    write_gray8(gt.join("a.png"), &Raster::filled(10, 10, 0u8)).unwrap();
    let mismatch = run(&gt);
    let msg = String::from_utf8_lossy(&mismatch.stderr).to_string();
    assert_eq!(mismatch.status.code(), Some(1));
    assert!(msg.contains(arg(&gt.join("a.png"))) && msg.contains("10x10") && msg.contains("64x48"), "{msg}");
    std::fs::write(gt.join("a.png"), b"this is not a PNG").unwrap();
    let garbage = run(&gt);
    let msg = String::from_utf8_lossy(&garbage.stderr).to_string();
    assert_eq!(garbage.status.code(), Some(1));
    assert!(msg.contains(arg(&gt.join("a.png"))) && msg.contains("PNG"), "{msg}");
    assert!(!out.exists(), "no JSON is written on error");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn usage_errors_exit_2() {
    let no_json = pileseg(&["eval", "contours", "--pred", "p", "--gt", "g"]);
    assert_eq!(no_json.status.code(), Some(2));
    let zero = pileseg(&["eval", "contours", "--pred", "p", "--gt", "g", "--thresholds", "0", "--json", "o"]);
    assert_eq!(zero.status.code(), Some(2));
    assert_eq!(pileseg(&["eval", "nothing"]).status.code(), Some(2));
}

#[test]
fn instances_json_layout() {
    let dir = scratch("instances");
    let (labels, _) = scene();
    write_gray16(dir.join("gt/s1.png"), &labels).unwrap();
    let mask = |l: u16| labels.map(|&v| if v == l { 255u8 } else { 0 });
    write_gray8(dir.join("pred/s1/p0.png"), &mask(2)).unwrap();
    write_gray8(dir.join("pred/s1/p1.png"), &mask(1)).unwrap();
    write_gray8(dir.join("pred/s1/p2.png"), &Raster::filled(64, 48, 0u8)).unwrap();
    let out = dir.join("instances.json");
    let run = eval("instances", &dir.join("pred"), &dir.join("gt"), &out, &[]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let json = read_json(&out);
    for key in ["avg_best_iou", "boundary_precision", "matched", "gt_instances", "per_image"] {
        assert!(json.get(key).is_some(), "missing {key}");
    }
    assert_eq!((json["avg_best_iou"].as_f64(), json["boundary_precision"].as_f64()), (Some(1.0), Some(1.0)));
    assert_eq!((json["matched"].as_u64(), json["gt_instances"].as_u64()), (Some(2), Some(2)));
    let image = &json["per_image"]["s1"];
    assert_eq!(image["proposals"], serde_json::json!(["p0.png", "p1.png", "p2.png"]));
    assert_eq!(image["instances"][0]["label"], 1);
    assert_eq!(image["instances"][0]["best_proposal"], 1);
    // A missing label map names the file.
    std::fs::create_dir_all(dir.join("pred/s2")).unwrap();
    let run = eval("instances", &dir.join("pred"), &dir.join("gt"), &out, &[]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("s2.png"));
    std::fs::remove_dir_all(&dir).unwrap();
}
