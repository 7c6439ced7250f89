//! The blending function α(u) of a blend: a clamped quadratic B-spline ([`Spline`], the paper's
//! §2.4) or a single transition ([`Transition`], the paper's conclusion; issue 22).
//!
//! In the model file a spline is `alpha: { "controls": [...], "knots": [...] }` exactly as before
//! the transition existed, and a transition is `alpha: { "kind": "transition", "direction":
//! "rising", "u0": …, "w": …, "character": … }`. The transition is for blends without a genus
//! change (`se+se`): the genus switch of `se+st` pins the spline's end control values.

use super::bspline::{BlendError, Spline};
use super::transition::{Transition, TransitionError};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Which kind of blending function (`--blend`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BlendKind {
    /// The clamped quadratic B-spline with L knots (2L − 1 parameters).
    #[default]
    Spline,
    /// One transition: location, width, character (3 parameters).
    Transition,
}

impl BlendKind {
    /// The name on the command line and in the report.
    pub fn name(self) -> &'static str {
        match self {
            BlendKind::Spline => "spline",
            BlendKind::Transition => "transition",
        }
    }
}

/// Why a blending function is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AlphaError {
    /// An invalid spline.
    #[error(transparent)]
    Spline(#[from] BlendError),
    /// An invalid transition.
    #[error(transparent)]
    Transition(#[from] TransitionError),
}

/// The blending function α(u) on [−π/2, π/2] (module docs).
#[derive(Debug, Clone, PartialEq)]
pub enum BlendFunction {
    /// The B-spline.
    Spline(Spline),
    /// The transition.
    Transition(Transition),
}

impl From<Spline> for BlendFunction {
    fn from(s: Spline) -> Self {
        BlendFunction::Spline(s)
    }
}

impl From<Transition> for BlendFunction {
    fn from(t: Transition) -> Self {
        BlendFunction::Transition(t)
    }
}

/// A transition as the model file holds it (with its `kind` tag).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TransitionFile {
    kind: TransitionTag,
    direction: super::transition::Direction,
    u0: f64,
    w: f64,
    character: f64,
}

/// The only `kind` a blending function object may name.
#[derive(Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum TransitionTag {
    Transition,
}

impl Serialize for BlendFunction {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            BlendFunction::Spline(b) => b.serialize(s),
            BlendFunction::Transition(t) => TransitionFile {
                kind: TransitionTag::Transition,
                direction: t.direction,
                u0: t.u0,
                w: t.w,
                character: t.character,
            }
            .serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for BlendFunction {
    /// A spline unless the object has a `kind` field; the inner type's own messages (missing or
    /// unknown fields) are kept.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let v = serde_json::Value::deserialize(d)?;
        if v.get("kind").is_some() {
            let t: TransitionFile = serde_json::from_value(v).map_err(D::Error::custom)?;
            let _ = t.kind;
            Ok(BlendFunction::Transition(Transition {
                direction: t.direction,
                u0: t.u0,
                w: t.w,
                character: t.character,
            }))
        } else {
            Ok(BlendFunction::Spline(
                serde_json::from_value(v).map_err(D::Error::custom)?,
            ))
        }
    }
}

impl BlendFunction {
    /// The spline α ≡ value with L uniform knots ([`Spline::constant`]).
    pub fn constant(l: usize, value: f64) -> Result<Self, BlendError> {
        Spline::constant(l, value).map(Self::Spline)
    }

    /// The spline linear ramp ([`Spline::linear`]).
    pub fn linear(l: usize) -> Result<Self, BlendError> {
        Spline::linear(l).map(Self::Spline)
    }

    /// A spline from controls and knots ([`Spline::new`]).
    pub fn new(controls: Vec<f64>, knots: Vec<f64>) -> Result<Self, BlendError> {
        Spline::new(controls, knots).map(Self::Spline)
    }

    /// Which kind this is.
    pub fn kind(&self) -> BlendKind {
        match self {
            BlendFunction::Spline(_) => BlendKind::Spline,
            BlendFunction::Transition(_) => BlendKind::Transition,
        }
    }

    /// The spline, if this is one.
    pub fn as_spline(&self) -> Option<&Spline> {
        match self {
            BlendFunction::Spline(s) => Some(s),
            BlendFunction::Transition(_) => None,
        }
    }

    /// The spline, if this is one (mutable).
    pub fn as_spline_mut(&mut self) -> Option<&mut Spline> {
        match self {
            BlendFunction::Spline(s) => Some(s),
            BlendFunction::Transition(_) => None,
        }
    }

    /// The transition, if this is one.
    pub fn as_transition(&self) -> Option<&Transition> {
        match self {
            BlendFunction::Transition(t) => Some(t),
            BlendFunction::Spline(_) => None,
        }
    }

    /// Validates the function.
    pub fn check(&self) -> Result<(), AlphaError> {
        match self {
            BlendFunction::Spline(s) => Ok(s.check()?),
            BlendFunction::Transition(t) => Ok(t.check()?),
        }
    }

    /// Number of parameters: 2L − 1 for a spline, 3 for a transition.
    pub fn n_params(&self) -> usize {
        match self {
            BlendFunction::Spline(s) => s.n_params(),
            BlendFunction::Transition(_) => Transition::N_PARAMS,
        }
    }

    /// Parameters q_b ([`Spline::params`], [`Transition::params`]).
    pub fn params(&self) -> Vec<f64> {
        match self {
            BlendFunction::Spline(s) => s.params(),
            BlendFunction::Transition(t) => t.params().to_vec(),
        }
    }

    /// Sets q_b without projection.
    pub fn set_params(&mut self, q: &[f64]) {
        match self {
            BlendFunction::Spline(s) => s.set_params(q),
            BlendFunction::Transition(t) => t.set_params(q),
        }
    }

    /// Parameter names (without the `blend.` prefix).
    pub fn param_names(&self) -> Vec<String> {
        match self {
            BlendFunction::Spline(s) => s.param_names(),
            BlendFunction::Transition(_) => Transition::param_names()
                .iter()
                .map(|n| n.to_string())
                .collect(),
        }
    }

    /// Projects onto the constraints.
    pub fn project(&mut self) {
        match self {
            BlendFunction::Spline(s) => s.project(),
            BlendFunction::Transition(t) => t.project(),
        }
    }

    /// α(u) (u clamped to [−π/2, π/2]).
    #[inline]
    pub fn value(&self, u: f64) -> f64 {
        match self {
            BlendFunction::Spline(s) => s.value(u),
            BlendFunction::Transition(t) => t.value(u),
        }
    }

    /// (α(u), α'(u)).
    #[inline]
    pub fn value_du(&self, u: f64) -> (f64, f64) {
        match self {
            BlendFunction::Spline(s) => s.value_du(u),
            BlendFunction::Transition(t) => t.value_du(u),
        }
    }

    /// α at the two ends (u = −π/2, π/2): a spline's first and last control values.
    pub fn ends(&self) -> (f64, f64) {
        match self {
            BlendFunction::Spline(s) => {
                let c = s.controls();
                (c[0], c[c.len() - 1])
            }
            BlendFunction::Transition(t) => (t.value(-FRAC_PI_2), t.value(FRAC_PI_2)),
        }
    }
}
