//! The paper's supertoroid (eq. 7, spec §2.2). With `k1 = a1/(a4+1)`, `k2 = a2/(a5+1)`, `w = 2u`:
//!
//! `t(u, v) = (k1 (a4 + C_w^ε1) C_v^ε2, k2 (a5 + C_w^ε1) S_v^ε2, a3 S_w^ε1)`,
//! (u, v) ∈ (−π/2, π/2] × (−π, π].
//!
//! Domain: a1, a2, a3, ε1, ε2 > 0 and hole sizes a4, a5 ≥ 1; a4 = a5 = 1 closes the hole and the
//! inner equator u = ±π/2 collapses to the origin (the pinch point of spec §8). The outer equator
//! u = 0 is `(a1 C_v, a2 S_v, 0)` whatever the hole sizes; hole half-widths are
//! `a1 (a4−1)/(a4+1)` and `a2 (a5−1)/(a5+1)`.

use super::{PrimEval, Uv, UvLogs, MAX_PRIM_PARAMS};
use crate::math::spow::{cpow, cpow_l, spow, spow_l, spow_sin, spow_sin_l, SignedPow};
use crate::math::Vec3;
use serde::{Deserialize, Serialize};

/// The paper's supertoroid with sizes a1..a3, hole sizes a4 (x) and a5 (y), squareness ε1, ε2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Supertoroid {
    /// Outer half-width along x (> 0).
    pub a1: f64,
    /// Outer half-width along y (> 0).
    pub a2: f64,
    /// Tube half-height along z (> 0).
    pub a3: f64,
    /// Hole size along x (≥ 1; 1 = closed). Serialized as `hole_x`.
    #[serde(rename = "hole_x")]
    pub a4: f64,
    /// Hole size along y (≥ 1; 1 = closed). Serialized as `hole_y`.
    #[serde(rename = "hole_y")]
    pub a5: f64,
    /// Squareness of the tube cross-section (> 0).
    pub eps1: f64,
    /// Squareness around the z axis (> 0).
    pub eps2: f64,
}

impl Supertoroid {
    /// Parameter names in Jacobian-column order.
    pub const PARAM_NAMES: [&'static str; 7] = ["a1", "a2", "a3", "a4", "a5", "eps1", "eps2"];

    /// A supertoroid with closed hole (a4 = a5 = 1) and round exponents, outer radius r, height h.
    pub fn closed(r: f64, h: f64) -> Self {
        Self {
            a1: r,
            a2: r,
            a3: h,
            a4: 1.0,
            a5: 1.0,
            eps1: 1.0,
            eps2: 1.0,
        }
    }

    /// Parameters as an array in column order.
    pub fn to_array(&self) -> [f64; 7] {
        [
            self.a1, self.a2, self.a3, self.a4, self.a5, self.eps1, self.eps2,
        ]
    }

    /// From a slice in column order (length ≥ 7).
    pub fn from_slice(q: &[f64]) -> Self {
        Self {
            a1: q[0],
            a2: q[1],
            a3: q[2],
            a4: q[3],
            a5: q[4],
            eps1: q[5],
            eps2: q[6],
        }
    }

    /// Hole half-widths (x, y) at the inner equator: `a1 (a4−1)/(a4+1)`, `a2 (a5−1)/(a5+1)`.
    pub fn hole_half_widths(&self) -> (f64, f64) {
        (
            self.a1 * (self.a4 - 1.0) / (self.a4 + 1.0),
            self.a2 * (self.a5 - 1.0) / (self.a5 + 1.0),
        )
    }

    /// Position t(u, v).
    pub fn position(&self, uv: &Uv) -> Vec3 {
        self.position_l(uv, &UvLogs::of(uv))
    }

    /// Position t(u, v) with the logarithms of `uv` given (only the v ones are used: w = 2u).
    pub fn position_l(&self, uv: &Uv, l: &UvLogs) -> Vec3 {
        let w = uv.u.doubled();
        let cw = spow(w.cos, self.eps1);
        let sw = spow(w.sin, self.eps1);
        let cv = spow_l(uv.v.cos, l.cv, self.eps2);
        let sv = spow_l(uv.v.sin, l.sv, self.eps2);
        let k1 = self.a1 / (self.a4 + 1.0);
        let k2 = self.a2 / (self.a5 + 1.0);
        Vec3::new(
            k1 * (self.a4 + cw) * cv,
            k2 * (self.a5 + cw) * sv,
            self.a3 * sw,
        )
    }

    /// The four signed powers at `uv` (C_w^ε1, S_w^ε1, C_v^ε2, S_v^ε2), w = 2u.
    #[inline]
    fn powers(&self, uv: &Uv, l: &UvLogs) -> [SignedPow; 4] {
        let w = uv.u.doubled();
        [
            cpow(w.cos, w.sin, self.eps1),
            spow_sin(w.cos, w.sin, self.eps1),
            cpow_l(uv.v.cos, uv.v.sin, l.cv, self.eps2),
            spow_sin_l(uv.v.cos, uv.v.sin, l.sv, self.eps2),
        ]
    }

    /// Position and material derivatives `(t, t_u, t_v)` only (as in [`Self::eval`]).
    pub fn tangents_l(&self, uv: &Uv, l: &UvLogs) -> [Vec3; 3] {
        let (a1, a2, a3, a4, a5) = (self.a1, self.a2, self.a3, self.a4, self.a5);
        let [cw, sw, cv, sv] = self.powers(uv, l);
        let (k1, k2) = (a1 / (a4 + 1.0), a2 / (a5 + 1.0));
        let (rx, ry) = (a4 + cw.val, a5 + cw.val);
        let (dcw, dsw) = (2.0 * cw.d_theta, 2.0 * sw.d_theta);
        [
            Vec3::new(k1 * rx * cv.val, k2 * ry * sv.val, a3 * sw.val),
            Vec3::new(k1 * dcw * cv.val, k2 * dcw * sv.val, a3 * dsw),
            Vec3::new(k1 * rx * cv.d_theta, k2 * ry * sv.d_theta, 0.0),
        ]
    }

    /// Position, material derivatives (with the chain factor 2 of w = 2u) and the 3×7 Jacobian.
    pub fn eval(&self, uv: &Uv) -> PrimEval {
        self.eval_l(uv, &UvLogs::of(uv))
    }

    /// [`Self::eval`] with the logarithms of `uv` given.
    pub fn eval_l(&self, uv: &Uv, l: &UvLogs) -> PrimEval {
        let (a1, a2, a3, a4, a5) = (self.a1, self.a2, self.a3, self.a4, self.a5);
        let [cw, sw, cv, sv] = self.powers(uv, l);
        let (k1, k2) = (a1 / (a4 + 1.0), a2 / (a5 + 1.0));
        let (rx, ry) = (a4 + cw.val, a5 + cw.val);
        let pos = Vec3::new(k1 * rx * cv.val, k2 * ry * sv.val, a3 * sw.val);
        let (dcw, dsw) = (2.0 * cw.d_theta, 2.0 * sw.d_theta);
        let du = Vec3::new(k1 * dcw * cv.val, k2 * dcw * sv.val, a3 * dsw);
        let dv = Vec3::new(k1 * rx * cv.d_theta, k2 * ry * sv.d_theta, 0.0);
        let mut dparams = [Vec3::zeros(); MAX_PRIM_PARAMS];
        dparams[0] = Vec3::new(rx * cv.val / (a4 + 1.0), 0.0, 0.0);
        dparams[1] = Vec3::new(0.0, ry * sv.val / (a5 + 1.0), 0.0);
        dparams[2] = Vec3::new(0.0, 0.0, sw.val);
        dparams[3] = Vec3::new(a1 * (1.0 - cw.val) * cv.val / (a4 + 1.0).powi(2), 0.0, 0.0);
        dparams[4] = Vec3::new(0.0, a2 * (1.0 - cw.val) * sv.val / (a5 + 1.0).powi(2), 0.0);
        dparams[5] = Vec3::new(
            k1 * cw.d_eps * cv.val,
            k2 * cw.d_eps * sv.val,
            a3 * sw.d_eps,
        );
        dparams[6] = Vec3::new(k1 * rx * cv.d_eps, k2 * ry * sv.d_eps, 0.0);
        PrimEval {
            pos,
            du,
            dv,
            dparams,
            zeta: sw.val,
        }
    }

    /// Outward unit normal `t_v × t_u` normalised (points toward the z axis on the inner equator).
    /// Returns `None` where the tangents are degenerate (e.g. the pinched inner row).
    pub fn normal(&self, uv: &Uv) -> Option<Vec3> {
        let e = self.eval(uv);
        let n = e.dv.cross(&e.du);
        let len = n.norm();
        (len > 1e-300 && len.is_finite()).then(|| n / len)
    }
}
