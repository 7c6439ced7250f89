//! Generalized forces and the two integrators (spec §5.5, §6).
//!
//! With each datum's match frozen, the energy is `E(q) = ½ Σ_j w_j ‖P_j (z_j − x(u_j; q))‖²`,
//! where `P_j` is the projection onto the residual direction (surface mode: the normal, so E is
//! the point-to-plane energy) or the identity (node mode). The generalized force is
//! `f_q = Σ_j w_j Λ_jᵀ P_j (z_j − x_j) = −∇E` and the Gauss–Newton normal matrix
//! `H = Σ_j w_j Λ_jᵀ P_j Λ_j`.
//!
//! * Dynamics (the paper): `D q̇ = f_q` with Jacobi-scaled damping `D = diag(H) + λ`, explicit
//!   Euler `q ← Π(q + Δt q̇)`, Δt grown ×[`DT_GROW`] on acceptance (E did not increase), ×[`DT_SHRINK`] otherwise.
//! * Levenberg–Marquardt: `(H + μ diag(H) + λ I) δ = f_q`, μ ÷[`LM_MU_DOWN`] on acceptance, ×[`LM_MU_UP`] otherwise.
//!
//! A step may be watched ([`Watch`]): one that would move a matched model point or a probe
//! farther than the radius is shortened to it (same direction) before the energy test.

use super::correspond::Match;
use crate::math::{Mat3, Vec3};
use crate::model::Model;
use crate::primitive::{Uv, UvLogs};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// Trust radius of one step: no matched model point or mesh node may move farther than this
/// (normalised units, where the data's RMS radius is 1). The fitter uses it for fits with global
/// deformations only (see `stage::StageRun::start`). The frozen-match energy is only a model of the
/// true energy while points move little compared with the shape: measured, without the bound a
/// taper step slid every datum along its tangent plane, lowered the frozen energy 3× and sent
/// the tapered fit to a 13 σ minimum.
pub const MAX_MOVE: f64 = 0.1;

/// Step attempts per iteration before the frozen problem counts as at its minimum: with
/// [`LM_MU_UP`] they span a damping range of 4¹² ≈ 1.7·10⁷ (the dynamics: Δt down by 2¹²).
pub const STEP_TRIES: usize = 12;
/// LM damping factor after a rejected step (or a failed Cholesky): large enough that a few
/// rejections reach a gradient-descent-like step.
pub const LM_MU_UP: f64 = 4.0;
/// LM damping divisor after an accepted step: lowered more slowly than it rises, so an accepted
/// step is not followed at once by a rejected one.
pub const LM_MU_DOWN: f64 = 3.0;
/// Smallest LM damping: keeps `H + μ diag(H)` away from singular where H is rank-deficient.
pub const LM_MU_MIN: f64 = 1e-12;
/// Euler time-step growth after an accepted step (the paper's adaptive Euler).
pub const DT_GROW: f64 = 1.2;
/// Euler time-step factor after a rejected step.
pub const DT_SHRINK: f64 = 0.5;
/// Largest Euler time step: with Jacobi scaling a step of 1 is the full diagonal Newton step.
pub const DT_MAX: f64 = 1.0;
/// A step clipped to the trust radius is shortened to this fraction of it, so that the
/// re-measured move lies safely within the radius.
pub const CLIP_MARGIN: f64 = 0.9;
/// Regularisation λ of the normal matrix relative to its mean diagonal: keeps fixed-direction
/// (zero-curvature) parameters from giving an infinite step.
pub const LAMBDA_REL: f64 = 1e-9;

/// Data per parallel work item; sums run over chunks in a fixed order (determinism).
const CHUNK: usize = 256;

/// A datum with its frozen match and weight.
#[derive(Debug, Clone, Copy)]
pub struct Attached {
    /// The datum (normalised units).
    pub z: Vec3,
    /// Its match.
    pub m: Match,
    /// Robust weight in [0, 1].
    pub w: f64,
}

/// Whether residuals are projected on the match direction (surface mode) or full vectors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Residual {
    /// Point-to-plane.
    Projected,
    /// Point-to-point.
    Full,
}

/// A datum's frozen material point with its trigonometry and logarithms.
type MaterialPoint = (Uv, UvLogs);

/// The data's frozen material points, computed once per step: the normal equations and every
/// trial model of a step evaluate the model at the same (u, v) (the same values as computing
/// them per evaluation).
fn material_points(data: &[Attached]) -> Vec<MaterialPoint> {
    data.iter()
        .map(|a| {
            let uv = Uv::new(a.m.u, a.m.v);
            (uv, UvLogs::of(&uv))
        })
        .collect()
}

fn residual_of(model: &Model, rot: &Mat3, a: &Attached, p: &MaterialPoint, kind: Residual) -> Vec3 {
    let x = model.position_l(rot, &p.0, &p.1);
    let r = a.z - x;
    match kind {
        Residual::Projected => a.m.dir * a.m.dir.dot(&r),
        Residual::Full => r,
    }
}

/// Frozen-correspondence energy ½ Σ w ‖P r‖².
#[cfg(test)]
pub fn energy(model: &Model, data: &[Attached], kind: Residual) -> f64 {
    energy_at(model, data, &material_points(data), kind)
}

/// [`energy`] with the data's material points given.
fn energy_at(model: &Model, data: &[Attached], points: &[MaterialPoint], kind: Residual) -> f64 {
    // Fixed-size chunks summed in order: bit-identical results whatever the thread count.
    let rot = model.pose.rotation_matrix();
    let parts: Vec<f64> = data
        .par_chunks(CHUNK)
        .zip(points.par_chunks(CHUNK))
        .map(|(c, p)| {
            c.iter()
                .zip(p)
                .map(|(a, p)| a.w * residual_of(model, &rot, a, p, kind).norm_squared())
                .sum::<f64>()
        })
        .collect();
    0.5 * parts.iter().sum::<f64>()
}

/// Normal matrix H and force f_q restricted to the `active` parameter indices, plus E.
pub fn normal_equations(
    model: &Model,
    data: &[Attached],
    active: &[usize],
    kind: Residual,
) -> (DMatrix<f64>, DVector<f64>, f64) {
    normal_equations_at(model, data, &material_points(data), active, kind)
}

/// [`normal_equations`] with the data's material points given.
fn normal_equations_at(
    model: &Model,
    data: &[Attached],
    points: &[MaterialPoint],
    active: &[usize],
    kind: Residual,
) -> (DMatrix<f64>, DVector<f64>, f64) {
    let m = active.len();
    let parts: Vec<_> = data
        .par_chunks(CHUNK)
        .zip(points.par_chunks(CHUNK))
        .map(|(chunk, points)| {
            // Lower triangle of H, row-major; the same sums in the same order as a per-entry
            // accumulation, with each datum's projected Jacobian row computed once.
            let mut h = vec![0.0; m * m];
            let mut g = vec![0.0; m];
            let mut e = 0.0;
            let mut jac = Vec::new();
            let mut rows = vec![Vec3::zeros(); m];
            let mut jn = vec![0.0; m];
            for (a, p) in chunk.iter().zip(points) {
                let pe = model.eval_l(&p.0, &p.1, &mut jac);
                let r = a.z - pe.x;
                for (row, &i) in rows.iter_mut().zip(active) {
                    *row = jac[i];
                }
                match kind {
                    Residual::Projected => {
                        let n = a.m.dir;
                        let rn = n.dot(&r);
                        e += 0.5 * a.w * rn * rn;
                        for (j, row) in jn.iter_mut().zip(&rows) {
                            *j = n.dot(row);
                        }
                        for k in 0..m {
                            let wk = a.w * jn[k];
                            g[k] += wk * rn;
                            for (hkl, jl) in h[k * m..=k * m + k].iter_mut().zip(&jn) {
                                *hkl += wk * jl;
                            }
                        }
                    }
                    Residual::Full => {
                        e += 0.5 * a.w * r.norm_squared();
                        for k in 0..m {
                            g[k] += a.w * rows[k].dot(&r);
                            for (hkl, rl) in h[k * m..=k * m + k].iter_mut().zip(&rows) {
                                *hkl += a.w * rows[k].dot(rl);
                            }
                        }
                    }
                }
            }
            (h, g, e)
        })
        .collect();
    let mut h = DMatrix::<f64>::zeros(m, m);
    let mut g = DVector::<f64>::zeros(m);
    let mut e = 0.0;
    for (ph, pg, pe) in parts {
        for k in 0..m {
            for l in 0..=k {
                h[(k, l)] += ph[k * m + l];
            }
            g[k] += pg[k];
        }
        e += pe;
    }
    for k in 0..m {
        for l in 0..k {
            h[(l, k)] = h[(k, l)];
        }
    }
    (h, g, e)
}

/// State carried between steps of one solver.
#[derive(Debug, Clone, Copy)]
pub struct StepState {
    /// Euler time step (dynamics) — dimensionless with Jacobi scaling.
    pub dt: f64,
    /// LM damping.
    pub mu: f64,
}

impl StepState {
    /// Initial step state.
    pub const INITIAL: Self = Self { dt: 0.5, mu: 1e-3 };
}

/// Result of one step attempt.
pub struct StepOutcome {
    /// Energy before the step (frozen matches); read by the solver's tests.
    #[cfg_attr(not(test), allow(dead_code))]
    pub e_before: f64,
    /// Energy after (equal to before if no step was accepted).
    pub e_after: f64,
    /// Whether a step was accepted.
    pub accepted: bool,
    /// How far the accepted step moved the farthest watched point ([`max_move`]); 0 when no
    /// step was accepted or the step was not watched.
    pub moved: f64,
}

/// What a step watches: the matched points and `probes` (the node mesh's (u, v)) may move at most
/// `radius` ([`MAX_MOVE`] for a trust region; ∞ only measures the motion, e.g. for a rest test).
#[derive(Debug, Clone, Copy)]
pub struct Watch<'a> {
    /// Largest allowed move (normalised units).
    pub radius: f64,
    /// Material points watched besides the matches.
    pub probes: &'a [Uv],
}

/// One accepted (or failed) step of the chosen solver; `project` enforces the constraints.
/// With `watch`, the step's motion is measured and longer steps are clipped to its radius;
/// without, nothing is measured (an unwatched step costs no extra surface evaluations).
#[allow(clippy::too_many_arguments)]
pub fn step(
    model: &mut Model,
    data: &[Attached],
    watch: Option<Watch>,
    active: &[usize],
    kind: Residual,
    lm: bool,
    st: &mut StepState,
    project: &dyn Fn(&mut Model),
) -> StepOutcome {
    let points = material_points(data);
    let (h, g, e0) = normal_equations_at(model, data, &points, active, kind);
    let m = active.len();
    let trace = (0..m).map(|k| h[(k, k)]).sum::<f64>();
    let lambda = LAMBDA_REL * trace / m.max(1) as f64 + 1e-300;
    let q0 = model.params();
    for _ in 0..STEP_TRIES {
        let delta = if lm {
            let mut a = h.clone();
            for k in 0..m {
                a[(k, k)] += st.mu * h[(k, k)] + lambda;
            }
            match a.cholesky() {
                Some(c) => c.solve(&g),
                None => {
                    st.mu *= LM_MU_UP;
                    continue;
                }
            }
        } else {
            DVector::from_fn(m, |k, _| st.dt * g[k] / (h[(k, k)] + lambda))
        };
        let mut trial = trial_model(model, &q0, active, &delta, 1.0, project);
        let mut moved = 0.0;
        if let Some(w) = watch {
            moved = max_move(model, &trial, data, w.probes);
            if moved > w.radius {
                // Clip the step to the trust radius (same direction, no change of damping).
                let scale = CLIP_MARGIN * w.radius / moved;
                trial = trial_model(model, &q0, active, &delta, scale, project);
                moved = max_move(model, &trial, data, w.probes);
            }
        }
        let within = watch.is_none_or(|w| moved <= w.radius);
        let e1 = energy_at(&trial, data, &points, kind);
        if e1.is_finite() && e1 <= e0 && within {
            *model = trial;
            if lm {
                st.mu = (st.mu / LM_MU_DOWN).max(LM_MU_MIN);
            } else {
                st.dt = (st.dt * DT_GROW).min(DT_MAX);
            }
            return StepOutcome {
                e_before: e0,
                e_after: e1,
                accepted: true,
                moved,
            };
        }
        if lm {
            st.mu *= LM_MU_UP;
        } else {
            st.dt *= DT_SHRINK;
        }
    }
    // No decrease even with heavy damping: the frozen problem is at its minimum. Start the next
    // iteration (new matches) from the initial damping, not from the exhausted one.
    *st = StepState::INITIAL;
    StepOutcome {
        e_before: e0,
        e_after: e0,
        accepted: false,
        moved: 0.0,
    }
}

/// `model` with the parameters `q0 + scale·δ` on the `active` indices, projected.
fn trial_model(
    model: &Model,
    q0: &[f64],
    active: &[usize],
    delta: &DVector<f64>,
    scale: f64,
    project: &dyn Fn(&mut Model),
) -> Model {
    let mut q = q0.to_vec();
    for (k, &i) in active.iter().enumerate() {
        q[i] += scale * delta[k];
    }
    let mut trial = model.clone();
    trial.set_params(&q);
    project(&mut trial);
    trial
}

/// The largest distance a matched model point or a probe point moves from `a` to `b`. The probes
/// matter where no datum is matched: a component's sizes where the blend gives it little weight
/// move no matched point, and unwatched they drifted to the size bound (measured with the trust
/// radius on for every model, on a partial scan of a chain: a1 = 10 RMS radii, a spike the
/// final stage could not undo; the fitter now keeps the radius for `--deform` fits only).
pub fn max_move(a: &Model, b: &Model, data: &[Attached], probes: &[Uv]) -> f64 {
    let shift = |uv: &Uv| (a.position(uv) - b.position(uv)).norm();
    let matched = data
        .par_chunks(CHUNK)
        .map(|c| {
            c.iter()
                .map(|d| shift(&Uv::new(d.m.u, d.m.v)))
                .fold(0.0, f64::max)
        })
        .reduce(|| 0.0, f64::max);
    probes.iter().map(shift).fold(matched, f64::max)
}

/// Inverse of H on its range (SVD pseudo-inverse; the quaternion gauge direction is excluded).
pub fn pseudo_inverse(h: &DMatrix<f64>) -> DMatrix<f64> {
    let svd = h.clone().svd(true, true);
    let smax = svd.singular_values.max();
    svd.pseudo_inverse(1e-10 * smax.max(1e-300))
        .unwrap_or_else(|_| DMatrix::zeros(h.nrows(), h.ncols()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::correspond::correspond;
    use crate::fit::options::Correspondence;
    use crate::mesh::NodeGrid;
    use crate::synth::sample_surface;
    use crate::tests::fd::{random_model, rng};

    /// Data from a perturbed copy of `m`, matched to `m` by closest point.
    fn attached(m: &Model, seed: u64) -> Vec<Attached> {
        let mut truth = m.clone();
        let mut q = truth.params();
        for (k, x) in q.iter_mut().enumerate() {
            *x *= 1.0 + 0.05 * ((seed as f64 + k as f64) * 1.7).sin();
        }
        truth.set_params(&q);
        truth.project(1e-3, 1e3);
        let pts: Vec<Vec3> = sample_surface(&truth, 300, 0.0, seed)
            .unwrap()
            .into_iter()
            .map(|s| s.point)
            .collect();
        let mut matches = Vec::new();
        let grid = NodeGrid::new(17, 17, m.genus).unwrap();
        correspond(
            m,
            grid,
            &pts,
            Correspondence::Surface,
            &mut matches,
            true,
            None,
        );
        pts.iter()
            .zip(matches)
            .map(|(z, mm)| Attached {
                z: *z,
                m: mm.unwrap(),
                w: 1.0,
            })
            .collect()
    }

    #[test]
    fn a_small_dynamics_step_lowers_the_energy_and_keeps_the_constraints() {
        let mut r = rng(31);
        for trial in 0..40 {
            let mut m = random_model(&mut r, trial, trial % 3 == 0);
            m.displacements = None;
            if m.genus == crate::model::Genus::One {
                continue; // a single supertoroid; blends are covered by kinds 2 and 3
            }
            let project = |x: &mut Model| {
                x.project(1e-3, 1e3);
                crate::fit::genus::apply_fixed(x); // the genus constraints, as the fitter does
            };
            project(&mut m);
            let data = attached(&m, trial as u64);
            let active: Vec<usize> = (0..m.params().len()).collect();
            for lm in [false, true] {
                let mut mm = m.clone();
                let mut st = StepState { dt: 1e-3, mu: 1e-3 };
                let out = step(
                    &mut mm,
                    &data,
                    Some(Watch {
                        radius: MAX_MOVE,
                        probes: &[],
                    }),
                    &active,
                    Residual::Projected,
                    lm,
                    &mut st,
                    &project,
                );
                // f_q = −∇E: a small step along it must be accepted and strictly lower E.
                assert!(out.accepted, "trial {trial} lm {lm}: no descent");
                assert!(
                    out.e_after < out.e_before,
                    "trial {trial} lm {lm}: {} >= {}",
                    out.e_after,
                    out.e_before
                );
                assert!(
                    mm.check().is_ok(),
                    "constraints after a step: {:?}",
                    mm.check()
                );
                // The energy the step reports is the frozen-match energy at the new state.
                assert!(
                    (energy(&mm, &data, Residual::Projected) - out.e_after).abs()
                        <= 1e-12 * (1.0 + out.e_after)
                );
            }
        }
    }
}
