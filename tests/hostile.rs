//! Hostile and careless command lines, each with the exit code and the message it must
//! give: usage errors exit 2 before anything runs, runtime errors exit 1, both with one line,
//! and no case panics, aborts, hangs, allocates without bound or overwrites an input.
//! Every input is made by code here; none is a large file.

mod cli_util;

use cli_util::{arg, pileseg, scratch};
use std::path::Path;

/// One case: the arguments, the exit code, a fragment of stderr.
struct Case {
    name: &'static str,
    args: Vec<String>,
    code: i32,
    needle: &'static str,
}

fn case(name: &'static str, args: &[&str], code: i32, needle: &'static str) -> Case {
    Case { name, args: args.iter().map(|s| s.to_string()).collect(), code, needle }
}

fn run(cases: &[Case]) {
    for c in cases {
        let args: Vec<&str> = c.args.iter().map(String::as_str).collect();
        let out = pileseg(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(c.code), "{}: {args:?}\n{err}", c.name);
        assert!(err.contains(c.needle), "{}: `{}` not in\n{err}", c.name, c.needle);
        assert!(!err.contains("panicked"), "{}: {err}", c.name);
        // Runtime and usage errors alike: one line.
        if c.code != 0 {
            assert_eq!(err.trim_end().lines().count(), 1, "{}: one line\n{err}", c.name);
        }
    }
}

fn gray_png(path: &Path, (w, h): (u32, u32), colour: png::ColorType) {
    let file = std::fs::File::create(path).unwrap();
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    enc.set_color(colour);
    enc.set_depth(png::BitDepth::Eight);
    let channels = if colour == png::ColorType::Rgb { 3 } else { 1 };
    enc.write_header().unwrap().write_image_data(&vec![0; (w * h) as usize * channels]).unwrap();
}

#[test]
fn values_out_of_range_are_usage_errors() {
    let dir = scratch("hostile", "ranges");
    let out = dir.join("ds");
    let o = arg(&out);
    run(&[
        case("scenes past u64", &["generate", "--out", o, "--scenes", "18446744073709551615"], 2, "--scenes"),
        case("a billion scenes", &["generate", "--out", o, "--scenes", "1000000000"], 2, "--scenes"),
        case("zero scenes", &["generate", "--out", o, "--scenes", "0"], 2, "--scenes"),
        case(
            "4096x4096",
            &["generate", "--out", o, "--scenes", "1", "--width", "4096", "--height", "4096"],
            2,
            "pixels",
        ),
        case("a huge side", &["generate", "--out", o, "--scenes", "1", "--width", "100000"], 2, "--width"),
        case("shard 3/2", &["generate", "--out", o, "--scenes", "4", "--shard", "3/2"], 2, "--shard"),
        case(
            "random shapes 2",
            &["generate", "--out", o, "--scenes", "1", "--random-shapes", "2"],
            2,
            "--random-shapes",
        ),
        case("3000 threads", &["--threads", "3000", "info"], 2, "--threads"),
        case(
            "max-dist 0.5",
            &["eval", "contours", "--pred", o, "--gt", o, "--max-dist", "0.5", "--json", "x.json"],
            2,
            "--max-dist",
        ),
        case(
            "eval threshold",
            &["eval", "model", "--model", "m", "--data", o, "--threshold", "1.5", "--json", "x"],
            2,
            "--threshold",
        ),
        case(
            "eval views",
            &["eval", "model", "--model", "m", "--data", o, "--views", "3", "--json", "x"],
            2,
            "--views",
        ),
        case(
            "eval target",
            &["eval", "model", "--model", "m", "--data", o, "--target-iou", "0", "--json", "x"],
            2,
            "--target-iou",
        ),
        case(
            "segment threshold",
            &[
                "segment",
                "--model",
                "m",
                "--depth",
                "d",
                "--click",
                "1,1",
                "--threshold",
                "1.5",
                "--out",
                "x",
            ],
            2,
            "--threshold",
        ),
        case(
            "segment views",
            &["segment", "--model", "m", "--depth", "d", "--click", "1,1", "--views", "3", "--out", "x"],
            2,
            "--views",
        ),
        case("train batch 0", &["train", "--data", o, "--out", "m", "--batch", "0"], 2, "--batch"),
        case("train lr -1", &["train", "--data", o, "--out", "m", "--lr", "-1"], 2, "--lr"),
        case("train epochs 0", &["train", "--data", o, "--out", "m", "--epochs", "0"], 2, "--epochs"),
        case("serve off loopback", &["serve", "--data", o, "--bind", "0.0.0.0:0"], 2, "--token"),
    ]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn outputs_never_overwrite_inputs() {
    let dir = scratch("hostile", "overwrite");
    let left = dir.join("left.png");
    gray_png(&left, (16, 8), png::ColorType::Grayscale);
    let l = arg(&left);
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/fcn_dol.safetensors");
    let m = arg(&model);
    let scene = dir.join("ds/scene_000000");
    std::fs::create_dir_all(&scene).unwrap();
    std::fs::write(scene.join("scene.json"), b"{}").unwrap();
    let ckpt = scene.join("ck.safetensors");
    let same_left = dir.join("ds/../left.png");
    run(&[
        case(
            "stereo onto its left",
            &["stereo", "--left", l, "--right", l, "--num-disp", "16", "--out", arg(&same_left)],
            2,
            "overwrite",
        ),
        case(
            "segment onto its depth",
            &["segment", "--model", m, "--depth", l, "--click", "1,1", "--out", l],
            2,
            "overwrite",
        ),
        case(
            "segment onto its model",
            &["segment", "--model", m, "--depth", l, "--click", "1,1", "--out", m],
            2,
            "overwrite",
        ),
        case(
            "overlay = out",
            &[
                "segment",
                "--model",
                m,
                "--depth",
                l,
                "--click",
                "1,1",
                "--out",
                "o.png",
                "--overlay",
                "o.png",
            ],
            2,
            "--out",
        ),
        case(
            "eval json onto the weights",
            &["eval", "model", "--model", m, "--data", arg(&dir.join("ds")), "--json", m],
            2,
            "overwrite",
        ),
        case(
            "train checkpoint in a scene",
            &["train", "--data", arg(&dir.join("ds")), "--out", "m.safetensors", "--checkpoint", arg(&ckpt)],
            2,
            "scene folder",
        ),
        case(
            "serve out = data",
            &["serve", "--data", arg(&dir.join("ds")), "--out", arg(&dir.join("ds"))],
            2,
            "inside",
        ),
    ]);
    assert!(std::fs::metadata(&left).unwrap().len() > 0, "the input is intact");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sizes_from_files_are_checked_before_allocating() {
    let dir = scratch("hostile", "sizes");
    let (big_l, big_r) = (dir.join("bl.png"), dir.join("br.png"));
    gray_png(&big_l, (12000, 12000), png::ColorType::Grayscale);
    std::fs::copy(&big_l, &big_r).unwrap();
    let rgb = dir.join("rgb.png");
    gray_png(&rgb, (32, 8), png::ColorType::Rgb);
    let out = dir.join("d.pfm");
    run(&[
        case(
            "a 12000x12000 pair",
            &[
                "stereo",
                "--left",
                arg(&big_l),
                "--right",
                arg(&big_r),
                "--num-disp",
                "128",
                "--out",
                arg(&out),
            ],
            1,
            "side limit",
        ),
        case(
            "an RGB pair",
            &["stereo", "--left", arg(&rgb), "--right", arg(&rgb), "--num-disp", "16", "--out", arg(&out)],
            1,
            "--allow-lossy",
        ),
    ]);
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_corrupt_dataset_is_refused_or_remade() {
    let dir = scratch("hostile", "dataset");
    let root = dir.join("ds");
    let r = arg(&root);
    let gen = [
        "generate",
        "--out",
        r,
        "--scenes",
        "1",
        "--width",
        "64",
        "--height",
        "48",
        "--objects",
        "2",
        "--quiet",
    ];
    assert_eq!(pileseg(&gen).status.code(), Some(0));
    // A corrupt scene.json is a scene to make again, not a complete one.
    let meta = root.join("scene_000000/scene.json");
    let good = std::fs::read(&meta).unwrap();
    std::fs::write(&meta, &good[..good.len() / 2]).unwrap();
    assert_eq!(pileseg(&gen).status.code(), Some(0));
    assert_eq!(std::fs::read(&meta).unwrap(), good, "the scene was made again, the same bytes");
    // A dataset.json claiming 2^64 - 1 scenes is refused at once.
    let settings = root.join("dataset.json");
    let text = std::fs::read_to_string(&settings).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json["scenes"] = serde_json::json!(u64::MAX);
    std::fs::write(&settings, json.to_string()).unwrap();
    run(&[case("2^64 scenes", &["generate", "--out", r, "--scenes", "1", "--coco"], 1, "more than")]);
    std::fs::remove_dir_all(&dir).unwrap();
}
