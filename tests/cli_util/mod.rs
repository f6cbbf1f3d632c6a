//! Helpers shared by the tests that run the `pileseg` binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh scratch folder for test `name` of the suite `suite`, unique to this process.
pub fn scratch(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pileseg-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the `pileseg` binary with `args`.
pub fn pileseg(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pileseg")).args(args).output().unwrap()
}

/// A path as a command-line argument.
pub fn arg(p: &Path) -> &str {
    p.to_str().unwrap()
}
