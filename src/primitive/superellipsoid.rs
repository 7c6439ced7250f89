//! Superellipsoid (spec §2.1; Barr 1981 without the TM91 scale a0):
//!
//! `e(u, v) = (a1 C_u^ε1 C_v^ε2, a2 C_u^ε1 S_v^ε2, a3 S_u^ε1)`, (u, v) ∈ [−π/2, π/2] × (−π, π].
//!
//! Domain: a1, a2, a3 > 0, ε1, ε2 > 0 (the fitter keeps ε ∈ [0.1, 2]). Poles at u = ±π/2 are
//! single points (0, 0, ±a3), exact thanks to quadrant-exact trigonometry.

use super::{PrimEval, Uv, UvLogs, MAX_PRIM_PARAMS};
use crate::math::spow::{cpow_l, spow, spow_l, spow_sin_l, SignedPow};
use crate::math::Vec3;
use serde::{Deserialize, Serialize};

/// A superellipsoid with semi-axes a1, a2, a3 and squareness exponents ε1 (along u), ε2 (along v).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Superellipsoid {
    /// Semi-axis along x (> 0).
    pub a1: f64,
    /// Semi-axis along y (> 0).
    pub a2: f64,
    /// Semi-axis along z (> 0).
    pub a3: f64,
    /// Squareness along u (north–south), > 0: 1 round, → 0 square, 2 pinched.
    pub eps1: f64,
    /// Squareness along v (around z), > 0.
    pub eps2: f64,
}

impl Superellipsoid {
    /// Parameter names in Jacobian-column order.
    pub const PARAM_NAMES: [&'static str; 5] = ["a1", "a2", "a3", "eps1", "eps2"];

    /// The sphere of radius r.
    pub fn sphere(r: f64) -> Self {
        Self {
            a1: r,
            a2: r,
            a3: r,
            eps1: 1.0,
            eps2: 1.0,
        }
    }

    /// Parameters as an array in column order.
    pub fn to_array(&self) -> [f64; 5] {
        [self.a1, self.a2, self.a3, self.eps1, self.eps2]
    }

    /// From a slice in column order (length ≥ 5).
    pub fn from_slice(q: &[f64]) -> Self {
        Self {
            a1: q[0],
            a2: q[1],
            a3: q[2],
            eps1: q[3],
            eps2: q[4],
        }
    }

    /// Position e(u, v).
    pub fn position(&self, uv: &Uv) -> Vec3 {
        self.position_l(uv, &UvLogs::of(uv))
    }

    /// Position e(u, v) with the logarithms of `uv` given.
    #[inline]
    pub fn position_l(&self, uv: &Uv, l: &UvLogs) -> Vec3 {
        let cu = spow_l(uv.u.cos, l.cu, self.eps1);
        let su = spow_l(uv.u.sin, l.su, self.eps1);
        let cv = spow_l(uv.v.cos, l.cv, self.eps2);
        let sv = spow_l(uv.v.sin, l.sv, self.eps2);
        Vec3::new(self.a1 * cu * cv, self.a2 * cu * sv, self.a3 * su)
    }

    /// The four signed powers at `uv` (C_u^ε1, S_u^ε1, C_v^ε2, S_v^ε2) with derivatives.
    #[inline]
    fn powers(&self, uv: &Uv, l: &UvLogs) -> [SignedPow; 4] {
        [
            cpow_l(uv.u.cos, uv.u.sin, l.cu, self.eps1),
            spow_sin_l(uv.u.cos, uv.u.sin, l.su, self.eps1),
            cpow_l(uv.v.cos, uv.v.sin, l.cv, self.eps2),
            spow_sin_l(uv.v.cos, uv.v.sin, l.sv, self.eps2),
        ]
    }

    /// Position and material derivatives `(e, e_u, e_v)` only (as in [`Self::eval`]).
    #[inline]
    pub fn tangents_l(&self, uv: &Uv, l: &UvLogs) -> [Vec3; 3] {
        self.tangents_of(&self.powers(uv, l))
    }

    /// [`Self::tangents_l`] of two superellipsoids at the same point, the signed powers taken
    /// once when both have the same exponents (the blend stage keeps ε = 1 in both components).
    /// The same values as two separate evaluations.
    #[inline]
    pub fn tangents_pair_l(a: &Self, b: &Self, uv: &Uv, l: &UvLogs) -> ([Vec3; 3], [Vec3; 3]) {
        let pa = a.powers(uv, l);
        let pb = if (a.eps1, a.eps2) == (b.eps1, b.eps2) {
            pa
        } else {
            b.powers(uv, l)
        };
        (a.tangents_of(&pa), b.tangents_of(&pb))
    }

    /// `(e, e_u, e_v)` from the four signed powers ([`Self::powers`]).
    #[inline]
    fn tangents_of(&self, p: &[SignedPow; 4]) -> [Vec3; 3] {
        let (a1, a2, a3) = (self.a1, self.a2, self.a3);
        let [cu, su, cv, sv] = *p;
        [
            Vec3::new(a1 * cu.val * cv.val, a2 * cu.val * sv.val, a3 * su.val),
            Vec3::new(
                a1 * cu.d_theta * cv.val,
                a2 * cu.d_theta * sv.val,
                a3 * su.d_theta,
            ),
            Vec3::new(a1 * cu.val * cv.d_theta, a2 * cu.val * sv.d_theta, 0.0),
        ]
    }

    /// Position, material derivatives and parameter Jacobian (spec §2.1).
    pub fn eval(&self, uv: &Uv) -> PrimEval {
        self.eval_l(uv, &UvLogs::of(uv))
    }

    /// [`Self::eval`] with the logarithms of `uv` given.
    pub fn eval_l(&self, uv: &Uv, l: &UvLogs) -> PrimEval {
        let (a1, a2, a3) = (self.a1, self.a2, self.a3);
        let [cu, su, cv, sv] = self.powers(uv, l);
        let pos = Vec3::new(a1 * cu.val * cv.val, a2 * cu.val * sv.val, a3 * su.val);
        let du = Vec3::new(
            a1 * cu.d_theta * cv.val,
            a2 * cu.d_theta * sv.val,
            a3 * su.d_theta,
        );
        let dv = Vec3::new(a1 * cu.val * cv.d_theta, a2 * cu.val * sv.d_theta, 0.0);
        let mut dparams = [Vec3::zeros(); MAX_PRIM_PARAMS];
        dparams[0] = Vec3::new(cu.val * cv.val, 0.0, 0.0);
        dparams[1] = Vec3::new(0.0, cu.val * sv.val, 0.0);
        dparams[2] = Vec3::new(0.0, 0.0, su.val);
        dparams[3] = Vec3::new(
            a1 * cu.d_eps * cv.val,
            a2 * cu.d_eps * sv.val,
            a3 * su.d_eps,
        );
        dparams[4] = Vec3::new(a1 * cu.val * cv.d_eps, a2 * cu.val * sv.d_eps, 0.0);
        PrimEval {
            pos,
            du,
            dv,
            dparams,
            zeta: su.val,
        }
    }

    /// Outward unit normal from Barr's closed form
    /// `n_B = (C_u^(2−ε1) C_v^(2−ε2)/a1, C_u^(2−ε1) S_v^(2−ε2)/a2, S_u^(2−ε1)/a3)`,
    /// finite everywhere for ε ≤ 2 and (0, 0, ±1) at the poles.
    pub fn normal(&self, uv: &Uv) -> Vec3 {
        let (e1, e2) = (2.0 - self.eps1, 2.0 - self.eps2);
        let cu = spow(uv.u.cos, e1);
        let n = Vec3::new(
            cu * spow(uv.v.cos, e2) / self.a1,
            cu * spow(uv.v.sin, e2) / self.a2,
            spow(uv.u.sin, e1) / self.a3,
        );
        n / n.norm()
    }

    /// Inside-outside function `F = (|x/a1|^(2/ε2) + |y/a2|^(2/ε2))^(ε2/ε1) + |z/a3|^(2/ε1)`;
    /// F = 1 on the surface, < 1 inside.
    pub fn inside_outside(&self, p: &Vec3) -> f64 {
        let xy = (p.x / self.a1).abs().powf(2.0 / self.eps2)
            + (p.y / self.a2).abs().powf(2.0 / self.eps2);
        xy.powf(self.eps2 / self.eps1) + (p.z / self.a3).abs().powf(2.0 / self.eps1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pair evaluation is two separate evaluations, bit for bit, with equal exponents (the
    /// shared path) and with different ones, near the poles and seams too.
    #[test]
    fn a_pair_evaluates_as_two_separate_evaluations() {
        let a = Superellipsoid {
            a1: 1.0,
            a2: 0.7,
            a3: 1.3,
            eps1: 1.0,
            eps2: 1.0,
        };
        let same = Superellipsoid { a1: 0.4, ..a };
        let other = Superellipsoid {
            eps1: 0.3,
            eps2: 1.7,
            ..same
        };
        use std::f64::consts::{FRAC_PI_2, PI};
        for (u, v) in [
            (0.3, -2.1),
            (FRAC_PI_2 - 1e-6, 0.0),
            (-1.2, PI - 1e-6),
            (0.0, FRAC_PI_2 - 1e-6),
        ] {
            let uv = Uv::new(u, v);
            let l = UvLogs::of(&uv);
            for b in [same, other] {
                let (pa, pb) = Superellipsoid::tangents_pair_l(&a, &b, &uv, &l);
                assert_eq!(pa, a.tangents_l(&uv, &l));
                assert_eq!(pb, b.tangents_l(&uv, &l));
            }
        }
    }
}
