//! Nearest-neighbour search over a fixed set of 3-D points.
//!
//! A thin wrapper over kiddo's `ImmutableKdTree` (the fastest of kiddo / kd-tree / rstar measured
//! for this workload): no kiddo type appears in our API, so a major-version change of kiddo stays
//! inside this file.

use crate::math::Vec3;
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use std::sync::OnceLock;

/// Sets of at most this many points answer [`PointIndex::nearest`] from a small k-d tree of our
/// own (`SmallTree`): a fit's node mesh (~250 nodes, queried by every datum every iteration),
/// a subset or a 2k scan. Measured over a 2k `se+se` fit (nodes and data queried together):
/// ~1.0k instructions a query with the build against kiddo's ~1.6k, and 280–410 µs against
/// 525–545 µs for 2000 data to 242 nodes (`benches/kernels.rs`, a loaded machine). The limit is
/// not tuned: larger sets keep kiddo's tree alone, built for millions of points.
pub const SMALL_MAX: usize = 8192;

/// Points per leaf of a [`SmallTree`]: a leaf is scanned linearly, a split costs a branch.
const LEAF: usize = 8;

/// A k-d tree over points, answering "which point is nearest?".
pub struct PointIndex {
    points: Vec<[f64; 3]>,
    small: Option<SmallTree>,
    tree: OnceLock<Option<ImmutableKdTree<f64, 3>>>,
}

impl PointIndex {
    /// Builds the index. Non-finite points must not be passed (callers only hold finite ones).
    pub fn new(points: &[Vec3]) -> Self {
        let points: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
        let tree = OnceLock::new();
        if points.len() > SMALL_MAX {
            // kiddo's tree alone, built at once (the points are not kept).
            let _ = tree.set(ImmutableKdTree::new_from_slice(&points).ok());
            return Self {
                points: Vec::new(),
                small: None,
                tree,
            };
        }
        let small = (!points.is_empty()).then(|| SmallTree::new(&points));
        Self {
            points,
            small,
            tree,
        }
    }

    /// kiddo's tree over the points (built on first use for a small set).
    fn kiddo(&self) -> Option<&ImmutableKdTree<f64, 3>> {
        self.tree
            .get_or_init(|| {
                if self.points.is_empty() {
                    None
                } else {
                    ImmutableKdTree::new_from_slice(&self.points).ok()
                }
            })
            .as_ref()
    }

    /// Index and squared distance of the point nearest to `q`, or `None` for an empty index.
    ///
    /// The same answer as kiddo's `nearest_one`, bit for bit: the squared distance is summed
    /// in the same order, `((x−qx)² + (y−qy)²) + (z−qz)²`, and where two points are exactly as
    /// near (a tie, whose winner depends on the tree) kiddo's tree answers instead.
    pub fn nearest(&self, q: &Vec3) -> Option<(usize, f64)> {
        if let Some(small) = &self.small {
            if let Some(hit) = small.nearest(&[q.x, q.y, q.z]) {
                return Some(hit);
            }
        }
        self.kiddo_nearest(q)
    }

    fn kiddo_nearest(&self, q: &Vec3) -> Option<(usize, f64)> {
        let tree = self.kiddo()?;
        let r = tree
            .query(&[q.x, q.y, q.z])
            .nearest_one::<SquaredEuclidean<f64>>()
            .execute();
        Some((r.item as usize, r.distance))
    }

    /// The `k` points nearest to `q` (nearest first) as (index, squared distance); fewer when
    /// the index holds fewer, none for `k = 0` or an empty index.
    pub fn k_nearest(&self, q: &Vec3, k: usize) -> Vec<(usize, f64)> {
        let (Some(tree), Some(k)) = (self.kiddo(), std::num::NonZeroUsize::new(k)) else {
            return Vec::new();
        };
        tree.query(&[q.x, q.y, q.z])
            .nearest_n::<SquaredEuclidean<f64>>(k)
            .execute()
            .into_iter()
            .map(|r| (r.item as usize, r.distance))
            .collect()
    }
}

/// Squared distance `((a0−b0)² + (a1−b1)²) + (a2−b2)²`, kiddo's `SquaredEuclidean` order.
#[inline(always)]
fn dist2(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let (d0, d1, d2) = (a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    d0 * d0 + d1 * d1 + d2 * d2
}

/// An exact k-d tree for small sets: median splits on the axis of largest extent, leaves of
/// [`LEAF`] points, the points stored in tree order, each node with its bounding box.
struct SmallTree {
    /// Points in tree order.
    pts: Vec<[f64; 3]>,
    /// Original index of each point in `pts`.
    ids: Vec<u32>,
    /// Tree nodes; node 0 is the root.
    nodes: Vec<Node>,
}

/// A node of a [`SmallTree`] over `pts[lo..hi]` with the bounding box `[min, max]` of those
/// points: a leaf (`left == 0`) or split at `split` on axis `dim` into nodes `left`
/// (coordinates ≤ split) and `right` (≥ split).
#[derive(Debug, Clone, Copy)]
struct Node {
    min: [f64; 3],
    max: [f64; 3],
    split: f64,
    lo: u32,
    hi: u32,
    left: u32,
    right: u32,
    dim: u8,
}

impl Node {
    /// A lower bound of [`dist2`] from `q` to every point of the node, summed in the same order:
    /// per axis the gap to the box is at most the gap to the point (rounding is monotone), and
    /// so are its square and the ordered sums. Equal to a point's distance at best, never above.
    #[inline(always)]
    fn bound(&self, q: &[f64; 3]) -> f64 {
        let gap = |d: usize| {
            if q[d] < self.min[d] {
                self.min[d] - q[d]
            } else if q[d] > self.max[d] {
                q[d] - self.max[d]
            } else {
                0.0
            }
        };
        let (g0, g1, g2) = (gap(0), gap(1), gap(2));
        g0 * g0 + g1 * g1 + g2 * g2
    }
}

impl SmallTree {
    fn new(points: &[[f64; 3]]) -> Self {
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * points.len() / LEAF + 1);
        build(points, &mut order, 0, &mut nodes);
        Self {
            pts: order.iter().map(|&i| points[i as usize]).collect(),
            ids: order,
            nodes,
        }
    }

    /// The nearest point to `q` as (original index, squared distance), or `None` when another
    /// point is exactly as near (or the distances are not numbers).
    fn nearest(&self, q: &[f64; 3]) -> Option<(usize, f64)> {
        let mut best = (f64::INFINITY, usize::MAX, false);
        self.search(0, q, &mut best);
        let (d2, at, tie) = best;
        (!tie && at != usize::MAX).then(|| (self.ids[at] as usize, d2))
    }

    /// Depth-first search, the child on the query's side of the split first. The other child is
    /// skipped only when its split plane or its box ([`Node::bound`]) is strictly farther than
    /// the best so far — a point beyond the plane is at least that far in floating point too
    /// (rounding is monotone) — so every point as near as the best is seen and a tie noticed.
    fn search(&self, n: usize, q: &[f64; 3], best: &mut (f64, usize, bool)) {
        let node = &self.nodes[n];
        if node.left == 0 {
            for i in node.lo as usize..node.hi as usize {
                let d2 = dist2(&self.pts[i], q);
                if d2 < best.0 {
                    *best = (d2, i, false);
                } else if d2 == best.0 {
                    best.2 = true;
                }
            }
            return;
        }
        let off = q[node.dim as usize] - node.split;
        let (near, far) = if off < 0.0 {
            (node.left, node.right)
        } else {
            (node.right, node.left)
        };
        self.search(near as usize, q, best);
        if off * off <= best.0 && self.nodes[far as usize].bound(q) <= best.0 {
            self.search(far as usize, q, best);
        }
    }
}

/// Builds the subtree over `order[..]` (whose first element is at `base` in the final order)
/// and returns its node index.
fn build(points: &[[f64; 3]], order: &mut [u32], base: usize, nodes: &mut Vec<Node>) -> u32 {
    let me = nodes.len();
    let (mut min, mut max) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for &i in order.iter() {
        for d in 0..3 {
            min[d] = min[d].min(points[i as usize][d]);
            max[d] = max[d].max(points[i as usize][d]);
        }
    }
    let (lo, hi) = (base as u32, (base + order.len()) as u32);
    nodes.push(Node {
        min,
        max,
        split: 0.0,
        lo,
        hi,
        left: 0,
        right: 0,
        dim: 0,
    });
    if order.len() <= LEAF {
        return me as u32;
    }
    let dim = (0..3)
        .max_by(|&a, &b| (max[a] - min[a]).total_cmp(&(max[b] - min[b])))
        .unwrap_or(0);
    let mid = order.len() / 2;
    order.select_nth_unstable_by(mid, |&a, &b| {
        points[a as usize][dim].total_cmp(&points[b as usize][dim])
    });
    let split = points[order[mid] as usize][dim];
    let (l, r) = order.split_at_mut(mid);
    let left = build(points, l, base, nodes);
    let right = build(points, r, base + mid, nodes);
    nodes[me] = Node {
        split,
        left,
        right,
        dim: dim as u8,
        ..nodes[me]
    };
    me as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_equals_brute_force() {
        let pts: Vec<Vec3> = (0..500)
            .map(|i| {
                let t = i as f64 * 0.37;
                Vec3::new(t.sin() * 3.0, (t * 1.3).cos(), (t * 0.7).sin() * 2.0)
            })
            .collect();
        let idx = PointIndex::new(&pts);
        for k in 0..100 {
            let q = Vec3::new(k as f64 * 0.05 - 2.5, 0.3, -0.2);
            let brute = pts
                .iter()
                .map(|p| (p - q).norm_squared())
                .fold(f64::INFINITY, f64::min);
            let (_, d) = idx.nearest(&q).unwrap();
            assert!((d - brute).abs() < 1e-12);
        }
        assert!(PointIndex::new(&[]).nearest(&Vec3::zeros()).is_none());
    }

    /// The small tree answers as kiddo's tree, index and squared distance bit for bit, on
    /// scattered points, on a node mesh (many exact ties by symmetry) and with duplicates.
    #[test]
    fn the_small_tree_answers_as_kiddo() {
        let scattered: Vec<Vec3> = (0..700)
            .map(|i| {
                let t = i as f64 * 0.37;
                Vec3::new(t.sin() * 3.0, (t * 1.3).cos(), (t * 0.7).sin() * 2.0)
            })
            .collect();
        let sphere = crate::model::Model::single(crate::primitive::Primitive::Superellipsoid(
            crate::primitive::Superellipsoid::sphere(1.0),
        ));
        let grid = crate::mesh::NodeGrid::new(17, 17, crate::model::Genus::Zero).unwrap();
        let nodes = grid.node_positions(&sphere);
        let mut dup = scattered[..50].to_vec();
        dup.extend_from_slice(&scattered[..50]);
        // Every point of `dup` has a twin: each query is a tie, answered by kiddo.
        for (pts, small_answers) in [(scattered, true), (nodes, true), (dup, false)] {
            let idx = PointIndex::new(&pts);
            let kd = idx.kiddo().unwrap();
            let mut hits = 0;
            for k in 0..3000 {
                let t = k as f64 * 0.013;
                let q = match k % 3 {
                    0 => Vec3::new(t.cos() * 1.5, (t * 2.1).sin(), (t * 0.3).cos()),
                    1 => pts[k % pts.len()],
                    _ => Vec3::new(0.0, 0.0, (t * 0.7).sin() * 2.0), // on the axis: ties
                };
                let r = kd
                    .query(&[q.x, q.y, q.z])
                    .nearest_one::<SquaredEuclidean<f64>>()
                    .execute();
                let want = (r.item as usize, r.distance);
                assert_eq!(idx.nearest(&q), Some(want), "query {k} {q:?}");
                hits += usize::from(
                    idx.small
                        .as_ref()
                        .unwrap()
                        .nearest(&[q.x, q.y, q.z])
                        .is_some(),
                );
            }
            assert_eq!(
                hits > 1000,
                small_answers,
                "the small tree answered {hits} of 3000"
            );
        }
    }

    #[test]
    fn k_nearest_equals_brute_force() {
        let pts: Vec<Vec3> = (0..300)
            .map(|i| {
                let t = i as f64 * 0.61;
                Vec3::new(t.cos() * 2.0, (t * 0.3).sin(), (t * 1.1).cos())
            })
            .collect();
        let idx = PointIndex::new(&pts);
        for k in 0..20 {
            let q = Vec3::new(0.1 * k as f64 - 1.0, 0.2, 0.1);
            let mut brute: Vec<f64> = pts.iter().map(|p| (p - q).norm_squared()).collect();
            brute.sort_by(f64::total_cmp);
            let got = idx.k_nearest(&q, 7);
            assert_eq!(got.len(), 7);
            for (g, b) in got.iter().zip(&brute) {
                assert!((g.1 - b).abs() < 1e-12);
            }
        }
        assert!(idx.k_nearest(&Vec3::zeros(), 0).is_empty());
        assert_eq!(
            PointIndex::new(&pts[..3])
                .k_nearest(&Vec3::zeros(), 5)
                .len(),
            3
        );
    }
}
