//! End-to-end semi-global matching on synthetic pairs with exact ground truth.

mod sgm_support;

use pileseg::stereo::sgm::{match_pair, match_raw, Paths, SgmParams};
use pileseg::Raster;
use sgm_support::{render, shifted_pair, Layer};

/// Interior pixels: at least `margin` from every border and from the left band where
/// the right pixel may fall outside the image.
fn interior(w: usize, h: usize, margin: usize, max_disp: usize) -> impl Iterator<Item = (usize, usize)> {
    (margin..h - margin).flat_map(move |y| (margin + max_disp..w - margin).map(move |x| (x, y)))
}

/// Mean absolute error and the fractions within 0.1 px and within 0.5 px (invalid = off).
fn shift_errors(shift: f64, seed: u64, params: &SgmParams) -> (f64, f64, f64) {
    let scene = shifted_pair(96, 48, shift, seed);
    let disparity = match_pair(&scene.left, &scene.right, params).unwrap();
    let errors: Vec<f64> =
        interior(96, 48, 5, 16).map(|(x, y)| (*disparity.get(x, y) as f64 - shift).abs()).collect();
    let n = errors.len() as f64;
    let within = |t: f64| errors.iter().filter(|&&e| e < t).count() as f64 / n;
    (errors.iter().filter(|e| e.is_finite()).sum::<f64>() / n, within(0.1), within(0.5))
}

#[test]
fn integer_shift_is_recovered_everywhere_inside() {
    let (mean, tenth, half) = shift_errors(7.0, 1, &SgmParams::with_range(0, 16));
    assert!(
        half > 0.999 && mean < 0.05 && tenth > 0.9,
        "mean {mean:.3}, {tenth:.3} within 0.1, {half:.3} within 0.5"
    );
}

#[test]
fn fractional_shift_is_recovered_to_a_tenth_of_a_pixel() {
    for (seed, shift) in [(2, 5.25), (3, 9.5), (4, 3.7), (5, 11.1)] {
        let params = SgmParams { median: false, ..SgmParams::with_range(0, 16) };
        let (mean, tenth, half) = shift_errors(shift, seed, &params);
        assert!(
            half > 0.999 && mean < 0.1 && tenth > 0.8,
            "shift {shift}: mean {mean:.3}, {tenth:.3} within 0.1 px"
        );
        // With the median (the default) the error only shrinks.
        let (with_median, _, _) = shift_errors(shift, seed, &SgmParams::with_range(0, 16));
        assert!(with_median < mean + 0.01, "shift {shift}: {with_median:.3} with the median");
    }
    // Fitting the aggregated costs instead is visibly worse: why the window is the default.
    let on_costs = SgmParams { median: false, subpixel_window: 0, ..SgmParams::with_range(0, 16) };
    assert!(shift_errors(5.25, 2, &on_costs).0 > 0.12);
}

#[test]
fn slanted_plane_is_recovered_with_sub_pixel_accuracy() {
    let big = (-300.0, 400.0, -10.0, 80.0);
    let scene = render(120, 64, &[Layer::new(big, (4.0, 0.05, 0.03), 5)]);
    let disparity = match_pair(&scene.left, &scene.right, &SgmParams::with_range(0, 16)).unwrap();
    let errors: Vec<f64> = interior(120, 64, 5, 16)
        .map(|(x, y)| (*disparity.get(x, y) as f64 - *scene.disparity.get(x, y) as f64).abs())
        .collect();
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    assert!(mean < 0.15, "mean error {mean:.3} px on a slanted plane");
}

#[test]
fn occluded_pixels_are_flagged_by_the_left_right_check() {
    let (w, h) = (128, 64);
    let layers = [
        Layer::new((-300.0, 500.0, -10.0, 80.0), (4.0, 0.0, 0.0), 6),
        Layer::new((60.0, 100.0, 16.0, 48.0), (16.0, 0.0, 0.0), 7),
    ];
    let scene = render(w, h, &layers);
    let unfiltered = SgmParams { speckle_size: 0, median: false, ..SgmParams::with_range(0, 24) };
    let no_check =
        match_pair(&scene.left, &scene.right, &SgmParams { lr_max_diff: None, ..unfiltered.clone() })
            .unwrap();
    let checked = match_pair(&scene.left, &scene.right, &unfiltered).unwrap();
    let (mut occluded, mut flagged, mut visible, mut kept) = (0, 0, 0, 0);
    for (x, y) in interior(w, h, 6, 24) {
        let correct = (*checked.get(x, y) - *scene.disparity.get(x, y)).abs() < 1.0;
        if *scene.occluded.get(x, y) {
            occluded += 1;
            flagged += usize::from(checked.get(x, y).is_infinite());
        } else if !(58..=62).contains(&x) && !(14..=18).contains(&y) && !(46..=50).contains(&y) {
            visible += 1;
            kept += usize::from(correct);
        }
    }
    // The foreground hides a 12-pixel band of background just left of it in the right view.
    assert!(occluded >= 12 * 30, "{occluded} occluded pixels");
    assert!(flagged as f64 > 0.8 * occluded as f64, "{flagged} of {occluded} occluded pixels flagged");
    assert!(kept as f64 > 0.97 * visible as f64, "{kept} of {visible} visible pixels kept and correct");
    // Without the check the occluded band gets (wrong) disparities.
    let guessed =
        interior(w, h, 6, 24).filter(|&(x, y)| *scene.occluded.get(x, y) && no_check.get(x, y).is_finite());
    assert!(guessed.count() as f64 > 0.5 * occluded as f64);
}

#[test]
fn constant_images_give_no_disparity() {
    let flat = Raster::filled(64, 32, 90u8);
    for paths in [Paths::Four, Paths::Eight, Paths::Sixteen] {
        let params =
            SgmParams { paths, uniqueness_ratio: 0, lr_max_diff: None, ..SgmParams::with_range(-3, 10) };
        let disparity = match_pair(&flat, &flat, &params).unwrap();
        assert!(disparity.data.iter().all(|d| d.is_infinite()), "{paths:?}");
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let scene = sgm_support::bench_scene(80, 61, -4.0, 24.0, 8);
    for paths in [Paths::Four, Paths::Eight, Paths::Sixteen] {
        let params = SgmParams { paths, bt_weight: 6, ..SgmParams::with_range(-4, 24) };
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                (
                    match_pair(&scene.left, &scene.right, &params).unwrap(),
                    match_raw(&scene.left, &scene.right, &params).unwrap(),
                )
            })
        };
        let (one, two) = (run(1), run(2));
        assert_eq!(
            one.0.data.iter().map(|d| d.to_bits()).collect::<Vec<_>>(),
            two.0.data.iter().map(|d| d.to_bits()).collect::<Vec<_>>()
        );
        assert_eq!(one.1, two.1, "{paths:?}");
        assert!(one.0.data.iter().filter(|d| d.is_finite()).count() > 80 * 61 / 2);
    }
}

#[test]
fn bad_inputs_are_errors() {
    let a = Raster::filled(16, 8, 1u8);
    let b = Raster::filled(15, 8, 1u8);
    let msg = match_pair(&a, &b, &SgmParams::default()).unwrap_err().to_string();
    assert!(msg.contains("16x8") && msg.contains("15x8"), "{msg}");
    let bad = SgmParams { p1: 20, p2: 10, ..SgmParams::default() };
    assert!(match_pair(&a, &a, &bad).unwrap_err().to_string().contains("P2"));
    assert!(
        match_pair(&Raster::filled(1, 1, 0u8), &Raster::filled(1, 1, 0u8), &SgmParams::default()).is_err()
    );
}
