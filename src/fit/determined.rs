//! Whether the data determine a fitted parameter (the report's `parameters[].determination`).
//!
//! The rule, once: a free parameter is undetermined when
//! * its value sits on a bound of its allowed range that the fitter clamps to (within
//!   [`ON_BOUND_TOL`] of the range, or of the bound for a size): the constraint holds it there, not the data, and its standard
//!   error (from the unconstrained curvature) says nothing; or
//! * its one-sigma interval `value ± std_error` is wider than the whole allowed range
//!   (`2 σ > hi − lo`): the data leave it anywhere in its range. A size's range is open at 0,
//!   so for a size the interval is compared with the value itself: `σ ≥ value`, the interval
//!   reaches a size of 0 (the data do not tell the part's size from nothing).
//!
//! The allowed ranges ([`range`]) are those the fitter projects onto (`Model::project`).

use super::limits::{A_MAX, A_MIN};
use super::report::Determination;
use crate::blend::bspline::KNOT_GAP;
use crate::deform::{BEND_EXTENT_MIN, TAPER_MAX};
use crate::model::{EPS_MAX, EPS_MIN};
use std::f64::consts::FRAC_PI_2;

/// A value within this fraction of its range's width (of the bound itself for a size) of a
/// bound is on it: the projection clamps to the bound exactly, and this only absorbs the
/// rounding of the change to input units.
pub const ON_BOUND_TOL: f64 = 1e-9;

/// The allowed range of a parameter (input units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound (may be infinite).
    pub hi: f64,
    /// A size (a1, a2, a3): its range is open at 0 for the wide-error test.
    pub size: bool,
    /// The fitter clamps the parameter to `[lo, hi]`, so a value on a bound is held there. Not
    /// so for a quaternion component, whose ±1 follow from the unit norm (w = 1 is the
    /// identity rotation, not a constraint at work).
    pub clamped: bool,
}

/// The allowed range of a layout parameter in input units (`scale`: the length scale of the
/// fit's normalisation, the sizes' bounds being `A_MIN`, `A_MAX` times it); `None` for a
/// parameter without bounds (the centre, the bend amount, the displacements).
pub fn range(name: &str, scale: f64) -> Option<Range> {
    let leaf = name.rsplit('.').next().unwrap_or(name);
    let part = name.split('.').next().unwrap_or("");
    let r = |lo, hi| Range {
        lo,
        hi,
        size: false,
        clamped: true,
    };
    match (part, leaf) {
        ("s1" | "s2", "a1" | "a2" | "a3") => Some(Range {
            size: true,
            ..r(A_MIN * scale, A_MAX * scale)
        }),
        ("s1" | "s2", "a4" | "a5") => Some(r(1.0, f64::INFINITY)),
        ("s1" | "s2", "eps1" | "eps2") => Some(r(EPS_MIN, EPS_MAX)),
        ("rotation", _) => Some(Range {
            clamped: false,
            ..r(-1.0, 1.0)
        }),
        ("blend", l) if l.starts_with('c') => Some(r(0.0, 1.0)),
        ("blend", l) if l.starts_with("knot") => {
            Some(r(-FRAC_PI_2 + KNOT_GAP, FRAC_PI_2 - KNOT_GAP))
        }
        ("deform", "taper_x" | "taper_y") => Some(r(-TAPER_MAX, TAPER_MAX)),
        ("deform", "bend_offset") => Some(r(-1.0, 1.0)),
        ("deform", "bend_extent") => Some(r(BEND_EXTENT_MIN, 1.0)),
        _ => None,
    }
}

/// The determination of a parameter of `value` and standard error `std_error` (`None`: fixed)
/// in the range `range` ([`range`]), by the rule of the module docs.
pub fn determination(value: f64, std_error: Option<f64>, range: Option<Range>) -> Determination {
    let Some(se) = std_error else {
        return Determination::Fixed;
    };
    let Some(Range {
        lo,
        hi,
        size,
        clamped,
    }) = range
    else {
        return Determination::Determined;
    };
    let tol = |bound: f64| {
        ON_BOUND_TOL
            * if size || !(hi - lo).is_finite() {
                bound.abs().max(f64::MIN_POSITIVE)
            } else {
                hi - lo
            }
    };
    let on = |bound: f64| clamped && bound.is_finite() && (value - bound).abs() <= tol(bound);
    if on(lo) || on(hi) {
        Determination::OnBound
    } else if !se.is_finite() || (size && se >= value) || 2.0 * se > hi - lo {
        Determination::WideError
    } else {
        Determination::Determined
    }
}
