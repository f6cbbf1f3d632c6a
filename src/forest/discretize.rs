//! Structured labels to classes at a tree node (the original's `discretize`, PCA, 2
//! classes): each label patch becomes a binary code of whether `samples` random pixel pairs
//! share a segment; the codes are centred, the patch nearest their mean is the node's
//! representative, and a patch's class is the sign of its code's projection on the first
//! principal component.

use rand::Rng;

/// The classes of a node's patches and its representative patch.
#[derive(Debug, PartialEq)]
pub struct Discrete {
    /// Class of each patch (0 or 1); all 0 when the codes do not vary.
    pub classes: Vec<u8>,
    /// Index (into the node's patches) of the patch nearest the mean code.
    pub representative: usize,
}

const WORDS: usize = 4;

/// Draws `samples` distinct unordered pairs of distinct pixels of a `pixels`-pixel patch.
pub fn draw_pairs(rng: &mut impl Rng, pixels: usize, samples: usize) -> Vec<(u16, u16)> {
    let total = pixels * (pixels - 1) / 2;
    let samples = samples.min(total).min(WORDS * 64);
    rand::seq::index::sample(rng, total, samples)
        .into_iter()
        .map(|k| {
            // k-th pair (i, j), i < j, in the order (0,1), (0,2), …, (1,2), …
            let (mut i, mut k) = (0usize, k);
            while k >= pixels - 1 - i {
                k -= pixels - 1 - i;
                i += 1;
            }
            (i as u16, (i + 1 + k) as u16)
        })
        .collect()
}

/// Discretises the label patches `patches` (each `pixels` labels) with the pixel pairs
/// `pairs` (at most 256).
pub fn discretize(patches: &[&[u8]], pairs: &[(u16, u16)]) -> Discrete {
    let n = patches.len();
    let k = pairs.len();
    let codes: Vec<[u64; WORDS]> = patches
        .iter()
        .map(|p| {
            let mut c = [0u64; WORDS];
            for (b, &(i, j)) in pairs.iter().enumerate() {
                if p[i as usize] == p[j as usize] {
                    c[b / 64] |= 1 << (b % 64);
                }
            }
            c
        })
        .collect();
    let mut ones = vec![0u32; k];
    for c in &codes {
        for (b, o) in ones.iter_mut().enumerate() {
            *o += ((c[b / 64] >> (b % 64)) & 1) as u32;
        }
    }
    let mu: Vec<f64> = ones.iter().map(|&o| o as f64 / n as f64).collect();
    let varies = ones.iter().any(|&o| o != 0 && o as usize != n);
    // ‖z − μ‖² = Σ z(1 − 2μ) + Σ μ²; the nearest to the mean is the first minimum.
    let weight: Vec<f64> = mu.iter().map(|m| 1.0 - 2.0 * m).collect();
    let dot = |c: &[u64; WORDS], w: &[f64]| -> f64 {
        (0..k).filter(|&b| (c[b / 64] >> (b % 64)) & 1 == 1).map(|b| w[b]).sum()
    };
    let mut representative = 0;
    let mut best = f64::INFINITY;
    for (i, c) in codes.iter().enumerate() {
        let d = dot(c, &weight);
        if d < best {
            best = d;
            representative = i;
        }
    }
    if !varies {
        return Discrete { classes: vec![0; n], representative };
    }
    let projection = if n <= k { project_rows(&codes, &mu, k) } else { project_columns(&codes, &mu, k) };
    Discrete { classes: projection.iter().map(|&p| u8::from(p < 0.0)).collect(), representative }
}

/// Count of bits set in both codes.
fn common(a: &[u64; WORDS], b: &[u64; WORDS]) -> u32 {
    a.iter().zip(b).map(|(x, y)| (x & y).count_ones()).sum()
}

/// First principal projections when there are fewer patches than bits: the top
/// eigenvector of the centred Gram matrix `(Z − μ)(Z − μ)ᵀ` (its entries scaled by σ₁).
fn project_rows(codes: &[[u64; WORDS]], mu: &[f64], k: usize) -> Vec<f64> {
    let n = codes.len();
    let mu_sq: f64 = mu.iter().map(|m| m * m).sum();
    let zmu: Vec<f64> = codes
        .iter()
        .map(|c| (0..k).filter(|&b| (c[b / 64] >> (b % 64)) & 1 == 1).map(|b| mu[b]).sum())
        .collect();
    let mut g = vec![0.0f64; n * n];
    for i in 0..n {
        for j in i..n {
            let v = common(&codes[i], &codes[j]) as f64 - zmu[i] - zmu[j] + mu_sq;
            g[i * n + j] = v;
            g[j * n + i] = v;
        }
    }
    top_eigenvector(&g, n)
}

/// First principal projections when there are more patches than bits: the top
/// eigenvector `v` of the covariance `(Z − μ)ᵀ(Z − μ)`, then `(z − μ)·v` for each patch.
fn project_columns(codes: &[[u64; WORDS]], mu: &[f64], k: usize) -> Vec<f64> {
    let n = codes.len() as f64;
    // Each bit as a column of packed patch bits.
    let words = codes.len().div_ceil(64);
    let mut cols = vec![0u64; k * words];
    for (i, c) in codes.iter().enumerate() {
        for b in 0..k {
            if (c[b / 64] >> (b % 64)) & 1 == 1 {
                cols[b * words + i / 64] |= 1 << (i % 64);
            }
        }
    }
    let mut cov = vec![0.0f64; k * k];
    for a in 0..k {
        for b in a..k {
            let both: u32 = cols[a * words..(a + 1) * words]
                .iter()
                .zip(&cols[b * words..])
                .map(|(x, y)| (x & y).count_ones())
                .sum();
            let v = both as f64 - n * mu[a] * mu[b];
            cov[a * k + b] = v;
            cov[b * k + a] = v;
        }
    }
    let v = top_eigenvector(&cov, k);
    codes
        .iter()
        .map(|c| (0..k).map(|b| (((c[b / 64] >> (b % 64)) & 1) as f64 - mu[b]) * v[b]).sum())
        .collect()
}

/// The unit eigenvector of the largest eigenvalue of the symmetric positive semi-definite
/// `m` (`n × n`), by power iteration from a fixed start (at most 300 steps), its largest
/// entry made positive.
pub fn top_eigenvector(m: &[f64], n: usize) -> Vec<f64> {
    let mut v: Vec<f64> = (0..n).map(|i| 1.0 + 1e-3 * i as f64).collect();
    normalise(&mut v);
    let mut next = vec![0.0; n];
    for _ in 0..300 {
        for (i, out) in next.iter_mut().enumerate() {
            *out = m[i * n..(i + 1) * n].iter().zip(&v).map(|(a, b)| a * b).sum();
        }
        if !normalise(&mut next) {
            break;
        }
        let change = next.iter().zip(&v).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        std::mem::swap(&mut v, &mut next);
        if change < 1e-10 {
            break;
        }
    }
    let big = v.iter().copied().fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
    if big < 0.0 {
        v.iter_mut().for_each(|x| *x = -*x);
    }
    v
}

fn normalise(v: &mut [f64]) -> bool {
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm <= 1e-300 {
        return false;
    }
    v.iter_mut().for_each(|x| *x /= norm);
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// A 16×16 patch split by a vertical (`vertical`) or horizontal line at `at`.
    fn split(vertical: bool, at: usize) -> Vec<u8> {
        (0..256).map(|i| u8::from(if vertical { i % 16 >= at } else { i / 16 >= at })).collect()
    }

    #[test]
    fn pairs_are_distinct_and_ordered() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let pairs = draw_pairs(&mut rng, 256, 256);
        assert_eq!(pairs.len(), 256);
        let mut sorted = pairs.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), 256);
        assert!(pairs.iter().all(|&(i, j)| i < j && j < 256));
        // Every pair index maps back: the last pair of all is (254, 255).
        let all = draw_pairs(&mut rng, 4, 100);
        let mut all = all.clone();
        all.sort();
        assert_eq!(all, vec![(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)]);
    }

    #[test]
    fn vertical_and_horizontal_edges_fall_in_different_classes() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let pairs = draw_pairs(&mut rng, 256, 256);
        for count in [6usize, 300] {
            // `count` patches (fewer, then more, than bits), alternating the two kinds.
            let patches: Vec<Vec<u8>> = (0..count).map(|i| split(i % 2 == 0, 6 + i % 5)).collect();
            let refs: Vec<&[u8]> = patches.iter().map(|p| p.as_slice()).collect();
            let d = discretize(&refs, &pairs);
            let first = d.classes[0];
            for (i, &c) in d.classes.iter().enumerate() {
                assert_eq!(c == first, i % 2 == 0, "patch {i} of {count}");
            }
        }
    }

    #[test]
    fn uniform_patches_are_one_class_with_the_first_as_representative() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let pairs = draw_pairs(&mut rng, 256, 256);
        let a = vec![0u8; 256];
        let d = discretize(&[&a, &a, &a], &pairs);
        assert_eq!(d, Discrete { classes: vec![0, 0, 0], representative: 0 });
    }

    #[test]
    fn the_representative_is_nearest_the_mean_code() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(2);
        let pairs = draw_pairs(&mut rng, 256, 256);
        // Three patches split at 7 and one at 8, which is nearest to what they share.
        let p: Vec<Vec<u8>> = vec![split(true, 2), split(true, 7), split(true, 8), split(true, 13)];
        let refs: Vec<&[u8]> = p.iter().map(|p| p.as_slice()).collect();
        let d = discretize(&refs, &pairs);
        // Naive reference: squared distances of the codes to their mean.
        let codes: Vec<Vec<f64>> = p
            .iter()
            .map(|q| {
                pairs.iter().map(|&(i, j)| f64::from(u8::from(q[i as usize] == q[j as usize]))).collect()
            })
            .collect();
        let mean: Vec<f64> =
            (0..pairs.len()).map(|b| codes.iter().map(|c| c[b]).sum::<f64>() / 4.0).collect();
        let dist: Vec<f64> =
            codes.iter().map(|c| c.iter().zip(&mean).map(|(a, m)| (a - m) * (a - m)).sum()).collect();
        let want = (0..4).min_by(|&a, &b| dist[a].total_cmp(&dist[b])).unwrap();
        assert_eq!(d.representative, want);
    }

    #[test]
    fn power_iteration_finds_the_top_eigenvector() {
        // diag(1, 5, 2) rotated by 45° in the first two axes.
        let s = std::f64::consts::FRAC_1_SQRT_2;
        let q = [[s, -s, 0.0], [s, s, 0.0], [0.0, 0.0, 1.0]];
        let d = [1.0, 5.0, 2.0];
        let mut m = vec![0.0; 9];
        for i in 0..3 {
            for j in 0..3 {
                m[i * 3 + j] = (0..3).map(|k| q[i][k] * d[k] * q[j][k]).sum();
            }
        }
        let v = top_eigenvector(&m, 3);
        approx::assert_abs_diff_eq!(v[0].abs(), s, epsilon = 1e-6);
        approx::assert_abs_diff_eq!(v[1].abs(), s, epsilon = 1e-6);
        approx::assert_abs_diff_eq!(v[2], 0.0, epsilon = 1e-6);
    }
}
