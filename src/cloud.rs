//! Point clouds: the data a model is fitted to.
//!
//! A [`PointCloud`] holds finite points in the user's units and frame. Readers in
//! [`crate::io`] drop non-finite points and count them; every point stored here is finite.

use nalgebra::Vector3;

/// A set of finite 3-D points (user units). Invariant: every coordinate is finite.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointCloud {
    points: Vec<Vector3<f64>>,
}

impl PointCloud {
    /// Builds a cloud from points, dropping every point with a NaN or infinite coordinate.
    /// Returns the cloud and the number of points dropped.
    pub fn from_points_dropping_nonfinite(points: Vec<Vector3<f64>>) -> (Self, usize) {
        let n = points.len();
        let points: Vec<_> = points
            .into_iter()
            .filter(|p| p.iter().all(|c| c.is_finite()))
            .collect();
        let dropped = n - points.len();
        (Self { points }, dropped)
    }

    /// The points.
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.points
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when the cloud has no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}
