//! The stages of a fit as values: [`Stage`] names one, [`StageRun`] runs it one iteration at a
//! time (argmin's init / next_iter / terminate), and [`StageEnd`] says why it ended.

use super::fitter::{Coarse, Fitter, StageRecord};
use super::genus;
use super::limits::{A_MAX, A_MIN};
use super::options::{Correspondence, Solver};
use super::param::{Stage, StageSet};
use super::prepare::DataSet;
use super::report::{StageEnd, StopReason};
use super::solver::{self, Residual, StepState};
use super::trial;
use crate::model::Model;
use crate::primitive::Uv;

/// Relative energy decrease that counts as progress in `stalled`. (Measured: a best-RMS-with-
/// patience rule ends the stages of a 20 %-outlier fit too early, because reweighting makes the
/// RMS drift.)
pub const STALL_TOL: f64 = 1e-6;

/// The paper's integrator has converged when the model has come to rest: its last
/// [`STALL_PATIENCE`] steps together moved no matched model point farther than this (normalised
/// units: 1e−3 of the data's RMS radius).
pub const REST_MOVE: f64 = 1e-3;

/// Iterations over which `stalled` and `at_rest` look back.
pub const STALL_PATIENCE: usize = 5;

/// Rejected steps in a row after which a stage gives up ([`StageEnd::NoProgress`]).
pub const MAX_FAILS: usize = 3;

/// Iterations of the `final` stage that re-anchor every datum at its nearest node.
pub const FINAL_REFRESH: usize = 3;

/// Whether the model is at rest (the dynamics' convergence test, see [`REST_MOVE`]). The energy
/// test of `stalled` does not fit the explicit integrator: its steps are small, and re-matching
/// and re-weighting change the energy of one iteration more than a step does (measured: it ended
/// an ε = 0.1 cylinder at 10 σ, where the model was still moving towards the flat ends).
fn at_rest(moves: &[f64]) -> bool {
    let n = moves.len();
    n > STALL_PATIENCE && moves[n - STALL_PATIENCE..].iter().sum::<f64>() < REST_MOVE
}

/// Whether a stage's energies (one per iteration) have stopped falling (the LM test): the last
/// is not lower than the one [`STALL_PATIENCE`] iterations before by the relative amount
/// [`STALL_TOL`].
fn stalled(history: &[f64]) -> bool {
    let n = history.len();
    n > STALL_PATIENCE && {
        let then = history[n - 1 - STALL_PATIENCE];
        then - history[n - 1] <= STALL_TOL * then.abs()
    }
}

/// One stage of one fitter in progress: [`StageRun::start`], then [`StageRun::next_iter`] until
/// it returns a [`StageEnd`], then [`StageRun::finish`]. The run holds the stage's own state
/// (step control, energy and motion history); the fitter holds the model.
#[derive(Debug, Clone)]
pub(crate) struct StageRun {
    stage: Stage,
    set: StageSet,
    max_it: usize,
    /// Iterations done in this run.
    it: usize,
    st: StepState,
    /// Energy after each step (the LM convergence test).
    history: Vec<f64>,
    /// How far each step moved the model (the dynamics' rest test).
    moves: Vec<f64>,
    /// Rejected steps in a row.
    fails: usize,
    /// The fitter's iteration count when the run started.
    first: usize,
    /// The fitter's trace length when the run started.
    trace_start: usize,
    /// The fitter's plain-springs flag before the run (restored by `finish`).
    saved_plain: bool,
    /// Trust radius of a step (`None`: unwatched).
    trust: Option<f64>,
    kind: Residual,
    lm: bool,
}

impl StageRun {
    /// Starts `stage` (moving `set`, at most `max_it` iterations) on `f`; `None` when a global
    /// limit has already stopped the fitter (the stage is then not run or reported).
    pub(crate) fn start(
        f: &mut Fitter,
        stage: Stage,
        set: StageSet,
        max_it: usize,
    ) -> Option<Self> {
        if f.stop.is_some() {
            return None;
        }
        // A stage starts from no matches (its data may be new), except `polish`, whose matches
        // are seeded from `final`'s on the comparison set.
        if stage != Stage::Polish {
            f.matches.truncate(0);
        }
        let kind = match f.opts.correspondence {
            Correspondence::Surface => Residual::Projected,
            Correspondence::Node => Residual::Full,
        };
        let lm = f.opts.solver == Solver::Lm;
        // The trust radius guards the deformation fits, where it was measured to matter (see
        // `solver::MAX_MOVE`); on the default models it only changed which local minimum real
        // scans settle in, better for some and worse for others, and slowed the reverse genus
        // change, so they step freely.
        // The dynamics' rest test reads how far each step moved: watched without a bound.
        let trust = if f.opts.taper || f.opts.bend {
            Some(solver::MAX_MOVE)
        } else if !lm {
            Some(f64::INFINITY)
        } else {
            None
        };
        // The paper's integrator fits the coarse stages with plain springs and weights robustly
        // only in `final`: its steps are small, and over its many iterations the MAD scale of
        // the residuals shrinks faster than the model moves, so Cauchy weights starve the parts
        // still far from the data (measured on an ε = 0.1 cylinder: the weighted RMS fell while
        // the RMS rose, and 2 of 4 seeds ended at 5–11 σ with the flat ends unfitted).
        let saved_plain = f.plain_springs;
        if (!lm || f.coarse == Coarse::Plain) && !stage.always_robust() {
            f.plain_springs = true;
        }
        Some(Self {
            stage,
            set,
            max_it,
            it: 0,
            st: StepState::INITIAL,
            history: Vec::new(),
            moves: Vec::new(),
            fails: 0,
            first: f.iterations,
            trace_start: f.trace.len(),
            saved_plain,
            trust,
            kind,
            lm,
        })
    }

    /// Runs one iteration on `f` (correspond, step, project, genus test, trace record), or
    /// returns why the stage is over: before an iteration when a budget is spent, after one
    /// when the stage converged or stopped progressing.
    pub(crate) fn next_iter(&mut self, f: &mut Fitter, data: &DataSet) -> Option<StageEnd> {
        if self.it >= self.max_it {
            return Some(StageEnd::IterationCap);
        }
        if f.out_of_budget() {
            return Some(match f.stop {
                Some(StopReason::TimeLimit) => StageEnd::TimeLimit,
                _ => StageEnd::IterationLimit,
            });
        }
        // Re-anchor every datum at its nearest node each iteration. Measured: a warm start
        // alone on every 2nd or 3rd iteration ruins the 20 %-outlier fit (inlier RMS 11×
        // worse) and the hammer scan, for a 10–25 % saving. The `final` stage starts from a
        // converged subset fit: after FINAL_REFRESH re-anchored iterations its data keep their
        // warm matches (the nearest node stays the fallback when it is closer); measured on
        // the suite and the real scans: same quality, 21 % fewer closest-point solves.
        // `polish` starts from matches seeded from `final`'s: warm from the first iteration.
        let refresh = match self.stage {
            Stage::Final => self.it < FINAL_REFRESH,
            Stage::Polish => false,
            _ => true,
        };
        f.opts.progress.say(|| {
            let (name, n, it) = (self.stage.name(), data.len(), self.it + 1);
            format!("stage {name} ({n} points), iteration {it}")
        });
        let Some(attached) = f.attach_in_time(data, refresh) else {
            return Some(StageEnd::TimeLimit);
        };
        self.it += 1;
        let active = f.active(self.set);
        let project = |m: &mut Model| {
            m.project(A_MIN, A_MAX);
            genus::apply_fixed(m);
        };
        // The node mesh is watched too (it can refold within a stage: built per step).
        let probes: Vec<Uv> = match self.trust {
            Some(_) => (0..f.grid.n_nodes()).map(|k| f.grid.node_uv(k)).collect(),
            None => Vec::new(),
        };
        let watch = self.trust.map(|radius| solver::Watch {
            radius,
            probes: &probes,
        });
        let out = solver::step(
            &mut f.model,
            &attached,
            watch,
            &active,
            self.kind,
            self.lm,
            &mut self.st,
            &project,
        );
        f.iterations += 1;
        let mut event = if f.opts.genus_change {
            trial::check(f, self.stage, data)
        } else {
            None
        };
        if f.opts.genus_change && self.stage.may_open_hole() && event.is_none() {
            // The hole trial: each side runs its stages to their end, then the trial decides.
            if let Some(mut t) = trial::begin(f, self.stage, self.set, data) {
                for (side, runs) in t.sides() {
                    for &(stage, set) in runs {
                        run(side, stage, set, data);
                    }
                }
                event = trial::decide(f, t, data);
            }
            if event.is_some() {
                self.history.clear(); // energies of the other genus are not comparable
                self.moves.clear();
                self.st = StepState::INITIAL;
            }
        }
        f.push_trace(self.stage, event);
        self.fails = if out.accepted { 0 } else { self.fails + 1 };
        self.history.push(out.e_after);
        self.moves.push(out.moved);
        let settled = if self.lm {
            stalled(&self.history)
        } else {
            at_rest(&self.moves)
        };
        if self.fails >= MAX_FAILS {
            Some(StageEnd::NoProgress)
        } else if settled && !f.genus_state.pending() {
            Some(StageEnd::Converged)
        } else {
            None
        }
    }

    /// Ends the run: restores the weighting, attaches the data to the final model, and records
    /// the stage (iterations, data, RMS, `end`) in the report and on its last trace record.
    pub(crate) fn finish(self, f: &mut Fitter, data: &DataSet, mut end: StageEnd) {
        f.plain_springs = self.saved_plain;
        if f.attach_in_time(data, true).is_none() {
            end = StageEnd::TimeLimit; // its last attachment was cut
        }
        if f.trace.len() > self.trace_start {
            if let Some(t) = f.trace.last_mut() {
                t.stage_end = Some(end);
            }
        }
        f.stages.push(StageRecord {
            stage: self.stage,
            iterations: f.iterations - self.first,
            points: data.len(),
            rms: f.last_rms,
            end,
        });
    }
}

/// Runs `stage` on `f` from start to end ([`StageRun`]), at most
/// [`FitOptions::max_stage_iterations`](super::options::FitOptions::max_stage_iterations)
/// iterations; nothing when a global limit has already stopped the fitter.
pub(crate) fn run(f: &mut Fitter, stage: Stage, set: StageSet, data: &DataSet) {
    run_from(
        f,
        stage,
        set,
        data,
        f.opts.max_stage_iterations,
        StepState::INITIAL,
    );
}

/// [`run`] for at most `max_it` iterations, its step control starting from `st` (a stage that
/// continues another on more data keeps its step size); returns the step control at its end.
pub(crate) fn run_from(
    f: &mut Fitter,
    stage: Stage,
    set: StageSet,
    data: &DataSet,
    max_it: usize,
    st: StepState,
) -> StepState {
    let Some(mut run) = StageRun::start(f, stage, set, max_it) else {
        return st;
    };
    run.st = st;
    let end = loop {
        if let Some(end) = run.next_iter(f, data) {
            break end;
        }
    };
    let st = run.st;
    run.finish(f, data, end);
    st
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::{fit, FitOptions, ModelKind};

    fn sphere_scan() -> crate::cloud::PointCloud {
        let truth = crate::gallery::by_name("sphere").expect("gallery sphere");
        let pts = crate::synth::sample_surface(&truth, 300, 0.005, 1).expect("sample");
        crate::cloud::PointCloud::from_points_dropping_nonfinite(
            pts.into_iter().map(|s| s.point).collect(),
        )
        .0
    }

    /// Every stage reports why it ended, in the report and on its last trace record: with a
    /// budget of 2 iterations per stage every stage ends at its cap; with 3 iterations for the
    /// whole fit the stage that runs out ends at the fit's limit.
    #[test]
    fn each_stage_reports_why_it_ended() {
        let cloud = sphere_scan();
        let mut opts = FitOptions::DEFAULT.with_model(ModelKind::Se);
        opts.max_stage_iterations = 2;
        let r = fit(&cloud, &opts).expect("fit");
        assert!(!r.report.stages.is_empty());
        for s in &r.report.stages {
            assert_eq!(s.end, Some(StageEnd::IterationCap), "{}", s.name);
        }
        let ends: Vec<_> = r.trace.iter().filter_map(|t| t.stage_end).collect();
        assert_eq!(ends.len(), r.report.stages.len());
        for (i, t) in r.trace.iter().enumerate() {
            let last_of_stage = r.trace.get(i + 1).is_none_or(|n| n.stage != t.stage);
            assert_eq!(
                t.stage_end.is_some(),
                last_of_stage && t.stage != "initial",
                "{i}"
            );
        }

        let opts = FitOptions::DEFAULT
            .with_model(ModelKind::Se)
            .with_max_iterations(3)
            .expect("valid");
        let r = fit(&cloud, &opts).expect("fit");
        let last = r.report.stages.last().expect("a stage ran");
        assert_eq!(last.end, Some(StageEnd::IterationLimit));
        assert_eq!(
            r.trace.last().and_then(|t| t.stage_end),
            Some(StageEnd::IterationLimit)
        );

        // Unlimited, the stages of this easy fit converge.
        let r = fit(&cloud, &FitOptions::DEFAULT.with_model(ModelKind::Se)).expect("fit");
        assert!(r
            .report
            .stages
            .iter()
            .all(|s| s.end == Some(StageEnd::Converged)));
    }
}
