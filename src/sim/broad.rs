//! Broad phase: sweep and prune along x over the bodies' bounding boxes. The sort is
//! stable and ties break by body index, so the pair list is deterministic.

use crate::geom::Aabb;

/// Pairs `(i, j)`, `i < j`, whose boxes overlap, sorted; `skip(i, j)` drops pairs that
/// need no test (two static bodies).
pub fn sweep_and_prune(
    boxes: &[Aabb],
    mut skip: impl FnMut(usize, usize) -> bool,
    order: &mut Vec<usize>,
) -> Vec<(usize, usize)> {
    order.clear();
    order.extend(0..boxes.len());
    order.sort_by(|&i, &j| boxes[i].min.x.total_cmp(&boxes[j].min.x).then(i.cmp(&j)));
    let mut pairs = Vec::new();
    for (k, &i) in order.iter().enumerate() {
        let bi = &boxes[i];
        for &j in &order[k + 1..] {
            let bj = &boxes[j];
            if bj.min.x > bi.max.x {
                break;
            }
            if bi.overlaps(bj) {
                let (a, b) = if i < j { (i, j) } else { (j, i) };
                if !skip(a, b) {
                    pairs.push((a, b));
                }
            }
        }
    }
    pairs.sort_unstable();
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Vec3;
    use rand::{rngs::StdRng, Rng, SeedableRng};

    #[test]
    fn finds_exactly_the_brute_force_pairs() {
        let mut rng = StdRng::seed_from_u64(7);
        let boxes: Vec<Aabb> = (0..60)
            .map(|_| {
                let c = Vec3::new(rng.random::<f64>(), rng.random::<f64>(), rng.random::<f64>());
                let h = Vec3::splat(0.02 + 0.08 * rng.random::<f64>());
                Aabb::new(c - h, c + h)
            })
            .collect();
        let mut order = Vec::new();
        let got = sweep_and_prune(&boxes, |_, _| false, &mut order);
        let mut expected = Vec::new();
        for i in 0..boxes.len() {
            for j in i + 1..boxes.len() {
                if boxes[i].overlaps(&boxes[j]) {
                    expected.push((i, j));
                }
            }
        }
        assert!(!expected.is_empty());
        assert_eq!(got, expected);
    }
}
