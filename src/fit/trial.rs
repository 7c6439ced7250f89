//! The genus rules applied to a fitter (the rules themselves are [`genus`]'s, on a model and its
//! [`GenusState`](genus::GenusState)): the genus test after each step ([`check`]: shutting an
//! unsupported hole, switching genus) and the hole trial (beyond the paper, spec §8). When a
//! genus-0 se+st model looks like a ring (both ends of α near 1, or both poles over empty
//! space), the trial fits a torus opened from it and the closed model side by side, each on its
//! own clone of the fitter ([`begin`] makes them and says which stages each runs; the stage
//! runner runs them, `stage::StageRun::next_iter`), and [`decide`] keeps the torus only if the
//! data prefer it (`TwoSided::beats`) and its hole opened.

use super::fitter::Fitter;
use super::genus::{self, open_shell, DWELL, POLE_GAP};
use super::param::{Stage, StageSet};
use super::prepare::DataSet;
use super::report::GenusEvent;
use crate::blend::Shape;
use crate::model::{Genus, Model};
use crate::primitive::Primitive;

/// Both end control values at or above this start a trial opening of the hole.
pub const TRIAL_C: f64 = 0.35;
/// The opened model must bring the two-sided error below this fraction of the closed one's.
pub const TRIAL_GAIN: f64 = 0.8;

/// The opened model is also kept when it brings the mean squared datum distance alone below this
/// fraction of the closed one's (`TwoSided::beats`).
pub const DATA_GAIN: f64 = 0.5;

/// The data must have pulled the hole open to at least this half-width (relative to the model
/// size) during the trial: a hole that stays shut is no hole.
pub const HOLE_MIN: f64 = 0.05;

/// Most unsupported-poles trials per fit (beyond the paper, like the trial itself). The first
/// runs as soon as both poles span empty space; a second runs [`DWELL`] iterations later only if
/// the first one's torus beat the closed model (`TwoSided::beats`) while its hole stayed narrower
/// than [`HOLE_MIN`]: the data favour a torus, but the closed model it was opened from was still
/// too far from them (measured on the
/// one-view ring hole 1.8, ε1 0.3, 60°: a slit a4 ≈ 110, a5 ≈ 1.04 on the first trial; a round
/// hole on the second, 50 iterations later, fitted to 0.303 against the true 0.286). Measured
/// over the 8 single-view rings × scan seeds 1–11 (88 fits): 73 passed with one trial, 79 with
/// this retry (on seeds 1–5 and 11 alone: 41, 44, and 43 of 48 with up to 3 trials). On the
/// gallery sphere, bullet, light bulb and box (scan seeds 3–10, a full scan and two one-view
/// scans each: 96 fits) 5 fits ended genus 1 with one trial and 6 with the retry, all one-view
/// scans but one (a full box scan, seed 7, with one trial); all 6 were open shells, which are
/// now refused ([`open_shell`]: none of the 96 ends genus 1).
pub const POLE_TRIALS: usize = 2;

/// The genus test after a step ([`genus::shut_unsupported_hole`], [`genus::switch_due`]);
/// returns an event text when the genus switched or an unsupported hole starts to shut.
pub(crate) fn check(f: &mut Fitter, stage: Stage, data: &DataSet) -> Option<String> {
    let closing = genus::shut_unsupported_hole(&mut f.model, f.grid, &mut f.genus_state, data);
    let switched = genus::switch_due(&f.model, &mut f.genus_state).map(|(new, text)| {
        switch(f, new, stage, &text);
        text
    });
    switched.or(closing)
}

/// Switches `f` to genus `new` ([`genus::refold`]) and records the event with the refold's own
/// node displacement (zero by construction).
fn switch(f: &mut Fitter, new: Genus, stage: Stage, trigger: &str) {
    let jump = genus::refold(&mut f.model, &mut f.grid, new);
    f.events.push(GenusEvent {
        iteration: f.iterations,
        stage: stage.name().into(),
        genus: new.into(),
        trigger: trigger.into(),
        refold_jump: jump,
    });
    f.genus_state.switched();
}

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

/// Whether the supertoroid component of `m` is an [`open_shell`] (false without one).
fn model_is_shell(m: &Model) -> bool {
    match &m.shape {
        Shape::Blend {
            s1: Primitive::Supertoroid(t),
            ..
        } => open_shell(t),
        _ => false,
    }
}

/// True when both poles of the genus-0 mesh are farther than [`POLE_GAP`] × size from every
/// datum: the sphere's caps then span a hole that the data do not support (a ring seen from any
/// side, or a flat ring whose caps have no reason to dimple).
fn poles_unsupported(f: &mut Fitter, data: &DataSet) -> bool {
    let index = data.index();
    let size = f.model.size();
    let grid = f.grid;
    [0, grid.n_nodes() - 1].iter().all(|&id| {
        let x = f.model.position(&grid.node_uv(id));
        index
            .nearest(&x)
            .is_some_and(|(_, d2)| d2.sqrt() > POLE_GAP * size)
    })
}

/// Two-sided error of a fitter on `data`: mean squared datum→surface distance plus mean squared
/// node→nearest-datum distance. The second term is what tells an empty hole from a membrane
/// spanning it: data→model distances alone cannot (no datum lies on the membrane).
fn two_sided(f: &mut Fitter, data: &DataSet) -> TwoSided {
    f.attach(data, true);
    let d: f64 = f
        .matches
        .iter()
        .map(|m| m.map_or(0.0, |m| m.dist * m.dist))
        .sum::<f64>()
        / data.len().max(1) as f64;
    let index = data.index();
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
    /// [`TRIAL_GAIN`], or the worst node gap does while the data are fitted as well (within 5 %),
    /// or the data error alone drops below [`DATA_GAIN`] of the closed one's. The last clause is
    /// for one-view scans: the torus's unseen half lies far from every datum, so its node gaps
    /// exceed those of a closed model collapsed onto the seen patch (measured: opened data error
    /// 6–24× lower, node gap² mean 3–7× higher, rejected); on the 24 single-view rings it raised
    /// the pass count from 10 to 14.
    fn beats(&self, closed: &TwoSided) -> bool {
        let mean = self.data + self.nodes_mean < TRIAL_GAIN * (closed.data + closed.nodes_mean);
        let gap = self.nodes_max < TRIAL_GAIN * closed.nodes_max && self.data <= 1.05 * closed.data;
        let data = self.data < DATA_GAIN * closed.data;
        mean || gap || data
    }
}

/// Beyond the paper: once both ends of α are well on their way to 1 (≥ [`TRIAL_C`]), or
/// (in a stage moving every parameter, at most [`POLE_TRIALS`] times) both poles span empty space
/// ([`POLE_GAP`]), try the
/// switch — pinch, refold as a torus, let the data pull the hole open with plain springs until
/// the stage converges — against staying genus 0 as long, and keep the torus only if the hole
/// opened (≥ [`HOLE_MIN`]) and `TwoSided::beats` holds ([`decide`]). Returns the trial to run,
/// or `None` when none is due.
///
/// The trial torus is fitted as it would be once accepted, with node pulls only toward
/// unexplained data ([`GenusState::only_unexplained`](genus::GenusState::only_unexplained));
/// pulling its unseen half onto the seen data flattened it before the comparison was made. A trial started in a stage that moves every
/// parameter first runs the paper's hole stage (spec §6.6 S3: the `blend` set, which holds a4 and
/// a5, with s1's sizes and every ε fixed) and only then the full set: opening the hole with
/// everything free let the step drive ε and the sizes to their bounds and the hole to a slit
/// (measured on one-view rings: a5 ≈ 9 with a4 ≈ 1.1, ε at 0.1 and 2). Measured over the 8
/// single-view rings × scan seeds 1–5 and 11: 26 of 48 passed before, 32 with the pulls rule
/// alone, 26 with the hole stage alone, 41 with both.
pub(crate) fn begin<'o>(
    f: &mut Fitter<'o>,
    stage: Stage,
    set: StageSet,
    data: &DataSet,
) -> Option<Trial<'o>> {
    let Shape::Blend {
        s1: Primitive::Supertoroid(_),
        alpha,
        ..
    } = &f.model.shape
    else {
        return None;
    };
    let (c0, cl) = alpha.ends();
    let lo = c0.min(cl);
    if f.model.genus != Genus::Zero {
        return None;
    }
    let dimpled = lo >= TRIAL_C.max(f.genus_state.next_trial);
    let g = &f.genus_state;
    let pole_trial = g.pole_trials == 0
        || (g.pole_trials < POLE_TRIALS
            && g.narrow_hole
            && f.iterations >= g.pole_trial_at + DWELL);
    let unsupported = set == StageSet::All && pole_trial && poles_unsupported(f, data);
    if !dimpled && !unsupported {
        return None;
    }
    if unsupported {
        f.genus_state.pole_trials += 1;
        f.genus_state.pole_trial_at = f.iterations;
    }
    let why = if dimpled {
        "both poles dimpled"
    } else {
        "both poles span empty space"
    };
    let text = format!(
        "trial ({why}): genus 0 -> 1 at c0 = {:.4}, cL = {:.4}",
        c0, cl
    );
    let mut open = f.clone();
    switch(&mut open, Genus::One, stage, &text);
    open.genus_state.node_pull = true;
    // The trial torus is fitted as an accepted one is (`GenusState::only_unexplained`).
    open.genus_state.hole_accepted = true;
    open.plain_springs = true;
    let mut open_runs = Vec::new();
    if set == StageSet::All {
        open_runs.push((Stage::Hole, StageSet::Blend));
    }
    open_runs.push((Stage::Hole, set));
    let mut closed = f.clone();
    closed.genus_state.next_trial = f64::INFINITY;
    Some(Trial {
        open,
        open_runs,
        closed,
        closed_runs: vec![(stage, set)],
        text,
        lo,
    })
}

/// A hole trial under way ([`begin`]): the torus opened from the fitter and the closed model,
/// each on its own clone, with the stages each runs before [`decide`] compares them. The trial
/// says what to run; the stage runner runs it.
pub(crate) struct Trial<'o> {
    /// The opened torus (plain springs while its hole is pulled open).
    open: Fitter<'o>,
    /// The stages `open` runs, in order.
    open_runs: Vec<(Stage, StageSet)>,
    /// The model kept genus 0 (no further trial on it).
    closed: Fitter<'o>,
    /// The stages `closed` runs: the stage the trial started in, as long.
    closed_runs: Vec<(Stage, StageSet)>,
    /// The event text.
    text: String,
    /// min(c_0, c_L) of the closed model when the trial started.
    lo: f64,
}

impl<'o> Trial<'o> {
    /// Each side with the stages it runs, in order: the opened torus, then the closed model.
    pub(crate) fn sides(&mut self) -> [(&mut Fitter<'o>, &[(Stage, StageSet)]); 2] {
        [
            (&mut self.open, &self.open_runs),
            (&mut self.closed, &self.closed_runs),
        ]
    }
}

/// Ends a trial whose sides have run their stages ([`Trial::sides`]): replaces `f` by the
/// opened torus when the data prefer it (`TwoSided::beats`), its hole opened (≥ [`HOLE_MIN`])
/// and its tube is no [`open_shell`], and returns the event text; otherwise keeps `f` genus 0,
/// counts both sides' iterations and raises the bar for the next trial.
pub(crate) fn decide<'o>(f: &mut Fitter<'o>, t: Trial<'o>, data: &DataSet) -> Option<String> {
    let Trial {
        mut open,
        mut closed,
        text,
        lo,
        ..
    } = t;
    open.plain_springs = false;
    let (eo, ec) = (two_sided(&mut open, data), two_sided(&mut closed, data));
    let hole = open_hole_width(&open.model) / open.model.size().max(1e-300);
    if eo.beats(&ec) && hole >= HOLE_MIN && !model_is_shell(&open.model) {
        let node_pull = f.genus_state.node_pull;
        *f = open;
        f.genus_state.node_pull = node_pull;
        f.genus_state.hole_accepted = true;
        if let Some(e) = f.events.last_mut() {
            e.trigger =
                format!(
                "{text}; kept: data {:.3e} vs {:.3e}, node gap² mean {:.3e} vs {:.3e}, max {:.3e} vs {:.3e}; hole {hole:.3} of the size",
                eo.data, ec.data, eo.nodes_mean, ec.nodes_mean, eo.nodes_max, ec.nodes_max
            );
        }
        return Some(text);
    }
    f.genus_state.narrow_hole = eo.beats(&ec);
    f.genus_state.next_trial = lo + 0.15;
    // A rejected trial still cost its iterations: count both sides.
    f.iterations += (open.iterations - f.iterations) + (closed.iterations - f.iterations);
    None
}
