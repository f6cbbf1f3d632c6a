//! Maximum-cardinality bipartite matching (Hopcroft–Karp) and the Dulmage–Mendelsohn
//! classification of the nodes that the exact assignment builds on.
//!
//! Given a maximum matching M, call *even* the nodes reachable from a free node of their
//! own side by an alternating path of even length (the free nodes included) and *odd* the
//! nodes reached at odd length. Every maximum matching matches each odd node of one side to
//! an even node of the other and matches the remaining (*core*) nodes among themselves,
//! perfectly; even left nodes only neighbour odd right nodes and the reverse (Gallai–
//! Edmonds). So the maximum matchings are exactly the unions of a matching saturating the
//! odd right nodes into the even left ones, one saturating the odd left nodes into the even
//! right ones, and a perfect matching of the core: their costs can be minimised apart.

use crate::eval::assignment::{Csr, UNMATCHED};
use std::collections::VecDeque;

/// A maximum matching of the bipartite graph given by the adjacency `left` of the left
/// nodes (the right side has `n_right` nodes). Returns the mates of both sides; `init`
/// gives a starting matching (mates of the left nodes, consistent) to extend.
pub(crate) fn hopcroft_karp(left: &Csr, n_right: usize, init: &[u32]) -> (Vec<u32>, Vec<u32>) {
    let n_left = left.len();
    let mut mate_l = init.to_vec();
    let mut mate_r = vec![UNMATCHED; n_right];
    for (i, &j) in mate_l.iter().enumerate() {
        if j != UNMATCHED {
            mate_r[j as usize] = i as u32;
        }
    }
    let mut layer = vec![u32::MAX; n_left];
    let mut queue = VecDeque::new();
    let mut cursor = vec![0usize; n_left];
    let mut stack: Vec<u32> = Vec::new();
    loop {
        // Breadth-first layers from the free left nodes.
        queue.clear();
        for (i, l) in layer.iter_mut().enumerate() {
            *l = if mate_l[i] == UNMATCHED {
                queue.push_back(i as u32);
                0
            } else {
                u32::MAX
            };
        }
        let mut found = false;
        while let Some(i) = queue.pop_front() {
            for &(j, _) in left.edges(i as usize) {
                let m = mate_r[j as usize];
                if m == UNMATCHED {
                    found = true;
                } else if layer[m as usize] == u32::MAX {
                    layer[m as usize] = layer[i as usize] + 1;
                    queue.push_back(m);
                }
            }
        }
        if !found {
            break;
        }
        // Depth-first vertex-disjoint shortest augmenting paths along the layers.
        for (i, c) in cursor.iter_mut().enumerate() {
            *c = left.start(i);
        }
        for root in 0..n_left {
            if mate_l[root] != UNMATCHED {
                continue;
            }
            stack.clear();
            stack.push(root as u32);
            while let Some(&top) = stack.last() {
                let i = top as usize;
                let mut advanced = false;
                while cursor[i] < left.end(i) {
                    let (j, _) = left.adj[cursor[i]];
                    cursor[i] += 1;
                    let m = mate_r[j as usize];
                    if m == UNMATCHED {
                        // Augment: each left node on the stack takes the right node it
                        // left by, the top one takes j.
                        let mut take = j;
                        while let Some(v) = stack.pop() {
                            let previous = mate_l[v as usize];
                            mate_l[v as usize] = take;
                            mate_r[take as usize] = v;
                            take = previous;
                        }
                        advanced = true;
                        break;
                    }
                    if layer[m as usize] == layer[i] + 1 {
                        stack.push(m);
                        advanced = true;
                        break;
                    }
                }
                if !advanced {
                    // Dead end: never visit again in this phase.
                    layer[i] = u32::MAX;
                    stack.pop();
                }
            }
        }
    }
    (mate_l, mate_r)
}

/// Dulmage–Mendelsohn class of a node with respect to a maximum matching.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Class {
    /// Reachable at even alternating distance from a free node of its own side.
    Even,
    /// Reachable at odd alternating distance from a free node of the other side.
    Odd,
    /// Matched in every maximum matching, to another core node.
    Core,
}

/// Classes of the left and right nodes for the maximum matching `(mate_l, mate_r)`;
/// `right` is the adjacency of the right nodes.
pub(crate) fn classify(left: &Csr, right: &Csr, mate_l: &[u32], mate_r: &[u32]) -> (Vec<Class>, Vec<Class>) {
    let mut class_l = vec![Class::Core; mate_l.len()];
    let mut class_r = vec![Class::Core; mate_r.len()];
    alternating_reach(left, mate_l, mate_r, &mut class_l, &mut class_r);
    alternating_reach(right, mate_r, mate_l, &mut class_r, &mut class_l);
    (class_l, class_r)
}

/// From every free node of side A, walk any edge to side B and then B's matched edge back
/// to A: marks A nodes even and B nodes odd.
fn alternating_reach(
    adj_a: &Csr,
    mate_a: &[u32],
    mate_b: &[u32],
    class_a: &mut [Class],
    class_b: &mut [Class],
) {
    let mut queue: VecDeque<u32> = VecDeque::new();
    for (a, &m) in mate_a.iter().enumerate() {
        if m == UNMATCHED {
            class_a[a] = Class::Even;
            queue.push_back(a as u32);
        }
    }
    while let Some(a) = queue.pop_front() {
        for &(b, _) in adj_a.edges(a as usize) {
            if class_b[b as usize] == Class::Odd {
                continue;
            }
            class_b[b as usize] = Class::Odd;
            let m = mate_b[b as usize];
            debug_assert!(m != UNMATCHED, "a maximum matching has no augmenting path");
            if m != UNMATCHED && class_a[m as usize] != Class::Even {
                class_a[m as usize] = Class::Even;
                queue.push_back(m);
            }
        }
    }
}
