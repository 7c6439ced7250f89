//! Genus change sphere ↔ torus during fitting (paper §3, spec §8).
//!
//! The rules here act on a model, its node grid and its [`GenusState`] alone, not on a fitter:
//! `trial::check` applies them after each step, and `trial` holds the hole trial.
//!
//! Constraints: genus 0 keeps the supertoroid's hole closed (a4 = a5 = 1); genus 1 keeps the
//! blend equal to the supertoroid at both ends (c_0 = c_L = 1). Both hold in the pinched state, so
//! the switch moves no node.
//!
//! * sphere → torus: `c_0, c_L ≥ 1 − 1e−3` for [`N_HOLD`] consecutive steps → snap them to 1, refold
//!   the node mesh as a torus, release a4, a5.
//! * torus → sphere (not in the paper; by symmetry): a4 = a5 = 1 held at their bound for
//!   [`N_HOLD`] steps → refold as a sphere, release c_0, c_L. A dwell of [`DWELL`] iterations in a
//!   genus is required before switching back (no chatter).
//!
//! Beyond the paper (spec §7.6, marked as such): nodes that no datum claims are pulled toward their
//! nearest datum ([`unclaimed_node_pulls`]) while the se+st model is coarse; that is what draws the
//! poles into the empty hole of a ring. On a torus the trial has accepted, and on the trial's own
//! torus, they pull only toward data the model does not explain yet
//! ([`GenusState::only_unexplained`]).
//!
//! Beyond the paper, the mirror of the pole test: a genus-1 hole must be supported by the data
//! (`hole_unsupported`): its passage (the hole's cross-section swept along the axis over the
//! model's height) holds no more than [`PASSAGE_DATA`] of the data, and some node of its rim lies
//! within [`POLE_GAP`] × size of a datum. After the dwell, an unsupported hole is shut by
//! shrinking bounds on a4, a5 ([`HOLE_SHRINK`] per iteration), after which the reverse rule fires.
//! Data forces alone do not do it: a ring refitted to a sphere's data opened its hole to
//! a4 ≈ 400 and covered the sphere with a degenerate blend (data→model distance is small there).
//! The same rule shuts the occasional hole a trial wrongly opens on a genus-0 object.
//!
//! Beyond the paper (issue 4): a trial torus whose tube is an open shell ([`open_shell`]: a band
//! of no thickness, a4 or a5 in the hundreds) is not accepted, and one the trial opened is shut
//! as unsupported. Without this, on the gallery sphere, bullet, light bulb and box (scan seeds
//! 3–10, a full scan and two one-view scans each: 96 fits) 6 fits ended genus 1, every one such
//! a band accepted by the data-only clause of `TwoSided::beats` on a one-view scan; with it none
//! does (96 of 96 genus 0), and the one-view rings over scan seeds 1–11 still pass 79 of 88.

use super::correspond::Match;
use super::param::{ParamId, Part};
use super::prepare::DataSet;
use super::solver::Attached;
use crate::blend::Shape;
use crate::math::stats::MAD_TO_SIGMA;
use crate::math::Vec3;
use crate::mesh::NodeGrid;
use crate::model::{Genus, Model};
use crate::primitive::Primitive;
use crate::query::nearest::PointIndex;

/// Weight of a node→datum pull relative to a datum's spring (1): weak, so that data dominate
/// wherever they are and the pulls only act where no datum claims the surface.
pub const NODE_PULL_WEIGHT: f64 = 0.1;

/// Pinch tolerance ε_c on the end control values.
pub const PINCH_TOL: f64 = 1e-3;
/// Consecutive steps a trigger must hold.
pub const N_HOLD: usize = 3;
/// Iterations to stay in a genus before switching back.
pub const DWELL: usize = 20;

/// Beyond the paper: the thinnest radial half-width of a hole's tube, `a1/(a4+1)` or
/// `a2/(a5+1)`, must be at least this fraction of its half-height a3 (`open_shell`).
pub const SHELL_ASPECT: f64 = 0.1;

/// Beyond the paper: the tube's thinner dimension (radial half-width or half-height) must be at
/// least this fraction of the torus's outer radius max(a1, a2) (`open_shell`): a thinner tube is
/// a wire or a flat band, not a solid ring (the rings of the test grid have ≥ 0.25).
pub const WIRE_RATIO: f64 = 0.02;

/// Whether the supertoroid is an open shell rather than a ring (beyond the paper). A hole is a
/// passage through a solid: the tube around it has a thickness. A tube whose radial half-width
/// is below [`SHELL_ASPECT`] of its half-height is a wall more than ten times taller than thick,
/// in the limit a4 or a5 → ∞ a zero-thickness band. Seen from one side, such a band fits any
/// patch of a convex surface with its seen face alone (the far face of the wall, which would
/// contradict it, is unseen), so the data-only clause of `TwoSided::beats` accepts it. Measured
/// (gallery sphere, bullet, light bulb, box; scan seeds 3–10; a full scan and two one-view scans
/// each): every fit that ended genus 1 was such a band (a4 or a5 = 16–384, thinnest radial
/// half-width 0.004–0.024 of a3), while a fitted ring's tube is round (ratio ≈ 1). Thin-walled
/// genus-1 objects (a pipe) are therefore not modelled as tori. A torus flat in both senses (a3
/// and the radial half-width both ≈ 0) is a shell too: its thinner dimension is below
/// [`WIRE_RATIO`] of its outer radius (measured on the box at a 60° view, scan seeds 6 and 8 of
/// 3–10: a3 ≈ 0.001 and 0.02 with a5 ≈ 470 and 90 ended genus 1 with the aspect test alone;
/// with both, 32 of 32 at that view end genus 0, the 96-fit genus-0 grid stays 96 of 96 and the
/// one-view ring grid over scan seeds 1–11 stays 79 of 88 with the same misses).
pub fn open_shell(t: &crate::primitive::Supertoroid) -> bool {
    let k = (t.a1 / (t.a4 + 1.0)).min(t.a2 / (t.a5 + 1.0));
    k < SHELL_ASPECT * t.a3 || k.min(t.a3) < WIRE_RATIO * t.a1.max(t.a2)
}

/// A pole spans empty space when its nearest datum is farther than this fraction of the size.
pub const POLE_GAP: f64 = 0.1;

/// Bookkeeping of the genus test.
#[derive(Debug, Clone, Default)]
pub struct GenusState {
    /// How many unsupported-poles trials have run (at most [`POLE_TRIALS`](super::trial::POLE_TRIALS) per fit).
    pub(crate) pole_trials: usize,
    /// Iteration at which the last unsupported-poles trial ran.
    pub(crate) pole_trial_at: usize,
    /// The last rejected trial's torus beat the closed model but its hole stayed narrower than
    /// [`HOLE_MIN`](super::trial::HOLE_MIN) (the unsupported-poles trial may run again, [`POLE_TRIALS`](super::trial::POLE_TRIALS)).
    pub(crate) narrow_hole: bool,
    /// A genus-1 hole is closed and waits for the dwell to pass.
    pub(crate) waiting: bool,
    pub(crate) held: usize,
    pub(crate) since_switch: usize,
    /// Smallest min(c_0, c_L) at which the next trial may run (raised after a rejected trial).
    pub(crate) next_trial: f64,
    /// Whether unclaimed nodes pull toward the data (se+st coarse stages).
    pub node_pull: bool,
    /// Upper bounds on (a4, a5) while an unsupported hole is being shut (`hole_unsupported`).
    pub(crate) hole_cap: Option<(f64, f64)>,
    /// The torus was accepted by the hole trial, or is the trial's own ([`begin`](super::trial::begin))
    /// ([`GenusState::only_unexplained`]).
    pub(crate) hole_accepted: bool,
    /// The pinch test is disarmed after an unsupported hole was shut, until the poles separate
    /// ([`REARM_C`]).
    pub(crate) pinch_disarmed: bool,
}

/// After a hole was shut, the pinch test re-arms once min(c_0, c_L) drops below this (the poles
/// have separated); otherwise a model left pinched by the shutting would reopen at once (box:
/// measured genus 0 → 1 → 0 → 1 within one fit).
pub const REARM_C: f64 = 1.0 - 100.0 * PINCH_TOL;

impl GenusState {
    /// Whether node pulls go only toward data the model does not explain yet
    /// ([`unclaimed_node_pulls`]): on a torus accepted by the hole trial, and on the trial's
    /// own torus while it is fitted (`trial::begin`). Its unclaimed nodes are
    /// mostly unseen surface (the hidden half of a one-view scan); pulling them onto the nearest
    /// seen datum, which the seen half already fits, flattened the hidden half (measured over
    /// the 8 single-view rings × 3 scan seeds: 4 of 24 passed with every pull, 10 with this rule;
    /// no pulls on an accepted torus also gave 10, but the coarse stages then converged slowly:
    /// a noise-free 375-point torus took 168 iterations, against 84 with every pull and 137 with
    /// this rule).
    pub fn only_unexplained(&self, genus: Genus) -> bool {
        genus == Genus::One && self.hole_accepted
    }

    /// True while a trigger is building up (the stage should not stop then).
    pub fn pending(&self) -> bool {
        self.held > 0 || self.waiting || self.hole_cap.is_some()
    }

    /// After a switch of genus: the triggers and the dwell count start over, and no hole is
    /// being shut.
    pub(crate) fn switched(&mut self) {
        self.held = 0;
        self.since_switch = 0;
        self.hole_cap = None;
    }
}

/// The parameters held fixed by the genus constraints.
pub(crate) fn fixed_params(m: &Model) -> Vec<ParamId> {
    match (&m.shape, m.genus) {
        (
            Shape::Blend {
                s1: Primitive::Supertoroid(_),
                ..
            },
            Genus::Zero,
        ) => vec![ParamId::Hole(Part::S1, 0), ParamId::Hole(Part::S1, 1)],
        (
            Shape::Blend {
                s1: Primitive::Supertoroid(_),
                alpha,
                ..
            },
            Genus::One,
        ) => {
            // A supertoroid's blend is a spline (the model check refuses a transition).
            alpha.as_spline().map_or_else(Vec::new, |s| {
                vec![ParamId::Control(0), ParamId::Control(s.n_knots())]
            })
        }
        _ => Vec::new(),
    }
}

/// Overwrites the fixed parameters with their constraint values.
pub fn apply_fixed(m: &mut Model) {
    let genus = m.genus;
    if let Shape::Blend {
        s1: Primitive::Supertoroid(t),
        alpha,
        ..
    } = &mut m.shape
    {
        match genus {
            Genus::Zero => (t.a4, t.a5) = (1.0, 1.0),
            Genus::One => {
                if let Some(alpha) = alpha.as_spline_mut() {
                    let l = alpha.n_knots();
                    alpha.set_control(0, 1.0);
                    alpha.set_control(l, 1.0);
                }
            }
        }
    }
}

/// Largest displacement of any grid point between two foldings of the same model, over the size.
pub fn refold_jump(m: &Model, a: NodeGrid, b: NodeGrid) -> f64 {
    let mut worst: f64 = 0.0;
    for id in 0..b.n_nodes() {
        let (i, j) = b.representative(id);
        let before = m.position(&a.uv(i, j));
        worst = worst.max((m.position(&b.node_uv(id)) - before).norm());
    }
    worst / m.size().max(1e-300)
}

/// The switch rules after a step (pinch, and a closed hole after the dwell), on `m` and its
/// genus bookkeeping `g`: the new genus with the event text once a trigger has held for
/// [`N_HOLD`] steps, which the caller then switches to ([`refold`], `trial::check`).
pub(crate) fn switch_due(m: &Model, g: &mut GenusState) -> Option<(Genus, String)> {
    let Shape::Blend {
        s1: Primitive::Supertoroid(t),
        alpha,
        ..
    } = &m.shape
    else {
        return None;
    };
    let (c0, cl) = alpha.ends();
    let (a4, a5) = (t.a4, t.a5);
    g.since_switch += 1;
    let closed = a4 <= 1.0 + 1e-9 && a5 <= 1.0 + 1e-9;
    if c0.min(cl) < REARM_C {
        g.pinch_disarmed = false;
    }
    let trigger = match m.genus {
        Genus::Zero => c0 >= 1.0 - PINCH_TOL && cl >= 1.0 - PINCH_TOL && !g.pinch_disarmed,
        Genus::One => closed && g.since_switch > DWELL,
    };
    // A closed hole waiting out its dwell keeps the stage going (the switch is pending).
    g.waiting = m.genus == Genus::One && closed && !trigger;
    g.held = if trigger { g.held + 1 } else { 0 };
    if g.held < N_HOLD {
        return None;
    }
    let new = match m.genus {
        Genus::Zero => Genus::One,
        Genus::One => Genus::Zero,
    };
    // A hole shut for lack of support must not reopen just because the model is still pinched.
    g.pinch_disarmed = new == Genus::Zero;
    let text = format!(
        "genus {} -> {}: c0 = {c0:.6}, cL = {cl:.6}, a4 = {a4:.6}, a5 = {a5:.6}",
        u8::from(m.genus),
        u8::from(new)
    );
    Some((new, text))
}

/// Snaps `m` to the pinched state (both genus constraints hold) and refolds it and its node
/// `grid` for `new`; returns the refold's own node displacement ([`refold_jump`], zero by
/// construction).
pub(crate) fn refold(m: &mut Model, grid: &mut NodeGrid, new: Genus) -> f64 {
    m.genus = Genus::Zero;
    apply_fixed(m);
    m.genus = Genus::One;
    apply_fixed(m);
    let old_grid = *grid;
    m.genus = new;
    *grid = grid.refold(new);
    if let Some(d) = &mut m.displacements {
        *d = d.refold(d.grid().refold(new));
    }
    refold_jump(m, old_grid, *grid)
}

/// A datum farther from the model than this many robust standard deviations ([`MAD_TO_SIGMA`] × median
/// distance) is not yet explained by it.
pub const UNEXPLAINED_K: f64 = 3.0;

/// Distance beyond which a datum is not explained by the model: [`UNEXPLAINED_K`] × [`MAD_TO_SIGMA`] ×
/// the median datum distance (0 without data).
pub(crate) fn unexplained_threshold(matches: &[Option<Match>]) -> f64 {
    let d: Vec<f64> = matches.iter().map(|m| m.map_or(0.0, |m| m.dist)).collect();
    UNEXPLAINED_K * MAD_TO_SIGMA * crate::math::stats::median(&d)
}

/// Attachments pulling every node that no datum claims toward its nearest datum (beyond the
/// paper); with `only_unexplained`, only toward a datum farther from the model than
/// `unexplained_threshold`.
pub fn unclaimed_node_pulls(
    m: &Model,
    grid: NodeGrid,
    data: &DataSet,
    index: &PointIndex,
    matches: &[Option<Match>],
    only_unexplained: bool,
) -> Vec<Attached> {
    let mut claimed = vec![false; grid.n_nodes()];
    for mm in matches.iter().flatten() {
        claimed[grid.nearest_node(mm.u, mm.v)] = true;
    }
    let thr = unexplained_threshold(matches);
    let mut out = Vec::new();
    for (id, _) in claimed.iter().enumerate().filter(|(_, c)| !**c) {
        let x = m.position(&grid.node_uv(id));
        let Some((k, d2)) = index.nearest(&x) else {
            continue;
        };
        if only_unexplained && matches[k].is_some_and(|m| m.dist <= thr) {
            continue;
        }
        out.extend(super::view::node_pull(
            grid,
            id,
            x,
            data[k],
            d2.sqrt(),
            NODE_PULL_WEIGHT,
        ));
    }
    out
}

/// The passage of a hole is its cross-section shrunk by this factor (so that noisy samples of the
/// inner wall, which lie on the rim, are not counted as data inside the hole).
pub const PASSAGE_SCALE: f64 = 0.8;
/// A hole whose passage holds more than this fraction of the data is unsupported.
pub const PASSAGE_DATA: f64 = 0.02;
/// While a hole is unsupported its size bounds shrink by this factor per iteration
/// (`a4 − 1 ← HOLE_SHRINK·(a4 − 1)`), so it is shut within a few dozen iterations.
pub const HOLE_SHRINK: f64 = 0.5;
/// Below this `a − 1` the shrinking bound snaps to 1 (the hole is closed).
pub const HOLE_SNAP: f64 = 1e-3;

/// Why the hole of a genus-1 model is not supported by `data`, if it is not (beyond the paper;
/// the mirror image of `trial::poles_unsupported`). A hole is a passage through the model: seen along
/// the axis, nothing is in it.
/// * "data in the passage": more than [`PASSAGE_DATA`] of the data lie inside the hole's
///   cross-section (scaled by [`PASSAGE_SCALE`]) within the model's height along the axis;
///   e.g. a ring whose hole opened wide and whose blend covers a sphere's data.
/// * "rim spans empty space": every node of the hole's rim (the merged row u = ±π/2) is farther
///   than [`POLE_GAP`] × size from every datum; e.g. a small hole inside a solid's data.
/// * "the tube is an open shell" ([`open_shell`]), on a torus the hole trial opened (its own
///   trial torus, or one it accepted): a band of no thickness, which one view of a solid cannot
///   refute. Shutting such a trial torus lets the trial reopen a round hole (measured on the
///   one-view rings × scan seeds 1–11: 79 of 88 pass with it, 76 with the open-shell test only
///   at acceptance). A refit's initial torus is the caller's and is left to the data (applied
///   there, the reverse-transition test's ring was shut at the dwell's end and its sphere ended
///   at Chamfer 0.0210 of the size, over that test's 0.02).
fn hole_unsupported(
    m: &Model,
    grid: NodeGrid,
    hole_accepted: bool,
    data: &DataSet,
) -> Option<String> {
    let Shape::Blend {
        s1: Primitive::Supertoroid(t),
        ..
    } = &m.shape
    else {
        return None;
    };
    let shell = open_shell(t);
    let (hx, hy) = t.hole_half_widths();
    let (hx, hy) = (PASSAGE_SCALE * hx, PASSAGE_SCALE * hy);
    let height = grid
        .node_positions(m)
        .iter()
        .map(|x| m.pose.inverse_apply(x).z.abs())
        .fold(0.0, f64::max);
    let inside = data
        .iter()
        .map(|z| m.pose.inverse_apply(z))
        .filter(|p| in_passage(p, hx, hy, height))
        .count();
    let frac = inside as f64 / data.len().max(1) as f64;
    if frac > PASSAGE_DATA {
        return Some(format!("data in the passage: {frac:.3} of the data"));
    }
    let size = m.size();
    let rim: Vec<Vec3> = (0..grid.nv())
        .map(|j| m.position(&grid.uv(grid.nu() - 1, j)))
        .collect();
    let index = data.index();
    let gap = rim
        .iter()
        .map(|x| index.nearest(x).map_or(f64::INFINITY, |(_, d2)| d2.sqrt()))
        .fold(f64::INFINITY, f64::min);
    if gap > POLE_GAP * size {
        return Some(format!(
            "rim spans empty space: gap {:.3} of the size",
            gap / size
        ));
    }
    (shell && hole_accepted).then(|| "the tube is an open shell".to_string())
}

/// Whether a body-frame point lies in the elliptic prism |x/hx|² + |y/hy|² < 1, |z| ≤ height.
fn in_passage(p: &Vec3, hx: f64, hy: f64, height: f64) -> bool {
    hx > 0.0 && hy > 0.0 && p.z.abs() <= height && (p.x / hx).powi(2) + (p.y / hy).powi(2) < 1.0
}

/// Next bound while a hole is being shut: `1 + HOLE_SHRINK·(a − 1)`, snapped to 1 below
/// [`HOLE_SNAP`].
fn shrink_bound(a: f64) -> f64 {
    let b = 1.0 + HOLE_SHRINK * (a - 1.0);
    if b - 1.0 < HOLE_SNAP {
        1.0
    } else {
        b
    }
}

/// Beyond the paper: after the dwell in genus 1, while `hole_unsupported` holds, shrinks the
/// bounds on a4, a5 of `m` (from their current values, [`shrink_bound`]) and clamps them, so that the
/// hole shuts and the reverse rule of [`switch_due`] fires; the bounds are released as soon as the
/// hole is supported again. Returns a trace text when the shutting starts.
pub(crate) fn shut_unsupported_hole(
    m: &mut Model,
    grid: NodeGrid,
    g: &mut GenusState,
    data: &DataSet,
) -> Option<String> {
    if m.genus != Genus::One || g.since_switch < DWELL {
        g.hole_cap = None;
        return None;
    }
    let (a4, a5) = match &m.shape {
        Shape::Blend {
            s1: Primitive::Supertoroid(t),
            ..
        } => (t.a4, t.a5),
        _ => return None,
    };
    if a4 <= 1.0 && a5 <= 1.0 {
        return None;
    }
    let Some(why) = hole_unsupported(m, grid, g.hole_accepted, data) else {
        g.hole_cap = None;
        return None;
    };
    let started = g.hole_cap.is_none();
    let (c4, c5) = g.hole_cap.unwrap_or((a4, a5));
    let cap = (shrink_bound(c4.min(a4)), shrink_bound(c5.min(a5)));
    g.hole_cap = Some(cap);
    if let Shape::Blend {
        s1: Primitive::Supertoroid(t),
        ..
    } = &mut m.shape
    {
        (t.a4, t.a5) = (t.a4.min(cap.0), t.a5.min(cap.1));
    }
    started.then(|| format!("hole unsupported ({why}) at a4 = {a4:.4}, a5 = {a5:.4}: shutting"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rule that shuts a hole (both of its reasons), on the gallery torus: its own surface
    /// supports the hole; a ball of data filling the hole, or data only on the outer half of
    /// the ring far from its rim, do not.
    #[test]
    fn a_hole_is_unsupported_with_data_in_its_passage_or_none_near_its_rim() {
        let ring = crate::gallery::by_name("torus").unwrap();
        let own: Vec<Vec3> = crate::synth::sample_surface(&ring, 1500, 0.0, 1)
            .unwrap()
            .into_iter()
            .map(|s| s.point)
            .collect();
        let (nu, nv) = crate::fit::FitOptions::DEFAULT.grid;
        let grid = NodeGrid::new(nu, nv, ring.genus).unwrap();
        assert_eq!(
            hole_unsupported(&ring, grid, false, &DataSet::new(own.clone())),
            None,
            "a ring's own data"
        );

        // A ball of radius 0.3 of the hole's half-width at the centre, 10 % of the data.
        let Shape::Blend {
            s1: Primitive::Supertoroid(t),
            ..
        } = &ring.shape
        else {
            unreachable!("the gallery torus is a blend with a supertoroid")
        };
        let (hx, _) = t.hole_half_widths();
        let mut filled = own.clone();
        filled.extend((0..150).map(|k| {
            let (t, p) = (k as f64 * 2.399_963, (k as f64 + 0.5) / 150.0);
            let (z, r) = (1.0 - 2.0 * p, (1.0 - (1.0 - 2.0 * p).powi(2)).sqrt());
            ring.pose
                .apply(&(0.3 * hx * Vec3::new(r * t.cos(), r * t.sin(), z)))
        }));
        let why = hole_unsupported(&ring, grid, false, &DataSet::new(filled))
            .expect("data fill the hole");
        assert!(why.starts_with("data in the passage"), "{why}");

        // Only the data farther from the axis than the ring's centre line.
        let mid = 0.5 * (hx + t.a1);
        let outer: Vec<Vec3> = own
            .iter()
            .filter(|z| {
                let b = ring.pose.inverse_apply(z);
                (b.x * b.x + b.y * b.y).sqrt() > mid
            })
            .copied()
            .collect();
        let why = hole_unsupported(&ring, grid, false, &DataSet::new(outer))
            .expect("no data near the rim");
        assert!(why.starts_with("rim spans empty space"), "{why}");
    }

    #[test]
    fn refold_moves_no_node() {
        let m = crate::gallery::by_name("pinched_sphere").unwrap();
        let g0 = NodeGrid::new(16, 12, Genus::Zero).unwrap();
        let g1 = g0.refold(Genus::One);
        assert!(refold_jump(&m, g0, g1) < 1e-12);
    }

    #[test]
    fn the_shrinking_bound_halves_the_hole_and_snaps_shut() {
        assert_eq!(shrink_bound(3.0), 2.0);
        assert_eq!(shrink_bound(1.0 + 1.5 * HOLE_SNAP), 1.0);
        let mut a = 1000.0;
        let mut n = 0;
        while a > 1.0 {
            a = shrink_bound(a);
            n += 1;
        }
        assert!(n < 25, "{n} iterations to shut a4 = 1000");
    }

    #[test]
    fn a_datum_is_unexplained_beyond_three_robust_deviations() {
        let m = |dist: f64| {
            Some(Match {
                u: 0.0,
                v: 0.0,
                dist,
                dir: Vec3::x(),
            })
        };
        let matches = vec![m(1.0), m(2.0), m(3.0), None, m(100.0)];
        // Median of (1, 2, 3, 0, 100) is 2: a far outlier does not move the threshold.
        let t = unexplained_threshold(&matches);
        assert!(
            (t - UNEXPLAINED_K * MAD_TO_SIGMA * 2.0).abs() < 1e-12,
            "{t}"
        );
        assert_eq!(unexplained_threshold(&[]), 0.0);
    }

    #[test]
    fn the_passage_is_the_elliptic_prism_over_the_model_height() {
        let p = |x, y, z| Vec3::new(x, y, z);
        assert!(in_passage(&p(0.0, 0.0, 0.0), 0.5, 0.2, 1.0));
        assert!(in_passage(&p(0.3, 0.1, -0.9), 0.5, 0.2, 1.0));
        assert!(!in_passage(&p(0.0, 0.25, 0.0), 0.5, 0.2, 1.0));
        assert!(!in_passage(&p(0.0, 0.0, 1.1), 0.5, 0.2, 1.0));
        assert!(
            !in_passage(&p(0.0, 0.0, 0.0), 0.0, 0.0, 1.0),
            "a closed hole has no passage"
        );
    }
}
