//! `pileseg dataset verify` and cluster-style generation: shards run as separate processes
//! in a shuffled order (with different thread counts, as on different machines) give the
//! bytes of one uninterrupted run, and verify tells complete, missing and damaged scenes.

mod cli_util;
use cli_util::{arg, pileseg, scratch};
use std::path::Path;

const SCENES: &str = "5";

fn generate(out: &Path, extra: &[&str]) {
    let mut args = vec!["--quiet", "generate", "--out", arg(out), "--scenes", SCENES, "--seed", "9"];
    args.extend_from_slice(&["--width", "96", "--height", "72", "--setup"]);
    args.push(concat!(env!("CARGO_MANIFEST_DIR"), "/setups/wide.json"));
    args.extend_from_slice(extra);
    let o = pileseg(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn verify(dir: &Path) -> (bool, String) {
    let o = pileseg(&["dataset", "verify", arg(dir)]);
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into_owned())
}

/// Every file under `dir`, relative path and bytes, sorted.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            out.extend(files(&path).into_iter().map(|(p, b)| (format!("{name}/{p}"), b)));
        } else {
            out.push((
                path.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&path).unwrap(),
            ));
        }
    }
    out.sort();
    out
}

#[test]
fn shards_run_apart_in_any_order_give_the_bytes_of_one_run() {
    let dir = scratch("dataset_verify", "shards");
    let (whole, sharded) = (dir.join("whole"), dir.join("sharded"));
    generate(&whole, &[]);
    for (shard, threads) in [("2/3", "1"), ("0/3", "2"), ("1/3", "1")] {
        generate(&sharded, &["--shard", shard, "--threads", threads]);
    }
    assert!(files(&whole) == files(&sharded), "the sharded dataset differs from the whole one");
    let (ok_a, a) = verify(&whole);
    let (ok_b, b) = verify(&sharded);
    assert!(ok_a && ok_b, "{a}\n{b}");
    assert_eq!(a, b);
    assert!(a.lines().last().unwrap().starts_with("5 scenes: 5 ok, 0 missing, 0 bad; dataset hash "), "{a}");
    assert_eq!(a.lines().filter(|l| l.contains(" ok ")).count(), 5);
}

#[test]
fn verify_names_missing_and_damaged_scenes_and_fails() {
    let dir = scratch("dataset_verify", "damaged").join("ds");
    generate(&dir, &[]);
    std::fs::remove_file(dir.join("scene_000004/scene.json")).unwrap();
    let (ok, out) = verify(&dir);
    assert!(!ok);
    assert!(out.contains("scene_000004 missing"), "{out}");
    // A label image of the wrong size, and a scene.json of another scene's seed.
    let labels = dir.join("scene_000000/labels.png");
    std::fs::write(&labels, pileseg::io::encode_gray16(&pileseg::Raster::filled(3, 3, 0u16)).unwrap())
        .unwrap();
    let a = std::fs::read_to_string(dir.join("scene_000001/scene.json")).unwrap();
    let b = std::fs::read_to_string(dir.join("scene_000002/scene.json")).unwrap();
    let seed = |s: &str| {
        s.lines()
            .find(|l| l.trim_start().starts_with("\"seed\": ") && l.starts_with("  \""))
            .unwrap()
            .to_string()
    };
    std::fs::write(dir.join("scene_000001/scene.json"), a.replacen(&seed(&a), &seed(&b), 1)).unwrap();
    let (ok, out) = verify(&dir);
    assert!(!ok);
    assert!(out.contains("scene_000000 bad: ") && out.contains("labels.png"), "{out}");
    assert!(out.contains("scene_000001 bad: ") && out.contains("seed"), "{out}");
    assert!(out.lines().last().unwrap().starts_with("5 scenes: 2 ok, 1 missing, 2 bad"), "{out}");
}

#[test]
fn verify_without_a_dataset_json_is_one_line_error() {
    let dir = scratch("dataset_verify", "empty");
    let o = pileseg(&["dataset", "verify", arg(&dir)]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("dataset.json"), "{err}");
}
