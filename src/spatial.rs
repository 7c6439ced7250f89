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
}
