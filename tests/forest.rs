//! The structured edge forest: its channels against an independent NumPy reference
//! (tests/golden/forest/channels.json, written by tools/forest_channels_golden.py), a
//! forest trained on toy piles that finds the edge of a new one, determinism, and its file.

use pileseg::forest::{channels, ForestOptions, StructuredForest, TrainMap, TrainOptions};
use pileseg::Raster;

#[derive(serde::Deserialize)]
struct Golden {
    width: usize,
    height: usize,
    depth: Vec<f32>,
    reg: Vec<f32>,
    sim: Vec<f32>,
}

#[test]
fn channels_match_the_numpy_reference() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/forest/channels.json");
    let g: Golden = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let c = channels::compute(&g.depth, g.width, g.height, &ForestOptions::default());
    assert_eq!((c.width, c.height, c.count), (g.width / 2, g.height / 2, 11));
    for (name, got, want) in [("reg", &c.reg, &g.reg), ("sim", &c.sim, &g.sim)] {
        assert_eq!(got.len(), want.len());
        let worst = got.iter().zip(want.iter()).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        assert!(worst < 2e-4, "{name}: worst difference {worst}");
    }
    // Not all flat: the reference has real gradients to compare.
    assert!(g.reg[g.reg.len() / 2..].iter().any(|&v| v > 0.5));
}

/// A toy pile of `w × h`: a floor at 1 m and axis-aligned boxes (labels 1, 2, …) at
/// heights from `seed`.
fn toy_map(w: usize, h: usize, seed: u64) -> TrainMap {
    let mut depth = Raster::filled(w, h, 1.0f32);
    let mut labels = Raster::filled(w, h, 0u16);
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let mut next = |m: usize| {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 33) % m as u64) as usize
    };
    for id in 1..=4u16 {
        let (bw, bh) = (12 + next(20), 12 + next(20));
        let (x0, y0) = (next(w - bw), next(h - bh));
        let z = 0.9 - 0.01 * next(5) as f32;
        for y in y0..y0 + bh {
            for x in x0..x0 + bw {
                *depth.get_mut(x, y) = z;
                *labels.get_mut(x, y) = id;
            }
        }
    }
    TrainMap { depth, labels }
}

fn small_options() -> (ForestOptions, TrainOptions) {
    let forest = ForestOptions { trees: 2, trees_eval: 2, ..ForestOptions::default() };
    let train = TrainOptions { patches: 3000, seed: 7, ..TrainOptions::default() };
    (forest, train)
}

#[test]
fn a_forest_trained_on_toy_piles_finds_the_edge_of_a_new_one() {
    let maps: Vec<TrainMap> = (0..6).map(|i| toy_map(96, 80, i)).collect();
    let (fo, to) = small_options();
    let (forest, report) = StructuredForest::train(&maps, &fo, &to).unwrap();
    // 250 positives and 250 negatives a map, fewer where a map has fewer candidates.
    assert!(report.patches.iter().all(|&p| (2500..=3000).contains(&p)), "{:?}", report.patches);
    assert!(report.leaves.iter().all(|&l| l > 10), "{:?}", report.leaves);
    // A new map: one box, its left edge at x = 30 from y = 20 to 59.
    let mut depth = Raster::filled(80, 80, 1.0f32);
    for y in 20..60 {
        for x in 30..60 {
            *depth.get_mut(x, y) = 0.9;
        }
    }
    let e = forest.detect(&depth).unwrap();
    assert_eq!(e.size(), (80, 80));
    let on_edge: f32 = (25..55).map(|y| e.get(29, y).max(*e.get(30, y))).sum::<f32>() / 30.0;
    let flat: f32 = (25..55).map(|y| *e.get(45, y)).sum::<f32>() / 30.0;
    let floor: f32 = (25..55).map(|y| *e.get(10, y)).sum::<f32>() / 30.0;
    assert!(on_edge > 0.3, "on the edge {on_edge}");
    assert!(flat < 0.05 && floor < 0.05, "inside {flat}, floor {floor}");
    // The strongest response of each row crossing the edge lies within 2 px of it.
    for y in 25..55 {
        let row: Vec<f32> = (15..45).map(|x| *e.get(x, y)).collect();
        let best = row.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap().0 + 15;
        assert!((28..=32).contains(&best), "row {y}: maximum at x = {best}");
    }
}

#[test]
fn training_is_deterministic_and_the_file_round_trips() {
    let maps: Vec<TrainMap> = (0..3).map(|i| toy_map(64, 64, 10 + i)).collect();
    let (fo, mut to) = small_options();
    to.patches = 800;
    let (a, _) = StructuredForest::train(&maps, &fo, &to).unwrap();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let (b, _) = one.install(|| StructuredForest::train(&maps, &fo, &to)).unwrap();
    let bytes = a.to_bytes().unwrap();
    assert_eq!(bytes, b.to_bytes().unwrap(), "same seed, same forest on 1 and many threads");
    let dir = std::env::temp_dir().join(format!("pileseg_forest_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("forest.safetensors");
    a.save(&path).unwrap();
    let loaded = StructuredForest::load(&path).unwrap();
    assert_eq!(loaded.trees(), a.trees());
    let depth = maps[0].depth.clone();
    assert_eq!(loaded.detect(&depth).unwrap().data, a.detect(&depth).unwrap().data);
    // Corruptions are clear errors naming the file.
    for cut in [10, bytes.len() / 2, bytes.len() - 3] {
        let e = StructuredForest::from_bytes(&bytes[..cut], &path).unwrap_err().to_string();
        assert!(e.contains("forest.safetensors"), "{e}");
    }
    let e = StructuredForest::from_bytes(pileseg::model::SHIPPED_WEIGHTS, "w.safetensors")
        .unwrap_err()
        .to_string();
    assert!(e.contains("not a forest file"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_depth_is_an_error_and_holes_are_filled() {
    let maps: Vec<TrainMap> = (0..2).map(|i| toy_map(64, 64, 20 + i)).collect();
    let (fo, mut to) = small_options();
    to.patches = 400;
    let (forest, _) = StructuredForest::train(&maps, &fo, &to).unwrap();
    assert!(forest.detect(&Raster::filled(0, 5, 1.0)).is_err());
    let mut d = maps[0].depth.clone();
    d.data.iter_mut().step_by(7).for_each(|v| *v = f32::NAN);
    let e = forest.detect(&d).unwrap();
    assert!(e.data.iter().all(|v| v.is_finite() && *v >= 0.0));
    // Tiny maps are padded, not refused.
    assert_eq!(forest.detect(&Raster::filled(3, 2, 0.5)).unwrap().size(), (3, 2));
}
