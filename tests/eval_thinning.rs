//! Properties of the thinning: one-pixel curves, idempotence, topology kept.

mod eval_common;

use eval_common::{binary_image, components8};
use pileseg::eval::thin;
use pileseg::Raster;
use proptest::prelude::*;

/// Number of 4-connected background components, counting the outside (pad with a frame).
fn holes(mask: &Raster<bool>) -> usize {
    let (w, h) = mask.size();
    let mut padded = Raster::filled(w + 2, h + 2, true);
    for y in 0..h {
        for x in 0..w {
            *padded.get_mut(x + 1, y + 1) = !*mask.get(x, y);
        }
    }
    let mut seen = vec![false; padded.data.len()];
    let mut count = 0;
    for start in 0..padded.data.len() {
        if !padded.data[start] || seen[start] {
            continue;
        }
        count += 1;
        let mut stack = vec![start];
        seen[start] = true;
        while let Some(p) = stack.pop() {
            let (x, y) = ((p % (w + 2)) as i64, (p / (w + 2)) as i64);
            for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                if padded.contains(x + dx, y + dy) {
                    let q = (y + dy) as usize * (w + 2) + (x + dx) as usize;
                    if padded.data[q] && !seen[q] {
                        seen[q] = true;
                        stack.push(q);
                    }
                }
            }
        }
    }
    count - 1
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn thinning_is_idempotent_and_keeps_topology(image in binary_image(30, 24)) {
        let thinned = thin(&image);
        prop_assert_eq!(thin(&thinned), thinned.clone(), "thinning twice changed the result");
        for (t, i) in thinned.data.iter().zip(&image.data) {
            prop_assert!(!t || *i, "thinning added a pixel");
        }
        prop_assert_eq!(components8(&thinned), components8(&image), "connectivity changed");
        prop_assert_eq!(holes(&thinned), holes(&image), "holes changed");
    }

    #[test]
    fn a_thick_curve_becomes_a_connected_thin_one(
        y0 in 3usize..12, amplitude in 0.0f64..6.0, thickness in 1usize..5, period in 8.0f64..30.0
    ) {
        // A sine-shaped band `thickness` pixels thick across a 60-pixel-wide image.
        let (w, h) = (60, 30);
        let mut band = Raster::filled(w, h, false);
        for x in 2..w - 2 {
            let centre = y0 as f64 + amplitude * (x as f64 * std::f64::consts::TAU / period).sin() + 6.0;
            for dy in 0..thickness {
                let y = (centre as usize + dy).min(h - 1);
                *band.get_mut(x, y) = true;
                *band.get_mut(x, (centre as usize).min(h - 1)) = true;
            }
        }
        let thinned = thin(&band);
        prop_assert_eq!(components8(&thinned), components8(&band));
        // One pixel wide: no 2×2 block of foreground remains.
        for y in 0..h - 1 {
            for x in 0..w - 1 {
                let block = [(x, y), (x + 1, y), (x, y + 1), (x + 1, y + 1)].iter().all(|&(a, b)| *thinned.get(a, b));
                prop_assert!(!block, "2x2 block at ({}, {})", x, y);
            }
        }
    }
}

#[test]
fn a_filled_square_shrinks_to_a_point_and_a_ring_to_a_loop() {
    let mut square = Raster::filled(15, 15, false);
    for y in 3..12 {
        for x in 3..12 {
            *square.get_mut(x, y) = true;
        }
    }
    let thinned = thin(&square);
    assert!(thinned.data.iter().filter(|&&b| b).count() <= 2, "{thinned:?}");
    let mut ring = square.clone();
    for y in 6..9 {
        for x in 6..9 {
            *ring.get_mut(x, y) = false;
        }
    }
    let loop_ = thin(&ring);
    assert_eq!((components8(&loop_), holes(&loop_)), (1, 1));
    assert!(loop_.data.iter().filter(|&&b| b).count() >= 12);
}
