//! The two parametric primitives of the paper over common material coordinates (u, v):
//! the superellipsoid (spec §2.1) and the paper's supertoroid (eq. 7, spec §2.2).
//!
//! Both share the orientation convention `∂/∂v × ∂/∂u` = outward, so a blend of the two is
//! consistently oriented. Each primitive evaluates its position, material derivatives and the
//! Jacobian with respect to its own parameters in one pass ([`PrimEval`]).

mod superellipsoid;
mod supertoroid;

pub use superellipsoid::Superellipsoid;
pub use supertoroid::Supertoroid;

use crate::math::{Angle, Vec3};
use serde::{Deserialize, Serialize};

/// A material point (u, v) with quadrant-exact trigonometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uv {
    /// u ∈ [−π/2, π/2], pole to pole along the model's z axis.
    pub u: Angle,
    /// v ∈ (−π, π], around the z axis.
    pub v: Angle,
}

impl Uv {
    /// A material point from float angles (snapped at quarter turns, spec §1.4.4).
    pub fn new(u: f64, v: f64) -> Self {
        Self {
            u: Angle::new(u),
            v: Angle::new(v),
        }
    }
}

/// `ln|cos u|, ln|sin u|, ln|cos v|, ln|sin v|` of a material point (0 where the value is 0),
/// computed once and shared by the components of a blend (same values as computing them in
/// each component).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UvLogs {
    /// ln|cos u|.
    pub cu: f64,
    /// ln|sin u|.
    pub su: f64,
    /// ln|cos v|.
    pub cv: f64,
    /// ln|sin v|.
    pub sv: f64,
}

impl UvLogs {
    /// The four logarithms of `uv`.
    #[inline]
    pub fn of(uv: &Uv) -> Self {
        use crate::math::spow::ln_abs;
        Self {
            cu: ln_abs(uv.u.cos),
            su: ln_abs(uv.u.sin),
            cv: ln_abs(uv.v.cos),
            sv: ln_abs(uv.v.sin),
        }
    }
}

/// Maximum number of parameters of one primitive (the supertoroid's 7).
pub const MAX_PRIM_PARAMS: usize = 7;

/// Everything a primitive yields at one material point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrimEval {
    /// Position e(u, v) in the primitive's frame.
    pub pos: Vec3,
    /// ∂e/∂u.
    pub du: Vec3,
    /// ∂e/∂v.
    pub dv: Vec3,
    /// ∂e/∂q_prim, columns in the primitive's parameter order (first `n` are used).
    pub dparams: [Vec3; MAX_PRIM_PARAMS],
    /// ζ = e_z / a3 ∈ [−1, 1], the normalised height used by the global deformation (spec §3.1).
    pub zeta: f64,
}

/// One primitive: a superellipsoid or a supertoroid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Primitive {
    /// Superellipsoid (a1, a2, a3, ε1, ε2).
    Superellipsoid(Superellipsoid),
    /// The paper's supertoroid (a1, a2, a3, a4, a5, ε1, ε2).
    Supertoroid(Supertoroid),
}

impl Primitive {
    /// Number of parameters (5 or 7).
    pub fn n_params(&self) -> usize {
        match self {
            Primitive::Superellipsoid(_) => 5,
            Primitive::Supertoroid(_) => 7,
        }
    }

    /// Parameter names in Jacobian-column order.
    pub fn param_names(&self) -> &'static [&'static str] {
        match self {
            Primitive::Superellipsoid(_) => &Superellipsoid::PARAM_NAMES,
            Primitive::Supertoroid(_) => &Supertoroid::PARAM_NAMES,
        }
    }

    /// Parameter values in Jacobian-column order.
    pub fn params(&self) -> Vec<f64> {
        match self {
            Primitive::Superellipsoid(p) => p.to_array().to_vec(),
            Primitive::Supertoroid(p) => p.to_array().to_vec(),
        }
    }

    /// Sets the parameters from a slice in column order (length [`Self::n_params`]).
    pub fn set_params(&mut self, q: &[f64]) {
        match self {
            Primitive::Superellipsoid(p) => *p = Superellipsoid::from_slice(q),
            Primitive::Supertoroid(p) => *p = Supertoroid::from_slice(q),
        }
    }

    /// Full evaluation at (u, v).
    pub fn eval(&self, uv: &Uv) -> PrimEval {
        self.eval_l(uv, &UvLogs::of(uv))
    }

    /// Full evaluation at (u, v) with its logarithms given.
    pub fn eval_l(&self, uv: &Uv, logs: &UvLogs) -> PrimEval {
        match self {
            Primitive::Superellipsoid(p) => p.eval_l(uv, logs),
            Primitive::Supertoroid(p) => p.eval_l(uv, logs),
        }
    }

    /// Position and material derivatives `(e, e_u, e_v)` only (same values as [`Self::eval`]).
    #[inline]
    pub fn tangents_l(&self, uv: &Uv, logs: &UvLogs) -> [Vec3; 3] {
        match self {
            Primitive::Superellipsoid(p) => p.tangents_l(uv, logs),
            Primitive::Supertoroid(p) => p.tangents_l(uv, logs),
        }
    }

    /// Position only.
    pub fn position(&self, uv: &Uv) -> Vec3 {
        self.position_l(uv, &UvLogs::of(uv))
    }

    /// Position only, with the logarithms of `uv` given.
    #[inline]
    pub fn position_l(&self, uv: &Uv, logs: &UvLogs) -> Vec3 {
        match self {
            Primitive::Superellipsoid(p) => p.position_l(uv, logs),
            Primitive::Supertoroid(p) => p.position_l(uv, logs),
        }
    }

    /// The z half-extent a3 (the deformation's normalisation length ℓ).
    pub fn a3(&self) -> f64 {
        match self {
            Primitive::Superellipsoid(p) => p.a3,
            Primitive::Supertoroid(p) => p.a3,
        }
    }

    /// Index of a3 in the parameter vector (2 for both).
    pub const A3_INDEX: usize = 2;

    /// Checks the parameter domain; returns the first offending (name, value, rule).
    pub fn check(&self) -> Result<(), (&'static str, f64, &'static str)> {
        let names = self.param_names();
        for (i, &val) in self.params().iter().enumerate() {
            let name = names[i];
            if !val.is_finite() {
                return Err((name, val, "must be finite"));
            }
            let hole = name == "a4" || name == "a5";
            if hole && val < 1.0 {
                return Err((name, val, "must be >= 1 (1 = closed hole)"));
            }
            if !hole && val <= 0.0 {
                return Err((name, val, "must be > 0"));
            }
        }
        Ok(())
    }
}
