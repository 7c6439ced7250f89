//! The blended deformable model `x(u, v) = c + R(θ)·(s(u, v) + d(u, v))` (paper eq. 1–9) and its
//! named parameter vector q with the full point Jacobian `Λ = ∂x/∂q = [I, B, R J_s, R S]`
//! (spec §5.4), where d are the optional local displacements ([`Displacements`], spec §5.3) and
//! `B = −R [p]× G` is taken at the body point `p = s + d`.
//!
//! # Parameter layout (normative; spec §0)
//!
//! | block | names | size |
//! |---|---|---|
//! | translation | `center.x`, `center.y`, `center.z` | 3 |
//! | rotation | `rotation.w`, `rotation.x`, `rotation.y`, `rotation.z` | 4 |
//! | component 1 | `s1.a1 s1.a2 s1.a3 [s1.a4 s1.a5] s1.eps1 s1.eps2` | 5 or 7 |
//! | component 2 (blends) | `s2.…` | 5 or 7 |
//! | blending (blends) | `blend.c0 … blend.cL`, `blend.knot2 … blend.knot{L−1}` | 2L − 1 |
//! | deformation (if any) | `deform.taper_x taper_y bend_amount bend_offset bend_extent` | 5 |
//! | displacements (if any) | `d.0.x d.0.y d.0.z d.1.x …` (node ids of the displacement grid) | 3·nodes |

use crate::blend::{AlphaError, BlendError, Shape};
use crate::deform::Deformation;
use crate::displacement::{DisplacementError, Displacements};
use crate::math::spow::ln_abs;
use crate::math::{Angle, Vec3};
pub use crate::mesh::Genus;
use crate::mesh::{NodeGrid, TriMesh};
use crate::pose::Pose;
use crate::primitive::{Primitive, Uv, UvLogs};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// Lower bound of a squareness exponent kept by the fitter's projection (spec §1.4.5).
pub const EPS_MIN: f64 = 0.1;
/// Upper bound of a squareness exponent kept by the fitter's projection.
pub const EPS_MAX: f64 = 2.0;

/// An invalid model: which field, its value, and the rule it breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A parameter outside its domain.
    #[error("{field} = {value}: {why}")]
    Param {
        /// Dotted field name, e.g. `s1.eps1`.
        field: String,
        /// The offending value.
        value: f64,
        /// The rule.
        why: &'static str,
    },
    /// The blending function is invalid.
    #[error("blend.{0}")]
    Blend(#[from] BlendError),
    /// An invalid transition blending function.
    #[error("blend: {0}")]
    Transition(#[from] crate::blend::TransitionError),
    /// Components or genus do not fit together.
    #[error("{0}")]
    Structure(String),
    /// The local displacements are invalid.
    #[error("{0}")]
    Displacements(#[from] DisplacementError),
}

/// A blended deformable model: pose ∘ deformation ∘ shape, with its genus.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Model {
    /// Translation and rotation.
    pub pose: Pose,
    /// Reference shape (one primitive or a blend of two).
    pub shape: Shape,
    /// Optional global deformation (tapering, bending), applied to each component before blending.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deformation: Option<Deformation>,
    /// Genus of the surface (decides how the node mesh is folded).
    pub genus: Genus,
    /// Optional local displacements d at the nodes of a folded grid of this genus (body frame):
    /// `p = s + d` (paper eq. 2). `None` means d ≡ 0 and no parameters.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub displacements: Option<Displacements>,
}

/// Offsets of each block in the parameter vector q.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamLayout {
    /// Translation (3).
    pub center: Range<usize>,
    /// Quaternion (4).
    pub rotation: Range<usize>,
    /// Component 1.
    pub s1: Range<usize>,
    /// Component 2 (blends only).
    pub s2: Option<Range<usize>>,
    /// Blending parameters (blends only): L + 1 controls then L − 2 knots.
    pub blend: Option<Range<usize>>,
    /// Deformation (if enabled).
    pub deform: Option<Range<usize>>,
    /// Local displacements (if any): 3 per node, `3·id + c` within the block, last in q.
    pub displacements: Option<Range<usize>>,
    /// Total size.
    pub len: usize,
}

/// World position and tangents of one model point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointEval {
    /// x = c + R (s + d).
    pub x: Vec3,
    /// ∂x/∂u = R (s_u + d_u).
    pub xu: Vec3,
    /// ∂x/∂v = R (s_v + d_v).
    pub xv: Vec3,
    /// Body-frame point p = s + d.
    pub body: Vec3,
}

impl Model {
    /// A model of one primitive at the identity pose.
    pub fn single(p: Primitive) -> Self {
        let genus = match p {
            Primitive::Supertoroid(_) => Genus::One,
            Primitive::Superellipsoid(_) => Genus::Zero,
        };
        Self {
            pose: Pose::IDENTITY,
            shape: Shape::Single { s1: p },
            deformation: None,
            genus,
            displacements: None,
        }
    }

    /// Validates every parameter and the structure; the error names the field. Displacements, if
    /// any, must live on a grid of the model's genus, have one finite vector per node
    /// (`displacements.d…`).
    pub fn check(&self) -> Result<(), ModelError> {
        let bad = |field: String, value, why| Err(ModelError::Param { field, value, why });
        for (i, c) in self.pose.center.iter().enumerate() {
            if !c.is_finite() {
                return bad(format!("pose.center[{i}]"), *c, "must be finite");
            }
        }
        let qn: f64 = self.pose.rotation.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !qn.is_finite() || (qn - 1.0).abs() > 1e-6 {
            return bad(
                "pose.rotation".into(),
                qn,
                "must be a unit quaternion (w, x, y, z)",
            );
        }
        let check_prim = |name: &str, p: &Primitive| {
            p.check().map_err(|(f, value, why)| ModelError::Param {
                field: format!("shape.{name}.{}", serde_name(f)),
                value,
                why,
            })
        };
        if let Some(d) = &self.deformation {
            d.check().map_err(|(f, value, why)| ModelError::Param {
                field: format!("deformation.{f}"),
                value,
                why,
            })?;
        }
        self.check_displacements()?;
        match &self.shape {
            Shape::Single { s1 } => {
                check_prim("s1", s1)?;
                let want = Model::single(*s1).genus;
                if self.genus != want {
                    return Err(ModelError::Structure(format!(
                        "genus: a single {} has genus {}",
                        prim_kind(s1),
                        u8::from(want)
                    )));
                }
            }
            Shape::Blend { s1, s2, alpha } => {
                check_prim("s1", s1)?;
                check_prim("s2", s2)?;
                match alpha.check() {
                    Err(AlphaError::Spline(e)) => return Err(e.into()),
                    Err(AlphaError::Transition(e)) => return Err(e.into()),
                    Ok(()) => {}
                }
                self.check_blend_genus(s1, s2, alpha)?;
            }
        }
        Ok(())
    }

    fn check_displacements(&self) -> Result<(), ModelError> {
        let Some(d) = &self.displacements else {
            return Ok(());
        };
        let g = d.grid().genus();
        if g != self.genus {
            return Err(ModelError::Structure(format!(
                "displacements.d: {} vectors fit a grid of genus {}, but the model has genus {}",
                d.values().len(),
                u8::from(g),
                u8::from(self.genus)
            )));
        }
        Ok(d.check()?)
    }

    fn check_blend_genus(
        &self,
        s1: &Primitive,
        s2: &Primitive,
        alpha: &crate::blend::BlendFunction,
    ) -> Result<(), ModelError> {
        let structure = |m: &str| Err(ModelError::Structure(m.to_string()));
        if matches!(s2, Primitive::Supertoroid(_)) {
            return structure("shape.s2: a supertoroid must be the first component (s1)");
        }
        let torus = match s1 {
            Primitive::Supertoroid(t) => t,
            Primitive::Superellipsoid(_) if self.genus == Genus::One => {
                return structure("genus: 1 needs a supertoroid as s1");
            }
            Primitive::Superellipsoid(_) => return Ok(()),
        };
        let Some(alpha) = alpha.as_spline() else {
            return structure(
                "shape.alpha: a transition blending function is for se+se blends; a supertoroid (se+st) needs the spline",
            );
        };
        let c = alpha.controls();
        match self.genus {
            Genus::Zero if torus.a4 != 1.0 || torus.a5 != 1.0 => structure(
                "shape.s1: genus 0 keeps the supertoroid's hole closed (hole_x = hole_y = 1)",
            ),
            Genus::One if c[0] != 1.0 || c[c.len() - 1] != 1.0 => {
                structure("blend.controls: genus 1 needs the first and last control value = 1")
            }
            _ => Ok(()),
        }
    }

    /// The parameter layout of this model.
    pub fn layout(&self) -> ParamLayout {
        let mut at = 7;
        let mut take = |n: usize| {
            let r = at..at + n;
            at += n;
            r
        };
        let (s1, s2, blend) = match &self.shape {
            Shape::Single { s1 } => (take(s1.n_params()), None, None),
            Shape::Blend { s1, s2, alpha } => (
                take(s1.n_params()),
                Some(take(s2.n_params())),
                Some(take(alpha.n_params())),
            ),
        };
        let deform = self.deformation.map(|_| take(5));
        let displacements = self.displacements.as_ref().map(|d| take(d.n_params()));
        ParamLayout {
            center: 0..3,
            rotation: 3..7,
            s1,
            s2,
            blend,
            deform,
            displacements,
            len: at,
        }
    }

    /// Parameter names in layout order (see the module table).
    pub fn param_names(&self) -> Vec<String> {
        let mut names: Vec<String> = ["center.x", "center.y", "center.z"]
            .into_iter()
            .chain(["rotation.w", "rotation.x", "rotation.y", "rotation.z"])
            .map(String::from)
            .collect();
        let prim = |tag: &'static str, p: &Primitive| {
            p.param_names().iter().map(move |n| format!("{tag}.{n}"))
        };
        match &self.shape {
            Shape::Single { s1 } => names.extend(prim("s1", s1)),
            Shape::Blend { s1, s2, alpha } => {
                names.extend(prim("s1", s1));
                names.extend(prim("s2", s2));
                names.extend(
                    alpha
                        .param_names()
                        .into_iter()
                        .map(|n| format!("blend.{n}")),
                );
            }
        }
        if self.deformation.is_some() {
            names.extend(
                Deformation::PARAM_NAMES
                    .iter()
                    .map(|n| format!("deform.{n}")),
            );
        }
        if let Some(d) = &self.displacements {
            names.extend(d.param_names());
        }
        names
    }

    /// The parameter vector q in layout order.
    pub fn params(&self) -> Vec<f64> {
        let mut q: Vec<f64> = self.pose.center.to_vec();
        q.extend_from_slice(&self.pose.rotation);
        match &self.shape {
            Shape::Single { s1 } => q.extend(s1.params()),
            Shape::Blend { s1, s2, alpha } => {
                q.extend(s1.params());
                q.extend(s2.params());
                q.extend(alpha.params());
            }
        }
        if let Some(d) = &self.deformation {
            q.extend(d.to_array());
        }
        if let Some(d) = &self.displacements {
            q.extend(d.params());
        }
        q
    }

    /// Sets q (layout order) without projecting; call [`Self::project`] afterwards.
    pub fn set_params(&mut self, q: &[f64]) {
        let lay = self.layout();
        assert_eq!(q.len(), lay.len, "parameter vector length");
        self.pose.center.copy_from_slice(&q[lay.center.clone()]);
        self.pose.rotation.copy_from_slice(&q[lay.rotation.clone()]);
        match &mut self.shape {
            Shape::Single { s1 } => s1.set_params(&q[lay.s1.clone()]),
            Shape::Blend { s1, s2, alpha } => {
                s1.set_params(&q[lay.s1.clone()]);
                s2.set_params(&q[lay.s2.clone().expect("blend layout")]);
                alpha.set_params(&q[lay.blend.clone().expect("blend layout")]);
            }
        }
        if let (Some(d), Some(r)) = (&mut self.deformation, lay.deform) {
            *d = Deformation::from_slice(&q[r]);
        }
        if let (Some(d), Some(r)) = (&mut self.displacements, lay.displacements) {
            d.set_params(&q[r]);
        }
    }

    /// Projects onto the parameter constraints (spec §6.5): unit quaternion, sizes in
    /// `[a_min, a_max]`, hole sizes ≥ 1, ε ∈ [EPS_MIN, EPS_MAX], blending and deformation
    /// constraints; non-finite displacement components become 0.
    pub fn project(&mut self, a_min: f64, a_max: f64) {
        self.pose.normalize();
        for c in &mut self.pose.center {
            if !c.is_finite() {
                *c = 0.0;
            }
        }
        let fix = |p: &mut Primitive| {
            let names = p.param_names();
            let mut q = p.params();
            for (x, n) in q.iter_mut().zip(names) {
                let (lo, hi) = match *n {
                    "a4" | "a5" => (1.0, f64::INFINITY),
                    "eps1" | "eps2" => (EPS_MIN, EPS_MAX),
                    _ => (a_min, a_max),
                };
                *x = if x.is_nan() {
                    lo.max(a_min)
                } else {
                    x.clamp(lo, hi)
                };
            }
            p.set_params(&q);
        };
        match &mut self.shape {
            Shape::Single { s1 } => fix(s1),
            Shape::Blend { s1, s2, alpha } => {
                fix(s1);
                fix(s2);
                alpha.project();
            }
        }
        if let Some(d) = &mut self.deformation {
            d.project();
        }
        if let Some(d) = &mut self.displacements {
            d.project();
        }
    }

    /// World position `x(u, v) = c + R (s + d)` only.
    pub fn position(&self, uv: &Uv) -> Vec3 {
        self.pose.apply(&self.body_position(uv))
    }

    /// [`Self::position`] with `r` = [`Pose::rotation_matrix`] given (computed once for many points).
    pub fn position_in(&self, r: &crate::math::Mat3, uv: &Uv) -> Vec3 {
        self.pose.c() + r * self.body_position(uv)
    }

    /// [`Self::position_in`] with the logarithms of `uv` given ([`UvLogs`], computed once for the
    /// trial models of a step).
    pub fn position_l(&self, r: &crate::math::Mat3, uv: &Uv, logs: &UvLogs) -> Vec3 {
        self.pose.c() + r * self.body_position_l(uv, logs)
    }

    /// Body-frame position `p(u, v) = s(u, v) + d(u, v)`.
    pub fn body_position(&self, uv: &Uv) -> Vec3 {
        self.body_position_l(uv, &UvLogs::of(uv))
    }

    fn body_position_l(&self, uv: &Uv, logs: &UvLogs) -> Vec3 {
        let s = self.shape.position_l(uv, logs, self.deformation.as_ref());
        match &self.displacements {
            Some(d) => s + d.value(uv),
            None => s,
        }
    }

    /// Position and tangents `x_u = R (s_u + d_u)`, `x_v = R (s_v + d_v)` without the Jacobian.
    pub fn tangents(&self, uv: &Uv) -> PointEval {
        self.tangents_in(&self.pose.rotation_matrix(), uv)
    }

    /// [`Self::tangents`] with `r` = [`Pose::rotation_matrix`] given (computed once for many points).
    #[inline]
    pub fn tangents_in(&self, r: &crate::math::Mat3, uv: &Uv) -> PointEval {
        let mut s = self.shape.tangents(uv, self.deformation.as_ref());
        if let Some(d) = &self.displacements {
            let e = d.eval(uv);
            (s.pos, s.du, s.dv) = (s.pos + e.d, s.du + e.du, s.dv + e.dv);
        }
        self.world(r, &s)
    }

    fn world(&self, r: &crate::math::Mat3, s: &crate::blend::ShapeEval) -> PointEval {
        PointEval {
            x: self.pose.c() + r * s.pos,
            xu: r * s.du,
            xv: r * s.dv,
            body: s.pos,
        }
    }

    /// Position, tangents and the full Jacobian Λ (columns in layout order, written to `jac`):
    /// `[I₃, B(p), R J_s, R S]` with `p = s + d` and the displacement block `R·N_k(u)` at the (up
    /// to 4) nodes of the cell containing (u, v), zero elsewhere.
    pub fn eval(&self, uv: &Uv, jac: &mut Vec<Vec3>) -> PointEval {
        self.eval_l(uv, &UvLogs::of(uv), jac)
    }

    /// [`Self::eval`] with the logarithms of `uv` given.
    pub fn eval_l(&self, uv: &Uv, logs: &UvLogs, jac: &mut Vec<Vec3>) -> PointEval {
        jac.clear();
        jac.extend([Vec3::x(), Vec3::y(), Vec3::z()]);
        jac.extend([Vec3::zeros(); 4]);
        let mut s = self.shape.eval_l(uv, logs, self.deformation.as_ref(), jac);
        let r = self.pose.rotation_matrix();
        for col in jac.iter_mut().skip(7) {
            *col = r * *col;
        }
        if let Some(d) = &self.displacements {
            let e = d.eval(uv);
            (s.pos, s.du, s.dv) = (s.pos + e.d, s.du + e.du, s.dv + e.dv);
            let start = jac.len();
            jac.resize(start + d.n_params(), Vec3::zeros());
            let w = e.weights;
            for c in 0..4 {
                for k in 0..3 {
                    jac[start + 3 * w.nodes[c] + k] += r.column(k) * w.n[c];
                }
            }
        }
        let b = self.pose.b_matrix(&r, &self.pose.g_matrix(), &s.pos);
        for k in 0..4 {
            jac[3 + k] = b.column(k).into();
        }
        self.world(&r, &s)
    }

    /// A characteristic size: the largest semi-axis of the components (body units).
    pub fn size(&self) -> f64 {
        let m = |p: &Primitive| {
            let q = p.params();
            q[0].max(q[1]).max(q[2])
        };
        match &self.shape {
            Shape::Single { s1 } => m(s1),
            Shape::Blend { s1, s2, .. } => m(s1).max(m(s2)),
        }
    }
}

/// Placing a model on a node grid. These [`NodeGrid`] methods live here, beside the model they
/// evaluate, so that `mesh` (the grid and its folding, which `Displacements` are stored on) stays
/// below `model`.
impl NodeGrid {
    /// World positions of every node of `model` (the same values as `model.position` at each
    /// node's [`Self::node_uv`]). The trigonometry and logarithms of the N_u row and N_v column
    /// angles, and the rotation matrix, are computed once, not once per node.
    pub fn node_positions(&self, model: &Model) -> Vec<Vec3> {
        let angle_logs = |a: Angle| (a, ln_abs(a.cos), ln_abs(a.sin));
        let rows: Vec<_> = (0..self.nu()).map(|i| angle_logs(self.u(i))).collect();
        let cols: Vec<_> = (0..self.nv()).map(|j| angle_logs(self.v(j))).collect();
        let rot = model.pose.rotation_matrix();
        (0..self.n_nodes())
            .map(|id| {
                let (i, j) = self.representative(id);
                let ((u, cu, su), (v, cv, sv)) = (rows[i], cols[j]);
                let logs = UvLogs { cu, su, cv, sv };
                model.position_l(&rot, &Uv { u, v }, &logs)
            })
            .collect()
    }

    /// The closed triangle mesh of `model` with area-weighted vertex normals.
    pub fn to_trimesh(&self, model: &Model) -> TriMesh {
        self.trimesh_at(self.node_positions(model))
    }
}

/// The model-file name of a primitive parameter (`a4` is written `hole_x`, `a5` `hole_y`).
pub fn serde_name(f: &str) -> &str {
    match f {
        "a4" => "hole_x",
        "a5" => "hole_y",
        other => other,
    }
}

fn prim_kind(p: &Primitive) -> &'static str {
    match p {
        Primitive::Superellipsoid(_) => "superellipsoid",
        Primitive::Supertoroid(_) => "supertoroid",
    }
}
