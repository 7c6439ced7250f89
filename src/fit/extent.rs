//! What data a fit can work with, checked before anything else (beyond the paper): data whose
//! shape a model cannot be determined from are refused with what is wrong, instead of being
//! fitted to a model that says "converged".
//!
//! [`check`] refuses, in this order (each a [`FitError`]):
//! 1. all points identical: the extent L, the longest side of the bounding box, is 0
//!    ([`FitError::Degenerate`]);
//! 2. L outside [`MIN_EXTENT`]..=[`MAX_EXTENT`] ([`FitError::ExtentOutOfRange`]): the fit and
//!    its report square lengths between ε·L and L/ε (ε = `f64::EPSILON`), which must stay normal
//!    f64 numbers;
//! 3. fewer than [`MIN_POINTS`] distinct points, two points closer than the [`tolerance`]
//!    counting as one ([`FitError::TooFewDistinct`]);
//! 4. fewer than 3 dimensions: the RMS distance of the points from their principal line, or
//!    from their least-squares plane, is at most the [`tolerance`] ([`FitError::Flat`]): a model
//!    of a line or a plane is free across it (a plane's points fit a box of any depth).
//!
//! Data far from the origin are first moved to it ([`centring_shift`]), so that a small object
//! at a large offset keeps the precision of its coordinates through the fit.

use super::error::FitError;
use super::limits::MIN_POINTS;
pub use super::limits::{MAX_EXTENT, MIN_EXTENT};
use crate::math::Vec3;

/// Data whose bounding-box centre is farther from the origin than this many extents are moved
/// to the origin first ([`centring_shift`]): 2²⁰. Beyond it the offset holds 20 or more of the
/// 53 bits of every coordinate, and steps that work in input coordinates (the support plane's
/// distances, the normalisation's centroid) round at 2⁻³³ of the extent or coarser; a unit
/// sphere at 1e15 was refused as having no extent. Below it data are used as given, so fits of
/// ordinary scans (a camera a few object sizes away) are unchanged.
pub const CENTRE_BEYOND: f64 = 1_048_576.0;

/// The longest side of the bounding box of `points` (input units; 0 for none). Computed without
/// squares, so it neither underflows nor overflows before the range check.
pub fn extent(points: &[Vec3]) -> f64 {
    bounds(points).map_or(0.0, |(lo, hi)| (hi - lo).amax())
}

fn bounds(points: &[Vec3]) -> Option<(Vec3, Vec3)> {
    let first = *points.first()?;
    Some(
        points
            .iter()
            .fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p))),
    )
}

/// The translation that moves `points` to the origin, when their bounding-box centre lies
/// farther from it than [`CENTRE_BEYOND`] extents (`None` otherwise, and for no points).
/// Subtracting it is exact for the coordinates that carry the offset (both numbers are within
/// a factor 2 of each other, Sterbenz's lemma).
pub fn centring_shift(points: &[Vec3]) -> Option<Vec3> {
    let (lo, hi) = bounds(points)?;
    let centre = lo / 2.0 + hi / 2.0; // halves first: no overflow
    (centre.amax() > CENTRE_BEYOND * (hi - lo).amax()).then_some(centre)
}

/// Distances (input units) at most this are taken for zero by [`check`]: max(n, 64)·ε·L for n
/// points of extent L. The RMS distances it is compared with are computed from a principal axis
/// found from the points' covariance, whose n-term sums carry a relative rounding error of up to
/// n·ε/2 (Higham's γₙ), and from differences and dot products of coordinates up to L, each
/// rounded by a few ε·L (the 64).
pub fn tolerance(n: usize, extent: f64) -> f64 {
    n.max(64) as f64 * f64::EPSILON * extent
}

/// Whether a fit can work with `points` (see the module doc), in the order given there.
/// `points` should already be centred as [`centring_shift`] says.
pub fn check(points: &[Vec3]) -> Result<(), FitError> {
    let extent = extent(points);
    if extent == 0.0 {
        return Err(FitError::Degenerate);
    }
    if !(MIN_EXTENT..=MAX_EXTENT).contains(&extent) {
        return Err(FitError::ExtentOutOfRange { extent });
    }
    let tolerance = tolerance(points.len(), extent);
    let distinct = distinct_up_to(points, tolerance, MIN_POINTS);
    if distinct < MIN_POINTS {
        return Err(FitError::TooFewDistinct {
            distinct,
            tolerance,
        });
    }
    let (line, plane) = principal_spread(points);
    let flat = |dimensions, spread| FitError::Flat {
        dimensions,
        spread,
        extent,
        tolerance,
    };
    if line <= tolerance {
        return Err(flat(1, line));
    }
    if plane <= tolerance {
        return Err(flat(2, plane));
    }
    Ok(())
}

/// How many points of `points` are distinct, counting up to `k`: a point is new when each of its
/// coordinates differs by more than `tol` from those of every point counted before it.
fn distinct_up_to(points: &[Vec3], tol: f64, k: usize) -> usize {
    let mut seen: Vec<Vec3> = Vec::with_capacity(k);
    for p in points {
        if seen.iter().all(|q| (p - q).amax() > tol) {
            seen.push(*p);
            if seen.len() >= k {
                break;
            }
        }
    }
    seen.len()
}

/// The RMS distance of `points` from their principal line (through the centroid along the axis
/// of largest variance) and their RMS distance from their least-squares plane (the spread along
/// the axis of least variance about its mean). Both are computed from the points themselves, not
/// from the covariance's eigenvalues, whose rounding (ε times the largest) would hide a spread
/// below √ε ≈ 1.5e−8 of the extent.
fn principal_spread(points: &[Vec3]) -> (f64, f64) {
    let n = points.len() as f64;
    let c = points.iter().fold(Vec3::zeros(), |a, p| a + p) / n;
    let (axes, _) = super::init::principal_axes(points);
    let (long, short) = (axes.column(0).into_owned(), axes.column(2).into_owned());
    let line = points
        .iter()
        .map(|p| {
            let d = p - c;
            (d - long * d.dot(&long)).norm_squared()
        })
        .sum::<f64>()
        / n;
    let height = |p: &Vec3| (p - c).dot(&short);
    let mean = points.iter().map(height).sum::<f64>() / n;
    let plane = points
        .iter()
        .map(|p| (height(p) - mean).powi(2))
        .sum::<f64>()
        / n;
    (line.sqrt(), plane.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_extent_limits_are_the_stated_powers_of_two() {
        assert_eq!(MIN_EXTENT, 2f64.powi(-459));
        assert_eq!(MAX_EXTENT, 2f64.powi(459));
        assert_eq!(MIN_EXTENT, f64::MIN_POSITIVE.sqrt() / f64::EPSILON);
        assert!((MIN_EXTENT * f64::EPSILON).powi(2).is_normal());
        assert!((MAX_EXTENT / f64::EPSILON).powi(2).is_finite());
        assert_eq!(CENTRE_BEYOND, 2f64.powi(20));
    }

    #[test]
    fn distinct_points_are_counted_up_to_k() {
        let p = |x: f64| Vec3::new(x, 0.0, 0.0);
        let pts: Vec<Vec3> = (0..100).map(|i| p((i % 3) as f64)).collect();
        assert_eq!(distinct_up_to(&pts, 1e-9, 10), 3);
        let many: Vec<Vec3> = (0..100).map(|i| p(i as f64)).collect();
        assert_eq!(distinct_up_to(&many, 1e-9, 10), 10);
        // Within the tolerance two points are one.
        assert_eq!(distinct_up_to(&[p(0.0), p(1e-12)], 1e-9, 10), 1);
    }

    #[test]
    fn a_far_cloud_is_centred_and_a_near_one_is_not() {
        let near = [Vec3::new(5.0, 5.0, 5.0), Vec3::new(6.0, 7.0, 5.5)];
        assert_eq!(centring_shift(&near), None);
        let far = [Vec3::new(1e15, 0.0, 0.0), Vec3::new(1e15 + 2.0, 1.0, 1.0)];
        assert_eq!(centring_shift(&far), Some(Vec3::new(1e15 + 1.0, 0.5, 0.5)));
    }
}
