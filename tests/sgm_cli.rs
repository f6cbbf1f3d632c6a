//! `pileseg stereo` as other tools call it: PNG pair in (any bit depth), PFM out, exit
//! codes 0 / 1 (runtime error naming the file) / 2 (usage error).

mod sgm_support;

use pileseg::stereo::pfm::{read_pfm, write_pfm};
use pileseg::stereo::sgm::{match_pair, SgmParams};
use pileseg::Raster;
use std::process::Command;

fn pileseg(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pileseg")).args(args).output().expect("run pileseg")
}

#[test]
fn stereo_writes_the_library_result_and_reads_16_bit_pngs() {
    let dir = std::env::temp_dir().join(format!("pileseg-sgm-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = sgm_support::bench_scene(72, 40, 2.0, 16.0, 3);
    let (left, right, out) = (dir.join("l.png"), dir.join("r.png"), dir.join("d.pfm"));
    // 16-bit inputs: the CLI converts them to 8-bit grey, which gives the 8-bit values back.
    let wide = |r: &Raster<u8>| r.map(|&v| v as u16 * 257);
    pileseg::io::write_gray16(&left, &wide(&scene.left)).unwrap();
    pileseg::io::write_gray16(&right, &wide(&scene.right)).unwrap();
    let path = |p: &std::path::Path| p.to_str().unwrap().to_string();
    let run = pileseg(&[
        "--quiet",
        "stereo",
        "--left",
        &path(&left),
        "--right",
        &path(&right),
        "--num-disp",
        "16",
        "--min-disp",
        "2",
        "--out",
        &path(&out),
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
    let from_cli = read_pfm(&out).unwrap();
    let expected = match_pair(&scene.left, &scene.right, &SgmParams::with_range(2, 16)).unwrap();
    assert_eq!(
        from_cli.data.iter().map(|d| d.to_bits()).collect::<Vec<_>>(),
        expected.data.iter().map(|d| d.to_bits()).collect::<Vec<_>>()
    );
    assert!(from_cli.data.iter().any(|d| d.is_infinite()) && from_cli.data.iter().any(|d| d.is_finite()));

    // A negative minimum disparity parses.
    let run = pileseg(&[
        "--quiet",
        "stereo",
        "--left",
        &path(&left),
        "--right",
        &path(&right),
        "--num-disp",
        "16",
        "--min-disp",
        "-4",
        "--out",
        &path(&out),
    ]);
    assert_eq!(run.status.code(), Some(0));

    // Runtime errors: a missing file, a size mismatch; one line naming the file.
    let run = pileseg(&[
        "stereo",
        "--left",
        "/nonexistent/l.png",
        "--right",
        &path(&right),
        "--num-disp",
        "16",
        "--out",
        &path(&out),
    ]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("/nonexistent/l.png"));
    let small = dir.join("small.png");
    pileseg::io::write_gray8(&small, &Raster::filled(10, 10, 3u8)).unwrap();
    let run = pileseg(&[
        "stereo",
        "--left",
        &path(&left),
        "--right",
        &path(&small),
        "--num-disp",
        "16",
        "--out",
        &path(&out),
    ]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("small.png"));

    // Usage errors: a missing argument, a disparity count out of range.
    assert_eq!(
        pileseg(&["stereo", "--left", &path(&left), "--right", &path(&right), "--out", &path(&out)])
            .status
            .code(),
        Some(2)
    );
    let run = pileseg(&[
        "stereo",
        "--left",
        &path(&left),
        "--right",
        &path(&right),
        "--num-disp",
        "1",
        "--out",
        &path(&out),
    ]);
    assert_eq!(run.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pfm_files_round_trip_and_corrupt_files_name_the_file() {
    let dir = std::env::temp_dir().join(format!("pileseg-sgm-pfm-{}", std::process::id()));
    let path = dir.join("disp.pfm");
    let raster = Raster::from_vec(3, 2, vec![1.5, f32::INFINITY, -2.0, 0.0, 7.25, 1e-3]).unwrap();
    write_pfm(&path, &raster).unwrap();
    assert_eq!(read_pfm(&path).unwrap(), raster);
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 2]).unwrap();
    let msg = read_pfm(&path).unwrap_err().to_string();
    assert!(msg.contains("disp.pfm") && msg.contains("data bytes"), "{msg}");
    assert!(read_pfm(dir.join("missing.pfm")).unwrap_err().to_string().contains("missing.pfm"));
    std::fs::remove_dir_all(&dir).unwrap();
}
