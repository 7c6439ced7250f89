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

    /// The axis-aligned bounding box as `(min, max)` corners, or `None` for an empty cloud.
    pub fn bounds(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let first = *self.points.first()?;
        Some(
            self.points
                .iter()
                .fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p))),
        )
    }

    /// Length of the bounding box's diagonal (user units); 0 for an empty cloud.
    pub fn diagonal(&self) -> f64 {
        self.bounds().map_or(0.0, |(lo, hi)| (hi - lo).norm())
    }
}

/// Length of the bounding-box diagonal.
pub fn bbox_diagonal(p: &[Vector3<f64>]) -> f64 {
    let lo = p
        .iter()
        .fold(Vector3::repeat(f64::INFINITY), |a, x| a.inf(x));
    let hi = p
        .iter()
        .fold(Vector3::repeat(f64::NEG_INFINITY), |a, x| a.sup(x));
    (hi - lo).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_and_diagonal() {
        assert_eq!(PointCloud::default().bounds(), None);
        assert_eq!(PointCloud::default().diagonal(), 0.0);
        let (c, dropped) = PointCloud::from_points_dropping_nonfinite(vec![
            Vector3::new(1.0, -2.0, 0.0),
            Vector3::new(f64::NAN, 0.0, 0.0),
            Vector3::new(-2.0, 2.0, 12.0),
        ]);
        assert_eq!(dropped, 1);
        let (lo, hi) = c.bounds().unwrap();
        assert_eq!(
            (lo, hi),
            (Vector3::new(-2.0, -2.0, 0.0), Vector3::new(1.0, 2.0, 12.0))
        );
        assert_eq!(c.diagonal(), 13.0);
    }
}
