//! The NoC protocol: the clicker against a brute-force reference written here, the
//! stopping rules, the summary on hand-made traces, and whole runs on analytic scenes.

use pileseg::eval::noc::{
    first_click, mask_iou, next_click, run_sample, squared_edt, summarize, MiouAt, NocOptions, SampleTrace,
    StopReason,
};
use pileseg::{Click, Error, Raster};
use proptest::collection::vec;
use proptest::prelude::*;

// ---------------------------------------------------------------- reference clicker

/// Squared distance from pixel `(x, y)` of a `w × h` image to the nearest pixel outside
/// `inside`, scanning the image zero-padded by one pixel; 0 outside.
fn brute_depth(inside: &dyn Fn(usize, usize) -> bool, (w, h): (usize, usize), x: usize, y: usize) -> u64 {
    if !inside(x, y) {
        return 0;
    }
    let mut best = u64::MAX;
    for oy in -1..=h as i64 {
        for ox in -1..=w as i64 {
            let beyond = ox < 0 || oy < 0 || ox >= w as i64 || oy >= h as i64;
            if beyond || !inside(ox as usize, oy as usize) {
                best = best.min(((ox - x as i64).pow(2) + (oy - y as i64).pow(2)) as u64);
            }
        }
    }
    best
}

/// The deepest admissible pixel of a region: (depth, x, y), the first in raster order.
fn brute_deepest(
    inside: &dyn Fn(usize, usize) -> bool,
    admissible: &dyn Fn(usize, usize) -> bool,
    size: (usize, usize),
) -> Option<(u64, usize, usize)> {
    let mut best: Option<(u64, usize, usize)> = None;
    for y in 0..size.1 {
        for x in 0..size.0 {
            if inside(x, y) && admissible(x, y) {
                let d = brute_depth(inside, size, x, y);
                if best.is_none_or(|b| d > b.0) {
                    best = Some((d, x, y));
                }
            }
        }
    }
    best
}

fn on(m: &Raster<u8>, x: usize, y: usize) -> bool {
    *m.get(x, y) != 0
}

fn reference_first(gt: &Raster<u8>, clickable: Option<&Raster<u8>>) -> Option<Click> {
    let can = |x, y| clickable.is_none_or(|c| on(c, x, y));
    brute_deepest(&|x, y| on(gt, x, y), &can, gt.size()).map(|(_, x, y)| Click::positive(x, y))
}

fn reference_next(
    gt: &Raster<u8>,
    pred: &Raster<u8>,
    clickable: Option<&Raster<u8>>,
    clicked: &[Click],
) -> Option<Click> {
    let can = |x, y| clickable.is_none_or(|c| on(c, x, y)) && !clicked.iter().any(|c| c.pixel() == (x, y));
    let size = gt.size();
    let missed = brute_deepest(&|x, y| on(gt, x, y) && !on(pred, x, y), &can, size);
    let spilled = brute_deepest(&|x, y| !on(gt, x, y) && on(pred, x, y), &can, size);
    let depth = |b: Option<(u64, usize, usize)>| b.map_or(0, |b| b.0);
    if missed.is_none() && spilled.is_none() {
        None
    } else if depth(missed) > depth(spilled) {
        missed.map(|(_, x, y)| Click::positive(x, y))
    } else {
        spilled.map(|(_, x, y)| Click::negative(x, y))
    }
}

fn brute_iou(a: &Raster<u8>, b: &Raster<u8>) -> f64 {
    let inter = a.data.iter().zip(&b.data).filter(|(&p, &q)| p != 0 && q != 0).count();
    let union = a.data.iter().zip(&b.data).filter(|(&p, &q)| p != 0 || q != 0).count();
    inter as f64 / union as f64
}

// ---------------------------------------------------------------- masks

/// A mask: empty, full, random pixels (various nonzero values) or a union of rectangles.
fn mask(w: usize, h: usize) -> impl Strategy<Value = Raster<u8>> {
    let n = w * h;
    prop_oneof![
        1 => Just(Raster::filled(w, h, 0u8)),
        1 => Just(Raster::filled(w, h, 1u8)),
        3 => (vec(0u8..100, n), 0u8..101).prop_map(move |(bits, p)| {
            Raster::from_vec(w, h, bits.iter().map(|&b| if b < p { b + 1 } else { 0 }).collect()).unwrap()
        }),
        3 => vec((0..w, 0..h, 0..w, 0..h), 1..4).prop_map(move |rects| {
            let mut m = Raster::filled(w, h, 0u8);
            for (xa, ya, xb, yb) in rects {
                for y in ya.min(yb)..=ya.max(yb) {
                    for x in xa.min(xb)..=xa.max(xb) {
                        *m.get_mut(x, y) = 255;
                    }
                }
            }
            m
        }),
    ]
}

/// A case of the clicker: GT, prediction, optional clickable mask, clicks already made.
type Case = (Raster<u8>, Raster<u8>, Option<Raster<u8>>, Vec<Click>);

fn case() -> impl Strategy<Value = Case> {
    (1usize..12, 1usize..12).prop_flat_map(|(w, h)| {
        let clickable = prop_oneof![1 => Just(None), 2 => mask(w, h).prop_map(Some)];
        let clicked = vec((0..w, 0..h, any::<bool>()), 0..8)
            .prop_map(|c| c.into_iter().map(|(x, y, positive)| Click { x, y, positive }).collect());
        (mask(w, h), mask(w, h), clickable, clicked)
    })
}

fn rect(w: usize, h: usize, xs: std::ops::Range<usize>, ys: std::ops::Range<usize>) -> Raster<u8> {
    Raster::from_vec(
        w,
        h,
        (0..w * h).map(|i| u8::from(xs.contains(&(i % w)) && ys.contains(&(i / w)))).collect(),
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn squared_edt_equals_brute_force(m in (1usize..13, 1usize..13).prop_flat_map(|(w, h)| mask(w, h))) {
        let (w, h) = m.size();
        let d = squared_edt(&m);
        prop_assert_eq!(d.size(), m.size());
        for y in 0..h {
            for x in 0..w {
                prop_assert_eq!(*d.get(x, y), brute_depth(&|x, y| on(&m, x, y), (w, h), x, y), "at ({}, {})", x, y);
            }
        }
    }

    #[test]
    fn first_and_next_clicks_equal_the_reference((gt, pred, clickable, clicked) in case()) {
        prop_assert_eq!(first_click(&gt, clickable.as_ref()).unwrap(), reference_first(&gt, clickable.as_ref()));
        let got = next_click(&gt, &pred, clickable.as_ref(), &clicked).unwrap();
        prop_assert_eq!(got, reference_next(&gt, &pred, clickable.as_ref(), &clicked));
    }
}

// ---------------------------------------------------------------- clicker rules

#[test]
fn equal_depths_give_a_negative_click_and_a_deeper_miss_a_positive_one() {
    // Two 5×5 squares: the GT one missed, the other predicted: both 3 deep (squared 9).
    let gt = rect(20, 10, 2..7, 2..7);
    let pred = rect(20, 10, 12..17, 2..7);
    assert_eq!(next_click(&gt, &pred, None, &[]).unwrap(), Some(Click::negative(14, 4)));
    // A 7×7 miss is deeper (squared 16): positive at its centre.
    let gt = rect(20, 10, 1..8, 1..8);
    assert_eq!(next_click(&gt, &pred, None, &[]).unwrap(), Some(Click::positive(4, 4)));
    // With the centre clicked, the miss is 3 deep at most, as deep as the spill: negative.
    assert_eq!(next_click(&gt, &pred, None, &[Click::positive(4, 4)]).unwrap(), Some(Click::negative(14, 4)));
    // A prediction equal to the GT leaves nothing to click.
    assert_eq!(next_click(&gt, &gt, None, &[]).unwrap(), None);
}

#[test]
fn regions_are_measured_whole_but_clicked_only_where_clickable() {
    // A 9×9 miss whose centre is a hole: its depth still peaks there (squared 25 at
    // (5, 5)); the click goes to the deepest clickable pixels, the ring of squared depth
    // 16, the first of which in raster order is (4, 4).
    let gt = rect(11, 11, 1..10, 1..10);
    let pred = Raster::filled(11, 11, 0u8);
    let clickable = Raster::from_vec(11, 11, (0..121).map(|i| u8::from(i != 5 * 11 + 5)).collect()).unwrap();
    assert_eq!(squared_edt(&gt).get(5, 5), &25);
    assert_eq!(next_click(&gt, &pred, Some(&clickable), &[]).unwrap(), Some(Click::positive(4, 4)));
    // The same restriction by an earlier click.
    assert_eq!(next_click(&gt, &pred, None, &[Click::negative(5, 5)]).unwrap(), Some(Click::positive(4, 4)));
}

#[test]
fn bad_sizes_and_clicks_are_refused() {
    let gt = rect(8, 6, 2..5, 2..5);
    let e = next_click(&gt, &Raster::filled(8, 5, 0), None, &[]).unwrap_err().to_string();
    assert_eq!(e, "invalid prediction: 8x5 mask for a 8x6 ground truth");
    assert!(next_click(&gt, &gt, Some(&Raster::filled(7, 6, 1)), &[]).is_err());
    let e = next_click(&gt, &gt, None, &[Click::positive(8, 0)]).unwrap_err().to_string();
    assert_eq!(e, "invalid clicked: (8, 0) is outside the 8x6 image");
    assert!(first_click(&gt, Some(&Raster::filled(1, 1, 1))).is_err());
    assert!(mask_iou(&gt, &Raster::filled(6, 8, 0)).is_err());
}

// ---------------------------------------------------------------- runs

/// Runs with `predict`, keeping every prediction it made.
fn run_keeping(
    gt: &Raster<u8>,
    clickable: Option<&Raster<u8>>,
    options: &NocOptions,
    index: u64,
    predict: impl Fn(&[Click]) -> Raster<u8>,
) -> (SampleTrace, Vec<Raster<u8>>) {
    let mut preds = Vec::new();
    let trace = run_sample(gt, clickable, options, index, |clicks| {
        let p = predict(clicks);
        preds.push(p.clone());
        Ok(p)
    })
    .unwrap();
    (trace, preds)
}

#[test]
fn an_oracle_takes_one_click() {
    let gt = rect(30, 20, 4..25, 3..12);
    let (trace, _) = run_keeping(&gt, None, &NocOptions::default(), 0, |_| gt.clone());
    assert_eq!(trace.clicks, [Click::positive(8, 7)]);
    assert_eq!((trace.ious.as_slice(), trace.stop), (&[1.0][..], StopReason::Target));
    let s = summarize(&[trace], &NocOptions::default());
    assert_eq!((s.noc80, s.noc85, s.noc90, s.nof85, s.nof90, s.instances), (1.0, 1.0, 1.0, 0, 0, 1));
    assert_eq!(s.miou_at, MiouAt { at1: 1.0, at2: 1.0, at3: 1.0, at5: 1.0, at10: 1.0, at20: 1.0 });
}

/// The GT (10×10 at (5, 5) in 20×20) with its first `n` pixels in raster order removed:
/// IoU (100 − n) / 100.
fn gt_minus(n: usize) -> Raster<u8> {
    let mut m = rect(20, 20, 5..15, 5..15);
    for i in (0..400).filter(|&i| m.data[i] != 0).take(n).collect::<Vec<_>>() {
        m.data[i] = 0;
    }
    m
}

#[test]
fn a_sample_stops_at_the_target_or_after_max_clicks() {
    let gt = gt_minus(0);
    let script = [50, 20, 10, 0];
    let predict = |clicks: &[Click]| gt_minus(script[clicks.len() - 1]);
    // IoU 0.5, 0.8, 0.9: the third reaches the 0.90 target exactly and stops.
    let (trace, preds) = run_keeping(&gt, None, &NocOptions::default(), 0, predict);
    assert_eq!(
        (trace.ious.as_slice(), trace.stop, preds.len()),
        (&[0.5, 0.8, 0.9][..], StopReason::Target, 3)
    );
    // Every click after the first is the clicker's answer to the previous prediction.
    for k in 1..trace.clicks.len() {
        assert_eq!(Some(trace.clicks[k]), reference_next(&gt, &preds[k - 1], None, &trace.clicks[..k]));
        assert!(trace.clicks[k].positive);
    }
    let options = NocOptions { max_clicks: 3, target_iou: 0.95, ..Default::default() };
    let (trace, _) = run_keeping(&gt, None, &options, 0, predict);
    assert_eq!((trace.ious.as_slice(), trace.stop), (&[0.5, 0.8, 0.9][..], StopReason::MaxClicks));
    let options = NocOptions { max_clicks: 1, ..Default::default() };
    let (trace, _) = run_keeping(&gt, None, &options, 0, predict);
    assert_eq!((trace.clicks.len(), trace.stop), (1, StopReason::MaxClicks));
}

#[test]
fn a_sample_stops_when_no_error_can_be_clicked_and_is_skipped_without_a_clickable_gt_pixel() {
    let gt = gt_minus(0);
    // The prediction spills on a column nobody can click.
    let clickable = gt.clone();
    let mut spill = gt.clone();
    for y in 0..20 {
        *spill.get_mut(17, y) = 1;
    }
    let perfect = NocOptions { target_iou: 1.0, ..Default::default() };
    let (trace, _) = run_keeping(&gt, Some(&clickable), &perfect, 0, |_| spill.clone());
    assert_eq!((trace.ious.as_slice(), trace.stop), (&[100.0 / 120.0][..], StopReason::NoClick));
    // The only miss is the pixel clicked first: no pixel left to click.
    let first = first_click(&gt, None).unwrap().unwrap();
    let mut holed = gt.clone();
    *holed.get_mut(first.x, first.y) = 0;
    let (trace, _) = run_keeping(&gt, None, &perfect, 0, |_| holed.clone());
    assert_eq!((trace.clicks, trace.stop), (vec![first], StopReason::NoClick));
    // No clickable GT pixel: skipped, the predictor never called.
    let trace = run_sample(&gt, Some(&Raster::filled(20, 20, 0)), &perfect, 0, |_| -> pileseg::Result<_> {
        panic!("a skipped sample predicts nothing")
    })
    .unwrap();
    assert!(trace.skipped() && trace.clicks.is_empty() && trace.stop == StopReason::Skipped);
    assert!(run_sample(&Raster::filled(20, 20, 0), None, &perfect, 0, |_| Ok(gt.clone())).unwrap().skipped());
}

#[test]
fn predictor_errors_and_bad_predictions_and_options_are_reported() {
    let gt = gt_minus(0);
    let options = NocOptions::default();
    let e =
        run_sample(&gt, None, &options, 0, |_| Err(Error::invalid("click", "on invalid depth"))).unwrap_err();
    assert_eq!(e.to_string(), "invalid click: on invalid depth");
    let e = run_sample(&gt, None, &options, 0, |_| Ok(Raster::filled(3, 3, 0))).unwrap_err();
    assert_eq!(e.to_string(), "invalid prediction: 3x3 mask for a 20x20 ground truth");
    let bad = NocOptions { max_clicks: 0, ..Default::default() };
    assert!(run_sample(&gt, None, &bad, 0, |_| Ok(gt.clone())).is_err());
    assert!(run_sample(&gt, Some(&Raster::filled(2, 2, 1)), &options, 0, |_| Ok(gt.clone())).is_err());
}

/// The disk scene: GT columns 5..35, rows 5..15 of a 40×20 image; the predictor paints a
/// disk of radius 5 (dx² + dy² ≤ 25) around each positive click and removes each
/// negative click's pixel.
fn disk_scene() -> Raster<u8> {
    rect(40, 20, 5..35, 5..15)
}

fn disk_predictor(clicks: &[Click]) -> Raster<u8> {
    let mut m = Raster::filled(40, 20, 0u8);
    for c in clicks.iter().filter(|c| c.positive) {
        for y in 0..20i64 {
            for x in 0..40i64 {
                if (x - c.x as i64).pow(2) + (y - c.y as i64).pow(2) <= 25 {
                    *m.get_mut(x as usize, y as usize) = 1;
                }
            }
        }
    }
    for c in clicks.iter().filter(|c| !c.positive) {
        *m.get_mut(c.x, c.y) = 0;
    }
    m
}

#[test]
fn disks_follow_the_clicker_along_a_bar() {
    let gt = disk_scene();
    let (trace, preds) = run_keeping(&gt, None, &NocOptions::default(), 0, disk_predictor);
    // The bar is 10 rows high: depth 5 at most, first reached at (9, 9); each disk of
    // radius 5 then leaves the next depth-5 pixel 10 columns on.
    assert_eq!(&trace.clicks[..3], &[Click::positive(9, 9), Click::positive(19, 9), Click::positive(29, 9)]);
    // Three disks of 81 pixels sharing (14, 9) and (24, 9); 4 pixels spill above and left.
    assert_eq!(trace.ious[2], 237.0 / 304.0);
    for k in 0..trace.clicks.len() {
        let want = if k == 0 {
            reference_first(&gt, None)
        } else {
            reference_next(&gt, &preds[k - 1], None, &trace.clicks[..k])
        };
        assert_eq!(Some(trace.clicks[k]), want, "click {k}");
        assert_eq!(trace.ious[k], brute_iou(&gt, &preds[k]));
    }
    // Then the spills are 1 deep, but (14, 13), between the first two disks' bottoms, has
    // its four neighbours missed too (squared depth 2): a positive click, whose disk spills
    // below the bar. Every disk spills: the IoU never reaches the target.
    assert_eq!(trace.clicks[3], Click::positive(14, 13));
    assert_eq!((trace.clicks.len(), trace.stop), (20, StopReason::MaxClicks));
}

#[test]
fn realistic_clicks_are_displaced_within_the_radius_deterministically() {
    let gt = disk_scene();
    let clickable =
        Raster::from_vec(40, 20, (0..800).map(|i| u8::from((i % 40 + i / 40) % 7 != 0)).collect()).unwrap();
    let options = NocOptions { jitter_px: 3.0, seed: 11, ..Default::default() };
    let runs: Vec<(SampleTrace, Vec<Raster<u8>>)> =
        (0..4).map(|k| run_keeping(&gt, Some(&clickable), &options, k, disk_predictor)).collect();
    let mut moved = 0;
    for (trace, preds) in &runs {
        for (k, &c) in trace.clicks.iter().enumerate() {
            let aimed = if k == 0 {
                first_click(&gt, Some(&clickable)).unwrap()
            } else {
                next_click(&gt, &preds[k - 1], Some(&clickable), &trace.clicks[..k]).unwrap()
            }
            .unwrap();
            let (dx, dy) = (c.x as i64 - aimed.x as i64, c.y as i64 - aimed.y as i64);
            assert!(
                dx * dx + dy * dy <= 9 && c.positive == aimed.positive,
                "click {k}: {c:?} aimed at {aimed:?}"
            );
            // In the region aimed at, clickable, not clicked before.
            let in_gt = on(&gt, c.x, c.y);
            let region =
                if k == 0 { in_gt } else { in_gt == c.positive && on(&preds[k - 1], c.x, c.y) != c.positive };
            assert!(
                region
                    && on(&clickable, c.x, c.y)
                    && !trace.clicks[..k].iter().any(|p| p.pixel() == c.pixel())
            );
            moved += usize::from(c != aimed);
        }
    }
    assert!(moved > 0);
    // Same seed and index, same clicks, in any order; other indices and seeds draw others.
    let key = |t: &SampleTrace| (t.clicks.clone(), t.ious.clone(), t.stop);
    for k in (0..4).rev() {
        let (again, _) = run_keeping(&gt, Some(&clickable), &options, k, disk_predictor);
        assert_eq!(key(&again), key(&runs[k as usize].0));
    }
    assert!(runs.windows(2).any(|p| p[0].0.clicks != p[1].0.clicks));
    let other = NocOptions { seed: 12, ..options };
    assert_ne!(run_keeping(&gt, Some(&clickable), &other, 0, disk_predictor).0.clicks, runs[0].0.clicks);
    // Without jitter the clicks are the clicker's own.
    let exact = NocOptions { jitter_px: 0.0, ..options };
    let (trace, preds) = run_keeping(&gt, Some(&clickable), &exact, 3, disk_predictor);
    for k in 1..trace.clicks.len() {
        assert_eq!(
            Some(trace.clicks[k]),
            reference_next(&gt, &preds[k - 1], Some(&clickable), &trace.clicks[..k])
        );
    }
}

// ---------------------------------------------------------------- summary

fn trace(ious: &[f64], seconds: f64, stop: StopReason) -> SampleTrace {
    let clicks = (0..ious.len()).map(|k| Click::positive(k, 0)).collect();
    SampleTrace { clicks, ious: ious.to_vec(), predict_seconds: seconds, stop }
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn the_summary_counts_clicks_failures_and_carries_stopped_samples_on() {
    let options = NocOptions { max_clicks: 5, ..Default::default() };
    let traces = [
        trace(&[0.95], 0.1, StopReason::Target),
        trace(&[0.5, 0.82, 0.87, 0.91], 0.4, StopReason::Target),
        trace(&[0.1, 0.2, 0.3, 0.4, 0.84], 0.5, StopReason::MaxClicks),
        trace(&[], 0.0, StopReason::Skipped),
        trace(&[0.6, 0.86], 0.2, StopReason::NoClick),
    ];
    let s = summarize(&traces, &options);
    assert_eq!((s.max_clicks, s.target_iou, s.instances, s.skipped), (5, 0.9, 4, 1));
    assert!(close(s.noc80, (1.0 + 2.0 + 5.0 + 2.0) / 4.0));
    assert!(close(s.noc85, (1.0 + 3.0 + 5.0 + 2.0) / 4.0));
    assert!(close(s.noc90, (1.0 + 4.0 + 5.0 + 5.0) / 4.0));
    assert_eq!((s.nof85, s.nof90), (1, 2));
    let m = s.miou_at;
    assert!(close(m.at1, (0.95 + 0.5 + 0.1 + 0.6) / 4.0));
    assert!(close(m.at2, (0.95 + 0.82 + 0.2 + 0.86) / 4.0));
    assert!(close(m.at3, (0.95 + 0.87 + 0.3 + 0.86) / 4.0));
    let at5 = (0.95 + 0.91 + 0.84 + 0.86) / 4.0;
    assert!(close(m.at5, at5) && m.at10 == m.at5 && m.at20 == m.at5);
    assert!(close(s.seconds_per_click, 1.2 / 12.0));
}

#[test]
fn thresholds_above_the_target_count_only_clicks_made_and_max_clicks_caps_traces() {
    let options = NocOptions { max_clicks: 4, target_iou: 0.85, ..Default::default() };
    let traces = [
        trace(&[0.5, 0.87], 0.0, StopReason::Target),
        trace(&[0.5, 0.93], 0.0, StopReason::Target),
        // Longer than max_clicks: its fifth IoU does not count.
        trace(&[0.1, 0.2, 0.3, 0.4, 0.95], 0.0, StopReason::MaxClicks),
    ];
    let s = summarize(&traces, &options);
    assert!(close(s.noc85, (2.0 + 2.0 + 4.0) / 3.0));
    assert!(close(s.noc90, (4.0 + 2.0 + 4.0) / 3.0));
    assert_eq!((s.nof85, s.nof90), (1, 2));
    assert!(close(s.miou_at.at20, (0.87 + 0.93 + 0.4) / 3.0));
    // No sample: zeros, not NaN.
    let s = summarize(&[], &options);
    assert_eq!((s.noc90, s.miou_at.at1, s.seconds_per_click, s.instances), (0.0, 0.0, 0.0, 0));
    assert!(serde_json::to_string(&s)
        .unwrap()
        .contains("\"miou_at\":{\"1\":0.0,\"2\":0.0,\"3\":0.0,\"5\":0.0"));
}
