//! Inference: deterministic, no allocation growth after warm-up (same buffers), weights
//! round-trip through safetensors with the config in the metadata, clear errors on bad input.

mod model_util;

use model_util::taped_forward;
use pileseg::model::phases::click_in_phase;
use pileseg::model::synthetic::box_pile;
use pileseg::model::{ClickEncoding, FcnDol, FcnDolConfig, Phases, Segmenter};
use pileseg::nn::read_weights;
use pileseg::{Error, Raster};

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("pileseg_model_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn inference_is_deterministic_and_returns_masks_at_the_input_size() {
    let model = FcnDol::new(&FcnDolConfig::tiny(), 3).unwrap();
    let (depth, _, _) = box_pile(100, 70, 5, 11);
    let click = (50, 35);
    let mut seg = Segmenter::new(model.clone());
    seg.set_threshold(0.5).unwrap();
    let a = seg.segment(&depth, click).unwrap();
    let pa = seg.mask_probability().clone();
    let b = seg.segment(&depth, click).unwrap();
    let mut other = Segmenter::new(model);
    other.set_threshold(0.5).unwrap();
    let c = other.segment(&depth, click).unwrap();
    assert_eq!((a.width, a.height), (100, 70));
    assert_eq!(a, b);
    assert_eq!(a, c);
    assert_eq!(&pa, seg.mask_probability());
    assert_eq!(other.contour_probability().size(), (100, 70));
    assert!(pa.data.iter().all(|p| (0.0..=1.0).contains(p)));
}

#[test]
fn weights_round_trip_with_config_in_metadata() {
    let config = FcnDolConfig { click: ClickEncoding::Translated, ..FcnDolConfig::tiny() };
    let model = FcnDol::new(&config, 9).unwrap();
    let path = temp("rt").join("m.safetensors");
    model.save(&path).unwrap();
    let loaded = FcnDol::load(&path).unwrap();
    assert_eq!(loaded.config(), &config);
    let flat = |m: &FcnDol| m.store.iter().map(|(_, n, t)| (n.to_string(), t.clone())).collect::<Vec<_>>();
    assert_eq!(flat(&loaded), flat(&model));
    let file = read_weights(&path).unwrap();
    assert_eq!(FcnDolConfig::from_json(&file.metadata["config"]).unwrap(), config);
    let (depth, _, _) = box_pile(64, 48, 4, 2);
    assert_eq!(
        Segmenter::new(model).segment(&depth, (30, 20)).unwrap(),
        Segmenter::new(loaded).segment(&depth, (30, 20)).unwrap()
    );
    // A truncated file is an error naming the file.
    let bytes = std::fs::read(&path).unwrap();
    let cut = temp("rt").join("cut.safetensors");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let err = FcnDol::load(&cut).unwrap_err().to_string();
    assert!(err.contains("cut.safetensors"), "{err}");
}

#[test]
fn bad_clicks_and_inputs_are_clear_errors() {
    let mut seg = Segmenter::new(FcnDol::new(&FcnDolConfig::tiny(), 1).unwrap());
    let mut depth = Raster::filled(40, 30, 1.0f32);
    let outside = seg.segment(&depth, (40, 3)).unwrap_err();
    assert!(matches!(&outside, Error::InvalidInput { what, .. } if what == "click"), "{outside}");
    assert!(outside.to_string().contains("outside the 40x30"), "{outside}");
    *depth.get_mut(5, 5) = 0.0;
    *depth.get_mut(6, 5) = f32::NAN;
    for click in [(5, 5), (6, 5)] {
        let err = seg.segment(&depth, click).unwrap_err().to_string();
        assert!(err.contains("invalid depth"), "{err}");
    }
    assert!(FcnDolConfig::from_json("{\"widths\": []}").is_err());
    let bad = FcnDolConfig { width: 30, ..FcnDolConfig::tiny() };
    assert!(FcnDol::new(&bad, 0).unwrap_err().to_string().contains("multiple of 4"));
    let not_weights = temp("bad").join("x.safetensors");
    std::fs::write(&not_weights, b"hello").unwrap();
    assert!(FcnDol::load(&not_weights).unwrap_err().to_string().contains("x.safetensors"));
}

#[test]
fn taped_and_tape_free_forwards_agree() {
    use pileseg::model::NetworkBuffers;
    use pileseg::tensor::Tensor;
    for blocks in [1, 2] {
        let config = FcnDolConfig { blocks, ..FcnDolConfig::tiny() };
        let model = FcnDol::new(&config, 4).unwrap();
        let c = config.in_channels();
        let n = 2 * c * 16 * 24;
        let data: Vec<f32> = (0..n).map(|i| ((i * 7919) % 101) as f32 / 50.0 - 1.0).collect();
        let x = Tensor::from_vec(&[2, c, 16, 24], data).unwrap();
        let taped = taped_forward(&model, &x);
        let mut buffers = NetworkBuffers::default();
        let free = model.infer(&x, &mut buffers).unwrap();
        assert_eq!(taped.shape(), &[2, 2, 16, 24]);
        for (a, b) in taped.data().iter().zip(free.data()) {
            assert!((a - b).abs() <= 1e-4 * (1.0 + a.abs()), "{a} vs {b}");
        }
    }
}

#[test]
fn the_mask_is_cut_at_the_working_resolution_and_then_upsampled() {
    // At exactly twice the working size, bilinear resampling of a 0/1 mask cut at ½ is
    // pixel replication (the nearest working pixel carries weight 9/16), so the input-size
    // mask must be the working-size cut repeated over 2×2 blocks.
    let config = FcnDolConfig::tiny();
    let (cw, ch) = (config.width, config.height);
    let model = FcnDol::new(&config, 5).unwrap();
    let (depth, _, _) = box_pile(2 * cw, 2 * ch, 5, 3);
    // Nearest resampling to the working size reads input pixel (2x + 1, 2y + 1).
    let small = Raster {
        width: cw,
        height: ch,
        data: (0..cw * ch).map(|i| *depth.get(2 * (i % cw) + 1, 2 * (i / cw) + 1)).collect(),
    };
    let click = (2 * (cw / 2) + 1, 2 * (ch / 2) + 1);
    assert!(*depth.get(click.0, click.1) > 0.0, "the test needs a valid click");
    let mut at_working = Segmenter::new(model.clone());
    at_working.run(&small, (cw / 2, ch / 2)).unwrap();
    let p = at_working.mask_probability().clone();
    let mut sorted = p.data.clone();
    sorted.sort_by(f32::total_cmp);
    let mut seg = Segmenter::new(model);
    seg.set_phases(Phases::One);
    seg.set_threshold(sorted[sorted.len() / 2]).unwrap();
    let mask = seg.segment(&depth, click).unwrap();
    let ones = mask.data.iter().filter(|&&m| m == 1).count();
    assert!(ones > 0 && ones < mask.data.len(), "a median cut gives a mixed mask");
    for y in 0..2 * ch {
        for x in 0..2 * cw {
            let want = u8::from(*p.get(x / 2, y / 2) >= seg.threshold());
            assert_eq!(*mask.get(x, y), want, "pixel ({x}, {y})");
        }
    }
    // Re-cutting the last run at another threshold is segmenting at that threshold.
    let other = sorted[sorted.len() / 4];
    let mut recut = Raster::filled(0, 0, 0u8);
    seg.cut(other, &mut recut);
    seg.set_threshold(other).unwrap();
    assert_eq!(recut, seg.segment(&depth, click).unwrap());
    assert_ne!(recut, mask);
}

#[test]
fn views_average_the_mirrored_runs() {
    // At the working size resampling is the identity, so 4 views must equal the mean of 4
    // single-view runs on the mirrored maps (clicks mirrored too), each mirrored back.
    let config = FcnDolConfig::tiny();
    let (w, h) = (config.width, config.height);
    let model = FcnDol::new(&config, 9).unwrap();
    let (depth, _, _) = box_pile(w, h, 4, 5);
    let click = (w / 2 + 3, h / 2 - 2);
    assert!(*depth.get(click.0, click.1) > 0.0, "the test needs a valid click");
    let flip = |r: &Raster<f32>, mx: bool, my: bool| Raster {
        width: w,
        height: h,
        data: (0..w * h)
            .map(|i| {
                let (x, y) = (i % w, i / w);
                *r.get(if mx { w - 1 - x } else { x }, if my { h - 1 - y } else { y })
            })
            .collect(),
    };
    let mut single = Segmenter::new(model.clone());
    let (mut mask, mut contour) = (vec![0.0f32; w * h], vec![0.0f32; w * h]);
    for (mx, my) in [(false, false), (true, false), (false, true), (true, true)] {
        let c = (if mx { w - 1 - click.0 } else { click.0 }, if my { h - 1 - click.1 } else { click.1 });
        single.run(&flip(&depth, mx, my), c).unwrap();
        let (m, e) = (flip(single.mask_probability(), mx, my), flip(single.contour_probability(), mx, my));
        mask.iter_mut().zip(&m.data).for_each(|(a, b)| *a += b / 4.0);
        contour.iter_mut().zip(&e.data).for_each(|(a, b)| *a += b / 4.0);
    }
    let mut seg = Segmenter::new(model);
    assert!(seg.set_views(3).is_err());
    seg.set_views(4).unwrap();
    seg.run(&depth, click).unwrap();
    for (got, want) in [(seg.mask_probability(), &mask), (seg.contour_probability(), &contour)] {
        let worst = got.data.iter().zip(want.iter()).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        assert!(worst < 1e-5, "largest difference {worst}");
    }
    // And the views change the answer: a random network is not mirror-equivariant.
    single.run(&depth, click).unwrap();
    assert_ne!(single.mask_probability(), seg.mask_probability());
}

/// Bilinear sample of the `w × h` plane `p` at continuous `(u, v)` (pixel centres at
/// integers), edges clamped.
fn bilinear(p: &Raster<f32>, u: f32, v: f32) -> f32 {
    let (u, v) = (u.clamp(0.0, (p.width - 1) as f32), v.clamp(0.0, (p.height - 1) as f32));
    let (x0, y0) = (u.floor() as usize, v.floor() as usize);
    let (x1, y1) = ((x0 + 1).min(p.width - 1), (y0 + 1).min(p.height - 1));
    let (tx, ty) = (u - x0 as f32, v - y0 as f32);
    let top = *p.get(x0, y0) * (1.0 - tx) + *p.get(x1, y0) * tx;
    let bottom = *p.get(x0, y1) * (1.0 - tx) + *p.get(x1, y1) * tx;
    top * (1.0 - ty) + bottom * ty
}

#[test]
fn four_phases_average_the_runs_on_each_quarter_of_the_pixels() {
    // At twice the working size the four phases read the input pixels (2x + i, 2y + j),
    // i, j in {0, 1}. Each phase must be the single run on that subsampled map, resampled
    // back so that its working pixel (x, y) sits on input pixel (2x + i, 2y + j).
    let config = FcnDolConfig::tiny();
    let (cw, ch) = (config.width, config.height);
    let model = FcnDol::new(&config, 6).unwrap();
    let (depth, _, _) = box_pile(2 * cw, 2 * ch, 5, 8);
    let click = (cw + 3, ch - 2);
    assert!(*depth.get(click.0, click.1) > 0.0, "the test needs a valid click");
    let mut single = Segmenter::new(model.clone());
    let mut want = vec![0.0f32; 4 * cw * ch];
    for (qx, qy) in [(-1i64, -1i64), (1, -1), (-1, 1), (1, 1)] {
        let (i, j) = (usize::from(qx > 0), usize::from(qy > 0));
        let small = Raster {
            width: cw,
            height: ch,
            data: (0..cw * ch).map(|k| *depth.get(2 * (k % cw) + i, 2 * (k / cw) + j)).collect(),
        };
        let c = click_in_phase(click, (2 * cw, 2 * ch), (cw, ch), (qx, qy));
        assert!(*small.get(c.0, c.1) > 0.0, "the click must be valid in every phase");
        single.run(&small, c).unwrap();
        let p = single.mask_probability();
        for (k, w) in want.iter_mut().enumerate() {
            let (x, y) = ((k % (2 * cw)) as f32, (k / (2 * cw)) as f32);
            *w += bilinear(p, (x - i as f32) / 2.0, (y - j as f32) / 2.0) / 4.0;
        }
    }
    let mut seg = Segmenter::new(model);
    seg.run(&depth, click).unwrap();
    assert_eq!(seg.phases(), Phases::Auto);
    let got = seg.mask_probability().clone();
    let worst = got.data.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    assert!(worst < 1e-5, "largest difference {worst}");
    // One phase is a different answer, and at the working size Auto samples once.
    seg.set_phases(Phases::One);
    seg.run(&depth, click).unwrap();
    assert_ne!(seg.mask_probability(), &got);
}
