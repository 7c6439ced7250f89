//! The schedule: which stages run on which data, for each candidate start, restart and the
//! nested start, up to the kept fit of one model family ([`fit_kind`]) and [`refit`].

use super::error::FitError;
use super::fitter::{Coarse, Fitter};
use super::init::{self, Normalization};
use super::options::{FitOptions, ModelKind};
use super::param::{Stage, StageSet};
use super::prepare::{CompareSet, DataSet, FitData, SetAside};
use super::restart;
use super::result::FitResult;
use super::result::{self, Fitted};
use super::solver::StepState;
use super::stage;
use crate::blend::Shape;
use crate::cloud::PointCloud;
use crate::math::stats::rms;
use crate::model::Model;
use crate::primitive::Primitive;
use rayon::prelude::*;
use std::time::Instant;

/// Iterations of `polish`: on a scan of more than [`COMPARE_MAX`](crate::fit::COMPARE_MAX) data, `final` runs on the
/// comparison set (a seeded random COMPARE_MAX of them) to convergence, then this many
/// iterations on all the data.
///
/// Why: `final` on all of a dense scan was its costliest stage (15–50 passes over every datum),
/// while 20 000 data pin a model of ≤ 31 parameters to a small fraction of their standard
/// errors; the passes on all the data move it the rest of the way (docs/decisions.md, "Dense
/// scans").
pub const POLISH_ITERATIONS: usize = 3;

/// How many candidate starts of a blend continue from the blend stage into the shape stage.
pub const SHAPE_STARTS: usize = 2;

/// Continues fitting from a given model (user units) on new data: one `refit` stage with every
/// parameter free and the genus tests on (e.g. a torus whose data now show no hole).
pub fn refit(
    initial: &Model,
    cloud: &PointCloud,
    opts: &FitOptions,
) -> Result<FitResult, FitError> {
    initial
        .check()
        .map_err(|e| FitError::BadModel(e.to_string()))?;
    // As in `fit`: data far from the origin are moved to it (with the model), then checked.
    let (cloud, shift) = super::prepare::checked(cloud)?;
    let initial = match shift {
        Some(t) => init::scale_model(initial, 1.0, -t),
        None => initial.clone(),
    };
    let norm = Normalization::of(cloud.points()).ok_or(FitError::Degenerate)?;
    let start = Instant::now();
    let data = DataSet::new(cloud.points().iter().map(|p| norm.forward(p)).collect());
    let model = norm.to_fitting(&initial);
    let kind = match &model.shape {
        Shape::Single { .. } => ModelKind::Se,
        Shape::Blend {
            s1: Primitive::Supertoroid(_),
            ..
        } => ModelKind::SeSt,
        Shape::Blend { .. } => ModelKind::SeSe,
    };
    let mut f = Fitter::new(model, opts, start);
    f.genus_state.node_pull = kind == ModelKind::SeSt && opts.genus_change;
    stage::run(&mut f, Stage::Refit, StageSet::All, &data);
    f.genus_state.node_pull = false;
    stage::run(&mut f, Stage::Final, StageSet::All, &data);
    let floor = super::prepare::noise_floor_of(&data, opts.seed);
    let fitted = f.finish(&cloud, &data, norm, kind, floor);
    let mut r = result::build(fitted, SetAside::default(), None, opts, start);
    if let Some(t) = shift {
        r.translate(t);
    }
    Ok(r)
}

/// Fits one model family: [`first_fit`], then, for a fit worth retrying ([`worth_rerun`]),
/// [`with_rerun`].
pub(crate) fn fit_kind(
    cloud: &PointCloud,
    prepared: &FitData,
    opts: &FitOptions,
    kind: ModelKind,
    norm: Normalization,
    start: Instant,
) -> Fitted {
    let mut f = first_fit(prepared, opts, kind, start);
    if worth_rerun(&f, prepared, opts, kind) {
        f = with_rerun(f, prepared, opts, kind, start);
    }
    f.finish(cloud, &prepared.data, norm, kind, prepared.floor)
}

/// One model family's fit with robust weights from the start: [`fit_schedule`], then `final` on
/// all the data (for `se+se` the [`nested_start`] too, kept as [`nested_replaces`] says).
fn first_fit<'o>(
    prepared: &FitData,
    opts: &'o FitOptions,
    kind: ModelKind,
    start: Instant,
) -> Fitter<'o> {
    schedule(prepared, opts, kind, Coarse::Robust, start)
}

/// Whether `f`, a [`first_fit`] of `kind`, is worth the rerun of [`with_rerun`]: restarts are on,
/// no global limit stopped it, and its distances are worth retrying
/// ([`restart::worth_retrying`]). For se+st only as a candidate of `auto`, whose comparison
/// with se and se+se guards against a hole the data do not need (measured with `--model se+st`
/// alone: a one-view box became a torus; in `auto` one-view scans of the gallery rings from 5
/// views × 3 scan seeds end genus 1 in 24 of 30, 20 before, and 20 one-view scans of genus-0
/// gallery shapes all stay genus 0).
fn worth_rerun(f: &Fitter, prepared: &FitData, opts: &FitOptions, kind: ModelKind) -> bool {
    opts.restarts
        && (kind != ModelKind::SeSt || opts.model == ModelKind::Auto)
        && f.stop.is_none()
        && restart::worth_retrying(
            &f.distances(),
            prepared.floor,
            restart::retry_floors(prepared.data.len()),
        )
}

/// `f` fitted again from the start with plain springs before `final` ([`Coarse::Plain`]); the
/// rerun is kept when it is better on all the data by both measures: a lower [`Fitter::score`]
/// and a lower RMS.
///
/// Why: Cauchy weights take their scale from the fit's own median residual, so a part of the
/// object that a start misses is weighted as outliers and stays missed (measured: a one-view
/// tapered rod ended at 1.8 σ, 0.98 σ with plain springs; the YCB screwdriver's shaft, Chamfer
/// to the full truth 1.6 % → 0.55 % full and 2.0 % → 0.72 % one-view). Plain springs everywhere
/// lose elsewhere (measured: 3 of 12 one-view blend and tapered fits that the robust schedule
/// recovers ended at 3–20 σ), hence the choice. By the score alone the plain fit won on scans it
/// fits worse (measured: the YCB banana's RMS 1.97 % → 2.86 % of the diagonal), hence both.
fn with_rerun<'o>(
    f: Fitter<'o>,
    prepared: &FitData,
    opts: &'o FitOptions,
    kind: ModelKind,
    start: Instant,
) -> Fitter<'o> {
    let floor = prepared.floor;
    let plain = schedule(prepared, opts, kind, Coarse::Plain, start);
    // A schedule that a global limit stopped before `final` has no full-data fit to compare.
    let complete = plain.stop.is_none();
    if complete && plain.score(floor) < f.score(floor) && plain.last_rms < f.last_rms {
        plain
    } else {
        f
    }
}

/// The stages of one family with the `coarse` weighting, up to `final` on all the data:
/// [`fit_schedule`] on the subset (with its restarts when `opts.restarts`), then `final` (on a
/// scan of more than [`COMPARE_MAX`](crate::fit::COMPARE_MAX) points: `final` on its comparison
/// set, then `polish` on all of it, [`POLISH_ITERATIONS`]); for `se+se` also the
/// [`nested_start`], compared on all the data (or on the comparison set of a large scan) and kept
/// as [`nested_replaces`] says.
fn schedule<'o>(
    prepared: &FitData,
    opts: &'o FitOptions,
    kind: ModelKind,
    coarse: Coarse,
    start: Instant,
) -> Fitter<'o> {
    let FitData {
        data, sub, floor, ..
    } = prepared;
    let floor = *floor;
    // Starts are compared on the data's own noise scale (`restart::score`); se+st's keep the
    // robust RMS, which its genus rules were measured with.
    let rank_floor = if kind == ModelKind::SeSt { None } else { floor };
    // `final` on `points`; returns the fitter and the step control `final` ended with.
    let final_on = |mut f: Fitter<'o>, points: &DataSet| {
        f.matches.clear();
        f.genus_state.node_pull = false;
        let max_it = f.opts.max_stage_iterations;
        let all = StageSet::All;
        let st = stage::run_from(
            &mut f,
            Stage::Final,
            all,
            points,
            max_it,
            StepState::INITIAL,
        );
        (f, st)
    };
    let compare = prepared.compare();
    // After `final` on a dense scan's comparison set: `polish` on all its data, with the step
    // control `final` ended with.
    let polish = |(mut f, st): (Fitter<'o>, StepState)| {
        if let Some(c) = compare {
            seed_from_compare(&mut f, data, c);
        }
        let all = StageSet::All;
        stage::run_from(&mut f, Stage::Polish, all, data, POLISH_ITERATIONS, st);
        f
    };
    let on_all_data = |f: Fitter<'o>| match compare {
        None => final_on(f, data).0,
        Some(c) => polish(final_on(f, &c.points)),
    };
    // How many noise floors make a fit worth retrying (`restart::retry_floors`).
    let retry_at = restart::retry_floors(data.len());
    let mut f = on_all_data(fit_schedule(
        kind,
        opts,
        sub,
        rank_floor,
        coarse,
        opts.restarts.then_some(retry_at),
        start,
    ));
    if kind == ModelKind::SeSe && opts.nested_start && f.stop.is_none() {
        if let Some(n) = nested_start(opts, sub, rank_floor, coarse, start) {
            let d = f.distances();
            let ((n, st), own) = match compare {
                None => (final_on(n, data), d),
                Some(c) => (
                    final_on(n, &c.points),
                    c.idx.iter().map(|&i| d[i]).collect(),
                ),
            };
            if n.stop.is_none() && nested_replaces(&n.distances(), &own, floor) {
                f = match compare {
                    None => n,
                    Some(_) => polish((n, st)),
                };
            }
        }
    }
    f
}

/// Seeds the matches of `f` on all of `data` from its matches on the comparison set `c` (as
/// `final` on `c` left them): each datum starts from the match of its nearest datum in `c`, so
/// that `polish` begins from converged correspondences. Without this, its first iterations
/// matched from the node seeds, which miss the parts of a small exponent next to its singular
/// lines, and 3 iterations on those matches left the 100k bench bullet at 3 times the RMS of
/// `final` on all the data.
fn seed_from_compare(f: &mut Fitter, data: &DataSet, c: &CompareSet) {
    let index = c.points.index();
    let own = std::mem::take(&mut f.matches);
    f.matches = data
        .par_iter()
        .map(|z| {
            let (j, _) = index.nearest(z)?;
            own.get(j).copied().flatten()
        })
        .collect();
}

/// The nested start of `se+se` on the subset `sub`: the `se` schedule ([`fit_schedule`],
/// without restarts), its model split into the blend that has the same surface
/// ([`init::nested_blend`]), then the `split` stage (everything free). `None` when a global
/// limit stopped the `se` schedule. Without the restarts the one-view bullets pass as often
/// (16 of 18) at half the cost: the `se` fit of a blend's data is poor by nature, so it would
/// always restart.
///
/// Why: the blend's own starts begin from an ellipsoid and fit the blending function before
/// the exponents, and on one view of a shape whose parts differ (a dome on a flat-based
/// cylinder) every one of them can settle with a part missed, while the single superellipsoid
/// settles reliably (one-view tests: 12 of 12) and the blend then only has to separate it into
/// two parts. Measured on one-view bullet scans (the recovery test's poses 0–17): 13 → 16 of 18
/// fitted within 1.2 σ and Chamfer 0.1 of the size (pose 1: 3.8 σ → 1.03 σ).
fn nested_start<'o>(
    opts: &'o FitOptions,
    sub: &DataSet,
    floor: Option<f64>,
    coarse: Coarse,
    start: Instant,
) -> Option<Fitter<'o>> {
    let mut f = fit_schedule(ModelKind::Se, opts, sub, floor, coarse, None, start);
    if f.stop.is_some() {
        return None;
    }
    let single = f.model.clone();
    f.model = init::nested_start_model(&single, opts)?;
    // The trace so far holds the single model's parameters: recorded as the blends with the
    // same surfaces, so that every record has the final layout.
    for t in &mut f.trace {
        let mut m = single.clone();
        m.set_params(&t.q);
        t.q = init::nested_start_model(&m, opts)?.params();
    }
    f.matches.clear();
    f.last_attach = None;
    // The same surface as the se fit's last attachment, so its RMS is the blend's.
    f.record(Stage::Split, "nested start: the se fit split into a blend");
    stage::run(&mut f, Stage::Split, StageSet::All, sub);
    Some(f)
}

/// Whether the nested start's fit replaces the fit of the blend's own starts, from their
/// distances `nested` and `own` to the same data after `final`: the nested fit is not poor
/// ([`restart::is_poor`]: it explains the data to their noise floor), and it is better by both
/// the [`restart::score`] and the RMS (the RMS alone where the data have no noise floor).
///
/// Why *not poor*: where a blend cannot explain the data either way (a mug's handle, a chain),
/// a closer fit of one view says nothing about the hidden side (measured, YCB one-view scans
/// with `se+se`: by score and RMS alone the nested fit won on the mug and the chain, and their
/// Chamfer to the full truth went 5.4 → 10.3 % and 2.5 → 3.5 % of the diagonal).
fn nested_replaces(nested: &[f64], own: &[f64], floor: Option<f64>) -> bool {
    let score = |d: &[f64]| floor.map_or_else(|| rms(d), |fl| restart::score(d, fl));
    !restart::is_poor(nested, floor) && score(nested) < score(own) && rms(nested) < rms(own)
}

/// The schedule up to `final` on the subset `sub`: every candidate start through the cheap
/// stages, the best through `shape`, and with `restarts` = `Some(k)` a best whose score is
/// above k noise floors restarted from turned frames ([`restart::worth_retrying`]).
fn fit_schedule<'o>(
    kind: ModelKind,
    opts: &'o FitOptions,
    sub: &DataSet,
    floor: Option<f64>,
    coarse: Coarse,
    restarts: Option<f64>,
    start: Instant,
) -> Fitter<'o> {
    let blended = kind != ModelKind::Se;
    // Every start runs the cheap stages (rough, blend). For se+se only the SHAPE_STARTS with the
    // lowest robust RMS after the blend stage run the long `shape` stage: the blend stage has
    // seen which end is which. A single primitive keeps all: its rough stage fits an ellipsoid
    // (ε = 1), which cannot tell which axis should carry ε1 (measured: pruning after `rough`
    // failed a random-pose superellipsoid, rms 2.5 σ).
    let frames = init::candidate_frames(sub, blended, opts.bend);
    let models = frames
        .into_iter()
        .map(|(rot, a)| init::initial_model(kind, opts, rot, a));
    let mut starts = opening_stages_all(models, kind, opts, sub, coarse, start);
    // Stable sort: ties keep the candidate order (deterministic). Not for se+st: its hole trial
    // runs in the shape stage, so after `blend` a start that will open the hole looks no better
    // than one that will not (measured: pruning to 2 starts took the single-view ring grid from
    // 5 of 8 to 1 of 8).
    if blended && kind != ModelKind::SeSt {
        starts.sort_by(|a, b| a.last_wrms.total_cmp(&b.last_wrms));
        starts.truncate(SHAPE_STARTS);
    }
    let mut best = best_after_shape(starts, sub, floor);
    // A poor best is restarted from turned frames (`restart`). Not for se+st: a restart of a
    // torus would have to repeat the genus change.
    let retry = restarts.filter(|_| kind != ModelKind::SeSt && best.stop.is_none());
    if retry.is_some_and(|k| restart::worth_retrying(&best.distances(), floor, k)) {
        let turned = restart::tilted(&best.model);
        let tries = opening_stages_all(turned, kind, opts, sub, coarse, start);
        let again = best_after_shape(tries, sub, floor);
        if again.score(floor) < restart::GAIN * best.score(floor) {
            best = again;
        }
    }
    best
}

/// The cheap stages of one start on the subset: `rough`, then `deform` (with `--deform`), then
/// `blend` (for blends; se+st first gives the torus the rough spheroid's extents).
fn opening_stages<'o>(
    model: Model,
    kind: ModelKind,
    opts: &'o FitOptions,
    sub: &DataSet,
    coarse: Coarse,
    start: Instant,
) -> Fitter<'o> {
    let mut f = Fitter::new(model, opts, start);
    f.coarse = coarse;
    f.genus_state.node_pull = kind == ModelKind::SeSt && opts.genus_change;
    f.record_initial(sub);
    stage::run(&mut f, Stage::Rough, StageSet::Rough, sub);
    if opts.taper || opts.bend {
        stage::run(&mut f, Stage::Deform, StageSet::Deform, sub);
    }
    if kind == ModelKind::SeSt {
        f.copy_sizes_to_torus();
    }
    if kind != ModelKind::Se {
        stage::run(&mut f, Stage::Blend, StageSet::Blend, sub);
    }
    f
}

/// [`opening_stages`] for each model, keeping the starts up to the first that a global limit
/// ends. The starts are independent and run in parallel: each fitter is deterministic whatever
/// the thread count (its sums run over fixed chunks), so the result is that of running them in
/// turn (with a time limit, more of them may have run when it strikes).
fn opening_stages_all<'o>(
    models: impl IntoIterator<Item = Model>,
    kind: ModelKind,
    opts: &'o FitOptions,
    sub: &DataSet,
    coarse: Coarse,
    start: Instant,
) -> Vec<Fitter<'o>> {
    let models: Vec<Model> = models.into_iter().collect();
    let mut out: Vec<Fitter<'o>> = models
        .into_par_iter()
        .map(|m| opening_stages(m, kind, opts, sub, coarse, start))
        .collect();
    if let Some(first_stopped) = out.iter().position(|f| f.stop.is_some()) {
        out.truncate(first_stopped + 1);
    }
    out
}

/// Runs the `shape` stage on each start (in parallel, as [`opening_stages_all`]) and keeps the
/// one with the lowest [`Fitter::score`] (the first on ties), taking the starts in turn and
/// stopping at one that a global limit ends.
fn best_after_shape<'o>(starts: Vec<Fitter<'o>>, sub: &DataSet, floor: Option<f64>) -> Fitter<'o> {
    let shaped: Vec<(f64, Fitter<'o>)> = starts
        .into_par_iter()
        .map(|mut f| {
            stage::run(&mut f, Stage::Shape, StageSet::All, sub);
            (f.score(floor), f)
        })
        .collect();
    let mut best: Option<(f64, Fitter)> = None;
    for (score, f) in shaped {
        if best.as_ref().is_none_or(|(b, _)| score < *b) {
            best = Some((score, f));
        }
        if best.as_ref().is_some_and(|(_, b)| b.stop.is_some()) {
            break;
        }
    }
    best.expect("at least one candidate").1
}
