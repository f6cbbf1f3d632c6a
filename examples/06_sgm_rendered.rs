//! Semi-global matching on a rendered pair: the bench scene of `benches/README.md`
//! ("Ray-tracing scene") seen by the bench rig, matched with the default parameters,
//! scored against the exact depth.
//!
//! `cargo run --release --example 06_sgm_rendered -- [OUT_DIR] [SEED] [WIDTH HEIGHT]`
//! (defaults: no files, seed 7, 640×480). With `OUT_DIR` it writes `left.png`,
//! `right.png`, `gt.pfm` (exact disparity, `inf` = no surface) and `disp.pfm`, the pair
//! `tools/sgm_compare.py` compares with OpenCV. Prints density, bad-2.0 and the fraction
//! of pixels whose depth is within 2 mm of the exact depth.

use pileseg::stereo::bench_scene::{bench_rig, bench_scene30};
use pileseg::stereo::pfm::write_pfm;
use pileseg::stereo::sgm::{match_depth, SgmParams};
use pileseg::stereo::{RenderSettings, Renderer};
use pileseg::Result;
use std::time::Instant;

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = args.first().filter(|a| !a.is_empty()).cloned();
    let seed = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(7);
    let width = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(640);
    let height = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(480);
    let scene = bench_scene30(seed)?;
    let rig = bench_rig(width, height);
    let pair = Renderer::new(&scene, &rig, &RenderSettings::default())?.render_stereo();
    let gt_disparity = pair.depth_m.map(|&z| rig.disparity_from_depth(f64::from(z)) as f32);
    let finite: Vec<f32> = gt_disparity.data.iter().copied().filter(|d| d.is_finite()).collect();
    let (lo, hi) = finite.iter().fold((f32::MAX, f32::MIN), |(a, b), &d| (a.min(d), b.max(d)));
    let (min_disp, num_disp) = bench_range(width);
    println!(
        "{width}x{height}, exact disparities {lo:.1}..{hi:.1} px, searched [{min_disp}, {})",
        min_disp + num_disp as i32
    );
    let params = SgmParams::with_range(min_disp, num_disp);
    let start = Instant::now();
    let (disparity, depth) = match_depth(&pair.left, &pair.right, &rig, &params)?;
    println!("matched in {:.1} ms", start.elapsed().as_secs_f64() * 1e3);
    let known: Vec<usize> =
        (0..gt_disparity.data.len()).filter(|&i| gt_disparity.data[i].is_finite()).collect();
    let n = known.len() as f64;
    let valid = known.iter().filter(|&&i| disparity.data[i].is_finite()).count() as f64;
    let good2 =
        known.iter().filter(|&&i| (disparity.data[i] - gt_disparity.data[i]).abs() <= 2.0).count() as f64;
    let within_2mm =
        known.iter().filter(|&&i| (depth.data[i] - pair.depth_m.data[i]).abs() <= 0.002).count() as f64;
    println!(
        "density {:.1}%, bad-2.0 {:.1}% (invalid counted as bad), depth within 2 mm {:.1}% of pixels with exact depth",
        100.0 * valid / n,
        100.0 * (1.0 - good2 / n),
        100.0 * within_2mm / n
    );
    if let Some(dir) = out {
        pileseg::io::write_gray8(format!("{dir}/left.png"), &pair.left)?;
        pileseg::io::write_gray8(format!("{dir}/right.png"), &pair.right)?;
        write_pfm(format!("{dir}/gt.pfm"), &gt_disparity)?;
        write_pfm(format!("{dir}/disp.pfm"), &disparity)?;
    }
    Ok(())
}

/// The disparity range of the bench: 128 disparities from `fx · B / 1.2 m` (the bench rig
/// looks down from 1 m, so the floor is at about `fx · B` px and objects are nearer).
fn bench_range(width: usize) -> (i32, usize) {
    let fx_b = width as f64 / 0.6 * 0.1;
    ((fx_b / 1.2).floor() as i32, 128.min(width / 2))
}
