//! Corrective clicks: a corrective-click model starts as the disk model it extends, the
//! query is checked, excluded pixels never enter the mask, and a metric model with a
//! camera reads the window its scale sets.

use pileseg::model::synthetic::box_pile;
use pileseg::model::{ClickEncoding, FcnDol, FcnDolConfig, Query, Segmenter};
use pileseg::stereo::Intrinsics;
use pileseg::{Click, Error, Raster};

fn max_diff(a: &Raster<f32>, b: &Raster<f32>) -> f32 {
    a.data.iter().zip(&b.data).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
}

#[test]
fn a_corrective_model_starts_as_its_base() {
    let (depth, _, _) = box_pile(96, 72, 6, 4);
    for base in [
        FcnDol::new(&FcnDolConfig::tiny(), 5).unwrap(),
        FcnDol::with_fine(&FcnDol::new(&FcnDolConfig::tiny(), 6).unwrap(), 4, 7).unwrap(),
    ] {
        let clicks = FcnDol::with_clicks(&base, 0.0).unwrap();
        assert_eq!(clicks.config().click, ClickEncoding::Clicks);
        assert_eq!(clicks.config().in_channels(), 7);
        let mut a = Segmenter::new(base);
        let mut b = Segmenter::new(clicks);
        a.run(&depth, (40, 30)).unwrap();
        b.run(&depth, (40, 30)).unwrap();
        assert!(max_diff(a.mask_probability(), b.mask_probability()) < 1e-5);
        assert!(max_diff(a.contour_probability(), b.contour_probability()) < 1e-5);
        // Only a disk model extends.
        assert!(FcnDol::with_clicks(b.model(), 0.0).is_err());
    }
}

#[test]
fn bad_queries_are_clear_errors() {
    let model = FcnDol::with_clicks(&FcnDol::new(&FcnDolConfig::tiny(), 1).unwrap(), 0.0).unwrap();
    let mut seg = Segmenter::new(model);
    let (mut depth, _, _) = box_pile(64, 48, 4, 2);
    *depth.get_mut(5, 5) = f32::NAN;
    let invalid = |r: pileseg::Result<_>| matches!(r, Err(Error::InvalidInput { .. }));
    assert!(invalid(seg.segment_query(&Query::new(&depth, &[])).map(|_| ())));
    assert!(invalid(seg.segment_query(&Query::new(&depth, &[Click::negative(3, 3)])).map(|_| ())));
    assert!(invalid(seg.segment_query(&Query::new(&depth, &[Click::positive(64, 3)])).map(|_| ())));
    assert!(invalid(seg.segment_query(&Query::new(&depth, &[Click::positive(5, 5)])).map(|_| ())));
    let small = Raster::filled(32, 24, 1u8);
    let clicks = [Click::positive(20, 20)];
    assert!(invalid(
        seg.segment_query(&Query::new(&depth, &clicks).with_prev_mask(Some(&small))).map(|_| ())
    ));
    assert!(invalid(seg.segment_query(&Query::new(&depth, &clicks).with_exclude(Some(&small))).map(|_| ())));
    // A negative click may fall on a hole; the query then runs.
    let ok = [Click::positive(20, 20), Click::negative(5, 5)];
    assert_eq!(seg.segment_query(&Query::new(&depth, &ok)).unwrap().mask.size(), (64, 48));
    assert!(Segmenter::builder(seg.model().clone()).threshold(1.5).build().is_err());
    assert!(Segmenter::builder(seg.model().clone()).views(3).build().is_err());
}

#[test]
fn excluded_pixels_are_never_in_the_mask() {
    let model = FcnDol::with_clicks(&FcnDol::new(&FcnDolConfig::tiny(), 2).unwrap(), 0.0).unwrap();
    let mut seg = Segmenter::builder(model).threshold(0.01).build().unwrap();
    let (depth, _, _) = box_pile(80, 60, 5, 9);
    let exclude = Raster::from_vec(80, 60, (0..80 * 60).map(|i| u8::from(i % 80 < 40)).collect()).unwrap();
    let clicks = [Click::positive(60, 30)];
    let free = seg.segment_query(&Query::new(&depth, &clicks)).unwrap().mask.clone();
    assert!(free.data.iter().enumerate().any(|(i, &m)| m != 0 && i % 80 < 40), "the test needs a wide mask");
    let out = seg.segment_query(&Query::new(&depth, &clicks).with_exclude(Some(&exclude))).unwrap();
    for (i, (&m, &p)) in out.mask.data.iter().zip(&out.probability.data).enumerate() {
        if i % 80 < 40 {
            assert_eq!((m, p), (0, 0.0), "pixel {i}");
        }
    }
}

#[test]
fn a_metric_model_scales_with_the_camera() {
    // A metric model of 4 mm pixels at 64×48 and a camera of focal 200 px: the window
    // holds the click and the mask is zero outside it.
    let base = FcnDol::new(&FcnDolConfig::tiny(), 3).unwrap();
    let model = FcnDol::with_clicks(&base, 4.0).unwrap();
    let (depth, _, _) = box_pile(160, 120, 6, 5);
    let camera = Intrinsics::centred(160, 120, 200.0);
    let mut seg = Segmenter::builder(model).threshold(0.01).camera(Some(camera)).build().unwrap();
    let out =
        seg.segment_query(&Query::new(&depth, &[Click::positive(20, 100)])).unwrap().probability.clone();
    assert!(seg.is_metric());
    // Box tops are 0.75 to 0.95 m away: at most 1.07 input pixels per working pixel, so
    // the window (at the image's left and bottom) is at most 69 × 52 input pixels.
    assert!(out.data.iter().enumerate().all(|(i, &p)| i % 160 < 70 || p == 0.0));
    assert!(out.data.iter().enumerate().all(|(i, &p)| i / 160 >= 120 - 53 || p == 0.0));
    assert!(out.data.iter().any(|&p| p > 0.0));
    // A camera of another size is an error.
    seg.set_camera(Some(Intrinsics::centred(320, 240, 400.0))).unwrap();
    assert!(seg.segment_query(&Query::new(&depth, &[Click::positive(20, 100)])).is_err());
}

/// A tiny corrective-click model trained here on box piles with simulated corrections:
/// on held-out piles, given a wrong previous mask that spills onto a neighbour, a negative
/// click on the neighbour removes most of the spill, and the clicked box stays.
#[test]
fn a_trained_model_honours_negative_clicks() {
    use pileseg::model::synthetic::box_piles;
    use pileseg::model::{LrScheduleKind, TrainOptions, Trainer};
    let config = FcnDolConfig { click: ClickEncoding::Clicks, ..FcnDolConfig::tiny() };
    let train = box_piles(32, 100, &config).unwrap();
    let options = TrainOptions {
        epochs: 8,
        lr: 3e-3,
        lr_schedule: LrScheduleKind::Cosine,
        lambda_contour: 1.0,
        lambda_mask: 4.0,
        seed: 4,
        checkpoint_every: 0,
        ..TrainOptions::default()
    };
    let mut trainer = Trainer::new(FcnDol::new(&config, 8).unwrap(), options).unwrap();
    trainer.run(&train, &[], &mut |_| {}).unwrap();
    let mut seg = Segmenter::new(trainer.model);
    let (mut spill_before, mut spill_after, mut kept, mut pairs) = (0usize, 0usize, 0.0f64, 0usize);
    for s in 0..12 {
        let (depth, labels, graspable) = box_pile(64, 48, 6, 900 + s);
        let mask_of = |id: u16| labels.map(|&l| u8::from(l == id));
        for &a in &graspable {
            // The neighbour: the graspable box with the longest shared border.
            let (w, h) = (64, 48);
            let mut touching = std::collections::HashMap::new();
            for y in 0..h {
                for x in 0..w - 1 {
                    let (l, r) = (*labels.get(x, y), *labels.get(x + 1, y));
                    if (l == a) != (r == a) && l != 0 && r != 0 {
                        *touching.entry(if l == a { r } else { l }).or_insert(0) += 1;
                    }
                }
            }
            let Some((&b, _)) =
                touching.iter().filter(|(b, _)| graspable.contains(b)).max_by_key(|&(b, n)| (*n, *b))
            else {
                continue;
            };
            let (ma, mb) = (mask_of(a), mask_of(b));
            let most_interior = |m: &Raster<u8>| {
                let p = pileseg::data::seeds::most_interior_pixel(m)?;
                pileseg::model::encode::is_valid_depth(*depth.get(p.0, p.1)).then_some(p)
            };
            let (Some(pa), Some(pb)) = (most_interior(&ma), most_interior(&mb)) else { continue };
            let wrong =
                Raster::from_vec(w, h, ma.data.iter().zip(&mb.data).map(|(&x, &y)| x | y).collect()).unwrap();
            let clicks = [Click::positive(pa.0, pa.1)];
            let before = seg
                .segment_query(&Query::new(&depth, &clicks).with_prev_mask(Some(&wrong)))
                .unwrap()
                .mask
                .clone();
            let fixed = [clicks[0], Click::negative(pb.0, pb.1)];
            let after = seg
                .segment_query(&Query::new(&depth, &fixed).with_prev_mask(Some(&wrong)))
                .unwrap()
                .mask
                .clone();
            let overlap = |m: &Raster<u8>, g: &Raster<u8>| {
                m.data.iter().zip(&g.data).filter(|&(&x, &y)| x != 0 && y != 0).count()
            };
            spill_before += overlap(&before, &mb);
            spill_after += overlap(&after, &mb);
            kept += pileseg::model::iou(&after, &ma);
            pairs += 1;
        }
    }
    assert!(pairs >= 10, "{pairs} pairs");
    eprintln!("spill {spill_before} -> {spill_after}, IoU with the clicked box {}", kept / pairs as f64);
    assert!(spill_before > 0 && 2 * spill_after < spill_before, "spill {spill_before} -> {spill_after}");
    assert!(kept / pairs as f64 > 0.5, "IoU with the clicked box {}", kept / pairs as f64);
}

/// Four phases shift the working grid by quarter pixels: a click on the image's edge,
/// where the window is pushed against it, falls just off some shifted grids and takes the
/// nearest working pixel there (it once stopped the program).
#[test]
fn clicks_on_the_image_corners_work_with_four_phases() {
    use pileseg::model::Phases;
    let model = FcnDol::with_clicks(&FcnDol::new(&FcnDolConfig::tiny(), 3).unwrap(), 4.0).unwrap();
    // About 4 input pixels per working pixel: the 64×48 window is 256×192 input pixels.
    let (depth, _, _) = box_pile(640, 480, 6, 5);
    let camera = Intrinsics::centred(640, 480, 800.0);
    let mut seg = Segmenter::builder(model).phases(Phases::Four).camera(Some(camera)).build().unwrap();
    for (x, y) in [(0, 0), (639, 0), (0, 479), (639, 479), (320, 479), (639, 240)] {
        let clicks = [Click::positive(x, y), Click::negative(639 - x, 479 - y)];
        let out = seg.segment_query(&Query::new(&depth, &clicks)).unwrap();
        assert_eq!(out.mask.size(), (640, 480));
    }
}
