//! Blended shapes (paper eq. 6, spec §2.3, §4–5.1):
//!
//! `s(u, v) = α(u)·s1(u, v) + (1 − α(u))·s2(u, v)`, `s_i = T(e_i; q_T)`,
//!
//! with Jacobian `J_s = [α J_s1, (1−α) J_s2, (s1 − s2) ⊗ ∂α/∂q_b, α J_T1 + (1−α) J_T2]`
//! (eq. 13–14). A single primitive is the same type without a blend ([`Shape::Single`]).

pub mod bspline;
pub mod function;
pub mod transition;

pub use bspline::{AlphaEval, BlendError, Spline};
pub use function::{AlphaError, BlendFunction, BlendKind};
pub use transition::{Direction, Transition, TransitionError, TransitionEval};

use crate::deform::{Deformation, DeformedEval};
use crate::math::Vec3;
use crate::primitive::{Primitive, Superellipsoid, Uv, UvLogs};
use serde::{Deserialize, Serialize};

/// The reference shape of a model: one primitive, or two blended along u.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// One primitive (no blending function).
    Single {
        /// The primitive.
        s1: Primitive,
    },
    /// `α s1 + (1 − α) s2`.
    Blend {
        /// First component (where α = 1). A supertoroid, if any, is s1.
        s1: Primitive,
        /// Second component (where α = 0).
        s2: Primitive,
        /// The blending function α(u).
        alpha: BlendFunction,
    },
}

/// Position, tangents and Jacobian of the reference shape at one (u, v).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeEval {
    /// s(u, v) in the body frame.
    pub pos: Vec3,
    /// ∂s/∂u.
    pub du: Vec3,
    /// ∂s/∂v.
    pub dv: Vec3,
}

fn deformed(p: &Primitive, uv: &Uv, logs: &UvLogs, t: Option<&Deformation>) -> DeformedEval {
    let e = p.eval_l(uv, logs);
    match t {
        Some(t) => t.deform_eval(p, &e),
        None => DeformedEval::identity(&e),
    }
}

impl Shape {
    /// Number of shape parameters (q_s1, q_s2, q_b; deformation excluded).
    pub fn n_params(&self) -> usize {
        match self {
            Shape::Single { s1 } => s1.n_params(),
            Shape::Blend { s1, s2, alpha } => s1.n_params() + s2.n_params() + alpha.n_params(),
        }
    }

    /// Position only (cheap path for meshes and sampling).
    pub fn position(&self, uv: &Uv, t: Option<&Deformation>) -> Vec3 {
        self.position_l(uv, &UvLogs::of(uv), t)
    }

    /// [`Self::position`] with the logarithms of `uv` given (computed once for many models).
    pub fn position_l(&self, uv: &Uv, logs: &UvLogs, t: Option<&Deformation>) -> Vec3 {
        let pos = |p: &Primitive| {
            let e = p.position_l(uv, logs);
            t.map_or(e, |t| t.apply(&e, p.a3()))
        };
        match self {
            Shape::Single { s1 } => pos(s1),
            Shape::Blend { s1, s2, alpha } => match alpha.value(uv.u.theta) {
                // A component of weight exactly 0 adds exact zeros: it is not evaluated.
                0.0 => pos(s2),
                1.0 => pos(s1),
                a => blend_vec(a, pos(s1), pos(s2)),
            },
        }
    }

    /// Position and material tangents only (no Jacobian; used by correspondence searches).
    pub fn tangents(&self, uv: &Uv, t: Option<&Deformation>) -> ShapeEval {
        let logs = UvLogs::of(uv);
        // Undeformed components need no Jacobian: the primitives' tangent-only path.
        let comp = |p: &Primitive| match t {
            None => p.tangents_l(uv, &logs),
            Some(_) => {
                let d = deformed(p, uv, &logs, t);
                [d.pos, d.du, d.dv]
            }
        };
        match self {
            Shape::Single { s1 } => {
                let [pos, du, dv] = comp(s1);
                ShapeEval { pos, du, dv }
            }
            Shape::Blend { s1, s2, alpha } => {
                let (a, da) = alpha.value_du(uv.u.theta);
                // Where α and α' are exactly 0 (or α = 1, α' = 0) one component has weight 0 in
                // s, s_u and s_v alike: it adds exact zeros and is not evaluated. The rough
                // stage's α ≡ 0 halves the cost of its closest-point searches this way.
                if da == 0.0 && (a == 0.0 || a == 1.0) {
                    let [pos, du, dv] = comp(if a == 0.0 { s2 } else { s1 });
                    return ShapeEval { pos, du, dv };
                }
                let ([p1, du1, dv1], [p2, du2, dv2]) = match (s1, s2, t) {
                    (Primitive::Superellipsoid(a), Primitive::Superellipsoid(b), None) => {
                        Superellipsoid::tangents_pair_l(a, b, uv, &logs)
                    }
                    _ => (comp(s1), comp(s2)),
                };
                ShapeEval {
                    pos: blend_vec(a, p1, p2),
                    du: (p1 - p2) * da + du1 * a + du2 * (1.0 - a),
                    dv: dv1 * a + dv2 * (1.0 - a),
                }
            }
        }
    }

    /// Full evaluation; pushes the Jacobian columns (q_s1, q_s2, q_b, then q_T if `t` is set) to `cols`.
    pub fn eval(&self, uv: &Uv, t: Option<&Deformation>, cols: &mut Vec<Vec3>) -> ShapeEval {
        self.eval_l(uv, &UvLogs::of(uv), t, cols)
    }

    /// [`Self::eval`] with the logarithms of `uv` given.
    pub fn eval_l(
        &self,
        uv: &Uv,
        logs: &UvLogs,
        t: Option<&Deformation>,
        cols: &mut Vec<Vec3>,
    ) -> ShapeEval {
        match self {
            Shape::Single { s1 } => {
                let d = deformed(s1, uv, logs, t);
                cols.extend_from_slice(&d.dparams[..s1.n_params()]);
                if t.is_some() {
                    cols.extend_from_slice(&d.ddeform);
                }
                ShapeEval {
                    pos: d.pos,
                    du: d.du,
                    dv: d.dv,
                }
            }
            Shape::Blend { s1, s2, alpha } => {
                let (d1, d2) = (deformed(s1, uv, logs, t), deformed(s2, uv, logs, t));
                let diff = d1.pos - d2.pos;
                let push_components = |cols: &mut Vec<Vec3>, w1: f64, w2: f64| {
                    cols.extend(d1.dparams[..s1.n_params()].iter().map(|c| c * w1));
                    cols.extend(d2.dparams[..s2.n_params()].iter().map(|c| c * w2));
                };
                let (value, da) = match alpha {
                    BlendFunction::Spline(alpha) => {
                        let (a, dknots) = alpha.eval_sparse(uv.u.theta);
                        push_components(cols, a.value, 1.0 - a.value);
                        push_blend_columns(&a, &dknots, alpha.n_knots(), diff, cols);
                        (a.value, a.du)
                    }
                    BlendFunction::Transition(t) => {
                        let a = t.eval(uv.u.theta);
                        push_components(cols, a.value, 1.0 - a.value);
                        cols.extend(a.dparams.iter().map(|g| diff * *g));
                        (a.value, a.du)
                    }
                };
                let (w1, w2) = (value, 1.0 - value);
                if t.is_some() {
                    cols.extend((0..5).map(|k| d1.ddeform[k] * w1 + d2.ddeform[k] * w2));
                }
                ShapeEval {
                    pos: blend_vec(w1, d1.pos, d2.pos),
                    du: diff * da + d1.du * w1 + d2.du * w2,
                    dv: d1.dv * w1 + d2.dv * w2,
                }
            }
        }
    }
}

/// `a·p + (1 − a)·q`.
fn blend_vec(a: f64, p: Vec3, q: Vec3) -> Vec3 {
    p * a + q * (1.0 - a)
}

/// J_b = (s1 − s2) ⊗ ∂α/∂q_b, pushed in q_b order (L + 1 controls, L − 2 movable knots), the
/// knot derivatives given sparsely ([`Spline::eval_sparse`]): each column is
/// `diff · ∂α/∂knot`, `diff · 0` where the derivative is 0 (the same values as the dense form).
fn push_blend_columns(
    a: &AlphaEval,
    dknots: &[Option<(usize, f64)>; 4],
    l: usize,
    diff: Vec3,
    cols: &mut Vec<Vec3>,
) {
    let start = cols.len();
    cols.resize(start + l + 1, Vec3::zeros());
    for (k, w) in a.dcontrols.iter().enumerate() {
        cols[start + a.first_control + k] = diff * *w;
    }
    let knots = cols.len();
    cols.extend((0..l.saturating_sub(2)).map(|_| diff * 0.0));
    for &(j, g) in dknots.iter().flatten() {
        cols[knots + j] = diff * g;
    }
}
