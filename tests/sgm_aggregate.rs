//! The two-sweep, byte-wide path scan against a slow direct evaluation of the
//! recurrence, one direction at a time over the whole image in `i64`.

use pileseg::stereo::sgm::aggregate::aggregate_rows;
use pileseg::stereo::sgm::cost::CostVolume;
use pileseg::stereo::sgm::{Paths, SgmParams};
use pileseg::Raster;
use proptest::prelude::*;

/// All real directions `(dx, dy)` of a path count (both sweeps).
fn all_directions(paths: Paths) -> Vec<(i64, i64)> {
    let mut half = vec![(1, 0), (0, 1)];
    if paths != Paths::Four {
        half.extend([(1, 1), (-1, 1)]);
    }
    if paths == Paths::Sixteen {
        half.extend([(2, 1), (1, 2), (-1, 2), (-2, 1)]);
    }
    half.iter().flat_map(|&(dx, dy)| [(dx, dy), (-dx, -dy)]).collect()
}

/// `S(x, y, k)` by the textbook recurrence, `L_r(p) = C(p) + min(...) - min L_r(p - r)`.
fn reference_s(left: &Raster<u8>, costs: &[Vec<i64>], params: &SgmParams) -> Vec<Vec<i64>> {
    let (w, h, nd) = (left.width as i64, left.height as i64, params.num_disp);
    let (p1, table) = (params.p1 as i64, params.p2_table());
    let at = |x: i64, y: i64| (y * w + x) as usize;
    let mut s = vec![vec![0i64; nd]; (w * h) as usize];
    for (dx, dy) in all_directions(params.paths) {
        let mut lr = vec![Vec::<i64>::new(); (w * h) as usize];
        // Visit pixels so that p - r always comes first.
        let ys: Vec<i64> =
            if dy > 0 || (dy == 0 && dx > 0) { (0..h).collect() } else { (0..h).rev().collect() };
        let xs: Vec<i64> =
            if dx > 0 || (dx == 0 && dy > 0) { (0..w).collect() } else { (0..w).rev().collect() };
        for &y in &ys {
            for &x in &xs {
                let c = &costs[at(x, y)];
                let (px, py) = (x - dx, y - dy);
                let value: Vec<i64> = if px < 0 || py < 0 || px >= w || py >= h {
                    c.clone()
                } else {
                    let prev = &lr[at(px, py)];
                    assert!(!prev.is_empty(), "visit order");
                    let m = *prev.iter().min().unwrap();
                    let step = left.get(x as usize, y as usize).abs_diff(*left.get(px as usize, py as usize));
                    let p2 = table[step as usize] as i64;
                    (0..nd)
                        .map(|k| {
                            let mut best = prev[k].min(m + p2);
                            if k > 0 {
                                best = best.min(prev[k - 1] + p1);
                            }
                            if k + 1 < nd {
                                best = best.min(prev[k + 1] + p1);
                            }
                            c[k] + best - m
                        })
                        .collect()
                };
                for k in 0..nd {
                    s[at(x, y)][k] += value[k];
                }
                lr[at(x, y)] = value;
            }
        }
    }
    s
}

fn check(left: &Raster<u8>, right: &Raster<u8>, params: &SgmParams) {
    params.validate().unwrap();
    let volume = CostVolume::new(left, right, params);
    let (w, h, nd, stride) = (left.width, left.height, params.num_disp, volume.stride());
    let mut row = vec![0u8; w * stride];
    let mut costs = Vec::new();
    for y in 0..h {
        volume.row(y, &mut row);
        costs.extend(
            (0..w).map(|x| row[x * stride..x * stride + nd].iter().map(|&c| c as i64).collect::<Vec<_>>()),
        );
    }
    let expected = reference_s(left, &costs, params);
    let mut rows = vec![Vec::new(); h];
    aggregate_rows(&volume, left, params, &mut rows, |_, s_row, out| *out = s_row.to_vec());
    for y in 0..h {
        for x in 0..w {
            let got: Vec<i64> = rows[y][x * stride..x * stride + nd].iter().map(|&v| v as i64).collect();
            assert_eq!(got, expected[y * w + x], "S at ({x}, {y}) with {params:?}");
        }
    }
}

fn image(w: usize, h: usize, seed: u64) -> Raster<u8> {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let data = (0..w * h)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % 200) as u8 + 20
        })
        .collect();
    Raster::from_vec(w, h, data).unwrap()
}

#[test]
fn every_path_count_matches_the_reference() {
    let (left, right) = (image(23, 11, 1), image(23, 11, 2));
    for paths in [Paths::Four, Paths::Eight, Paths::Sixteen] {
        for (p2_gradient_scale, bt_weight) in [(0, 0), (16, 0), (24, 10)] {
            let params = SgmParams {
                paths,
                p1: 7,
                p2: 90,
                p2_gradient_scale,
                bt_weight,
                census_width: 5,
                census_height: 5,
                ..SgmParams::with_range(-3, 37)
            };
            check(&left, &right, &params);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn random_sizes_ranges_and_penalties_match_the_reference(
        w in 2usize..19, h in 1usize..9, min_disp in -6i32..6, num_disp in 2usize..40,
        p1 in 1u16..30, extra in 1u16..100, seed in 0u64..1000, sixteen in any::<bool>(),
    ) {
        let paths = if sixteen { Paths::Sixteen } else { Paths::Eight };
        let params = SgmParams { paths, p1, p2: p1 + extra, census_width: 3, census_height: 3, ..SgmParams::with_range(min_disp, num_disp) };
        check(&image(w, h, seed), &image(w, h, seed + 7), &params);
    }
}
