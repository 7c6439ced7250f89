//! The reduced blending function of the paper's conclusion: one smooth transition from 0 to 1
//! with a location, a width and a "character" (issue 22).
//!
//! `α(u) = T(y)`, `y = c(ν) + k(ν) z`, `z = s (u − u0) / w`, `ν = e^ρ`, with the generalized
//! logistic (Richards) step
//!
//! `T(y) = (1 + e^{−y})^{−ν} = exp(−ν · softplus(−y))`, `softplus(x) = ln(1 + e^x)`,
//!
//! its level `y_p(ν) = −ln(e^{a_p} − 1)`, `a_p = −ln p / ν` (T(y_p) = p), the centring
//! `c = y_{1/2}` that puts the half-way point at the location (`α(u0) = 1/2` for every
//! character), and the scale `k = (y_{0.9} − y_{0.1}) / (2 ln 9)` that makes the 10–90 % part of
//! the transition `2 ln 9 · w ≈ 4.39 w` long in u for every character (k = 1 for the logistic):
//! so w is the width and ρ only the asymmetry, which keeps the two apart in the fit (without k,
//! a change of ρ also widened the transition, and fits crept along that valley to the
//! iteration cap). `s = +1` rises from 0 (at u = −π/2) to 1 (at u = π/2), `s = −1` falls
//! ([`Direction`]). The character ρ is the log of the Richards exponent: ρ = 0 is the symmetric
//! logistic, ρ > 0 a transition that leaves 0 sharply (the tail below u0 decays like e^{νy}) and
//! approaches 1 slowly (like 1 − ν e^{−y}), ρ < 0 the opposite. T maps ℝ onto (0, 1)
//! monotonically, so α ∈ [0, 1] always; the limits are exact: w → 0 is the step at u0, w → ∞
//! the constant 1/2.
//!
//! Fitted parameters `q_b = (u0, λ = ln w, ρ)` (3): ln w because the width's useful range spans
//! decades (a crease at 0.01 rad to a ramp over π) and a step in λ is a relative change of w;
//! [`Transition::project`] keeps `u0 ∈ [−π/2, π/2]`, `w ∈ [W_MIN, W_MAX]`, `ρ ∈ [−RHO_MAX,
//! RHO_MAX]` (docs/decisions.md). Derivatives, with `T_y = ν T σ(−y)`, `σ(x) = 1/(1 + e^{−x})`
//! and `dy_p/dρ = a_p / (1 − e^{−a_p})`:
//!
//! - `∂α/∂u = T_y k s / w`, `∂α/∂u0 = −T_y k s / w`, `∂α/∂λ = −T_y k z`,
//! - `∂α/∂ρ = T_y (dc/dρ + z dk/dρ) − ν T softplus(−y)`.
//!
//! u is clamped to [−π/2, π/2] like the spline's.

use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Smallest width w (rad): a transition over 0.06° is a crease at any mesh resolution.
pub const W_MIN: f64 = 1e-3;
/// Largest width w (rad): over ±π/2, w = 100 makes α within 0.4 % of 1/2 (constant).
pub const W_MAX: f64 = 100.0;
/// Largest |ρ|: the Richards exponent ν = e^ρ in [0.22, 4.5] (3 let fits creep to the bound, docs/decisions.md).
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

/// The transition blending function α(u) = T(s (u − u0)/w + c(ν)) (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Transition {
    /// Which way α goes.
    pub direction: Direction,
    /// Location u0 (rad): α(u0) = 1/2.
    pub u0: f64,
    /// Width w (rad).
    pub w: f64,
    /// Character ρ = ln ν (0: the symmetric logistic).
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

/// `ln(1 + e^x)` without overflow.
fn softplus(x: f64) -> f64 {
    x.max(0.0) + (-x.abs()).exp().ln_1p()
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
    /// rising at u0 = 1.2, w = 0.15, symmetric, so α < 0.01 below u = 0.5 and s2 is the model
    /// but for the top cap, where ∂α/∂(u0, ln w) let the blend stage move the transition down.
    /// At u0 = π/2, w = 0.25 one full bullet scan of 4 kept u0 at the bound (docs/decisions.md).
    pub const OPENING: Self = Self {
        direction: Direction::Rising,
        u0: 1.2,
        w: 0.15,
        character: 0.0,
    };

    /// The nested start's α (s1 = s2, so α does not change the surface): rising at the
    /// equator, w = 0.4, so α(±π/2) = σ(±3.9) ≈ 0.02 / 0.98, like the spline's linear ramp
    /// giving the components different weights along u.
    pub const NESTED: Self = Self {
        direction: Direction::Rising,
        u0: 0.0,
        w: 0.4,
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

    /// `(ν, c, k, dc/dρ, dk/dρ)` of the character (module docs).
    fn shape(&self) -> (f64, f64, f64, f64, f64) {
        let nu = self.character.exp();
        // y_p and dy_p/dρ for the level p.
        let level = |p: f64| {
            let a = -p.ln() / nu;
            (-a.exp_m1().ln(), a / -(-a).exp_m1())
        };
        let (c, dc) = level(0.5);
        let ((y9, d9), (y1, d1)) = (level(0.9), level(0.1));
        let span = 2.0 * 9f64.ln();
        (nu, c, (y9 - y1) / span, dc, (d9 - d1) / span)
    }

    /// `(z, y)` at u (clamped to [−π/2, π/2]) and the character's `(ν, c, k, dc/dρ, dk/dρ)`.
    #[inline]
    fn y(&self, u: f64) -> (f64, f64, (f64, f64, f64, f64, f64)) {
        let u = u.clamp(-FRAC_PI_2, FRAC_PI_2);
        let sh = self.shape();
        let z = self.direction.sign() * (u - self.u0) / self.w;
        (z, sh.1 + sh.2 * z, sh)
    }

    /// α(u).
    pub fn value(&self, u: f64) -> f64 {
        let (_, y, (nu, ..)) = self.y(u);
        (-nu * softplus(-y)).exp()
    }

    /// (α(u), ∂α/∂u).
    pub fn value_du(&self, u: f64) -> (f64, f64) {
        let (_, y, (nu, _, k, ..)) = self.y(u);
        let t = (-nu * softplus(-y)).exp();
        (t, nu * t * sigmoid(-y) * k * self.direction.sign() / self.w)
    }

    /// α(u) with all derivatives (module docs).
    pub fn eval(&self, u: f64) -> TransitionEval {
        let (z, y, (nu, _, k, dc, dk)) = self.y(u);
        let sp = softplus(-y);
        let t = (-nu * sp).exp();
        let ty = nu * t * sigmoid(-y);
        let s = self.direction.sign();
        TransitionEval {
            value: t,
            du: ty * k * s / self.w,
            dparams: [
                -ty * k * s / self.w,
                -ty * k * z,
                ty * (dc + z * dk) - nu * t * sp,
            ],
        }
    }

    /// The u where α = p (p ∈ (0, 1)), unclamped: `u = u0 + s w (y_p − c) / k`.
    pub fn level(&self, p: f64) -> f64 {
        let (nu, c, k, ..) = self.shape();
        let y = -((-p.ln() / nu).exp_m1()).ln();
        self.u0 + self.direction.sign() * self.w * (y - c) / k
    }

    /// The 10–90 % interval of u (ordered low, high; may reach beyond the ends).
    pub fn span_10_90(&self) -> (f64, f64) {
        let (a, b) = (self.level(0.1), self.level(0.9));
        (a.min(b), a.max(b))
    }
}
