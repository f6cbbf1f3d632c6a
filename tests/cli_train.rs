//! `pileseg train` run as a user would, on datasets made by `pileseg generate`: several
//! `--data` roots, which scenes it validates on, and errors that name the root.

mod cli_util;

use cli_util::{arg, pileseg};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    cli_util::scratch("train-cli", name)
}

/// `pileseg generate` of `scenes` small scenes with `objects` objects each.
fn generate(root: &Path, scenes: &str, size: (&str, &str), objects: &str, seed: &str) {
    let args = [
        "--quiet",
        "--threads",
        "1",
        "generate",
        "--out",
        arg(root),
        "--scenes",
        scenes,
        "--width",
        size.0,
        "--height",
        size.1,
        "--objects",
        objects,
        "--seed",
        seed,
    ];
    let out = pileseg(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// Graspable instances recorded in a scene folder's scene.json.
fn graspable(scene: &Path) -> u64 {
    let text = std::fs::read_to_string(scene.join("scene.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    let n = v["objects"].as_array().unwrap().iter().filter(|i| i["graspable"] == Value::Bool(true)).count();
    n as u64
}

/// One epoch of a tiny model on `roots` (in that order), validating on the last scene;
/// returns stderr and the validation clicks of the log.
fn train(dir: &Path, roots: &[&Path]) -> (String, u64) {
    let (out, log) = (dir.join("m.safetensors"), dir.join("log.jsonl"));
    let _ = std::fs::remove_file(&log);
    let mut args = vec!["--quiet", "--threads", "1", "train", "--out", arg(&out), "--log", arg(&log)];
    for r in roots {
        args.extend(["--data", arg(r)]);
    }
    args.extend(["--epochs", "1", "--widths", "4,8", "--size", "32x32", "--val-fraction", "0.3"]);
    let run = pileseg(&args);
    let stderr = String::from_utf8_lossy(&run.stderr).into_owned();
    assert!(run.status.success(), "{stderr}");
    assert!(out.is_file());
    let line = std::fs::read_to_string(&log).unwrap();
    let v: Value = serde_json::from_str(line.lines().last().unwrap()).unwrap();
    (stderr, v["validation"]["clicks"].as_u64().unwrap())
}

#[test]
fn several_data_roots_are_concatenated_and_the_last_scene_validates() {
    let dir = scratch("roots");
    let (a, b) = (dir.join("a"), dir.join("b"));
    // Two roots of different sizes: the training resizes every scene to the model's.
    generate(&a, "2", ("96", "72"), "3", "4");
    generate(&b, "1", ("128", "96"), "1", "5");
    let (last_a, last_b) = (a.join("scene_000001"), b.join("scene_000000"));
    assert_ne!(graspable(&last_a), graspable(&last_b), "the two candidates must tell the orders apart");

    let (stderr, clicks) = train(&dir, &[&a, &b]);
    assert!(stderr.contains("training 2 scenes, validating 1"), "{stderr}");
    assert_eq!(clicks, graspable(&last_b));

    let (stderr, clicks) = train(&dir, &[&b, &a]);
    assert!(stderr.contains("training 2 scenes, validating 1"), "{stderr}");
    assert_eq!(clicks, graspable(&last_a));
}

#[test]
fn a_missing_or_empty_root_is_an_error_naming_it() {
    let dir = scratch("bad");
    let (good, empty, missing) = (dir.join("good"), dir.join("empty"), dir.join("missing"));
    generate(&good, "1", ("96", "72"), "2", "1");
    std::fs::create_dir_all(&empty).unwrap();
    let out = dir.join("m.safetensors");
    for bad in [&empty, &missing] {
        let run =
            pileseg(&["--quiet", "train", "--out", arg(&out), "--data", arg(&good), "--data", arg(bad)]);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains(arg(bad)), "{stderr}");
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(!out.exists());
    }
}

/// A run stopped after its first epoch and resumed without `--epochs` keeps the total it
/// was started with: the log has that many epochs and the weights are those of the
/// uninterrupted run (the learning-rate schedule spans the same total).
#[test]
fn resume_without_epochs_keeps_the_run_total() {
    let dir = scratch("resume");
    let data = dir.join("data");
    generate(&data, "2", ("64", "48"), "2", "3");
    let run = |name: &str, extra: &[&str]| {
        let (out, log) = (dir.join(format!("{name}.safetensors")), dir.join(format!("{name}.jsonl")));
        let mut args = vec!["--quiet", "--threads", "1", "train", "--out", arg(&out), "--log", arg(&log)];
        args.extend(["--data", arg(&data), "--widths", "4,8", "--size", "32x32", "--val-fraction", "0"]);
        args.extend(["--lr-schedule", "cosine", "--seed", "2"]);
        args.extend(extra);
        let r = pileseg(&args);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        (out, log)
    };
    let (whole, _) = run("whole", &["--epochs", "3"]);
    run("parts", &["--epochs", "3", "--stop-after-epoch", "1"]);
    let (parts, log) = run("parts", &["--resume"]);
    let epochs = std::fs::read_to_string(&log).unwrap().lines().count();
    assert_eq!(epochs, 3, "the resumed run logged {epochs} epochs in all");
    assert!(std::fs::read(&whole).unwrap() == std::fs::read(&parts).unwrap(), "resumed weights differ");
}
