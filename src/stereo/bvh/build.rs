//! Binned-SAH construction of the [`Bvh`] (after pbrt-v4 and Wald 2007): at each node
//! the triangles' centroids are binned along all three axes, the split of least surface
//! area heuristic cost is taken, and the tree is flattened depth first so the first child
//! follows its parent. Subtrees are built in parallel with `rayon::join`.

use super::ray::Vec3f;

/// Largest number of bins per axis.
const BINS: usize = 16;

/// Bins used for a node of `n` triangles: fewer for small nodes, whose cost is
/// dominated by the sweeps over the bins rather than by binning the triangles.
#[inline]
fn bins_for(n: usize) -> usize {
    n.clamp(4, BINS)
}
/// Largest leaf the SAH may choose.
const MAX_LEAF: usize = 8;
/// Cost of a node visit relative to one triangle test (high: leaves of a few triangles
/// build faster and trace as fast, measured on the bench scene with packets).
const TRAVERSAL_COST: f32 = 3.0;
/// Below this many triangles subtrees are built on the current thread.
const PARALLEL_MIN: usize = 4096;
/// Past this depth nodes split at the object median, bounding the tree depth.
const SAH_MAX_DEPTH: usize = 48;
/// Upper bound of the tree depth (traversal stack size).
pub(crate) const MAX_DEPTH: usize = SAH_MAX_DEPTH + 34;

/// A flattened node: bounds, then either the first triangle and count of a leaf, or the
/// index of the second child of an interior node (the first is the next node).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(crate) struct Node {
    pub min: [f32; 3],
    /// Leaf: first triangle slot; interior: index of the second child.
    pub offset: u32,
    pub max: [f32; 3],
    /// Triangles in a leaf; 0 for an interior node.
    pub count: u16,
    /// Split axis of an interior node.
    pub axis: u16,
}

/// A bounding volume hierarchy over world-space triangles, with per-triangle ids.
#[derive(Clone, Debug)]
pub struct Bvh {
    pub(crate) nodes: Vec<Node>,
    /// Triangle corners in leaf order.
    pub(crate) triangles: Vec<[Vec3f; 3]>,
    /// `(instance, triangle within its mesh)` in leaf order.
    pub(crate) ids: Vec<(u32, u32)>,
}

#[derive(Clone, Copy)]
struct PrimRef {
    min: Vec3f,
    max: Vec3f,
    /// Index into the input triangles.
    index: u32,
}

impl PrimRef {
    /// Twice the centroid (the factor cancels in binning).
    #[inline]
    fn centroid2(&self, axis: usize) -> f32 {
        self.min.0[axis] + self.max.0[axis]
    }
}

#[derive(Clone, Copy)]
struct Bounds {
    min: Vec3f,
    max: Vec3f,
}

impl Bounds {
    const EMPTY: Bounds = Bounds { min: Vec3f([f32::INFINITY; 3]), max: Vec3f([f32::NEG_INFINITY; 3]) };
    #[inline]
    fn grow(&mut self, min: Vec3f, max: Vec3f) {
        self.min = self.min.min(min);
        self.max = self.max.max(max);
    }
    #[inline]
    fn half_area(&self) -> f32 {
        let e = self.max - self.min;
        if e.0[0] < 0.0 {
            return 0.0;
        }
        e.0[0] * e.0[1] + e.0[1] * e.0[2] + e.0[2] * e.0[0]
    }
}

enum BuildNode {
    Leaf { bounds: Bounds, first: usize, count: usize },
    Interior { bounds: Bounds, axis: usize, children: Box<[BuildNode; 2]> },
}

impl Bvh {
    /// Builds the hierarchy over `triangles` (world corners), with `ids[i]` =
    /// `(instance, triangle within its mesh)` reported for hits on triangle `i`.
    ///
    /// # Panics
    /// If `ids.len() != triangles.len()` or there are 2³² triangles or more (programmer
    /// errors; scenes are checked before).
    pub fn build(triangles: &[[Vec3f; 3]], ids: &[(u32, u32)]) -> Bvh {
        assert_eq!(triangles.len(), ids.len(), "one id per triangle");
        assert!(triangles.len() < u32::MAX as usize, "too many triangles");
        let mut prims: Vec<PrimRef> = triangles
            .iter()
            .enumerate()
            .map(|(i, t)| PrimRef {
                min: t[0].min(t[1]).min(t[2]),
                max: t[0].max(t[1]).max(t[2]),
                index: i as u32,
            })
            .collect();
        let mut nodes = Vec::with_capacity(2 * prims.len() / 3 + 1);
        if prims.is_empty() {
            // No nodes at all: traversal returns at once.
            return Bvh { nodes, triangles: Vec::new(), ids: Vec::new() };
        }
        let (bounds, centroids) = bounds_of(&prims);
        let root = build_node(&mut prims, 0, 0, bounds, centroids);
        flatten(&root, &mut nodes);
        let order = prims.iter().map(|p| p.index as usize);
        Bvh {
            nodes,
            triangles: order.clone().map(|i| triangles[i]).collect(),
            ids: order.map(|i| ids[i]).collect(),
        }
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// World bounds of all triangles `(min, max)`, or `None` for an empty hierarchy.
    pub fn bounds(&self) -> Option<(Vec3f, Vec3f)> {
        self.nodes.first().map(|n| (Vec3f(n.min), Vec3f(n.max)))
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }
}

fn bounds_of(prims: &[PrimRef]) -> (Bounds, Bounds) {
    let mut b = Bounds::EMPTY;
    let mut c = Bounds::EMPTY;
    for p in prims {
        b.grow(p.min, p.max);
        let c2 = p.min + p.max;
        c.grow(c2, c2);
    }
    (b, c)
}

/// The best SAH split as `(axis, bin boundary, cost)`, costs relative to the node's area.
/// One pass bins the centroids along all three axes.
fn best_split(prims: &[PrimRef], centroids: &Bounds) -> Option<(usize, usize, f32)> {
    let nb = bins_for(prims.len());
    let lo = centroids.min.0;
    let extent = (centroids.max - centroids.min).0;
    let scale = extent.map(|e| if e > 0.0 { nb as f32 / e } else { 0.0 });
    let mut bins = [[(Bounds::EMPTY, 0u32); BINS]; 3];
    for p in prims {
        for axis in 0..3 {
            let b = (((p.centroid2(axis) - lo[axis]) * scale[axis]) as usize).min(nb - 1);
            bins[axis][b].0.grow(p.min, p.max);
            bins[axis][b].1 += 1;
        }
    }
    let mut best: Option<(usize, usize, f32)> = None;
    for (axis, bins) in bins.iter().enumerate() {
        if extent[axis] <= 0.0 {
            continue;
        }
        // Right-to-left sweep of areas × counts, then left-to-right with the cost.
        let mut right_cost = [0.0f32; BINS];
        let (mut acc, mut n) = (Bounds::EMPTY, 0u32);
        for i in (1..nb).rev() {
            acc.grow(bins[i].0.min, bins[i].0.max);
            n += bins[i].1;
            right_cost[i] = acc.half_area() * n as f32;
        }
        let (mut acc, mut n) = (Bounds::EMPTY, 0u32);
        for i in 0..nb - 1 {
            acc.grow(bins[i].0.min, bins[i].0.max);
            n += bins[i].1;
            let cost = acc.half_area() * n as f32 + right_cost[i + 1];
            if n > 0 && (n as usize) < prims.len() && best.is_none_or(|b| cost < b.2) {
                best = Some((axis, i + 1, cost));
            }
        }
    }
    best
}

/// In-place partition: elements satisfying `left` first. Returns their count and the
/// bounds and centroid bounds of both sides, gathered in the same pass.
fn partition(prims: &mut [PrimRef], left: impl Fn(&PrimRef) -> bool) -> (usize, [(Bounds, Bounds); 2]) {
    let mut sides = [(Bounds::EMPTY, Bounds::EMPTY); 2];
    let mut i = 0;
    for j in 0..prims.len() {
        let p = prims[j];
        let side = usize::from(!left(&p));
        sides[side].0.grow(p.min, p.max);
        let c2 = p.min + p.max;
        sides[side].1.grow(c2, c2);
        if side == 0 {
            prims.swap(i, j);
            i += 1;
        }
    }
    (i, sides)
}

/// Builds the subtree over `prims` (the triangles `first..first + prims.len()` of the
/// final order), given their bounds and centroid bounds.
fn build_node(
    prims: &mut [PrimRef],
    first: usize,
    depth: usize,
    bounds: Bounds,
    centroids: Bounds,
) -> BuildNode {
    let n = prims.len();
    let leaf = BuildNode::Leaf { bounds, first, count: n };
    if n == 1 {
        return leaf;
    }
    let split = if depth < SAH_MAX_DEPTH { best_split(prims, &centroids) } else { None };
    let mut parts = None;
    let axis = match split {
        Some((axis, boundary, cost)) => {
            let split_cost = TRAVERSAL_COST + cost / bounds.half_area().max(f32::MIN_POSITIVE);
            if n <= MAX_LEAF && split_cost >= n as f32 {
                return leaf;
            }
            let (lo, hi) = (centroids.min.0[axis], centroids.max.0[axis]);
            let nb = bins_for(n);
            let scale = nb as f32 / (hi - lo);
            let (mid, sides) =
                partition(prims, |p| (((p.centroid2(axis) - lo) * scale) as usize).min(nb - 1) < boundary);
            if mid > 0 && mid < n {
                parts = Some((mid, sides));
            }
            axis
        }
        None => {
            if n <= MAX_LEAF {
                return leaf;
            }
            // Coincident centroids or the depth limit: split at the object median below.
            let e = (centroids.max - centroids.min).0;
            if e[0] >= e[1] && e[0] >= e[2] {
                0
            } else if e[1] >= e[2] {
                1
            } else {
                2
            }
        }
    };
    let (mid, [(lb, lc), (rb, rc)]) = parts.unwrap_or_else(|| {
        prims.select_nth_unstable_by(n / 2, |a, b| a.centroid2(axis).total_cmp(&b.centroid2(axis)));
        let (l, r) = prims.split_at(n / 2);
        (n / 2, [bounds_of(l), bounds_of(r)])
    });
    let (left, right) = prims.split_at_mut(mid);
    let children = if n >= PARALLEL_MIN {
        rayon::join(
            || build_node(left, first, depth + 1, lb, lc),
            || build_node(right, first + mid, depth + 1, rb, rc),
        )
    } else {
        (build_node(left, first, depth + 1, lb, lc), build_node(right, first + mid, depth + 1, rb, rc))
    };
    BuildNode::Interior { bounds, axis, children: Box::new([children.0, children.1]) }
}

fn flatten(node: &BuildNode, nodes: &mut Vec<Node>) {
    match node {
        BuildNode::Leaf { bounds, first, count } => {
            // Leaves past u16 triangles cannot occur: the SAH stops at MAX_LEAF and the
            // median fallback halves until then.
            nodes.push(Node {
                min: bounds.min.0,
                offset: *first as u32,
                max: bounds.max.0,
                count: *count as u16,
                axis: 0,
            });
        }
        BuildNode::Interior { bounds, axis, children } => {
            let me = nodes.len();
            nodes.push(Node {
                min: bounds.min.0,
                offset: 0,
                max: bounds.max.0,
                count: 0,
                axis: *axis as u16,
            });
            flatten(&children[0], nodes);
            nodes[me].offset = nodes.len() as u32;
            flatten(&children[1], nodes);
        }
    }
}
