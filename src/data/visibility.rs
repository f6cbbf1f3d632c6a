//! Per-instance visibility and the graspable rule: how many pixels of each object the
//! reference camera sees, what fraction of the object rendered alone that is, whether
//! the visible mask is one 8-connected piece, and whether all that makes it graspable.

use crate::Raster;
use serde::{Deserialize, Serialize};

/// When an instance counts as graspable (recorded in `dataset.json`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraspRule {
    /// Minimum `visible_fraction` (default 0.95).
    pub min_visible_fraction: f64,
    /// Whether the visible mask must be one 8-connected piece (default true).
    pub require_one_piece: bool,
    /// Minimum visible pixels as a fraction of the image's pixels (default 0.001).
    pub min_area_fraction: f64,
}

impl Default for GraspRule {
    fn default() -> Self {
        GraspRule { min_visible_fraction: 0.95, require_one_piece: true, min_area_fraction: 0.001 }
    }
}

/// The visibility of one instance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Visibility {
    /// Pixels of the label map holding the instance.
    pub visible_px: u64,
    /// `visible_px / alone_px` (0 when the object alone covers no pixel), at most 1.
    pub visible_fraction: f64,
    /// Whether the visible pixels form exactly one 8-connected piece.
    pub one_piece: bool,
    /// Whether [`GraspRule`] holds.
    pub graspable: bool,
}

/// Number of 8-connected pieces of each label `1..=count` in `labels` (index `id − 1`).
pub fn pieces_per_label(labels: &Raster<u16>, count: usize) -> Vec<u32> {
    let (w, h) = labels.size();
    let mut seen = vec![false; w * h];
    let mut pieces = vec![0u32; count];
    let mut stack = Vec::new();
    for start in 0..w * h {
        let id = labels.data[start] as usize;
        if id == 0 || id > count || seen[start] {
            continue;
        }
        pieces[id - 1] += 1;
        seen[start] = true;
        stack.push(start);
        while let Some(p) = stack.pop() {
            let (x, y) = ((p % w) as i64, (p / w) as i64);
            for (dx, dy) in [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)] {
                let (nx, ny) = (x + dx, y + dy);
                if labels.contains(nx, ny) {
                    let q = ny as usize * w + nx as usize;
                    if !seen[q] && labels.data[q] as usize == id {
                        seen[q] = true;
                        stack.push(q);
                    }
                }
            }
        }
    }
    pieces
}

/// The visibility of objects `1..=alone_px.len()`, where `alone_px[id − 1]` is the number
/// of pixels object `id` covers when rendered alone with the same camera.
pub fn visibility(labels: &Raster<u16>, alone_px: &[u64], rule: &GraspRule) -> Vec<Visibility> {
    let count = alone_px.len();
    let mut visible = vec![0u64; count];
    for &l in &labels.data {
        if l != 0 && (l as usize) <= count {
            visible[l as usize - 1] += 1;
        }
    }
    let pieces = pieces_per_label(labels, count);
    let image_px = (labels.width * labels.height) as f64;
    (0..count)
        .map(|i| {
            let visible_px = visible[i];
            let visible_fraction =
                if alone_px[i] == 0 { 0.0 } else { (visible_px as f64 / alone_px[i] as f64).min(1.0) };
            let one_piece = pieces[i] == 1;
            let graspable = visible_px > 0
                && visible_fraction >= rule.min_visible_fraction
                && (one_piece || !rule.require_one_piece)
                && visible_px as f64 >= rule.min_area_fraction * image_px;
            Visibility { visible_px, visible_fraction, one_piece, graspable }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paint(r: &mut Raster<u16>, x0: usize, y0: usize, x1: usize, y1: usize, id: u16) {
        for y in y0..y1 {
            for x in x0..x1 {
                *r.get_mut(x, y) = id;
            }
        }
    }

    #[test]
    fn hidden_split_and_tiny_objects_are_not_graspable() {
        let mut labels = Raster::filled(100, 100, 0u16);
        // 1: a free 20×20 square. 2: a 20×20 square half covered by 3 (seen alone: 400 px).
        // 4: cut in two by 5. 6: tiny (5 px < 0.1% of 10,000 = 10 px). 7: touches 1 diagonally only.
        paint(&mut labels, 0, 0, 20, 20, 1);
        paint(&mut labels, 30, 0, 50, 20, 2);
        paint(&mut labels, 40, 0, 55, 20, 3);
        paint(&mut labels, 0, 40, 30, 50, 4);
        paint(&mut labels, 10, 40, 12, 50, 5);
        paint(&mut labels, 90, 90, 95, 91, 6);
        paint(&mut labels, 20, 20, 25, 25, 7);
        let alone = [400, 400, 300, 280, 20, 5, 25];
        let v = visibility(&labels, &alone, &GraspRule::default());
        assert_eq!(
            v[0],
            Visibility { visible_px: 400, visible_fraction: 1.0, one_piece: true, graspable: true }
        );
        assert_eq!(v[1].visible_px, 200);
        assert!((v[1].visible_fraction - 0.5).abs() < 1e-12 && !v[1].graspable);
        assert!(v[2].graspable);
        assert!(!v[3].one_piece && !v[3].graspable && v[3].visible_fraction > 0.95);
        assert!(v[4].graspable);
        assert!(v[5].one_piece && v[5].visible_fraction == 1.0 && !v[5].graspable);
        assert!(v[6].one_piece && v[6].graspable);
        let lenient = GraspRule { require_one_piece: false, ..GraspRule::default() };
        assert!(visibility(&labels, &alone, &lenient)[3].graspable);
        assert_eq!(pieces_per_label(&labels, 7), vec![1, 1, 1, 2, 1, 1, 1]);
    }
}
