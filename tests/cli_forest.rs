//! `pileseg forest`, `pileseg edges` and `pileseg eval model` on a forest: trained on a
//! small generated dataset, the forest's contour map of a scene scores well above chance,
//! the same map comes from `edges` as from the library, and bad inputs fail cleanly.

mod cli_util;
use cli_util::{arg, pileseg, scratch};

#[test]
fn forest_trains_detects_and_scores_from_the_command_line() {
    let dir = scratch("cli_forest", "run");
    let data = dir.join("data");
    let o = pileseg(&[
        "--quiet",
        "generate",
        "--out",
        arg(&data),
        "--scenes",
        "3",
        "--seed",
        "4",
        "--width",
        "160",
        "--height",
        "120",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let forest = dir.join("forest.safetensors");
    let report = dir.join("train.json");
    let o = pileseg(&[
        "--quiet",
        "forest",
        "--data",
        arg(&data),
        "--maps",
        "2",
        "--patches",
        "2000",
        "--trees",
        "2",
        "--out",
        arg(&forest),
        "--json",
        arg(&report),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    assert_eq!(r["patches"].as_array().unwrap().len(), 2);

    // edges writes the library's map, quantised to 8 bits.
    let depth = data.join("scene_000002/depth.png");
    let out = dir.join("edges.png");
    let o = pileseg(&["edges", "--model", arg(&forest), "--depth", arg(&depth), "--out", arg(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png = pileseg::io::read_gray8(&out).unwrap();
    let f = pileseg::forest::StructuredForest::load(&forest).unwrap();
    let scene = pileseg::data::read_scene(&data.join("scene_000002")).unwrap();
    let want = f.detect(&scene.depth_m()).unwrap();
    assert_eq!(png.size(), (160, 120));
    for (&p, &w) in png.data.iter().zip(&want.data) {
        assert_eq!(p, (w.clamp(0.0, 1.0) * 255.0).round() as u8);
    }

    // eval model scores the forest's contours on the scene it did not see.
    let held = dir.join("held");
    std::fs::create_dir_all(&held).unwrap();
    std::fs::rename(data.join("scene_000002"), held.join("scene_000000")).unwrap();
    let json = dir.join("eval.json");
    let o = pileseg(&[
        "--quiet",
        "eval",
        "model",
        "--model",
        arg(&forest),
        "--data",
        arg(&held),
        "--json",
        arg(&json),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let f_ods = e["contours"]["ods"]["f"].as_f64().unwrap();
    assert!(f_ods > 0.4, "ODS F {f_ods}");
    assert!(e.get("instances").is_none());

    // A network's contour head through the same command.
    let o = pileseg(&[
        "edges",
        "--model",
        concat!(env!("CARGO_MANIFEST_DIR"), "/assets/fcn_dol.safetensors"),
        "--depth",
        arg(&held.join("scene_000000/depth.png")),
        "--out",
        arg(&dir.join("net.png")),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    // Bad inputs: an output onto the input, a file that is neither.
    let o = pileseg(&["edges", "--model", arg(&forest), "--depth", arg(&out), "--out", arg(&out)]);
    assert_eq!(o.status.code(), Some(2));
    let o = pileseg(&[
        "edges",
        "--model",
        arg(&report),
        "--depth",
        arg(&depth),
        "--out",
        arg(&dir.join("x.png")),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    let o = pileseg(&["forest", "--data", arg(&data), "--out", arg(&dir.join("f.st")), "--patches", "1"]);
    assert_eq!(o.status.code(), Some(2));
}
