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
    assert!(invalid(seg.segment_query(&Query::new(&depth, &clicks).with_prev_mask(Some(&small))).map(|_| ())));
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
    let out = seg.segment_query(&Query::new(&depth, &[Click::positive(20, 100)])).unwrap().probability.clone();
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
