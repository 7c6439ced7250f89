//! Nearest-neighbour search over a fixed set of 3-D points.
//!
//! A thin wrapper over kiddo's `ImmutableKdTree` (the fastest of kiddo / kd-tree / rstar measured
//! for this workload): no kiddo type appears in our API, so a major-version change of kiddo stays
//! inside this file.

use crate::math::Vec3;
use kiddo::{ImmutableKdTree, SquaredEuclidean};

/// A k-d tree over points, answering "which point is nearest?".
pub struct PointIndex {
    tree: Option<ImmutableKdTree<f64, 3>>,
}

impl PointIndex {
    /// Builds the index. Non-finite points must not be passed (callers only hold finite ones).
    pub fn new(points: &[Vec3]) -> Self {
        let entries: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
        let tree = if entries.is_empty() {
            None
        } else {
            ImmutableKdTree::new_from_slice(&entries).ok()
        };
        Self { tree }
    }

    /// Index and squared distance of the point nearest to `q`, or `None` for an empty index.
    pub fn nearest(&self, q: &Vec3) -> Option<(usize, f64)> {
        let tree = self.tree.as_ref()?;
        let r = tree
            .query(&[q.x, q.y, q.z])
            .nearest_one::<SquaredEuclidean<f64>>()
            .execute();
        Some((r.item as usize, r.distance))
    }

    /// The `k` points nearest to `q` (nearest first) as (index, squared distance); fewer when
    /// the index holds fewer, none for `k = 0` or an empty index.
    pub fn k_nearest(&self, q: &Vec3, k: usize) -> Vec<(usize, f64)> {
        let (Some(tree), Some(k)) = (self.tree.as_ref(), std::num::NonZeroUsize::new(k)) else {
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
