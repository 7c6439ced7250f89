//! The reduced blending function of the paper's conclusion: one smooth transition from 0 to 1
//! with a location, a width and a "character" (issue 22).
//!
//! `α(u) = T(x)`, `x = clamp(s (u − u0)/w + ½, 0, 1)`, with the compactly supported step
//!
//! `T(x) = x^p / (x^p + (1 − x)^p) = σ(p · r)`, `r = ln(x / (1 − x))`, `p = 1 + e^ρ`,
//!
//! `σ(t) = 1/(1 + e^{−t})`. So α is exactly 0 on one side of the support `[u0 − w/2, u0 + w/2]`
//! and exactly 1 on the other (`s = +1` rises from 0 at u = −π/2 to 1 at u = π/2, `s = −1` falls,
//! [`Direction`]); a component of weight exactly 0 is skipped by the blend's evaluation. T is
//! odd about x = ½ (`T(1 − x) = 1 − T(x)`, so α(u0) = ½ for every character), monotone, and C¹
//! at the support's ends because p > 1 (`T ~ x^p` there). The character ρ is the log of p − 1:
//! the slope at u0 is `p / w`, so ρ → −∞ is the linear ramp over the support (p → 1) and large ρ
//! a step at u0 within it; the 10–90 % part is `w · tanh(ln 9 / (2p))` long. The limits are exact:
//! w → 0 is the step at u0 (exactly, beyond w/2 from it), w → ∞ the constant ½.
//!
//! Fitted parameters `q_b = (u0, λ = ln w, ρ)` (3): ln w because the width's useful range spans
//! decades (a crease at 0.01 rad to a ramp over π) and a step in λ is a relative change of w;
//! [`Transition::project`] keeps `u0 ∈ [−π/2, π/2]`, `w ∈ [W_MIN, W_MAX]`, `ρ ∈ [−RHO_MAX,
//! RHO_MAX]` (docs/decisions.md). Inside the support (0 < x < 1), with `T_x = p T (1 − T) /
//! (x (1 − x))`:
//!
//! - `∂α/∂u = T_x s / w`, `∂α/∂u0 = −T_x s / w`, `∂α/∂λ = −T_x (x − ½)`,
//! - `∂α/∂ρ = T (1 − T) r (p − 1)`;
//!
//! outside it (x ∈ {0, 1}) every derivative is exactly 0, and both sides agree at the ends.
//! u is clamped to [−π/2, π/2] like the spline's.

use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Smallest width w (rad): a transition over 0.06° is a crease at any mesh resolution.
pub const W_MIN: f64 = 1e-3;
/// Largest width w (rad): over ±π/2, w = 100 keeps α within p·π/100 ≤ 0.17 of ½ (T's slope ≤ p).
pub const W_MAX: f64 = 100.0;
/// Largest |ρ|: p = 1 + e^ρ in [1.22, 5.48] (a C¹ ramp to a step over a third of w, docs/decisions.md).
pub const RHO_MAX: f64 = 1.5;

/// Which way the transition goes along u.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// α goes from 0 (u = −π/2) to 1 (u = π/2): s = +1.
    Rising,
    /// α goes from 1 (u = −π/2) to 0 (u = π/2): s = −1.
    Falling,
}

impl Direction {
    /// The sign s.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Rising => 1.0,
            Direction::Falling => -1.0,
        }
    }
}

/// Why a transition is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TransitionError {
    /// u0 outside [−π/2, π/2] or not finite.
    #[error("u0 = {0}: the location must be in [-pi/2, pi/2]")]
    Location(f64),
    /// w outside [W_MIN, W_MAX] or not finite.
    #[error("w = {0}: the width must be in [0.001, 100] rad")]
    Width(f64),
    /// ρ outside [−RHO_MAX, RHO_MAX] or not finite.
    #[error("character = {0}: the character must be in [-1.5, 1.5]")]
    Character(f64),
}

/// The transition blending function α(u) = T(clamp(s (u − u0)/w + ½, 0, 1)) (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Transition {
    /// Which way α goes.
    pub direction: Direction,
    /// Location u0 (rad): α(u0) = 1/2.
    pub u0: f64,
    /// Width w (rad) of the support, where 0 < α < 1.
    pub w: f64,
    /// Character ρ = ln(p − 1): the slope at u0 is p / w (0: p = 2).
    pub character: f64,
}

/// α(u) of a transition with its derivatives at one u.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransitionEval {
    /// α(u) ∈ [0, 1].
    pub value: f64,
    /// ∂α/∂u.
    pub du: f64,
    /// ∂α/∂(u0, ln w, ρ).
    pub dparams: [f64; 3],
}

/// `1 / (1 + e^{−x})` without overflow.
fn sigmoid(x: f64) -> f64 {
    if x >= 0.0 {
        1.0 / (1.0 + (-x).exp())
    } else {
        let e = x.exp();
        e / (1.0 + e)
    }
}

impl Transition {
    /// Number of parameters (u0, ln w, ρ).
    pub const N_PARAMS: usize = 3;

    /// The fit's opening α for `--blend transition` (the spline's α ≡ 0 has no transition):
    /// rising at u0 = 1.2 over w = 1.4, symmetric, so α = 0 below u = 0.5 and s2 is the model
    /// but for the top cap (α(π/2) ≈ 0.91), where ∂α/∂(u0, ln w) let the blend stage move the
    /// transition down. The support reaches u = 0.5 where the logistic opening (u0 = 1.2, w = 0.15)
    /// had α = 0.01, so the gradient sees the same data (docs/decisions.md).
    pub const OPENING: Self = Self {
        direction: Direction::Rising,
        u0: 1.2,
        w: 1.4,
        character: 0.0,
    };

    /// The nested start's α (s1 = s2, so α does not change the surface): rising over the whole
    /// domain (u0 = 0, w = π, so α(±π/2) = 0 / 1), like the spline's linear ramp giving the
    /// components different weights along u.
    pub const NESTED: Self = Self {
        direction: Direction::Rising,
        u0: 0.0,
        w: std::f64::consts::PI,
        character: 0.0,
    };

    /// A validated transition.
    pub fn new(
        direction: Direction,
        u0: f64,
        w: f64,
        character: f64,
    ) -> Result<Self, TransitionError> {
        let t = Self {
            direction,
            u0,
            w,
            character,
        };
        t.check()?;
        Ok(t)
    }

    /// Validates the ranges in the module docs.
    pub fn check(&self) -> Result<(), TransitionError> {
        if !(-FRAC_PI_2..=FRAC_PI_2).contains(&self.u0) {
            return Err(TransitionError::Location(self.u0));
        }
        if !(W_MIN..=W_MAX).contains(&self.w) {
            return Err(TransitionError::Width(self.w));
        }
        if !(-RHO_MAX..=RHO_MAX).contains(&self.character) {
            return Err(TransitionError::Character(self.character));
        }
        Ok(())
    }

    /// Parameters `(u0, ln w, ρ)`.
    pub fn params(&self) -> [f64; 3] {
        [self.u0, self.w.ln(), self.character]
    }

    /// Sets `(u0, ln w, ρ)` without projection (call [`Self::project`] after a step).
    pub fn set_params(&mut self, q: &[f64]) {
        self.u0 = q[0];
        self.w = q[1].exp();
        self.character = q[2];
    }

    /// Parameter names `u0`, `log_w`, `character`.
    pub fn param_names() -> [&'static str; 3] {
        ["u0", "log_w", "character"]
    }

    /// Clamps onto the ranges of the module docs (NaN → the range's middle: u0 = 0, w = 1, ρ = 0).
    pub fn project(&mut self) {
        let fix =
            |x: f64, lo: f64, hi: f64, nan: f64| if x.is_nan() { nan } else { x.clamp(lo, hi) };
        self.u0 = fix(self.u0, -FRAC_PI_2, FRAC_PI_2, 0.0);
        self.w = fix(self.w, W_MIN, W_MAX, 1.0);
        self.character = fix(self.character, -RHO_MAX, RHO_MAX, 0.0);
    }

    /// The exponent p = 1 + e^ρ.
    fn p(&self) -> f64 {
        1.0 + self.character.exp()
    }

    /// x = clamp(s (u − u0)/w + ½, 0, 1) at u (clamped to [−π/2, π/2]).
    #[inline]
    fn x(&self, u: f64) -> f64 {
        let u = u.clamp(-FRAC_PI_2, FRAC_PI_2);
        (self.direction.sign() * (u - self.u0) / self.w + 0.5).clamp(0.0, 1.0)
    }

    /// `(T, T (1 − T), r)` at x ∈ (0, 1) for exponent p (module docs).
    #[inline]
    fn inner(x: f64, p: f64) -> (f64, f64, f64) {
        let r = x.ln() - (-x).ln_1p();
        let (t, t1) = (sigmoid(p * r), sigmoid(-p * r));
        (t, t * t1, r)
    }

    /// α(u).
    pub fn value(&self, u: f64) -> f64 {
        let x = self.x(u);
        if x <= 0.0 || x >= 1.0 {
            return x;
        }
        Self::inner(x, self.p()).0
    }

    /// (α(u), ∂α/∂u).
    pub fn value_du(&self, u: f64) -> (f64, f64) {
        let e = self.eval(u);
        (e.value, e.du)
    }

    /// α(u) with all derivatives (module docs).
    pub fn eval(&self, u: f64) -> TransitionEval {
        let x = self.x(u);
        if x <= 0.0 || x >= 1.0 {
            return TransitionEval {
                value: x,
                du: 0.0,
                dparams: [0.0; 3],
            };
        }
        let p = self.p();
        let (t, tt, r) = Self::inner(x, p);
        let tx = p * tt / (x * (1.0 - x));
        let s = self.direction.sign();
        TransitionEval {
            value: t,
            du: tx * s / self.w,
            dparams: [-tx * s / self.w, -tx * (x - 0.5), tt * r * (p - 1.0)],
        }
    }

    /// The u where α = q (q ∈ (0, 1)), unclamped: `u = u0 + s w (x_q − ½)`, `x_q = σ(logit(q) / p)`.
    pub fn level(&self, q: f64) -> f64 {
        let xq = sigmoid((q.ln() - (-q).ln_1p()) / self.p());
        self.u0 + self.direction.sign() * self.w * (xq - 0.5)
    }

    /// The support `[u0 − w/2, u0 + w/2]` where 0 < α < 1 (may reach beyond the ends).
    pub fn support(&self) -> (f64, f64) {
        (self.u0 - 0.5 * self.w, self.u0 + 0.5 * self.w)
    }

    /// The 10–90 % interval of u (ordered low, high; may reach beyond the ends).
    pub fn span_10_90(&self) -> (f64, f64) {
        let (a, b) = (self.level(0.1), self.level(0.9));
        (a.min(b), a.max(b))
    }
}
