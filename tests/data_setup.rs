//! Setups: files round-trip through `setup --print`; ranges draw deterministically from
//! the scene seed, inside their ends, integer ends included, each field independent of
//! the others; nested objects merge field by field; every kind of bad file is a one-line
//! error naming the field; without ranges generation is byte for byte the old path; with
//! ranges every scene records its drawn settings and has their image size.

mod cli_util;

mod tree_util;

use cli_util::{arg, pileseg, scratch};
use pileseg::data::dataset::scene_seed;
use pileseg::data::{
    generate_dataset, generate_dataset_with_setup, read_scene, scene_dir, Dataset, GeneratorConfig,
    SceneGenerator, Setup, Shard,
};
use pileseg::stereo::RenderSettings;
use serde_json::{json, Value};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use tree_util::files;

const PRESETS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/setups");

fn presets() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(PRESETS)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    files
}

/// The value at a JSON path such as `render.read_noise_dn` or `bin_inner_m[1]`.
fn at<'a>(tree: &'a Value, path: &str) -> &'a Value {
    path.split('.').fold(tree, |v, part| match part.split_once('[') {
        Some((key, index)) => &v[key][index.trim_end_matches(']').parse::<usize>().unwrap()],
        None => &v[part],
    })
}

/// Small, quick scenes: 64×48, two or three objects, a short settling time.
fn small() -> GeneratorConfig {
    GeneratorConfig { objects: [2, 3], settle_limit_s: 1.0, ..GeneratorConfig::with_size(64, 48) }
}

#[test]
fn every_preset_loads_prints_and_round_trips() {
    let files = presets();
    assert!(files.len() >= 3, "{files:?}");
    for file in files {
        let setup = Setup::from_file(&file).unwrap_or_else(|e| panic!("{e}"));
        let out = pileseg(&["setup", "--print", "--setup", arg(&file)]);
        assert!(out.status.success(), "{}: {}", file.display(), String::from_utf8_lossy(&out.stderr));
        let printed: Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(&printed, setup.effective(), "{}", file.display());
        // print → parse → the same effective setup, and the same text again.
        let again = Setup::from_json(&printed).unwrap();
        assert_eq!(again.effective(), setup.effective(), "{}", file.display());
        assert_eq!(again.to_json_pretty().as_bytes(), &out.stdout[..]);
        assert_eq!(again.draw(3).unwrap(), setup.draw(3).unwrap());
        // The preset's own fields are in force, and each draw is valid.
        let given: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
        let drawn = serde_json::to_value(setup.draw(11).unwrap()).unwrap();
        for (key, value) in given.as_object().unwrap() {
            if !value.is_array() && !value.is_object() {
                assert_eq!(drawn[key].as_f64(), value.as_f64(), "{}: {key}", file.display());
            }
        }
    }
    // Without --setup: the defaults.
    let out = pileseg(&["setup", "--print"]);
    let printed: Value = serde_json::from_slice(&out.stdout).unwrap();
    let defaults: GeneratorConfig = serde_json::from_value(printed).unwrap();
    assert_eq!(defaults, GeneratorConfig::default());
}

#[test]
fn the_sensor_presets_have_their_data_sheet_figures() {
    let read = |name: &str| Setup::from_file(Path::new(PRESETS).join(name)).unwrap().draw(0).unwrap();
    for (name, baseline, hfov) in [
        ("realsense_d415.json", 0.055, 65.0),
        ("realsense_d435.json", 0.05, 87.0),
        ("realsense_d455.json", 0.095, 87.0),
    ] {
        let c = read(name);
        assert_eq!((c.width, c.height, c.baseline_m, c.hfov_deg), (1280, 720, baseline, hfov), "{name}");
        // Derived: the pattern at twice the image size, the projector midway.
        assert_eq!((c.projector.pattern_width, c.projector.pattern_height), (2560, 1440));
        assert_eq!(c.projector.offset_m, [baseline / 2.0, 0.0, 0.0]);
        assert!(c.projector.hfov_deg > hfov, "the pattern covers the image: {}", c.projector.hfov_deg);
        SceneGenerator::check(&c).unwrap();
    }
    // The broad ranges, against the defaults they scale.
    let wide = Setup::from_file(Path::new(PRESETS).join("wide.json")).unwrap();
    let tree = wide.effective();
    let d = GeneratorConfig::default();
    assert_eq!(at(tree, "camera_height_m"), &json!([0.6, 1.6]));
    assert_eq!(at(tree, "hfov_deg"), &json!([40.0, 70.0]));
    assert_eq!(at(tree, "baseline_m"), &json!([0.04, 0.15]));
    assert_eq!(at(tree, "bin_inner_m"), &json!([[0.3, 0.8], [0.3, 0.8]]));
    let range = |path: &str| (at(tree, path)[0].as_f64().unwrap(), at(tree, path)[1].as_f64().unwrap());
    assert_eq!(
        range("render.read_noise_dn"),
        (f64::from(d.render.read_noise_dn), 4.0 * f64::from(d.render.read_noise_dn))
    );
    let full_well = f64::from(d.render.full_well_electrons);
    assert_eq!(range("render.full_well_electrons"), (full_well / 4.0, full_well));
    let (lo, hi) = range("projector.dot_density");
    assert!(
        (lo - 0.5 * d.projector.dot_density).abs() < 1e-12
            && (hi - 1.5 * d.projector.dot_density).abs() < 1e-12
    );
    let (lo, hi) = range("bin_wall_height_m");
    assert!(lo > 0.0 && lo < d.bin_wall_height_m && hi > d.bin_wall_height_m && hi <= 0.5);
    // The camera's extremes make valid generators (a 0.6 m high, narrow, wide-baseline rig).
    let extreme = wide.with(&json!({"camera_height_m": 0.6, "hfov_deg": 40.0, "baseline_m": 0.15})).unwrap();
    SceneGenerator::check(&extreme.draw(0).unwrap()).unwrap();
}

#[test]
fn ranges_draw_deterministically_inside_their_ends() {
    let setup = Setup::from_file(Path::new(PRESETS).join("wide.json")).unwrap();
    let paths = setup.ranges();
    assert_eq!(paths.len(), 9, "{paths:?}");
    let draws: Vec<Value> = (0..40).map(|s| serde_json::to_value(setup.draw(s).unwrap()).unwrap()).collect();
    for seed in [0, 7, 39] {
        assert_eq!(
            serde_json::to_value(setup.draw(seed).unwrap()).unwrap(),
            draws[seed as usize],
            "same seed"
        );
    }
    for path in &paths {
        let ends = at(setup.effective(), path);
        let (lo, hi) = (ends[0].as_f64().unwrap(), ends[1].as_f64().unwrap());
        let values: Vec<f64> = draws.iter().map(|d| at(d, path).as_f64().unwrap()).collect();
        // f32 fields round to f32 after the draw; allow that rounding at the upper end.
        assert!(values.iter().all(|&v| v >= lo && v <= hi), "{path}: {values:?} outside [{lo}, {hi}]");
        let distinct: BTreeSet<u64> = values.iter().map(|v| v.to_bits()).collect();
        assert!(distinct.len() >= 35, "{path}: different seeds should differ, {} distinct", distinct.len());
        // Roughly uniform: the mean of 40 draws is near the middle (4.5 standard errors).
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let sd = (hi - lo) / 12f64.sqrt() / (values.len() as f64).sqrt();
        assert!((mean - (lo + hi) / 2.0).abs() < 4.5 * sd, "{path}: mean {mean} of [{lo}, {hi}]");
    }
    // Derived fields follow the drawn values in every scene.
    for d in &draws {
        let b = d["baseline_m"].as_f64().unwrap();
        assert_eq!(d["projector"]["offset_m"], json!([b / 2.0, 0.0, 0.0]));
        assert!(d["projector"]["hfov_deg"].as_f64().unwrap() > d["hfov_deg"].as_f64().unwrap());
    }
}

#[test]
fn integer_ranges_hit_both_ends_and_fields_draw_independently() {
    let setup =
        Setup::from_json(&json!({"width": [100, 103], "objects": [[1, 3], 5], "sgm_paths": 16})).unwrap();
    let mut widths = BTreeSet::new();
    let mut mins = BTreeSet::new();
    for seed in 0..200 {
        let c = setup.draw(seed).unwrap();
        widths.insert(c.width);
        mins.insert(c.objects[0]);
        assert_eq!(c.objects[1], 5);
        assert_eq!(c.projector.pattern_width, 2 * c.width, "the with_size rule, per scene");
        assert_eq!(c.projector.pattern_height, 960, "height not given: the default");
    }
    assert_eq!(widths, (100..=103).collect::<BTreeSet<_>>());
    assert_eq!(mins, (1..=3).collect::<BTreeSet<_>>());
    // Adding a range on another field, or giving fields in another order, leaves a field's draws alone.
    let alone = Setup::from_json(&json!({"camera_height_m": [0.6, 1.6]})).unwrap();
    let more = Setup::from_json(&json!({"baseline_m": [0.04, 0.15], "render": {"exposure": [0.5, 2.0]}, "camera_height_m": [0.6, 1.6]}))
        .unwrap();
    for seed in 0..30 {
        assert_eq!(alone.draw(seed).unwrap().camera_height_m, more.draw(seed).unwrap().camera_height_m);
    }
    // A range in code equals the same range in JSON; an explicit pattern size is kept.
    let coded = Setup::from_config(&GeneratorConfig::default()).with_range("width", 100u64, 103u64).unwrap();
    let json = Setup::from_json(&json!({"width": [100, 103]})).unwrap();
    assert_eq!(coded.effective(), json.effective());
    assert_eq!(coded.effective()["projector"]["pattern_width"], json!("auto"));
    let pinned =
        Setup::from_json(&json!({"width": [100, 103], "projector": {"pattern_width": 700}})).unwrap();
    assert!((0..20).all(|s| pinned.draw(s).unwrap().projector.pattern_width == 700));
}

#[test]
fn nested_objects_merge_field_by_field() {
    let setup =
        Setup::from_json(&json!({"render": {"read_noise_dn": 2.5}, "grasp": {"min_visible_fraction": 0.8}}))
            .unwrap();
    let d = GeneratorConfig::default();
    let mut expected = d.clone();
    expected.render = RenderSettings { read_noise_dn: 2.5, ..d.render };
    expected.grasp.min_visible_fraction = 0.8;
    assert_eq!(setup.draw(0).unwrap(), expected);
    assert!(!setup.has_ranges());
    assert_eq!(Setup::from_json(&json!({})).unwrap().draw(5).unwrap(), d);
    // A library user's own base: its values stay where the setup says nothing.
    let base = GeneratorConfig { friction: 0.8, ..small() };
    let over = Setup::from_config(&base).with(&json!({"render": {"exposure": [0.5, 1.5]}})).unwrap();
    let c = over.draw(1).unwrap();
    assert_eq!((c.friction, c.width, c.render.ambient), (0.8, 64, base.render.ambient));
    assert!((0.5..1.5).contains(&c.render.exposure));
}

/// The error of a setup file holding `text`, checked to be one line naming the file.
fn file_error(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    let e = Setup::from_file(&path).unwrap_err().to_string();
    assert!(!e.contains('\n'), "{e}");
    assert!(e.starts_with(&format!("{}: ", path.display())), "{e}");
    e[path.display().to_string().len() + 2..].to_string()
}

#[test]
fn bad_files_give_one_line_naming_the_field() {
    let dir = scratch("setup", "bad");
    let cases: &[(&str, &str, &str)] = &[
        (
            r#"{"render": {"read_nois_dn": 2}}"#,
            "render.read_nois_dn: unknown field (did you mean read_noise_dn?)",
            "read_noise_dn, samples_per_pixel",
        ),
        (
            r#"{"camera_hieght_m": 1}"#,
            "camera_hieght_m: unknown field (did you mean camera_height_m?)",
            "the settings are: ",
        ),
        (
            r#"{"render": {"read_noise_dn": "2"}}"#,
            "render.read_noise_dn: \"2\" is a string; expected a number",
            "",
        ),
        (r#"{"width": "640"}"#, "width: \"640\" is a string; expected a whole number", ""),
        (r#"{"width": 640.5}"#, "width: 640.5 is not a whole number", ""),
        (r#"{"render": 3}"#, "render: 3 is a number; expected an object", ""),
        (r#"{"render": {"shadows": 1}}"#, "render.shadows: 1 is a number; expected a boolean", ""),
        (r#"{"baseline_m": [0.15, 0.04]}"#, "baseline_m: the range [0.15, 0.04] has lo > hi", ""),
        (r#"{"render": {"shadows": [false, true]}}"#, "render.shadows: cannot be a range", "a boolean"),
        (r#"{"kind": ["multi", "mono"]}"#, "kind: cannot be a range", "a string"),
        (r#"{"bin_inner_m": [0.5]}"#, "bin_inner_m: has 1 values; expected 2", ""),
        (r#"{"hfov_deg": [40, 50, 60]}"#, "hfov_deg: [40,50,60] has 3 values; a range is [lo, hi]", ""),
        (
            r#"{"camera_height_m": 1000}"#,
            "camera_height_m: 1000 m is not in (0, 20]",
            "is this in millimetres? the field is in metres",
        ),
        (r#"{"bin_inner_m": [500, 400]}"#, "bin_inner_m[0]: 500 m is not in (0, 10]", "millimetres"),
        (r#"{"hfov_deg": 0.785}"#, "hfov_deg: ", "is this in radians? the field is in degrees"),
        (r#"{"render": {"read_noise_dn": -1}}"#, "render.read_noise_dn: ", "-1 must be finite and >= 0"),
        (r#"{"sgm_paths": 5}"#, "sgm_paths: ", "5 is not 4, 8 or 16"),
        (r#"{"kind": "triple"}"#, "kind: ", "unknown variant `triple`"),
        (r#"{"baseline_m": [0.05, 3.0]}"#, "baseline_m: upper end of the range: 3 m is not in (0, 2]", ""),
        (r#"{"width": [8, 640]}"#, "width: lower end of the range: ", "8x480"),
        (r#"{"objects": [[5, 40], 30]}"#, "objects: upper end of the range: ", "[40, 30]"),
        (r#"[1, 2]"#, "a setup is a JSON object of settings", ""),
    ];
    for (i, (text, starts, contains)) in cases.iter().enumerate() {
        let e = file_error(&dir, &format!("s{i}.json"), text);
        assert!(e.starts_with(starts), "{text}: {e}");
        assert!(e.contains(contains), "{text}: {e}");
    }
    // Not JSON: the line of the syntax error.
    let path = dir.join("syntax.json");
    std::fs::write(&path, "{\n  \"width\": 640,\n  \"height\" 480\n}\n").unwrap();
    let e = Setup::from_file(&path).unwrap_err().to_string();
    assert!(e.starts_with(&format!("{}:3: not JSON", path.display())), "{e}");
    // Through the binary: exit 1, one line on stderr naming the file and the field.
    let bad = dir.join("s12.json");
    for args in [
        vec!["setup", "--print", "--setup", arg(&bad)],
        vec!["--quiet", "generate", "--out", arg(&dir), "--scenes", "1", "--setup", arg(&bad)],
    ] {
        let out = pileseg(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains("s12.json: camera_height_m: 1000 m"), "{stderr}");
    }
    assert!(!dir.join("dataset.json").exists(), "nothing generated");
    // Usage errors: exit 2.
    assert_eq!(pileseg(&["setup"]).status.code(), Some(2));
    assert_eq!(pileseg(&["setup", "--print", "--setup"]).status.code(), Some(2));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn drawn_settings_are_checked_per_scene() {
    // Both ends and the middle are valid ([1, 20], [25, 30], [13, 25]), some draws are not.
    let setup = Setup::from_json(&json!({"objects": [[1, 25], [20, 30]]})).unwrap();
    let results: Vec<_> = (0..300).map(|seed| (seed, setup.draw(seed))).collect();
    let failed: Vec<_> = results.iter().filter(|(_, r)| r.is_err()).collect();
    assert!(!failed.is_empty() && failed.len() < 60, "{} of 300 draws fail", failed.len());
    for (seed, r) in &results {
        match r {
            Ok(c) => assert!(c.objects[0] <= c.objects[1]),
            Err(e) => {
                let e = e.to_string();
                assert!(e.contains(&format!("seed {seed}")) && e.contains("objects"), "{e}");
            }
        }
    }
}

#[test]
fn without_ranges_generation_is_the_old_path_byte_for_byte() {
    let root = scratch("setup", "same");
    let (old, new, cli_old, cli_new) =
        (root.join("old"), root.join("new"), root.join("cli_old"), root.join("cli_new"));
    let config = small();
    generate_dataset(&old, &SceneGenerator::new(&config).unwrap(), 3, 2, Shard::ALL, &|_, _| {}).unwrap();
    let setup = Setup::from_config(&config);
    generate_dataset_with_setup(&new, &setup, 3, 2, Shard::ALL, &|_, _| {}).unwrap();
    let reference = files(&old);
    assert_eq!(reference.len(), 1 + 8 * 2);
    assert!(files(&new) == reference, "a setup without ranges changed the scenes");
    let text = String::from_utf8(reference["scene_000001/scene.json"].clone()).unwrap();
    assert!(!text.contains("\"setup\""), "no setup key without ranges");
    assert!(!String::from_utf8_lossy(&reference["dataset.json"]).contains("\"setup\""));
    // The binary: options alone, and a setup file giving the same settings (no ranges).
    let file = root.join("same.json");
    std::fs::write(&file, r#"{"objects": [2, 2], "settle_limit_s": 1.0}"#).unwrap();
    let common = ["--quiet", "generate", "--scenes", "1", "--seed", "4", "--width", "64", "--height", "48"];
    let run = |out: &Path, extra: &[&str]| {
        let mut args: Vec<&str> = common.to_vec();
        args.extend(["--out", arg(out)]);
        args.extend(extra);
        let o = pileseg(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&cli_old, &["--objects", "2"]);
    run(&cli_new, &["--setup", arg(&file)]);
    // The options alone use the default settle limit; the library call with it must agree.
    let lib = root.join("lib");
    let c = GeneratorConfig { objects: [2, 2], ..GeneratorConfig::with_size(64, 48) };
    generate_dataset(&lib, &SceneGenerator::new(&c).unwrap(), 4, 1, Shard::ALL, &|_, _| {}).unwrap();
    assert!(files(&cli_old) == files(&lib), "the options path changed");
    let c = GeneratorConfig { settle_limit_s: 1.0, ..c };
    std::fs::remove_dir_all(&lib).unwrap();
    generate_dataset(&lib, &SceneGenerator::new(&c).unwrap(), 4, 1, Shard::ALL, &|_, _| {}).unwrap();
    assert!(files(&cli_new) == files(&lib), "the setup file path differs from its settings");
    std::fs::remove_dir_all(root).unwrap();
}

#[test]
fn a_dataset_with_ranges_records_each_scenes_drawn_settings() {
    let root = scratch("setup", "ranges");
    let out = root.join("data");
    let setup = Setup::from_config(&small())
        .with(&json!({"width": [48, 80], "height": [32, 56], "camera_height_m": [0.8, 1.2], "render": {"read_noise_dn": [0.5, 2.0]}}))
        .unwrap();
    let report = generate_dataset_with_setup(&out, &setup, 8, 3, Shard::ALL, &|_, _| {}).unwrap();
    assert_eq!(report.generated, 3);
    let dataset = Dataset::open(&out).unwrap();
    assert_eq!(dataset.settings.setup.as_ref(), Some(setup.effective()));
    assert_eq!(dataset.settings.config, setup.nominal().unwrap());
    assert_eq!((dataset.settings.config.width, dataset.settings.config.height), (64, 44), "the middle");
    let mut sizes = BTreeSet::new();
    for index in 0..3 {
        let scene = read_scene(&scene_dir(&out, index)).unwrap();
        let drawn = setup.draw(scene_seed(8, index)).unwrap();
        assert_eq!(scene.meta.setup.as_ref(), Some(&drawn), "scene {index}");
        assert_eq!(scene.left.size(), (drawn.width, drawn.height));
        assert_eq!(scene.depth.size(), (drawn.width, drawn.height));
        assert_eq!(scene.meta.intrinsics.width, drawn.width);
        assert_eq!(scene.meta.projector, drawn.projector);
        let png = pileseg::io::read_gray8(scene_dir(&out, index).join("right.png")).unwrap();
        assert_eq!(png.size(), (drawn.width, drawn.height));
        sizes.insert((drawn.width, drawn.height));
        // The scene is the one a generator with the drawn settings makes from its seed.
        let (alone, _) = SceneGenerator::new(&drawn).unwrap().generate(scene_seed(8, index)).unwrap();
        assert!(alone.left == scene.left && alone.labels == scene.labels, "scene {index}");
    }
    assert!(sizes.len() > 1, "three draws of the size, all equal: {sizes:?}");
    // Resuming skips every scene and leaves the bytes; another setup on the root is refused.
    let before = files(&out);
    let again = generate_dataset_with_setup(&out, &setup, 8, 3, Shard::ALL, &|_, _| {}).unwrap();
    assert_eq!((again.generated, again.skipped), (0, 3));
    assert!(files(&out) == before);
    // Shards draw the same settings: scene i's come from its own seed.
    let sharded = root.join("sharded");
    for shard in ["0/2", "1/2"] {
        generate_dataset_with_setup(&sharded, &setup, 8, 3, shard.parse().unwrap(), &|_, _| {}).unwrap();
    }
    assert!(files(&sharded) == before, "sharded generation differs");
    let other = setup.with(&json!({"camera_height_m": [0.9, 1.2]})).unwrap();
    let e = generate_dataset_with_setup(&out, &other, 8, 3, Shard::ALL, &|_, _| {}).unwrap_err().to_string();
    assert!(e.contains("dataset.json"), "{e}");

    // The binary: explicit options override the file, ranges and all.
    let file = root.join("cell.json");
    std::fs::write(&file, r#"{"width": [48, 80], "height": 40, "objects": [2, 3], "settle_limit_s": 1.0}"#)
        .unwrap();
    let cli = root.join("cli");
    let o = pileseg(&[
        "--quiet",
        "generate",
        "--out",
        arg(&cli),
        "--scenes",
        "2",
        "--setup",
        arg(&file),
        "--height",
        "36",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for index in 0..2 {
        let scene = read_scene(&scene_dir(&cli, index)).unwrap();
        let drawn = scene.meta.setup.unwrap();
        assert_eq!(drawn.height, 36, "--height overrides the file");
        assert!((48..=80).contains(&drawn.width));
        assert_eq!(scene.left.size(), (drawn.width, 36));
    }
    std::fs::remove_dir_all(root).unwrap();
}

#[test]
fn unit_checks_name_the_field_and_the_likely_unit() {
    let d = GeneratorConfig::default();
    let cases = [
        (GeneratorConfig { camera_height_m: 1000.0, ..d.clone() }, "camera_height_m", "millimetres"),
        (GeneratorConfig { baseline_m: 55.0, ..d.clone() }, "baseline_m", "millimetres"),
        (GeneratorConfig { bin_wall_height_m: 200.0, ..d.clone() }, "bin_wall_height_m", "millimetres"),
        (GeneratorConfig { hfov_deg: 0.8, ..d.clone() }, "hfov_deg", "radians"),
        (GeneratorConfig { hfov_deg: 175.0, ..d.clone() }, "hfov_deg", "(1, 170)"),
        (GeneratorConfig { restitution: 1.5, ..d.clone() }, "restitution", "[0, 1]"),
        (GeneratorConfig { settle_limit_s: 0.0, ..d.clone() }, "settle_limit_s", "(0, 600]"),
    ];
    for (config, field, hint) in cases {
        let e = config.validate().unwrap_err().to_string();
        assert!(e.starts_with(&format!("invalid {field}: ")) && e.contains(hint), "{e}");
    }
    let mut offset = d.clone();
    offset.projector.offset_m = [50.0, 0.0, 0.0];
    assert!(offset.validate().unwrap_err().to_string().contains("projector.offset_m"));
    // The limits themselves are valid.
    let edge = GeneratorConfig { camera_height_m: 20.0, baseline_m: 2.0, hfov_deg: 169.0, ..d };
    edge.validate().unwrap();
}
