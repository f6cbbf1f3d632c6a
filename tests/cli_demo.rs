//! `pileseg demo` end to end with the shipped weights embedded in the binary: it writes
//! its pictures and reports an IoU and a latency. Catches shipped weights that no longer
//! fit the model code (the input encoding or the architecture changed).

use std::process::Command;

#[test]
fn demo_runs_with_the_shipped_weights() {
    let dir = std::env::temp_dir().join(format!("pileseg_demo_{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_pileseg"))
        .args(["--quiet", "demo", "--out"])
        .arg(&dir)
        .output()
        .expect("run pileseg");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "demo failed: {}{}", stdout, String::from_utf8_lossy(&out.stderr));
    for name in ["ir.png", "depth.png", "contours.png", "overlay.png", "mask.png"] {
        assert!(dir.join(name).is_file(), "no {name} in {}", dir.display());
    }
    let iou: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("IoU vs exact mask: "))
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or_else(|| panic!("no IoU line in {stdout}"));
    assert!((0.0..=1.0).contains(&iou), "IoU {iou}");
    assert!(stdout.contains("click latency: "), "{stdout}");
    std::fs::remove_dir_all(&dir).unwrap();
}
