//! The assignment solver and the pixel correspondence: known answers, and brute force on
//! small random graphs.

use pileseg::eval::{correspond_pixels, min_cost_max_matching, SparseBipartite, UNMATCHED};
use pileseg::Raster;
use proptest::prelude::*;

/// Best (size, −cost) over every matching, by exhaustive search.
fn brute_force(n_left: usize, n_right: usize, edges: &[(u32, u32, u32)]) -> (usize, u64) {
    fn go(
        i: usize,
        n_left: usize,
        edges: &[(u32, u32, u32)],
        used: &mut Vec<bool>,
        size: usize,
        cost: u64,
        best: &mut (usize, u64),
    ) {
        if i == n_left {
            if size > best.0 || (size == best.0 && cost < best.1) {
                *best = (size, cost);
            }
            return;
        }
        go(i + 1, n_left, edges, used, size, cost, best);
        for &(a, b, c) in edges {
            if a as usize == i && !used[b as usize] {
                used[b as usize] = true;
                go(i + 1, n_left, edges, used, size + 1, cost + c as u64, best);
                used[b as usize] = false;
            }
        }
    }
    let mut best = (0, 0);
    go(0, n_left, edges, &mut vec![false; n_right], 0, 0, &mut best);
    best
}

fn graph_strategy() -> impl Strategy<Value = (usize, usize, Vec<(u32, u32, u32)>)> {
    (1usize..7, 1usize..7).prop_flat_map(|(nl, nr)| {
        let edge = (0..nl as u32, 0..nr as u32, prop_oneof![Just(0u32), Just(100), Just(141), 0u32..600]);
        (Just(nl), Just(nr), proptest::collection::vec(edge, 0..20))
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]
    #[test]
    fn solver_reaches_the_brute_force_optimum((nl, nr, edges) in graph_strategy()) {
        let g = SparseBipartite::from_edges(nl, nr, &edges);
        let a = min_cost_max_matching(&g);
        prop_assert_eq!((a.matched, a.cost), brute_force(nl, nr, &edges));
        // A valid one-to-one matching along existing edges, never larger than either side.
        prop_assert!(a.matched <= nl.min(nr));
        for (i, &j) in a.left_mate.iter().enumerate() {
            if j != UNMATCHED {
                prop_assert_eq!(a.right_mate[j as usize], i as u32);
                prop_assert!(edges.iter().any(|&(x, y, _)| x as usize == i && y == j));
            }
        }
        prop_assert_eq!(a.right_mate.iter().filter(|&&m| m != UNMATCHED).count(), a.matched);
    }

    #[test]
    fn pixel_matching_is_never_larger_than_either_side(
        seed in any::<u64>(), density in 0.02f64..0.4, tol in 0.0f64..3.5
    ) {
        use rand::{rngs::StdRng, Rng, SeedableRng};
        let mut rng = StdRng::seed_from_u64(seed);
        let mut a = Raster::filled(24, 18, false);
        let mut b = a.clone();
        for p in 0..a.data.len() {
            a.data[p] = rng.random::<f64>() < density;
            b.data[p] = rng.random::<f64>() < density * 0.7;
        }
        let c = correspond_pixels(&a, &b, tol).unwrap();
        prop_assert!(c.matched <= c.pred_total.min(c.gt_total));
        prop_assert_eq!(c.pred_matched.data.iter().filter(|&&m| m).count(), c.matched);
        for &(p, g) in &c.pairs {
            let (dx, dy) = ((p % 24) as f64 - (g % 24) as f64, (p / 24) as f64 - (g / 24) as f64);
            prop_assert!(dx * dx + dy * dy <= tol * tol);
            prop_assert!(a.data[p] && b.data[g]);
        }
        // Symmetric objective: swapping the maps gives the same size and cost.
        let swapped = correspond_pixels(&b, &a, tol).unwrap();
        prop_assert_eq!((swapped.matched, swapped.cost), (c.matched, c.cost));
    }
}

fn points(width: usize, height: usize, pts: &[(usize, usize)]) -> Raster<bool> {
    let mut r = Raster::filled(width, height, false);
    for &(x, y) in pts {
        *r.get_mut(x, y) = true;
    }
    r
}

#[test]
fn two_predicted_pixels_compete_for_one_gt_pixel() {
    // Both predictions are within reach; only one can be matched, the nearer one.
    let pred = points(10, 10, &[(4, 5), (7, 5)]);
    let gt = points(10, 10, &[(5, 5)]);
    let c = correspond_pixels(&pred, &gt, 2.5).unwrap();
    assert_eq!((c.matched, c.cost), (1, 100));
    assert_eq!(c.pairs, vec![(5 * 10 + 4, 5 * 10 + 5)]);
}

#[test]
fn cardinality_comes_before_distance() {
    // The nearest pairing (a-x at 0) would leave b without a partner; the benchmark
    // prefers two pairs at a larger total distance.
    let pred = points(10, 3, &[(2, 1), (4, 1)]); // a, b
    let gt = points(10, 3, &[(2, 1), (0, 1)]); // x, y: b reaches only x
    let c = correspond_pixels(&pred, &gt, 2.0).unwrap();
    assert_eq!(c.matched, 2);
    assert_eq!(c.cost, 200 + 200);
}

#[test]
fn one_pixel_shift_inside_and_beyond_the_tolerance() {
    let line = |y: usize| points(20, 10, &(2..18).map(|x| (x, y)).collect::<Vec<_>>());
    let (pred, gt) = (line(5), line(6));
    let inside = correspond_pixels(&pred, &gt, 1.0).unwrap();
    assert_eq!((inside.matched, inside.cost), (16, 1600));
    let beyond = correspond_pixels(&pred, &gt, 0.99).unwrap();
    assert_eq!(beyond.matched, 0);
}

#[test]
fn empty_maps_and_bad_tolerance() {
    let empty = Raster::filled(8, 8, false);
    let c = correspond_pixels(&empty, &points(8, 8, &[(1, 1)]), 3.0).unwrap();
    assert_eq!((c.matched, c.pred_total, c.gt_total), (0, 0, 1));
    assert!(correspond_pixels(&empty, &empty, f64::NAN).is_err());
    let msg = correspond_pixels(&empty, &Raster::filled(8, 9, false), 1.0).unwrap_err().to_string();
    assert!(msg.contains("8x8") && msg.contains("8x9"), "{msg}");
}
