//! Exact one-to-one assignment on a sparse bipartite graph: the largest number of matched
//! pairs, and among those the smallest total cost. This is the objective of the BSDS
//! benchmark's `correspondPixels` (which solves it with Goldberg's cost-scaling CSA over
//! a graph with outlier nodes whose cost dwarfs every real edge).
//!
//! A maximum matching (Hopcroft–Karp) gives the Dulmage–Mendelsohn classes
//! ([`crate::eval::cardinality`]): the maximum matchings are exactly the unions of three
//! independent matchings, each saturating one side of its block, so the minimum cost is
//! found block by block with the Hungarian method ([`crate::eval::hungarian`]). There
//! every row is sure to find an augmenting path, and each search stays inside the row's
//! connected component of the pair graph (in practice a small neighbourhood of it), so
//! the components are solved independently without being extracted.

use crate::eval::cardinality::{classify, hopcroft_karp, Class};
use crate::eval::hungarian::{Block, Hungarian};

/// "No node" in mate arrays.
pub const UNMATCHED: u32 = u32::MAX;

/// A bipartite graph with left nodes `0..n_left`, right nodes `0..n_right` and
/// non-negative integer edge costs, stored as adjacency lists of the left nodes.
#[derive(Clone, Debug, Default)]
pub struct SparseBipartite {
    n_right: usize,
    left: Csr,
}

impl SparseBipartite {
    /// Builds the graph from `(left, right, cost)` triples. Panics if a node index is out
    /// of range (a programmer error). Duplicate pairs are allowed (the cheapest counts).
    pub fn from_edges(n_left: usize, n_right: usize, edges: &[(u32, u32, u32)]) -> Self {
        for &(i, j, _) in edges {
            assert!((i as usize) < n_left && (j as usize) < n_right, "edge ({i}, {j}) out of range");
        }
        SparseBipartite { n_right, left: Csr::from_triples(n_left, edges.iter().copied()) }
    }

    /// Builds the graph from per-left adjacency in compressed rows: the edges of left node
    /// `i` are `right[start[i]..start[i + 1]]` with costs `cost[..]`. Panics if the arrays
    /// are inconsistent (a programmer error).
    pub fn from_csr(n_right: usize, start: Vec<usize>, right: Vec<u32>, cost: Vec<u32>) -> Self {
        assert!(!start.is_empty() && start[start.len() - 1] == right.len() && right.len() == cost.len());
        assert!(right.iter().all(|&j| (j as usize) < n_right), "right node out of range");
        let adj = right.into_iter().zip(cost).collect();
        SparseBipartite { n_right, left: Csr { offsets: start, adj } }
    }

    /// Number of left nodes.
    pub fn n_left(&self) -> usize {
        self.left.len()
    }

    /// Number of right nodes.
    pub fn n_right(&self) -> usize {
        self.n_right
    }

    /// Number of edges.
    pub fn n_edges(&self) -> usize {
        self.left.adj.len()
    }

    /// The `(right, cost)` edges of left node `i`.
    pub fn edges(&self, i: usize) -> impl Iterator<Item = (u32, u32)> + Clone + '_ {
        self.left.edges(i).iter().copied()
    }
}

/// A one-to-one matching between the two sides.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Assignment {
    /// For each left node, its right mate or [`UNMATCHED`].
    pub left_mate: Vec<u32>,
    /// For each right node, its left mate or [`UNMATCHED`].
    pub right_mate: Vec<u32>,
    /// Number of matched pairs.
    pub matched: usize,
    /// Total cost of the matched edges.
    pub cost: u64,
}

/// Solves the assignment: maximum number of pairs, then minimum total cost.
///
/// ```
/// use pileseg::eval::{min_cost_max_matching, SparseBipartite};
/// // Left 0 may take right 0 (cost 1) or right 1 (cost 5); left 1 only right 0 (cost 2).
/// // Maximum size first: both must be matched, so left 0 takes right 1.
/// let g = SparseBipartite::from_edges(2, 2, &[(0, 0, 1), (0, 1, 5), (1, 0, 2)]);
/// let a = min_cost_max_matching(&g);
/// assert_eq!((a.matched, a.cost), (2, 7));
/// assert_eq!(a.left_mate, vec![1, 0]);
/// ```
pub fn min_cost_max_matching(graph: &SparseBipartite) -> Assignment {
    let (n_left, n_right) = (graph.n_left(), graph.n_right);
    let left = &graph.left;
    let right = left.transpose(n_right);
    // Zero-cost pairs (coinciding pixels) seed the maximum matching.
    let mut seed = vec![UNMATCHED; n_left];
    let mut taken = vec![false; n_right];
    for (i, slot) in seed.iter_mut().enumerate() {
        if let Some(&(j, _)) = left.edges(i).iter().find(|&&(j, c)| c == 0 && !taken[j as usize]) {
            taken[j as usize] = true;
            *slot = j;
        }
    }
    let (mut left_mate, mut right_mate) = hopcroft_karp(left, n_right, &seed);
    let (class_l, class_r) = classify(left, &right, &left_mate, &right_mate);
    left_mate.fill(UNMATCHED);
    right_mate.fill(UNMATCHED);
    let mut hungarian = Hungarian::default();
    // Odd right nodes into even left nodes, odd left nodes into even right nodes, and the
    // core perfectly (its left nodes as rows).
    hungarian.solve(
        Block::new(&right, &class_r, Class::Odd, &class_l, Class::Even),
        &mut right_mate,
        &mut left_mate,
    );
    hungarian.solve(
        Block::new(left, &class_l, Class::Odd, &class_r, Class::Even),
        &mut left_mate,
        &mut right_mate,
    );
    hungarian.solve(
        Block::new(left, &class_l, Class::Core, &class_r, Class::Core),
        &mut left_mate,
        &mut right_mate,
    );
    let mut matched = 0;
    let mut cost = 0u64;
    for (i, &j) in left_mate.iter().enumerate() {
        if j != UNMATCHED {
            matched += 1;
            cost += left.edges(i).iter().filter(|e| e.0 == j).map(|e| e.1 as u64).min().unwrap_or(0);
        }
    }
    Assignment { left_mate, right_mate, matched, cost }
}

/// Adjacency lists in compressed rows: the edges `(target, cost)` of node `i` are
/// `adj[start[i]..start[i + 1]]`.
#[derive(Clone, Debug, Default)]
pub(crate) struct Csr {
    offsets: Vec<usize>,
    pub(crate) adj: Vec<(u32, u32)>,
}

impl Csr {
    /// Builds the lists from `(source, target, cost)` triples of `n` source nodes.
    fn from_triples(n: usize, triples: impl Iterator<Item = (u32, u32, u32)> + Clone) -> Self {
        let mut offsets = vec![0usize; n + 1];
        for (a, _, _) in triples.clone() {
            offsets[a as usize + 1] += 1;
        }
        for k in 0..n {
            offsets[k + 1] += offsets[k];
        }
        let mut fill = offsets.clone();
        let mut adj = vec![(0u32, 0u32); offsets[n]];
        for (a, b, c) in triples {
            adj[fill[a as usize]] = (b, c);
            fill[a as usize] += 1;
        }
        Csr { offsets, adj }
    }

    /// The reversed lists, for `n_targets` target nodes.
    pub(crate) fn transpose(&self, n_targets: usize) -> Csr {
        let mut offsets = vec![0usize; n_targets + 1];
        for &(b, _) in &self.adj {
            offsets[b as usize + 1] += 1;
        }
        for k in 0..n_targets {
            offsets[k + 1] += offsets[k];
        }
        let mut fill = offsets.clone();
        let mut adj = vec![(0u32, 0u32); self.adj.len()];
        for a in 0..self.len() {
            for &(b, c) in self.edges(a) {
                adj[fill[b as usize]] = (a as u32, c);
                fill[b as usize] += 1;
            }
        }
        Csr { offsets, adj }
    }

    /// Number of source nodes.
    pub(crate) fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// The edges of node `i`.
    pub(crate) fn edges(&self, i: usize) -> &[(u32, u32)] {
        &self.adj[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Index of node `i`'s first edge in `adj`.
    pub(crate) fn start(&self, i: usize) -> usize {
        self.offsets[i]
    }

    /// One past node `i`'s last edge in `adj`.
    pub(crate) fn end(&self, i: usize) -> usize {
        self.offsets[i + 1]
    }
}
