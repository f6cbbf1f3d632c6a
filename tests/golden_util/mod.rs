//! Reading the committed golden files of `tests/golden/`.
#![allow(dead_code)]

use std::path::PathBuf;

/// `tests/golden/PATH`.
pub fn golden(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(path)
}

/// A golden file of raw little-endian float32 values.
pub fn floats(path: &str) -> Vec<f32> {
    let bytes = std::fs::read(golden(path)).unwrap();
    bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
}
