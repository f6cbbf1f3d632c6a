//! Weights files: round trip, the config in the metadata, and clear errors (not panics)
//! for truncated, foreign and mismatched files.

use pileseg::nn::unet::{Unet, UnetConfig};
use pileseg::nn::{load_weights, read_weights, save_weights, ParamStore};
use pileseg::tensor::Tensor;
use pileseg::Error;
use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pileseg-nn-weights-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn small(widths: Vec<usize>, seed: u64) -> (ParamStore, Unet) {
    let mut store = ParamStore::new();
    let net = Unet::new(&mut store, UnetConfig { in_channels: 2, out_channels: 2, widths }, seed).unwrap();
    (store, net)
}

fn format_message(e: Error) -> String {
    match e {
        Error::Format { .. } => e.to_string(),
        other => panic!("expected a Format error, got {other:?}"),
    }
}

#[test]
fn round_trip_keeps_names_shapes_values_and_config() {
    let dir = temp_dir("round");
    let path = dir.join("model.safetensors");
    let (store, net) = small(vec![3, 5], 1);
    save_weights(&store, &path, &net.config_json()).unwrap();
    let (mut other, _) = small(vec![3, 5], 2);
    assert_ne!(other.get(other.id("enc1.0.weight").unwrap()), store.get(store.id("enc1.0.weight").unwrap()));
    let config = load_weights(&mut other, &path).unwrap();
    assert_eq!(serde_json::from_str::<UnetConfig>(&config).unwrap(), *net.config());
    for ((_, n1, t1), (_, n2, t2)) in store.iter().zip(other.iter()) {
        assert_eq!((n1, t1), (n2, t2));
    }
    let file = read_weights(&path).unwrap();
    assert_eq!(file.metadata["format"], "pt");
    assert_eq!(file.tensors.len(), store.len());
    // Saving again replaces the file atomically: no temporary file left behind.
    save_weights(&store, &path, "{}").unwrap();
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("model.safetensors")]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn truncated_file_names_the_file_and_the_tensor() {
    let dir = temp_dir("truncated");
    let path = dir.join("cut.safetensors");
    let (mut store, net) = small(vec![3, 5], 1);
    save_weights(&store, &path, &net.config_json()).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let before = store.get(store.id("head.weight").unwrap()).clone();
    std::fs::write(&path, &bytes[..bytes.len() - 10]).unwrap();
    let msg = format_message(load_weights(&mut store, &path).unwrap_err());
    assert!(msg.contains("cut.safetensors") && msg.contains("truncated") && msg.contains('`'), "{msg}");
    assert_eq!(store.get(store.id("head.weight").unwrap()), &before, "the store is unchanged on error");
    std::fs::write(&path, &bytes[..20]).unwrap();
    let msg = format_message(load_weights(&mut store, &path).unwrap_err());
    assert!(msg.contains("cut.safetensors") && msg.contains("header"), "{msg}");
    std::fs::write(&path, b"not a weights file at all").unwrap();
    assert!(format_message(load_weights(&mut store, &path).unwrap_err()).contains("cut.safetensors"));
    assert!(matches!(load_weights(&mut store, dir.join("absent.safetensors")), Err(Error::Io { .. })));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn another_architecture_is_a_clear_error() {
    let dir = temp_dir("arch");
    let path = dir.join("wide.safetensors");
    let (wide, net) = small(vec![4, 6], 1);
    save_weights(&wide, &path, &net.config_json()).unwrap();
    let (mut narrow, _) = small(vec![3, 6], 1);
    let msg = format_message(load_weights(&mut narrow, &path).unwrap_err());
    assert!(
        msg.contains("wide.safetensors") && msg.contains("`enc1.0.weight`") && msg.contains("[4, 2, 3, 3]"),
        "{msg}"
    );
    let (mut deeper, _) = small(vec![4, 6, 8], 1);
    let msg = format_message(load_weights(&mut deeper, &path).unwrap_err());
    assert!(msg.contains("missing"), "{msg}");
    let (mut shallower, _) = small(vec![4], 1);
    let msg = format_message(load_weights(&mut shallower, &path).unwrap_err());
    assert!(msg.contains("not part of this model"), "{msg}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn duplicate_names_are_refused() {
    let mut store = ParamStore::new();
    store.add("a", Tensor::zeros(&[1])).unwrap();
    assert!(store.add("a", Tensor::zeros(&[1])).is_err());
}

#[test]
fn the_same_weights_give_the_same_bytes() {
    // The safetensors crate writes its header from hash maps, whose order changes from one
    // map to the next; the files must not.
    let dir = temp_dir("bytes");
    let (store, net) = small(vec![3, 5], 1);
    let files: Vec<Vec<u8>> = (0..8)
        .map(|i| {
            let path = dir.join(format!("m{i}.safetensors"));
            save_weights(&store, &path, &net.config_json()).unwrap();
            std::fs::read(&path).unwrap()
        })
        .collect();
    assert!(files.iter().all(|f| *f == files[0]));
    // The header's keys are sorted, the metadata's too, and the file still loads.
    let n = u64::from_le_bytes(files[0][..8].try_into().unwrap()) as usize;
    let header = std::str::from_utf8(&files[0][8..8 + n]).unwrap();
    assert!(header.starts_with(r#"{"__metadata__":{"config":"#), "{}", &header[..60]);
    assert!(header.find(r#""format":"pt""#).unwrap() < header.find("enc1.0.weight").unwrap());
    let (mut other, _) = small(vec![3, 5], 2);
    load_weights(&mut other, dir.join("m3.safetensors")).unwrap();
    assert_eq!(other.get(other.id("enc1.0.weight").unwrap()), store.get(store.id("enc1.0.weight").unwrap()));
    std::fs::remove_dir_all(&dir).unwrap();
}
