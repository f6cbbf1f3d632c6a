//! Exact one-to-one assignment on a sparse bipartite graph: the largest number of matched
//! pairs, and among those the smallest total cost. This is the objective of the BSDS
//! benchmark's `correspondPixels` (which solves it with Goldberg's cost-scaling CSA over
//! a graph with outlier nodes whose cost dwarfs every real edge).
//!
//! Here the graph is split into connected components and each one is solved as a
//! min-cost max-flow (source → left → right → sink, unit capacities) by successive
//! shortest paths with node potentials (Dijkstra on reduced costs
//! c_π(u, v) = c(u, v) + π(u) − π(v) ≥ 0). Each phase computes the distances d from the
//! source, raises π(v) by min(d(v), D) where D = d(sink), and then augments along a maximal
//! set of vertex-disjoint paths made of zero-reduced-cost arcs, all of which are shortest.
//! Successive shortest paths keep the flow of minimum cost for its value, so when no
//! augmenting path is left the matching has maximum size and, for that size, minimum cost.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// "No node" in mate arrays.
pub const UNMATCHED: u32 = u32::MAX;

/// A bipartite graph with left nodes `0..n_left`, right nodes `0..n_right` and
/// non-negative integer edge costs, stored as adjacency lists of the left nodes.
#[derive(Clone, Debug, Default)]
pub struct SparseBipartite {
    n_left: usize,
    n_right: usize,
    /// Edges of left node `i` are `start[i]..start[i + 1]`.
    start: Vec<usize>,
    right: Vec<u32>,
    cost: Vec<u32>,
}

impl SparseBipartite {
    /// Builds the graph from `(left, right, cost)` triples. Panics if a node index is out
    /// of range (a programmer error). Duplicate pairs are allowed (the cheapest counts).
    pub fn from_edges(n_left: usize, n_right: usize, edges: &[(u32, u32, u32)]) -> Self {
        let mut start = vec![0usize; n_left + 1];
        for &(i, j, _) in edges {
            assert!((i as usize) < n_left && (j as usize) < n_right, "edge ({i}, {j}) out of range");
            start[i as usize + 1] += 1;
        }
        for i in 0..n_left {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut right = vec![0u32; edges.len()];
        let mut cost = vec![0u32; edges.len()];
        for &(i, j, c) in edges {
            let slot = &mut fill[i as usize];
            right[*slot] = j;
            cost[*slot] = c;
            *slot += 1;
        }
        SparseBipartite { n_left, n_right, start, right, cost }
    }

    /// Builds the graph from per-left adjacency already in CSR form: the edges of left
    /// node `i` are `right[start[i]..start[i + 1]]` with costs `cost[..]`.
    pub fn from_csr(n_right: usize, start: Vec<usize>, right: Vec<u32>, cost: Vec<u32>) -> Self {
        assert!(!start.is_empty() && start[start.len() - 1] == right.len() && right.len() == cost.len());
        SparseBipartite { n_left: start.len() - 1, n_right, start, right, cost }
    }

    /// Number of left nodes.
    pub fn n_left(&self) -> usize {
        self.n_left
    }

    /// Number of right nodes.
    pub fn n_right(&self) -> usize {
        self.n_right
    }

    /// Number of edges.
    pub fn n_edges(&self) -> usize {
        self.right.len()
    }

    /// The `(right, cost)` edges of left node `i`.
    pub fn edges(&self, i: usize) -> impl Iterator<Item = (u32, u32)> + '_ {
        let range = self.start[i]..self.start[i + 1];
        self.right[range.clone()].iter().copied().zip(self.cost[range].iter().copied())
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
    let components = Components::of(graph);
    let mut left_mate = vec![UNMATCHED; graph.n_left];
    let mut right_mate = vec![UNMATCHED; graph.n_right];
    let mut solver = ComponentSolver::default();
    for c in 0..components.count() {
        solver.solve(graph, components.left(c), components.right(c), &mut left_mate, &mut right_mate);
    }
    let mut matched = 0;
    let mut cost = 0u64;
    for (i, &j) in left_mate.iter().enumerate() {
        if j != UNMATCHED {
            matched += 1;
            cost += graph.edges(i).filter(|&(r, _)| r == j).map(|(_, c)| c as u64).min().unwrap_or(0);
        }
    }
    Assignment { left_mate, right_mate, matched, cost }
}

/// Connected components of the graph, as lists of left and right nodes. Isolated nodes
/// belong to no component.
struct Components {
    left_nodes: Vec<u32>,
    left_start: Vec<usize>,
    right_nodes: Vec<u32>,
    right_start: Vec<usize>,
}

impl Components {
    fn of(graph: &SparseBipartite) -> Self {
        let n = graph.n_left + graph.n_right;
        let mut parent: Vec<u32> = (0..n as u32).collect();
        fn find(parent: &mut [u32], mut v: u32) -> u32 {
            while parent[v as usize] != v {
                let grand = parent[parent[v as usize] as usize];
                parent[v as usize] = grand;
                v = grand;
            }
            v
        }
        for i in 0..graph.n_left {
            for (j, _) in graph.edges(i) {
                let a = find(&mut parent, i as u32);
                let b = find(&mut parent, (graph.n_left + j as usize) as u32);
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        }
        // Number the components by their root, in order of first appearance.
        let mut id = vec![u32::MAX; n];
        let mut count = 0usize;
        let mut left_of = Vec::new();
        for i in 0..graph.n_left {
            if graph.start[i] == graph.start[i + 1] {
                continue;
            }
            let root = find(&mut parent, i as u32) as usize;
            if id[root] == u32::MAX {
                id[root] = count as u32;
                count += 1;
            }
            left_of.push((id[root], i as u32));
        }
        let mut right_of = Vec::new();
        let mut has_edge = vec![false; graph.n_right];
        for &j in &graph.right {
            has_edge[j as usize] = true;
        }
        for (j, _) in has_edge.iter().enumerate().filter(|(_, &e)| e) {
            let root = find(&mut parent, (graph.n_left + j) as u32) as usize;
            right_of.push((id[root], j as u32));
        }
        let (left_nodes, left_start) = group(left_of, count);
        let (right_nodes, right_start) = group(right_of, count);
        Components { left_nodes, left_start, right_nodes, right_start }
    }

    fn count(&self) -> usize {
        self.left_start.len() - 1
    }

    fn left(&self, c: usize) -> &[u32] {
        &self.left_nodes[self.left_start[c]..self.left_start[c + 1]]
    }

    fn right(&self, c: usize) -> &[u32] {
        &self.right_nodes[self.right_start[c]..self.right_start[c + 1]]
    }
}

/// Groups `(component, node)` pairs (nodes in increasing order) by component.
fn group(pairs: Vec<(u32, u32)>, count: usize) -> (Vec<u32>, Vec<usize>) {
    let mut start = vec![0usize; count + 1];
    for &(c, _) in &pairs {
        start[c as usize + 1] += 1;
    }
    for c in 0..count {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut nodes = vec![0u32; pairs.len()];
    for (c, v) in pairs {
        nodes[fill[c as usize]] = v;
        fill[c as usize] += 1;
    }
    (nodes, start)
}

const INF: i64 = i64::MAX / 4;

/// Buffers reused from one component to the next. Nodes are numbered locally: left
/// `0..nl`, right `nl..nl + nr`.
#[derive(Default)]
struct ComponentSolver {
    /// Local adjacency of the left nodes: `(local right, cost)`.
    start: Vec<usize>,
    adj: Vec<(u32, u32)>,
    /// Global right index → local index (valid for the current component's nodes only).
    local_right: Vec<u32>,
    mate: Vec<u32>,
    potential: Vec<i64>,
    dist: Vec<i64>,
    heap: BinaryHeap<Reverse<(i64, u32)>>,
    visited: Vec<bool>,
    cursor: Vec<usize>,
    stack: Vec<u32>,
}

impl ComponentSolver {
    fn solve(
        &mut self,
        graph: &SparseBipartite,
        lefts: &[u32],
        rights: &[u32],
        left_mate: &mut [u32],
        right_mate: &mut [u32],
    ) {
        let (nl, nr) = (lefts.len(), rights.len());
        if nl == 1 || nr == 1 {
            // One pair at most: the cheapest edge.
            let best = lefts
                .iter()
                .flat_map(|&i| graph.edges(i as usize).map(move |(j, c)| (c, i, j)))
                .min()
                .expect("a component has an edge");
            left_mate[best.1 as usize] = best.2;
            right_mate[best.2 as usize] = best.1;
            return;
        }
        if self.local_right.len() < graph.n_right {
            self.local_right.resize(graph.n_right, 0);
        }
        for (k, &j) in rights.iter().enumerate() {
            self.local_right[j as usize] = (nl + k) as u32;
        }
        self.start.clear();
        self.adj.clear();
        self.start.push(0);
        for &i in lefts {
            for (j, c) in graph.edges(i as usize) {
                self.adj.push((self.local_right[j as usize], c));
            }
            self.start.push(self.adj.len());
        }
        self.run(nl, nr);
        for (k, &i) in lefts.iter().enumerate() {
            let m = self.mate[k];
            if m != UNMATCHED {
                let j = rights[m as usize - nl];
                left_mate[i as usize] = j;
                right_mate[j as usize] = i;
            }
        }
    }

    /// Successive shortest paths on the local graph. The source and sink potentials are
    /// kept apart: the source's stays 0, the sink's is `sink`.
    fn run(&mut self, nl: usize, nr: usize) {
        let n = nl + nr;
        self.mate.clear();
        self.mate.resize(n, UNMATCHED);
        self.potential.clear();
        self.potential.resize(n, 0);
        // Zero-cost pairs can be matched at once: with all potentials 0 every residual
        // arc still has a non-negative reduced cost.
        for i in 0..nl {
            for &(j, c) in &self.adj[self.start[i]..self.start[i + 1]] {
                if c == 0 && self.mate[j as usize] == UNMATCHED {
                    self.mate[i] = j;
                    self.mate[j as usize] = i as u32;
                    break;
                }
            }
        }
        let mut sink = 0i64;
        loop {
            let reach = self.shortest_paths(nl, sink);
            if reach >= INF {
                break;
            }
            for v in 0..n {
                self.potential[v] += self.dist[v].min(reach);
            }
            sink += reach;
            self.augment_admissible(nl, sink);
        }
    }

    /// Dijkstra from the source over reduced costs; returns the distance to the sink.
    fn shortest_paths(&mut self, nl: usize, sink: i64) -> i64 {
        let n = self.mate.len();
        self.dist.clear();
        self.dist.resize(n, INF);
        self.heap.clear();
        for i in 0..nl {
            if self.mate[i] == UNMATCHED {
                // Arc source → i, cost 0, reduced cost 0 − π(i) (the source's π is 0).
                let d = -self.potential[i];
                debug_assert!(d >= 0);
                self.dist[i] = d;
                self.heap.push(Reverse((d, i as u32)));
            }
        }
        let mut reach = INF;
        while let Some(Reverse((d, v))) = self.heap.pop() {
            let v = v as usize;
            if d > self.dist[v] {
                continue;
            }
            if d >= reach {
                break;
            }
            if v < nl {
                let pv = self.potential[v];
                for &(j, c) in &self.adj[self.start[v]..self.start[v + 1]] {
                    if self.mate[v] == j {
                        continue;
                    }
                    let nd = d + c as i64 + pv - self.potential[j as usize];
                    debug_assert!(nd >= d);
                    if nd < self.dist[j as usize] {
                        self.dist[j as usize] = nd;
                        self.heap.push(Reverse((nd, j)));
                    }
                }
            } else if self.mate[v] == UNMATCHED {
                reach = reach.min(d + self.potential[v] - sink);
            } else {
                // The matched edge backwards is tight: reduced cost 0.
                let i = self.mate[v] as usize;
                if d < self.dist[i] {
                    self.dist[i] = d;
                    self.heap.push(Reverse((d, i as u32)));
                }
            }
        }
        reach
    }

    /// Augments along a maximal set of vertex-disjoint source–sink paths of zero reduced
    /// cost (iterative depth-first search, each right node entered at most once).
    fn augment_admissible(&mut self, nl: usize, sink: i64) {
        let n = self.mate.len();
        self.visited.clear();
        self.visited.resize(n, false);
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.start[..nl]);
        for root in 0..nl {
            if self.mate[root] != UNMATCHED || self.potential[root] != 0 {
                continue;
            }
            self.stack.clear();
            self.stack.push(root as u32);
            while let Some(&top) = self.stack.last() {
                let i = top as usize;
                let end = self.start[i + 1];
                let mut next = None;
                while self.cursor[i] < end {
                    let (j, c) = self.adj[self.cursor[i]];
                    self.cursor[i] += 1;
                    let j = j as usize;
                    if self.visited[j] || self.mate[i] == j as u32 {
                        continue;
                    }
                    if c as i64 + self.potential[i] - self.potential[j] != 0 {
                        continue;
                    }
                    self.visited[j] = true;
                    next = Some(j);
                    break;
                }
                match next {
                    None => {
                        self.stack.pop();
                    }
                    Some(j) if self.mate[j] == UNMATCHED => {
                        if self.potential[j] == sink {
                            self.flip_path(j);
                            break;
                        }
                    }
                    Some(j) => self.stack.push(self.mate[j]),
                }
            }
        }
    }

    /// Flips the matched/unmatched edges along the stack of left nodes ending at free
    /// right node `free_right`: each left node takes the right node it was leaving by.
    fn flip_path(&mut self, free_right: usize) {
        let mut take = free_right as u32;
        while let Some(i) = self.stack.pop() {
            let previous = self.mate[i as usize];
            self.mate[i as usize] = take;
            self.mate[take as usize] = i;
            take = previous;
        }
        debug_assert_eq!(take, UNMATCHED);
    }
}
