//! Genus change sphere ↔ torus during fitting (paper §3, spec §8).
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
//! poles into the empty hole of a ring.

use super::correspond::Match;
use super::solver::{Attached, StepOutcome};
use super::Fitter;
use crate::blend::Shape;
use crate::math::Vec3;
use crate::mesh::NodeGrid;
use crate::model::{Genus, Model};
use crate::primitive::Primitive;
use crate::spatial::PointIndex;

/// Weight of a node→datum pull relative to a datum's spring (1): weak, so that data dominate
/// wherever they are and the pulls only act where no datum claims the surface.
pub const NODE_PULL_WEIGHT: f64 = 0.1;

/// Pinch tolerance ε_c on the end control values.
pub const PINCH_TOL: f64 = 1e-3;
/// Consecutive steps a trigger must hold.
pub const N_HOLD: usize = 3;
/// Iterations to stay in a genus before switching back.
pub const DWELL: usize = 20;

/// Both end control values at or above this start a trial opening of the hole.
pub const TRIAL_C: f64 = 0.35;
/// The opened model must bring the two-sided error below this fraction of the closed one's.
pub const TRIAL_GAIN: f64 = 0.8;

/// The data must have pulled the hole open to at least this half-width (relative to the model
/// size) during the trial: a hole that stays shut is no hole.
pub const HOLE_MIN: f64 = 0.05;

/// The smaller hole half-width of the supertoroid component (body units; 0 without one).
pub fn open_hole_width(m: &Model) -> f64 {
    match &m.shape {
        Shape::Blend {
            s1: Primitive::Supertoroid(t),
            ..
        } => {
            let (x, y) = t.hole_half_widths();
            x.min(y)
        }
        _ => 0.0,
    }
}

/// A pole spans empty space when its nearest datum is farther than this fraction of the size.
pub const POLE_GAP: f64 = 0.1;

/// True when both poles of the genus-0 mesh are farther than [`POLE_GAP`] × size from every
/// datum: the sphere's caps then span a hole that the data do not support (a ring seen from any
/// side, or a flat ring whose caps have no reason to dimple).
fn poles_unsupported(f: &mut Fitter, data: &[Vec3]) -> bool {
    let index = f.data_index(data);
    let size = f.model.size();
    let grid = f.grid;
    [0, grid.n_nodes() - 1].iter().all(|&id| {
        let x = f.model.position(&grid.node_uv(id));
        index
            .nearest(&x)
            .is_some_and(|(_, d2)| d2.sqrt() > POLE_GAP * size)
    })
}

/// Bookkeeping of the genus test.
#[derive(Debug, Clone, Default)]
pub struct GenusState {
    /// Whether the unsupported-poles trial has run (it runs once per fit).
    pole_trial_done: bool,
    /// A genus-1 hole is closed and waits for the dwell to pass.
    waiting: bool,
    held: usize,
    since_switch: usize,
    /// Smallest min(c_0, c_L) at which the next trial may run (raised after a rejected trial).
    next_trial: f64,
    /// Whether unclaimed nodes pull toward the data (se+st coarse stages).
    pub node_pull: bool,
}

impl GenusState {
    /// True while a trigger is building up (the stage should not stop then).
    pub fn pending(&self) -> bool {
        self.held > 0 || self.waiting
    }
}

/// Layout names held fixed by the genus constraints.
pub fn fixed_params(m: &Model) -> Vec<String> {
    match (&m.shape, m.genus) {
        (
            Shape::Blend {
                s1: Primitive::Supertoroid(_),
                ..
            },
            Genus::Zero,
        ) => vec!["s1.a4".into(), "s1.a5".into()],
        (
            Shape::Blend {
                s1: Primitive::Supertoroid(_),
                alpha,
                ..
            },
            Genus::One,
        ) => {
            vec!["blend.c0".into(), format!("blend.c{}", alpha.n_knots())]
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
                let l = alpha.n_knots();
                alpha.set_control(0, 1.0);
                alpha.set_control(l, 1.0);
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

/// The genus test after a step; returns an event text when the genus switched.
pub(crate) fn check(f: &mut Fitter, stage: &str, _out: &StepOutcome) -> Option<String> {
    let Shape::Blend {
        s1: Primitive::Supertoroid(t),
        alpha,
        ..
    } = &f.model.shape
    else {
        return None;
    };
    let c = alpha.controls();
    let (c0, cl) = (c[0], c[c.len() - 1]);
    let (a4, a5) = (t.a4, t.a5);
    f.genus_state.since_switch += 1;
    let closed = a4 <= 1.0 + 1e-9 && a5 <= 1.0 + 1e-9;
    let trigger = match f.model.genus {
        Genus::Zero => c0 >= 1.0 - PINCH_TOL && cl >= 1.0 - PINCH_TOL,
        Genus::One => closed && f.genus_state.since_switch > DWELL,
    };
    // A closed hole waiting out its dwell keeps the stage going (the switch is pending).
    f.genus_state.waiting = f.model.genus == Genus::One && closed && !trigger;
    f.genus_state.held = if trigger { f.genus_state.held + 1 } else { 0 };
    if f.genus_state.held < N_HOLD {
        return None;
    }
    let new = match f.model.genus {
        Genus::Zero => Genus::One,
        Genus::One => Genus::Zero,
    };
    let text = format!(
        "genus {} -> {}: c0 = {c0:.6}, cL = {cl:.6}, a4 = {a4:.6}, a5 = {a5:.6}",
        u8::from(f.model.genus),
        u8::from(new)
    );
    switch(f, new, stage, &text);
    Some(text)
}

/// Snaps to the pinched state (both genus constraints hold), refolds the node mesh for `new`,
/// and records the event with the refold's own node displacement (zero by construction).
pub(crate) fn switch(f: &mut Fitter, new: Genus, stage: &str, trigger: &str) {
    f.model.genus = Genus::Zero;
    apply_fixed(&mut f.model);
    f.model.genus = Genus::One;
    apply_fixed(&mut f.model);
    let old_grid = f.grid;
    f.model.genus = new;
    f.grid = f.grid.refold(new);
    if let Some(d) = &mut f.model.displacements {
        *d = d.refold(d.grid().refold(new));
    }
    let jump = refold_jump(&f.model, old_grid, f.grid);
    f.events.push(super::report::GenusEvent {
        iteration: f.iterations,
        stage: stage.into(),
        genus: new.into(),
        trigger: trigger.into(),
        refold_jump: jump,
    });
    f.genus_state.held = 0;
    f.genus_state.since_switch = 0;
}

/// Two-sided error of a fitter on `data`: mean squared datum→surface distance plus mean squared
/// node→nearest-datum distance. The second term is what tells an empty hole from a membrane
/// spanning it: data→model distances alone cannot (no datum lies on the membrane).
fn two_sided(f: &mut Fitter, data: &[Vec3]) -> TwoSided {
    f.attach(data, true);
    let d: f64 = f
        .matches
        .iter()
        .map(|m| m.map_or(0.0, |m| m.dist * m.dist))
        .sum::<f64>()
        / data.len().max(1) as f64;
    let index = f.data_index(data);
    let nodes = f.grid.node_positions(&f.model);
    let n2: Vec<f64> = nodes
        .iter()
        .map(|x| index.nearest(x).map_or(0.0, |(_, d2)| d2))
        .collect();
    TwoSided {
        data: d,
        nodes_mean: n2.iter().sum::<f64>() / n2.len().max(1) as f64,
        nodes_max: n2.iter().copied().fold(0.0, f64::max),
    }
}

/// The parts of the two-sided error.
#[derive(Debug, Clone, Copy)]
struct TwoSided {
    /// Mean squared datum→surface distance.
    data: f64,
    /// Mean squared node→nearest-datum distance.
    nodes_mean: f64,
    /// Largest squared node→nearest-datum distance (a membrane over a hole shows here).
    nodes_max: f64,
}

impl TwoSided {
    /// Whether `self` (the opened model) beats `closed`: the mean two-sided error drops by
    /// [`TRIAL_GAIN`], or the worst node gap does while the data are fitted as well (within 5 %).
    fn beats(&self, closed: &TwoSided) -> bool {
        let mean = self.data + self.nodes_mean < TRIAL_GAIN * (closed.data + closed.nodes_mean);
        let gap = self.nodes_max < TRIAL_GAIN * closed.nodes_max && self.data <= 1.05 * closed.data;
        mean || gap
    }
}

/// Beyond the paper: once both ends of α are well on their way to 1 (≥ [`TRIAL_C`]), or once
/// (in a stage moving every parameter) both poles span empty space ([`POLE_GAP`]), try the
/// switch — pinch, refold as a torus, let the data pull the hole open with plain springs until
/// the stage converges — against staying genus 0 as long, and keep the torus only if the hole
/// opened (≥ [`HOLE_MIN`]) and [`TwoSided::beats`] holds. Returns the event text on a switch.
pub(crate) fn maybe_open_hole(
    f: &mut Fitter,
    stage: &str,
    set: super::StageSet,
    data: &[Vec3],
) -> Option<String> {
    let Shape::Blend {
        s1: Primitive::Supertoroid(_),
        alpha,
        ..
    } = &f.model.shape
    else {
        return None;
    };
    let c = alpha.controls().to_vec();
    let lo = c[0].min(c[c.len() - 1]);
    if f.model.genus != Genus::Zero {
        return None;
    }
    let dimpled = lo >= TRIAL_C.max(f.genus_state.next_trial);
    let unsupported =
        set == super::StageSet::All && !f.genus_state.pole_trial_done && poles_unsupported(f, data);
    if !dimpled && !unsupported {
        return None;
    }
    if unsupported {
        f.genus_state.pole_trial_done = true;
    }
    let why = if dimpled {
        "both poles dimpled"
    } else {
        "both poles span empty space"
    };
    let text = format!(
        "trial ({why}): genus 0 -> 1 at c0 = {:.4}, cL = {:.4}",
        c[0],
        c[c.len() - 1]
    );
    let mut open = f.clone();
    switch(&mut open, Genus::One, stage, &text);
    open.genus_state.node_pull = true;
    open.plain_springs = true;
    open.run_stage_n("hole", data, set, f.opts.max_stage_iterations);
    open.plain_springs = false;
    let mut closed = f.clone();
    closed.genus_state.next_trial = f64::INFINITY;
    closed.run_stage_n(stage, data, set, f.opts.max_stage_iterations);
    let (eo, ec) = (two_sided(&mut open, data), two_sided(&mut closed, data));
    let hole = open_hole_width(&open.model) / open.model.size().max(1e-300);
    if eo.beats(&ec) && hole >= HOLE_MIN {
        let node_pull = f.genus_state.node_pull;
        *f = open;
        f.genus_state.node_pull = node_pull;
        if let Some(e) = f.events.last_mut() {
            e.trigger =
                format!(
                "{text}; kept: data {:.3e} vs {:.3e}, node gap² mean {:.3e} vs {:.3e}, max {:.3e} vs {:.3e}; hole {hole:.3} of the size",
                eo.data, ec.data, eo.nodes_mean, ec.nodes_mean, eo.nodes_max, ec.nodes_max
            );
        }
        return Some(text);
    }
    f.genus_state.next_trial = lo + 0.15;
    // A rejected trial still cost its iterations: count both sides.
    f.iterations += (open.iterations - f.iterations) + (closed.iterations - f.iterations);
    None
}

/// Attachments pulling every node that no datum claims toward its nearest datum (beyond the paper).
pub fn unclaimed_node_pulls(
    m: &Model,
    grid: NodeGrid,
    data: &[Vec3],
    index: &PointIndex,
    matches: &[Option<Match>],
) -> Vec<Attached> {
    let mut claimed = vec![false; grid.n_nodes()];
    for mm in matches.iter().flatten() {
        claimed[grid.nearest_node(mm.u, mm.v)] = true;
    }
    let mut out = Vec::new();
    for (id, _) in claimed.iter().enumerate().filter(|(_, c)| !**c) {
        let uv = grid.node_uv(id);
        let x = m.position(&uv);
        let Some((k, d2)) = index.nearest(&x) else {
            continue;
        };
        let d = d2.sqrt();
        if d <= 0.0 {
            continue;
        }
        let z = data[k];
        out.push(Attached {
            w: NODE_PULL_WEIGHT,
            z,
            m: Match {
                u: uv.u.theta,
                v: uv.v.theta,
                dist: d,
                dir: (z - x) / d,
            },
        });
    }
    out
}
