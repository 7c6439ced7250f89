//! Whether the data determine a fitted parameter (the report's `parameters[].determination`).
//!
//! The rule, once: a free parameter is undetermined when
//! * its value sits on a bound of its allowed range (within [`ON_BOUND_TOL`] of the range, or
//!   of the bound for a size): the constraint holds it there, not the data, and its standard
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

/// The allowed range `[lo, hi]` of a layout parameter in input units (`scale`: the length
/// scale of the fit's normalisation, the sizes' bounds being `A_MIN`, `A_MAX` times it), and
/// whether it is a size; `None` for a parameter without bounds (the centre, the bend amount,
/// the displacements).
pub fn range(name: &str, scale: f64) -> Option<(f64, f64, bool)> {
    let leaf = name.rsplit('.').next().unwrap_or(name);
    let part = name.split('.').next().unwrap_or("");
    match (part, leaf) {
        ("s1" | "s2", "a1" | "a2" | "a3") => Some((A_MIN * scale, A_MAX * scale, true)),
        ("s1" | "s2", "a4" | "a5") => Some((1.0, f64::INFINITY, false)),
        ("s1" | "s2", "eps1" | "eps2") => Some((EPS_MIN, EPS_MAX, false)),
        ("rotation", _) => Some((-1.0, 1.0, false)),
        ("blend", l) if l.starts_with('c') => Some((0.0, 1.0, false)),
        ("blend", l) if l.starts_with("knot") => {
            Some((-FRAC_PI_2 + KNOT_GAP, FRAC_PI_2 - KNOT_GAP, false))
        }
        ("deform", "taper_x" | "taper_y") => Some((-TAPER_MAX, TAPER_MAX, false)),
        ("deform", "bend_offset") => Some((-1.0, 1.0, false)),
        ("deform", "bend_extent") => Some((BEND_EXTENT_MIN, 1.0, false)),
        _ => None,
    }
}

/// The determination of a parameter of `value` and standard error `std_error` (`None`: fixed)
/// in the range `range` ([`range`]), by the rule of the module docs.
pub fn determination(
    value: f64,
    std_error: Option<f64>,
    range: Option<(f64, f64, bool)>,
) -> Determination {
    let Some(se) = std_error else {
        return Determination::Fixed;
    };
    let Some((lo, hi, size)) = range else {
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
    let on = |bound: f64| bound.is_finite() && (value - bound).abs() <= tol(bound);
    if on(lo) || on(hi) {
        Determination::OnBound
    } else if !se.is_finite() || (size && se >= value) || 2.0 * se > hi - lo {
        Determination::WideError
    } else {
        Determination::Determined
    }
}
