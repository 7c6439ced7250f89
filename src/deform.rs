//! Global deformations: linear tapering along z and bending in the x–z plane (spec §3.1,
//! Metaxas–Terzopoulos form with a normalised bend position):
//!
//! `T(e) = ((t1 ζ + 1) e_x + b1 cos β, (t2 ζ + 1) e_y, e_z)`, `ζ = e_z/ℓ`, `β = π b3 (ζ + b2)`,
//!
//! where ℓ is the primitive's own a3, so ζ ∈ [−1, 1] depends only on u. Domain (enforced by
//! [`Deformation::check`]): |t1|, |t2| ≤ 0.95, b2 ∈ [−1, 1], b3 ∈ [0.05, 1], b1 any length.
//! `q_T = 0` is the identity. The paper applies one T to both blended components before blending.

use crate::math::{Mat3, Vec3};
use crate::primitive::{PrimEval, Primitive, MAX_PRIM_PARAMS};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Bound on |t1|, |t2|: keeps `det J_T^e = (t1ζ+1)(t2ζ+1) > 0` (orientation preserved).
pub const TAPER_MAX: f64 = 0.95;
/// Lower bound of the bend's region of influence b3.
pub const BEND_EXTENT_MIN: f64 = 0.05;

/// Tapering and bending parameters q_T = (t1, t2, b1, b2, b3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Deformation {
    /// t1: taper of x along z, in [−0.95, 0.95] (x scaled by 1 + t1 at the top, 1 − t1 at the bottom).
    pub taper_x: f64,
    /// t2: taper of y along z, in [−0.95, 0.95].
    pub taper_y: f64,
    /// b1: bend magnitude (a length): the axis is displaced in x by b1 cos β.
    pub bend_amount: f64,
    /// b2 ∈ [−1, 1]: where the bend sits (the displacement peaks at ζ = −b2).
    pub bend_offset: f64,
    /// b3 ∈ [0.05, 1]: the bend's region of influence (spatial frequency).
    pub bend_extent: f64,
}

impl Deformation {
    /// Parameter names in Jacobian-column order.
    pub const PARAM_NAMES: [&'static str; 5] = [
        "taper_x",
        "taper_y",
        "bend_amount",
        "bend_offset",
        "bend_extent",
    ];

    /// The identity deformation (b3 = 1 so that bending can start from b1 = 0).
    pub const IDENTITY: Self = Self {
        taper_x: 0.0,
        taper_y: 0.0,
        bend_amount: 0.0,
        bend_offset: 0.0,
        bend_extent: 1.0,
    };

    /// Parameters in column order.
    pub fn to_array(&self) -> [f64; 5] {
        [
            self.taper_x,
            self.taper_y,
            self.bend_amount,
            self.bend_offset,
            self.bend_extent,
        ]
    }

    /// From a slice in column order.
    pub fn from_slice(q: &[f64]) -> Self {
        Self {
            taper_x: q[0],
            taper_y: q[1],
            bend_amount: q[2],
            bend_offset: q[3],
            bend_extent: q[4],
        }
    }

    /// Checks the domain; returns the first offending (name, value, rule).
    pub fn check(&self) -> Result<(), (&'static str, f64, &'static str)> {
        let q = self.to_array();
        if let Some(i) = q.iter().position(|x| !x.is_finite()) {
            return Err((Self::PARAM_NAMES[i], q[i], "must be finite"));
        }
        for (i, t) in [self.taper_x, self.taper_y].into_iter().enumerate() {
            if t.abs() > TAPER_MAX {
                return Err((Self::PARAM_NAMES[i], t, "must be in [-0.95, 0.95]"));
            }
        }
        if self.bend_offset.abs() > 1.0 {
            return Err(("bend_offset", self.bend_offset, "must be in [-1, 1]"));
        }
        if !(BEND_EXTENT_MIN..=1.0).contains(&self.bend_extent) {
            return Err(("bend_extent", self.bend_extent, "must be in [0.05, 1]"));
        }
        Ok(())
    }

    /// Projects onto the domain (clamping each parameter into its range).
    pub fn project(&mut self) {
        self.taper_x = self.taper_x.clamp(-TAPER_MAX, TAPER_MAX);
        self.taper_y = self.taper_y.clamp(-TAPER_MAX, TAPER_MAX);
        self.bend_offset = self.bend_offset.clamp(-1.0, 1.0);
        self.bend_extent = self.bend_extent.clamp(BEND_EXTENT_MIN, 1.0);
    }

    /// Position T(e) for normalisation length ℓ (> 0).
    pub fn apply(&self, e: &Vec3, ell: f64) -> Vec3 {
        let zeta = e.z / ell;
        let beta = PI * self.bend_extent * (zeta + self.bend_offset);
        Vec3::new(
            (self.taper_x * zeta + 1.0) * e.x + self.bend_amount * beta.cos(),
            (self.taper_y * zeta + 1.0) * e.y,
            e.z,
        )
    }

    /// Deforms a full primitive evaluation (spec §3.1): position, tangents `J_T^e e_u`, `J_T^e e_v`,
    /// primitive columns `J_T^e J_prim + ∂T/∂ℓ ⊗ ∂ℓ/∂q` (ℓ = a3), and the five ∂T/∂q_T columns.
    pub fn deform_eval(&self, prim: &Primitive, e: &PrimEval) -> DeformedEval {
        let ell = prim.a3();
        let (t1, t2, b1, b2, b3) = (
            self.taper_x,
            self.taper_y,
            self.bend_amount,
            self.bend_offset,
            self.bend_extent,
        );
        let zeta = e.zeta;
        let beta = PI * b3 * (zeta + b2);
        let (sb, cb) = beta.sin_cos();
        let p = e.pos;
        let jt = Mat3::new(
            t1 * zeta + 1.0,
            0.0,
            t1 * p.x / ell - PI * b1 * b3 * sb / ell,
            0.0,
            t2 * zeta + 1.0,
            t2 * p.y / ell,
            0.0,
            0.0,
            1.0,
        );
        let dell = Vec3::new(
            -t1 * zeta * p.x / ell + PI * b1 * b3 * zeta * sb / ell,
            -t2 * zeta * p.y / ell,
            0.0,
        );
        let mut dparams = [Vec3::zeros(); MAX_PRIM_PARAMS];
        for (k, col) in dparams.iter_mut().enumerate().take(prim.n_params()) {
            *col = jt * e.dparams[k];
        }
        dparams[Primitive::A3_INDEX] += dell;
        let ddeform = [
            Vec3::new(zeta * p.x, 0.0, 0.0),
            Vec3::new(0.0, zeta * p.y, 0.0),
            Vec3::new(cb, 0.0, 0.0),
            Vec3::new(-PI * b1 * b3 * sb, 0.0, 0.0),
            Vec3::new(-PI * b1 * (zeta + b2) * sb, 0.0, 0.0),
        ];
        DeformedEval {
            pos: Vec3::new(
                (t1 * zeta + 1.0) * p.x + b1 * cb,
                (t2 * zeta + 1.0) * p.y,
                p.z,
            ),
            du: jt * e.du,
            dv: jt * e.dv,
            dparams,
            ddeform,
        }
    }
}

/// A primitive evaluation after the global deformation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeformedEval {
    /// s = T(e).
    pub pos: Vec3,
    /// ∂s/∂u.
    pub du: Vec3,
    /// ∂s/∂v.
    pub dv: Vec3,
    /// ∂s/∂q_prim (first n_params columns used).
    pub dparams: [Vec3; MAX_PRIM_PARAMS],
    /// ∂s/∂q_T in [`Deformation::PARAM_NAMES`] order.
    pub ddeform: [Vec3; 5],
}

impl DeformedEval {
    /// The undeformed evaluation seen as a deformed one (T = identity, no q_T columns used).
    pub fn identity(e: &PrimEval) -> Self {
        Self {
            pos: e.pos,
            du: e.du,
            dv: e.dv,
            dparams: e.dparams,
            ddeform: [Vec3::zeros(); 5],
        }
    }
}
