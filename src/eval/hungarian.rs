//! The Hungarian method (shortest augmenting paths with dual potentials, as Jonker and
//! Volgenant) for a sparse rectangular assignment in which every row must be matched.
//!
//! Duals u (rows) and v (columns) keep the reduced costs c̄(i, j) = c(i, j) − u(i) − v(j)
//! non-negative, zero on matched edges, with v = 0 on free columns and v ≤ 0 elsewhere.
//! Each free row r runs Dijkstra over reduced costs (row → column by an edge, column →
//! its row by the matched edge, at no cost) until the first free column is settled at
//! distance D; settled columns get v −= D − d, their rows u += D − d, and the path is
//! flipped. When every row is matched the duals prove the assignment optimal.

use crate::eval::assignment::{Csr, UNMATCHED};
use crate::eval::cardinality::Class;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// One assignment problem inside a larger graph: the rows are the nodes of `rows` whose
/// class is `row_class`, the columns the nodes of the other side of class `col_class`.
pub(crate) struct Block<'a> {
    rows: &'a Csr,
    row_classes: &'a [Class],
    row_class: Class,
    col_classes: &'a [Class],
    col_class: Class,
}

impl<'a> Block<'a> {
    pub(crate) fn new(
        rows: &'a Csr,
        row_classes: &'a [Class],
        row_class: Class,
        col_classes: &'a [Class],
        col_class: Class,
    ) -> Self {
        Block { rows, row_classes, row_class, col_classes, col_class }
    }

    /// The edges of row `i` to columns of the block.
    fn edges(&self, i: usize) -> impl Iterator<Item = (usize, i64)> + '_ {
        self.rows
            .edges(i)
            .iter()
            .filter(|&&(j, _)| self.col_classes[j as usize] == self.col_class)
            .map(|&(j, c)| (j as usize, c as i64))
    }
}

/// Reusable buffers.
#[derive(Default)]
pub(crate) struct Hungarian {
    u: Vec<i64>,
    v: Vec<i64>,
    dist: Vec<i64>,
    /// The row a column was last reached from.
    via: Vec<u32>,
    /// Search number in which a column's `dist` was set / it was settled.
    seen: Vec<u32>,
    settled: Vec<u32>,
    search: u32,
    touched: Vec<u32>,
    heap: BinaryHeap<Reverse<(i64, u32)>>,
}

impl Hungarian {
    /// Matches every row of `block` at minimum total cost, writing both sides' mates
    /// (which must be [`UNMATCHED`] on the block's nodes). A row for which, against the
    /// caller's promise, no saturating matching exists is left unmatched.
    pub(crate) fn solve(&mut self, block: Block<'_>, row_mate: &mut [u32], col_mate: &mut [u32]) {
        let (n_rows, n_cols) = (block.rows.len(), block.col_classes.len());
        self.u.clear();
        self.u.resize(n_rows, 0);
        self.v.clear();
        self.v.resize(n_cols, 0);
        self.dist.resize(n_cols, 0);
        self.via.resize(n_cols, 0);
        self.seen.clear();
        self.seen.resize(n_cols, 0);
        self.settled.clear();
        self.settled.resize(n_cols, 0);
        self.search = 0;
        let rows: Vec<usize> = (0..n_rows).filter(|&i| block.row_classes[i] == block.row_class).collect();
        // Row reduction: u(i) = the row's cheapest edge, then take such a column if free.
        for &i in &rows {
            let Some(cheapest) = block.edges(i).map(|e| e.1).min() else { continue };
            self.u[i] = cheapest;
            if let Some((j, _)) = block.edges(i).find(|&(j, c)| c == cheapest && col_mate[j] == UNMATCHED) {
                row_mate[i] = j as u32;
                col_mate[j] = i as u32;
            }
        }
        for &r in &rows {
            if row_mate[r] == UNMATCHED {
                self.augment_from(&block, r, row_mate, col_mate);
            }
        }
    }

    fn augment_from(&mut self, block: &Block<'_>, r: usize, row_mate: &mut [u32], col_mate: &mut [u32]) {
        self.search += 1;
        let search = self.search;
        self.heap.clear();
        self.touched.clear();
        // Scan row r at distance 0, then settle columns in order of distance.
        let mut row = r;
        let mut row_dist = 0i64;
        let end = loop {
            let base = row_dist - self.u[row];
            for (j, c) in block.edges(row) {
                if self.settled[j] == search {
                    continue;
                }
                let d = base + c - self.v[j];
                if self.seen[j] != search || d < self.dist[j] {
                    if self.seen[j] != search {
                        self.seen[j] = search;
                        self.touched.push(j as u32);
                    }
                    self.dist[j] = d;
                    self.via[j] = row as u32;
                    self.heap.push(Reverse((d, j as u32)));
                }
            }
            let next = loop {
                match self.heap.pop() {
                    None => break None,
                    Some(Reverse((d, j)))
                        if self.settled[j as usize] != search && d == self.dist[j as usize] =>
                    {
                        break Some((d, j as usize))
                    }
                    Some(_) => continue,
                }
            };
            let Some((d, j)) = next else {
                debug_assert!(false, "row {r} has no augmenting path");
                break None;
            };
            self.settled[j] = search;
            if col_mate[j] == UNMATCHED {
                break Some((d, j));
            }
            row = col_mate[j] as usize;
            row_dist = d;
        };
        let Some((reach, free_col)) = end else { return };
        // Dual update on the settled columns and their rows (and row r).
        self.u[r] += reach;
        for &j in &self.touched {
            let j = j as usize;
            if self.settled[j] == search && j != free_col {
                let slack = reach - self.dist[j];
                self.v[j] -= slack;
                self.u[col_mate[j] as usize] += slack;
            }
        }
        // Flip the path back from the free column.
        let mut col = free_col;
        loop {
            let i = self.via[col] as usize;
            let previous = row_mate[i];
            row_mate[i] = col as u32;
            col_mate[col] = i as u32;
            if i == r {
                break;
            }
            col = previous as usize;
        }
    }
}
