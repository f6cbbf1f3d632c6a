//! The seed corpora of the fuzz targets (`fuzz/corpus/TARGET/`, written by `tools/
//! examples/fuzz_corpus.rs`) are valid inputs of their loaders, so fuzzing starts from files that
//! reach past the first check.

use pileseg::data::{decode_depth_png, CameraFile, CameraQuery, DatasetSettings, SceneMeta, Setup};
use pileseg::geom::mesh_io::{parse_obj, parse_ply, parse_stl};
use pileseg::model::{checkpoint_from_bytes, FcnDol};
use pileseg::stereo::pfm::decode_pfm;
use std::path::{Path, PathBuf};

/// The seeds of `target`, sorted by name; at least one.
fn seeds(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/corpus").join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no seed in {}", dir.display());
    files
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            assert!(bytes.len() < 100_000, "{}: {} bytes", p.display(), bytes.len());
            (p, bytes)
        })
        .collect()
}

fn text(path: &Path, bytes: &[u8]) -> String {
    String::from_utf8(bytes.to_vec()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn model_and_mesh_seeds_load() {
    for (p, b) in seeds("weights") {
        FcnDol::from_bytes(&b, &p).unwrap();
    }
    for (p, b) in seeds("checkpoint") {
        checkpoint_from_bytes(&b, &p).unwrap();
    }
    for (p, b) in seeds("obj") {
        parse_obj(&text(&p, &b), &p).unwrap();
    }
    for (p, b) in seeds("stl") {
        parse_stl(&b, &p).unwrap();
    }
    let plys: Vec<_> = seeds("ply").into_iter().map(|(p, b)| parse_ply(&b, &p).unwrap()).collect();
    assert!(plys.windows(2).all(|w| w[0] == w[1]), "the three PLY encodings differ");
}

#[test]
fn image_and_json_seeds_load() {
    for (p, b) in seeds("depth_png") {
        decode_depth_png(&b, &p.display().to_string(), 0.1, true).unwrap();
    }
    for (p, b) in seeds("pfm") {
        decode_pfm(&b).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    }
    for (p, b) in seeds("scene_json") {
        serde_json::from_slice::<SceneMeta>(&b).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    }
    for (p, b) in seeds("dataset_json") {
        serde_json::from_slice::<DatasetSettings>(&b).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    }
    for (p, b) in seeds("setup") {
        let json: serde_json::Value = serde_json::from_slice(&b).unwrap();
        Setup::from_json(&json).unwrap_or_else(|e| panic!("{}: {e}", p.display())).nominal().unwrap();
    }
    let query = CameraQuery { image_id: None, image_size: Some((640, 480)) };
    for (p, b) in seeds("camera_json") {
        CameraFile::from_json_str(&text(&p, &b), &p, &query).unwrap();
    }
}

#[cfg(feature = "serve")]
#[test]
fn serve_request_seeds_parse() {
    use pileseg::serve::http::split_target;
    use pileseg::serve::state::{clicks_field, mask_field, threshold_field};
    for (p, b) in seeds("serve_request") {
        let text = text(&p, &b);
        let (target, body) = text.split_once('\n').unwrap();
        assert!(split_target(target).is_ok(), "{}: target {target:?}", p.display());
        let json: serde_json::Value = serde_json::from_str(body).unwrap();
        assert!(clicks_field(&json["clicks"]).is_ok(), "{}: clicks", p.display());
        assert!(threshold_field(&json["threshold"]).is_ok(), "{}: threshold", p.display());
        if !json["prev_mask_png"].is_null() {
            assert!(
                mask_field(&json["prev_mask_png"], "prev_mask_png", (64, 48)).is_ok(),
                "{}: mask",
                p.display()
            );
        }
    }
}
