//! Why a fit could not run: the typed errors of [`fit`](super::fit) and [`refit`](super::refit).

use super::limits::{MAX_EXTENT, MIN_EXTENT, MIN_POINTS};

/// Why a fit could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// Fewer than [`MIN_POINTS`] valid points.
    #[error("{got} valid points; a fit needs at least {MIN_POINTS}")]
    TooFewPoints {
        /// Valid points given.
        got: usize,
    },
    /// All points coincide (zero extent; [`extent::check`](super::extent::check)).
    #[error("the points have no extent (all identical)")]
    Degenerate,
    /// The extent of the points (the longest side of their bounding box, input units) is
    /// outside [`extent::MIN_EXTENT`](super::extent::MIN_EXTENT)..=[`extent::MAX_EXTENT`](super::extent::MAX_EXTENT): the fit's squared lengths would
    /// underflow or overflow f64.
    #[error("{}", range_message(*.extent))]
    ExtentOutOfRange {
        /// The extent (input units).
        extent: f64,
    },
    /// Fewer than [`MIN_POINTS`] distinct points ([`extent::check`](super::extent::check)).
    #[error("{distinct} distinct points (points closer than {tolerance:.1e} input units count as one); a fit needs at least {MIN_POINTS}")]
    TooFewDistinct {
        /// Distinct points found (counted up to [`MIN_POINTS`]).
        distinct: usize,
        /// Points closer than this in every coordinate count as one ([`extent::tolerance`](super::extent::tolerance)).
        tolerance: f64,
    },
    /// The points span fewer than 3 dimensions: they lie on a line or a plane up to f64
    /// rounding ([`extent::check`](super::extent::check)).
    #[error("{}", flat_message(*.dimensions, *.spread, *.extent, *.tolerance))]
    Flat {
        /// Dimensions spanned: 1 (a line) or 2 (a plane).
        dimensions: usize,
        /// RMS distance of the points from their least-squares line (1) or plane (2), input
        /// units.
        spread: f64,
        /// The extent: the longest side of the bounding box (input units).
        extent: f64,
        /// A spread up to this is rounding ([`extent::tolerance`](super::extent::tolerance)).
        tolerance: f64,
    },
    /// The starting model of [`refit`](super::refit) is invalid.
    #[error("starting model: {0}")]
    BadModel(String),
}

/// The message of [`FitError::Flat`].
fn flat_message(dimensions: usize, spread: f64, extent: f64, tolerance: f64) -> String {
    let what = if dimensions == 1 { "line" } else { "plane" };
    format!(
        "the points span {dimensions} dimension(s), not 3: their RMS distance from their \
         least-squares {what} is {spread:.3e} ({:.1e} of their extent {extent:.3e}, the longest \
         side of their bounding box; up to {:.1e} of the extent is f64 rounding)",
        spread / extent,
        tolerance / extent
    )
}

/// The message of [`FitError::ExtentOutOfRange`].
fn range_message(extent: f64) -> String {
    let (what, side) = if extent < MIN_EXTENT {
        ("underflow", "below")
    } else {
        ("overflow", "above")
    };
    format!(
        "the points' extent (the longest side of their bounding box) is {extent:.3e}, {side} \
         the range {MIN_EXTENT:.1e} to {MAX_EXTENT:.1e} the fit works in: it squares lengths \
         from 1e-16 to 1e16 times the extent, which would {what} f64; rescale the coordinates"
    )
}
