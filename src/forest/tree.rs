//! One structured decision tree: its layout, and its training (the original's
//! `forestTrain` with Gini splits over 2 classes rediscretised at every node).

use super::discretize::{discretize, draw_pairs};
use rand::rngs::StdRng;
use rand::Rng;
use rayon::prelude::*;

/// Marks an internal node in [`Tree::leaf`].
pub const NOT_A_LEAF: u32 = u32::MAX;

/// A trained tree. Node 0 is the root; an internal node `k` sends a patch to
/// `child[k]` if its feature `fid[k]` is below `thr[k]`, else to `child[k] + 1`.
#[derive(Clone, Debug, PartialEq)]
pub struct Tree {
    /// Feature index of each node (0 at leaves).
    pub fid: Vec<u32>,
    /// Threshold of each node (0 at leaves).
    pub thr: Vec<f32>,
    /// First child of each node; 0 at leaves.
    pub child: Vec<u32>,
    /// For a leaf its index into `segs`, else [`NOT_A_LEAF`].
    pub leaf: Vec<u32>,
    /// The leaves' segmentations, `label × label` each, segments numbered from 0 in order
    /// of first appearance.
    pub segs: Vec<u8>,
}

/// The training data of one tree: `features` feature-major (`fids.len()` rows of
/// `samples`), the label patches (`label_pixels` each).
pub struct TreeData<'a> {
    /// Feature values, `features[f * samples + i]` for the `f`-th sampled feature.
    pub features: &'a [f32],
    /// The global feature index of each sampled feature.
    pub fids: &'a [u32],
    /// Number of patches.
    pub samples: usize,
    /// Label patches, `label_pixels` bytes each.
    pub labels: &'a [u8],
    /// Pixels of a label patch.
    pub label_pixels: usize,
}

/// Growth limits and node sampling.
#[derive(Clone, Copy, Debug)]
pub struct GrowOptions {
    /// Nodes with at most this many patches become leaves.
    pub min_count: usize,
    /// A split must leave at least this many patches on each side.
    pub min_child: usize,
    /// Nodes deeper than this become leaves.
    pub max_depth: usize,
    /// Pixel pairs per node for the discretisation.
    pub pair_samples: usize,
    /// Features tried per node (the original: √ of the sampled features).
    pub node_features: usize,
}

/// Renumbers a patch's labels from 0 in order of first appearance.
/// (A patch has at most 256 distinct labels: one per pixel of a 16×16 patch.)
pub fn canonical<T: Copy + PartialEq>(patch: &[T]) -> Vec<u8> {
    let mut seen: Vec<T> = Vec::new();
    patch
        .iter()
        .map(|&l| match seen.iter().position(|&s| s == l) {
            Some(i) => i as u8,
            None => {
                seen.push(l);
                (seen.len() - 1) as u8
            }
        })
        .collect()
}

/// Grows a tree on `data`.
pub fn grow(data: &TreeData<'_>, opts: &GrowOptions, rng: &mut StdRng) -> Tree {
    let mut tree =
        Tree { fid: vec![0], thr: vec![0.0], child: vec![0], leaf: vec![NOT_A_LEAF], segs: Vec::new() };
    // Breadth-first, as the original numbers its nodes.
    let mut queue: std::collections::VecDeque<(usize, Vec<u32>, usize)> = std::collections::VecDeque::new();
    queue.push_back((0, (0..data.samples as u32).collect(), 0));
    let pixels = data.label_pixels;
    while let Some((k, ids, depth)) = queue.pop_front() {
        let patch = |i: u32| &data.labels[i as usize * pixels..(i as usize + 1) * pixels];
        let pairs = draw_pairs(rng, pixels, opts.pair_samples);
        let refs: Vec<&[u8]> = ids.iter().map(|&i| patch(i)).collect();
        let d = discretize(&refs, &pairs);
        let pure = d.classes.iter().all(|&c| c == d.classes[0]);
        let n = ids.len();
        let split = if pure || n <= opts.min_count || depth > opts.max_depth || n < 2 * opts.min_child {
            None
        } else {
            let tried =
                rand::seq::index::sample(rng, data.fids.len(), opts.node_features.min(data.fids.len()));
            let mut tried: Vec<usize> = tried.into_iter().collect();
            tried.sort_unstable();
            best_split(data, &ids, &d.classes, &tried)
        };
        let accepted = split.filter(|s| s.2 > 1e-10).and_then(|(f, thr, _)| {
            let column = &data.features[f * data.samples..(f + 1) * data.samples];
            let (left, right): (Vec<u32>, Vec<u32>) = ids.iter().partition(|&&i| column[i as usize] < thr);
            (left.len() >= opts.min_child && right.len() >= opts.min_child).then_some((f, thr, left, right))
        });
        match accepted {
            Some((f, thr, left, right)) => {
                let first = tree.fid.len();
                tree.fid[k] = data.fids[f];
                tree.thr[k] = thr;
                tree.child[k] = first as u32;
                for _ in 0..2 {
                    tree.fid.push(0);
                    tree.thr.push(0.0);
                    tree.child.push(0);
                    tree.leaf.push(NOT_A_LEAF);
                }
                queue.push_back((first, left, depth + 1));
                queue.push_back((first + 1, right, depth + 1));
            }
            None => {
                tree.leaf[k] = (tree.segs.len() / pixels) as u32;
                tree.segs.extend(canonical(patch(ids[d.representative])));
            }
        }
    }
    tree
}

/// The best Gini split of the node holding `ids` over the sampled features `tried`:
/// `(feature row, threshold, gain)`, the gain in units of the whole training set's
/// weight (the original's weights sum to 1). `None` if no feature separates two values.
fn best_split(
    data: &TreeData<'_>,
    ids: &[u32],
    classes: &[u8],
    tried: &[usize],
) -> Option<(usize, f32, f64)> {
    let n = ids.len();
    let total1 = classes.iter().filter(|&&c| c == 1).count();
    let gini = |c1: usize, m: usize| -> f64 {
        if m == 0 {
            return 0.0;
        }
        let p = c1 as f64 / m as f64;
        1.0 - p * p - (1.0 - p) * (1.0 - p)
    };
    let parent = n as f64 * gini(total1, n);
    let search = |&f: &usize| -> Option<(usize, f32, f64)> {
        let column = &data.features[f * data.samples..(f + 1) * data.samples];
        let mut v: Vec<(f32, u8)> = ids.iter().zip(classes).map(|(&i, &c)| (column[i as usize], c)).collect();
        v.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut best: Option<(f64, f32)> = None;
        let mut left1 = 0usize;
        for j in 0..n - 1 {
            left1 += v[j].1 as usize;
            if v[j + 1].0 - v[j].0 < 1e-6 {
                continue;
            }
            let l = j + 1;
            let cost = l as f64 * gini(left1, l) + (n - l) as f64 * gini(total1 - left1, n - l);
            if best.is_none_or(|(c, _)| cost < c) {
                best = Some((cost, 0.5 * (v[j].0 + v[j + 1].0)));
            }
        }
        best.map(|(cost, thr)| (f, thr, (parent - cost) / data.samples as f64))
    };
    let found: Vec<Option<(usize, f32, f64)>> =
        if n > 20_000 { tried.par_iter().map(search).collect() } else { tried.iter().map(search).collect() };
    // The largest gain; the first feature tried wins a tie.
    found.into_iter().flatten().fold(None, |best: Option<(usize, f32, f64)>, c| match best {
        Some(b) if b.2 >= c.2 => Some(b),
        _ => Some(c),
    })
}

/// Draws `count` of `total` feature indices, sorted.
pub fn sample_features(rng: &mut impl Rng, total: usize, count: usize) -> Vec<u32> {
    let mut f: Vec<u32> =
        rand::seq::index::sample(rng, total, count.min(total)).into_iter().map(|i| i as u32).collect();
    f.sort_unstable();
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn canonical_labels_follow_first_appearance() {
        assert_eq!(canonical(&[7, 7, 3, 9, 3, 7]), vec![0, 0, 1, 2, 1, 0]);
    }

    #[test]
    fn a_tree_separates_two_kinds_of_patch_on_the_feature_that_tells_them_apart() {
        // 64 patches of 4×4: vertical split (feature 1 high) or uniform (feature 1 low);
        // feature 0 is noise.
        let n = 64;
        let mut rng = StdRng::seed_from_u64(5);
        let mut features = vec![0.0f32; 2 * n];
        let mut labels = Vec::new();
        for i in 0..n {
            let edge = i % 2 == 0;
            features[i] = rng.random::<f32>();
            features[n + i] = if edge { 1.0 + rng.random::<f32>() } else { rng.random::<f32>() };
            labels.extend((0..16).map(|p| u8::from(edge && p % 4 >= 2)));
        }
        let data =
            TreeData { features: &features, fids: &[10, 20], samples: n, labels: &labels, label_pixels: 16 };
        let opts =
            GrowOptions { min_count: 1, min_child: 8, max_depth: 64, pair_samples: 64, node_features: 2 };
        let tree = grow(&data, &opts, &mut StdRng::seed_from_u64(1));
        assert_eq!(tree.fid[0], 20);
        assert!(tree.thr[0] > 0.9 && tree.thr[0] < 1.1, "{}", tree.thr[0]);
        // Both children are pure, so leaves: one holds an edge, the other none.
        assert_eq!(tree.fid.len(), 3);
        let seg = |node: usize| &tree.segs[tree.leaf[node] as usize * 16..][..16];
        assert!(seg(1).iter().all(|&s| s == 0));
        assert_eq!(seg(2).iter().filter(|&&s| s == 1).count(), 8);
    }
}
