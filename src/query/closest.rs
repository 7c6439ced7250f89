//! Closest points on a model's surface: damped Gauss–Newton on (u, v) with the pole/seam chart
//! rules of spec §7.3, and the seed ladders next to the singular lines that make a report's
//! distances exact ([`refine_with_ladder`]).

use crate::math::angle::wrap_pi;
use crate::math::{Mat3, Vec3};
use crate::mesh::NodeGrid;
use crate::model::{Genus, Model, PointEval};
use crate::primitive::Uv;
use crate::query::nearest::PointIndex;
use rayon::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

/// Where a datum attaches: material point and the unit direction its residual is measured along.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Match {
    /// Material coordinate u.
    pub u: f64,
    /// Material coordinate v.
    pub v: f64,
    /// Distance from the datum to the model point (≥ 0).
    pub dist: f64,
    /// Unit direction of the residual (surface normal or datum − model point).
    pub dir: Vec3,
}

/// Applies the chart rules: through a pole (genus 0) or periodic in u (genus 1); v wrapped.
pub fn chart(genus: Genus, mut u: f64, mut v: f64) -> (f64, f64) {
    match genus {
        Genus::Zero => {
            if u > FRAC_PI_2 {
                u = PI - u;
                v += PI;
            } else if u < -FRAC_PI_2 {
                u = -PI - u;
                v += PI;
            }
            u = u.clamp(-FRAC_PI_2, FRAC_PI_2);
        }
        Genus::One => {
            while u > FRAC_PI_2 {
                u -= PI;
            }
            while u <= -FRAC_PI_2 {
                u += PI;
            }
        }
    }
    (u, wrap_pi(v))
}

/// Offset of a seed whose tangent vanishes. On a coordinate line θ ∈ (π/2)ℤ (every node row
/// u = 0, v = 0, ±π/2, π) the factor `|sin θ|^(ε−1)` or `|cos θ|^(ε−1)` of a superquadric's
/// tangent is 0 when ε > 1, and Gauss–Newton cannot leave the line. Measured: a bent rod's fit
/// (ε1 = 1.005) kept 156 of 2000 data stuck on the equator at 5–20 σ. Only a vanishing tangent
/// is moved: for ε < 1 the tangent is large but finite there, and an offset would jump along
/// the surface (ε1 = 0.1: u = 1e−3 is already half-way up a cylinder's wall). Applied to models
/// with a global deformation only: on the undeformed default models the move changed which
/// local minimum some fits settle in (the full-surface bullet blend recovery then ended above
/// 1.2 σ), so it stays off there until the chart itself is fixed.
///
/// What that costs, measured: any exponent just above 1 stops the solves from such nodes. A
/// full-surface pinched sphere refitted from its true model (ε = 1.0001–1.01 after the refit)
/// had 527 of 2000 data stuck, a fitting RMS of 11 σ against 2.7 σ to the exact closest points;
/// a one-view torus's `se+st` fit (ε = 1.0015, 1.002) 259 of 2000, 5.1 σ against 1.1 σ. The
/// report's distances are exact ([`refine_with_ladder`]), so only the fit's forces suffer. With
/// the move on every model the outcomes were mixed: YCB Chamfer and the one-view bullet and
/// light bulb grids unchanged; full-surface pinched spheres 4 → 5 of 6; `auto` on one-view
/// boxes 6 → 5 of 6 and on one-view tori 4 → 5, asymmetric tori 5 → 4 of 6; `se+se` on the 23
/// real scans RMS 0.97 → 1.00 % of the diagonal on average and 16 % slower; and two genus
/// tests failed (a one-view box became a torus; a ring's fit given a sphere's data kept its
/// hole), their rules having been measured with the stuck matches.
pub const SEED_NUDGE: f64 = 1e-6;

/// Initial damping of the closest-point Gauss–Newton.
const MU_START: f64 = 1e-3;

/// Gauss–Newton stops, without evaluating it, when a step taken at no more than the initial
/// damping is below this `|Δu| + |Δv|` (radians): the point would move by ~1e−9 model sizes.
/// (A heavily damped step is small because of the damping, not convergence: it is tried.)
pub const STEP_TOL: f64 = 1e-9;

/// Closest point on the model to `z` by damped Gauss–Newton from (u0, v0) (moved off a line
/// where a tangent vanishes first, see [`SEED_NUDGE`]).
pub fn closest_point(model: &Model, z: &Vec3, u0: f64, v0: f64) -> Match {
    closest_point_with(model, z, u0, v0, Solve::Fitting)
}

/// How far [`closest_point_with`] solves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solve {
    /// While fitting: at most 12 iterations; stop when a step moves (u, v) by less than
    /// [`STEP_TOL`] (or an accepted one by 1e−10).
    Fitting,
    /// For a report's distances: at most [`LADDER_ITERATIONS`]; stop when a step moves the
    /// model point by less than 1e−12 of the datum's distance from the origin (plus 1); each
    /// direction damped on its own scale; a failed step followed by single-direction steps and
    /// a pattern search on the logarithm of the offset from the singular line. Next to a
    /// singular line a tiny step in (u, v) still moves the point (a flat top of ε1 = 0.1 is
    /// within 1e−13 rad of its pole), so the fitting rules stop there too early.
    Exact,
}

/// [`closest_point`] solved as `solve` says.
pub fn closest_point_with(model: &Model, z: &Vec3, u0: f64, v0: f64, solve: Solve) -> Match {
    let rot = model.pose.rotation_matrix();
    closest_point_seeded(model, &rot, z, (u0, v0), None, solve)
}

/// [`closest_point_with`] with `rot` = [`crate::pose::Pose::rotation_matrix`] given and,
/// optionally, `seed_eval` = `model.tangents_in(rot, &Uv::new(u0, v0))` already computed (a node
/// seed shared by many data): the same result, bit for bit, with one surface evaluation fewer.
pub fn closest_point_seeded(
    model: &Model,
    rot: &Mat3,
    z: &Vec3,
    uv0: (f64, f64),
    seed_eval: Option<PointEval>,
    solve: Solve,
) -> Match {
    // One compiled solve per mode: the fitting solve, on every datum every iteration, carries
    // none of the exact solve's branches and state.
    match solve {
        Solve::Fitting => solve_from::<false>(model, rot, z, uv0, seed_eval),
        Solve::Exact => solve_from::<true>(model, rot, z, uv0, seed_eval),
    }
}

/// [`closest_point_seeded`] for `EXACT` = (`solve` == [`Solve::Exact`]).
#[inline]
fn solve_from<const EXACT: bool>(
    model: &Model,
    rot: &Mat3,
    z: &Vec3,
    (u0, v0): (f64, f64),
    seed_eval: Option<PointEval>,
) -> Match {
    let exact = EXACT;
    let iterations = if exact {
        LADDER_ITERATIONS
    } else {
        CP_ITERATIONS
    };
    let point_tol = 1e-12 * (1.0 + z.norm());
    let (mut u, mut v) = (u0, v0);
    let rot = *rot;
    let mut start = seed_eval;
    // At a pole of the sphere chart every v gives the same point; the chart rules handle it.
    let pole = model.genus == Genus::Zero && FRAC_PI_2 - u.abs() < 1e-9;
    if !pole && model.deformation.is_some() {
        let e0 = start.unwrap_or_else(|| model.tangents_in(&rot, &Uv::new(u, v)));
        let tiny = 1e-12 * (e0.xu.norm() + e0.xv.norm() + e0.x.norm() + 1e-300);
        let off = |t: &Vec3| if t.norm() <= tiny { SEED_NUDGE } else { 0.0 };
        let (nu, nv) = chart(model.genus, u + off(&e0.xu), v + off(&e0.xv));
        // Not moved (the usual case): the seed's evaluation is the start's, bit for bit.
        let same = nu.to_bits() == u.to_bits() && nv.to_bits() == v.to_bits();
        start = same.then_some(e0);
        (u, v) = (nu, nv);
    }
    let mut e = start.unwrap_or_else(|| model.tangents_in(&rot, &Uv::new(u, v)));
    let mut phi = (e.x - z).norm_squared();
    let mut mu = MU_START;
    // Exact: the pattern search's step in ln |offset| for u and v (a decade to start).
    let mut log_step = [std::f64::consts::LN_10; 2];
    for _ in 0..iterations {
        let r = e.x - z;
        let (h11, h12, h22) = (e.xu.dot(&e.xu), e.xu.dot(&e.xv), e.xv.dot(&e.xv));
        let (g1, g2) = (e.xu.dot(&r), e.xv.dot(&r));
        // Exact: each direction damped on its own scale. Next to a singular line |x_u| is
        // ~10¹² times |x_v|, and a floor shared by both would freeze v.
        let (a, d) = if exact {
            (
                h11 * (1.0 + mu + 1e-12) + 1e-300,
                h22 * (1.0 + mu + 1e-12) + 1e-300,
            )
        } else {
            let scale = h11 + h22 + 1e-300;
            (
                h11 * (1.0 + mu) + 1e-12 * scale,
                h22 * (1.0 + mu) + 1e-12 * scale,
            )
        };
        let det = a * d - h12 * h12;
        if !(det.is_finite() && det > 0.0) {
            break;
        }
        let du = (-(d * g1) + h12 * g2) / det;
        let dv = (-(a * g2) + h12 * g1) / det;
        let tiny_step = if exact {
            (e.xu * du + e.xv * dv).norm() < point_tol
        } else {
            du.abs() + dv.abs() < STEP_TOL
        };
        if mu <= MU_START && tiny_step {
            break; // converged: a lightly damped step would not move the point measurably
        }
        let try_step = |du: f64, dv: f64| {
            let (nu, nv) = chart(
                model.genus,
                u + du.clamp(-MAX_UV_STEP, MAX_UV_STEP),
                v + dv.clamp(-MAX_UV_STEP, MAX_UV_STEP),
            );
            let ne = model.tangents_in(&rot, &Uv::new(nu, nv));
            let nphi = (ne.x - z).norm_squared();
            (nu, nv, ne, nphi)
        };
        let (mut nu, mut nv, mut ne, mut nphi) = try_step(du, dv);
        if exact && nphi >= phi {
            // The joint step failed: try each direction alone, then a pattern search on the
            // logarithm of each coordinate's offset from its nearest singular line. Within
            // `TANGENT_FLOOR` (1e−9) of the line the tangent is floored (`math::spow`), so a step
            // of Gauss–Newton there is far too long; the offset's decades move the point.
            let singles = [(-g1 / a, 0.0), (0.0, -g2 / d)];
            for (su, sv) in singles {
                let t = try_step(su, sv);
                if t.3 < nphi.min(phi) {
                    (nu, nv, ne, nphi) = t;
                }
            }
            for (k, (theta, lines)) in [(u, U_LINES.as_slice()), (v, V_LINES.as_slice())]
                .into_iter()
                .enumerate()
            {
                let mut moved = false;
                for step in log_steps(theta, lines, log_step[k]).into_iter().flatten() {
                    let t = if k == 0 {
                        try_step(step, 0.0)
                    } else {
                        try_step(0.0, step)
                    };
                    if t.3 < nphi.min(phi) {
                        (nu, nv, ne, nphi) = t;
                        moved = true;
                    }
                }
                if !moved {
                    log_step[k] *= 0.5;
                }
            }
        }
        if nphi < phi {
            let small = if exact {
                (ne.x - e.x).norm() < point_tol
            } else {
                (nu - u).abs() + (wrap_pi(nv - v)).abs() < 1e-10
            };
            (u, v, e, phi) = (nu, nv, ne, nphi);
            mu = (mu / CP_MU_DOWN).max(CP_MU_MIN);
            if small {
                break;
            }
        } else {
            mu *= CP_MU_UP;
            if mu > CP_MU_GIVE_UP {
                break;
            }
        }
    }
    finish(&e, z, u, v)
}

/// Closest-point iterations of a warm-started search (the exact ladder search runs
/// `LADDER_ITERATIONS`): a warm start is near its answer, and Gauss–Newton converges in a few.
pub const CP_ITERATIONS: usize = 12;

/// Largest change of u or v in one closest-point step (rad): a Gauss–Newton step beyond it
/// leaves the region where the local quadratic model of the distance holds.
pub const MAX_UV_STEP: f64 = 0.2;
/// Damping divisor after an accepted closest-point step.
pub const CP_MU_DOWN: f64 = 3.0;
/// Smallest damping after an accepted closest-point step.
pub const CP_MU_MIN: f64 = 1e-9;
/// Damping factor after a rejected closest-point step.
pub const CP_MU_UP: f64 = 10.0;
/// Damping beyond which the search gives up: the step is then ~10⁻⁶ of Gauss–Newton's, too small
/// to move the point measurably.
pub const CP_MU_GIVE_UP: f64 = 1e6;
/// The pattern search on the logarithm of an offset from a singular line works within this
/// distance of the line (rad), where the tangent floor distorts the Gauss–Newton step.
pub const LOG_OFFSET_MAX: f64 = 0.2;

/// The singular lines of u: where `sin u` or `cos u` is 0.
const U_LINES: [f64; 3] = [0.0, FRAC_PI_2, -FRAC_PI_2];
/// The singular lines of v (±π both: v is wrapped to (−π, π]).
const V_LINES: [f64; 5] = [0.0, FRAC_PI_2, PI, -FRAC_PI_2, -PI];

/// The steps of θ that scale its offset from the nearest of `lines` by `e^{±s}`, for an offset
/// of at most [`LOG_OFFSET_MAX`] (none on a line or farther from it).
fn log_steps(theta: f64, lines: &[f64], s: f64) -> Option<[f64; 2]> {
    let c = lines
        .iter()
        .copied()
        .min_by(|a, b| (theta - a).abs().total_cmp(&(theta - b).abs()))?;
    let off = theta - c;
    (off != 0.0 && off.abs() <= LOG_OFFSET_MAX).then(|| [off * s.exp_m1(), off * (-s).exp_m1()])
}

pub(crate) fn finish(e: &PointEval, z: &Vec3, u: f64, v: f64) -> Match {
    let r = z - e.x;
    let dist = r.norm();
    let n = e.xv.cross(&e.xu);
    let dir = if n.norm() > 1e-12 * (e.xu.norm() * e.xv.norm() + 1e-300) {
        let n = n.normalize();
        if n.dot(&r) < 0.0 {
            -n
        } else {
            n
        }
    } else if dist > 0.0 {
        r / dist
    } else {
        Vec3::zeros()
    };
    Match { u, v, dist, dir }
}

/// Offsets (radians) of the [`ladder_seeds`] from the lines where a superquadric's tangent is
/// singular, spread over the decades where a small exponent puts its surface: for ε = 0.1,
/// `sin(u)^ε` is 0.04 at u = 1e−14, 0.16 at 1e−8, 0.5 at 1e−3 and 0.79 at 0.1.
pub const LADDER: [f64; 10] = [1e-14, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-3, 1e-2, 0.04, 0.1];

/// Closest-point seeds next to the singular lines of the material coordinates: u ∈ {0, ±π/2}
/// and v ∈ {0, ±π/2, π}, offset by each of [`LADDER`], crossed with the grid's rows and columns.
///
/// Why: a superquadric factor `|sin θ|^ε` changes fastest where its tangent is singular, so a
/// small ε puts most of a part (a flat base, the middle of a cylinder's wall) within 10⁻³ rad of
/// a node row, where the nodes do not reach and Gauss–Newton from a node stalls. Measured on
/// one-view bullet fits (ε1 = 0.1 at the truth): the fitter's closest points put the RMS at up
/// to 4.6 σ where a search from a 129×129 grid finds 1.1 σ.
pub fn ladder_seeds(grid: NodeGrid) -> Vec<(f64, f64)> {
    let rows: Vec<f64> = (0..grid.nu()).map(|i| grid.u(i).theta).collect();
    let cols: Vec<f64> = (0..grid.nv() - 1).map(|j| grid.v(j).theta).collect();
    let lu: Vec<f64> = LADDER
        .iter()
        .flat_map(|&d| [d, -d, FRAC_PI_2 - d, d - FRAC_PI_2])
        .collect();
    let lv: Vec<f64> = [0.0, FRAC_PI_2, PI, -FRAC_PI_2]
        .iter()
        .flat_map(|&c| LADDER.iter().flat_map(move |&d| [c + d, c - d]))
        .map(wrap_pi)
        .collect();
    let ladder_rows = lu
        .iter()
        .flat_map(|&u| cols.iter().chain(&lv).map(move |&v| (u, v)));
    let ladder_cols = rows.iter().flat_map(|&u| lv.iter().map(move |&v| (u, v)));
    ladder_rows.chain(ladder_cols).collect()
}

/// Most iterations of [`Solve::Exact`]: its pattern search halves its step on each miss, so
/// it needs more than the fitting solve's 12.
pub const LADDER_ITERATIONS: usize = 100;

/// Improves every match by a Gauss–Newton solve from its nearest [`ladder_seeds`] seed, keeping
/// the closer of the two: the exact distances of a fit's report (and of [`super::surface::surface_distances`]),
/// which are never larger than the matches they start from. Not used while fitting: fitting
/// with these matches was measured worse (YCB Chamfer to the full truth, mean 1.92 % → 2.88 %:
/// the fit then shapes thin features of small exponents to reach data).
pub fn refine_with_ladder(
    model: &Model,
    grid: NodeGrid,
    data: &[Vec3],
    matches: &mut [Option<Match>],
) {
    let seeds = ladder_seeds(grid);
    let pos: Vec<Vec3> = seeds
        .par_iter()
        .map(|(u, v)| model.position(&Uv::new(*u, *v)))
        .collect();
    let index = PointIndex::new(&pos);
    let rot = model.pose.rotation_matrix();
    matches
        .par_iter_mut()
        .zip(data.par_iter())
        .for_each(|(m, z)| {
            let Some((id, _)) = index.nearest(z) else {
                return;
            };
            let (u, v) = seeds[id];
            // The seed evaluated once for both solves.
            let e = model.tangents_in(&rot, &Uv::new(u, v));
            // Both solves, the closer kept: neither converges from every seed (measured: with the
            // exact solve alone one-view bullet pose 13 reported 1.26 σ, with both below 1.2 σ).
            for solve in [Solve::Fitting, Solve::Exact] {
                let fresh = closest_point_seeded(model, &rot, z, (u, v), Some(e), solve);
                if m.is_none_or(|old| fresh.dist < old.dist) {
                    *m = Some(fresh);
                }
            }
        });
}
