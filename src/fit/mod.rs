//! Physics-based fitting of blended models to range data (paper §4–5, spec §6–§9).
//!
//! [`fit`] is the one-shot entry point. Pipeline:
//! 1. normalise the data (unit RMS radius, spec §6.7);
//! 2. for each candidate start ([`init::candidate_frames`]): `rough` (pose + s2 sizes) →
//!    `blend` (+ blending function) on a seeded 1/10 subset (at most [`SUBSET_MAX`] points);
//!    then `shape` (everything) for all starts of `se` and `se+st`, or for the
//!    [`SHAPE_STARTS`] `se+se` starts with the lowest robust subset RMS;
//! 3. keep the candidate with the lowest robust subset RMS and run `final` with all data;
//!    for `se+se` also fit the nested start (the `se` fit split into a blend,
//!    [`init::nested_blend`]) through `final`, and keep it when it explains the data better
//!    (`nested_start`);
//! 4. map back to user units, compute error figures and standard errors.
//!
//! Each iteration: correspondences ([`correspond`]) → frozen-match step ([`solver::step`]) →
//! projection onto the constraints → genus test ([`genus`]).

pub mod clutter;
pub mod correspond;
pub mod genus;
pub mod init;
pub mod options;
mod param;
pub mod report;
pub mod restart;
pub mod solver;
mod stage;
pub mod view;

pub use options::{Correspondence, FitOptions, ModelKind, OptionError, Robust, Solver};
pub use report::{FitReport, StopReason, TraceRecord};
pub use stage::StageEnd;
pub use stage::{FINAL_REFRESH, REST_MOVE, STALL_PATIENCE, STALL_TOL};

use crate::blend::{BlendFunction, Shape};
use crate::cloud::PointCloud;
use crate::deform::Deformation;
use crate::math::Vec3;
use crate::mesh::{NodeGraph, NodeGrid};
use crate::model::{Genus, Model};
use crate::pose::Pose;
use crate::primitive::{Primitive, Superellipsoid, Supertoroid};
use crate::spatial::PointIndex;
use correspond::Match;
use init::Normalization;
use param::{param_ids, Part, StageSet};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rayon::prelude::*;
use report::{CandidateReport, GenusEvent, ParamReport, StageReport};
use solver::{Attached, Residual};
use stage::Stage;
use std::sync::{Arc, OnceLock};
use std::time::Instant;

/// How many candidate starts of a blend continue from the blend stage into the shape stage.
pub const SHAPE_STARTS: usize = 2;

/// Fewest valid points accepted by [`fit`].
pub const MIN_POINTS: usize = 10;
/// Smallest size a_min in the normalised frame (1e−3 of the RMS radius).
pub const A_MIN: f64 = 1e-3;
/// Largest size in the normalised frame: 10 RMS radii. A semi-axis longer than that reaches far
/// beyond every datum (no surface of the data is that far from their centroid), so no data
/// support it; without the bound a cluttered scan can grow a huge flat side through a table.
pub const A_MAX: f64 = 10.0;

/// Why a fit could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// Fewer than [`MIN_POINTS`] valid points.
    #[error("{got} valid points; a fit needs at least {MIN_POINTS}")]
    TooFewPoints {
        /// Valid points given.
        got: usize,
    },
    /// All points coincide (zero extent) or coordinates overflow.
    #[error("the points have no extent (all identical) or overflow f64")]
    Degenerate,
    /// The starting model of [`refit`] is invalid.
    #[error("starting model: {0}")]
    BadModel(String),
}

/// A fitted model with its report and per-iteration trace.
#[derive(Debug, Clone)]
pub struct FitResult {
    /// The model in user units.
    pub model: Model,
    /// The node grid (resolution and final folding).
    pub grid: NodeGrid,
    /// The report.
    pub report: FitReport,
    /// One record per iteration.
    pub trace: Vec<TraceRecord>,
    /// How the model and the data cover each other at the end.
    pub coverage: Coverage,
}

/// How a fitted model and its data cover each other (input units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coverage {
    /// Mean distance from a datum to the model (the report's `rms` is the root mean square).
    pub data_to_surface: f64,
    /// Mean distance from the model's surface to the nearest datum, area-weighted
    /// ([`view::surface_to_data`] on a 33×33 node mesh of the model).
    pub surface_to_data: f64,
    /// Length of the mean outward normal at the data's matches ([`view::view_strength`]): about 0
    /// for a scan seen all round, above [`view::VIEW_MIN`] for one view.
    pub view_strength: f64,
}

impl Coverage {
    /// The symmetric mean distance between data and model, `(data_to_surface +
    /// surface_to_data) / 2` (a Chamfer distance between the data and the model's surface).
    pub fn two_sided(&self) -> f64 {
        0.5 * (self.data_to_surface + self.surface_to_data)
    }
}

/// Node mesh resolution of [`Coverage::surface_to_data`].
const COVERAGE_MESH: usize = 33;

/// Fits `cloud` with `opts`. Deterministic for a given input and seed.
pub fn fit(cloud: &PointCloud, opts: &FitOptions) -> Result<FitResult, FitError> {
    // The whole fit runs on a thread of the rayon pool: its many small parallel loops are then
    // split among the pool's threads from within, instead of each being handed over to the pool
    // from outside and waited for (measured: 2k bullet fit, 1 thread, 199 → 191 ms CPU).
    rayon::scope(|_| fit_inner(cloud, opts))
}

fn fit_inner(cloud: &PointCloud, opts: &FitOptions) -> Result<FitResult, FitError> {
    if cloud.len() < MIN_POINTS {
        return Err(FitError::TooFewPoints { got: cloud.len() });
    }
    let start = Instant::now();
    // Set a support plane (a table) aside first: it is structure, not noise (see `clutter`);
    // then the isolated points (stray returns) of what is left.
    let mut pts = cloud.points().to_vec();
    let n_plane = if opts.remove_support_plane {
        let mask = clutter::support_plane(&pts, opts.seed);
        set_aside(&mut pts, mask)
    } else {
        0
    };
    let n_sparse = if opts.remove_sparse_points {
        let mask = clutter::sparse_points(&pts);
        set_aside(&mut pts, Some(mask))
    } else {
        0
    };
    let kept = PointCloud::from_points_dropping_nonfinite(pts).0;
    let cloud = &kept;
    let norm = Normalization::of(cloud.points()).ok_or(FitError::Degenerate)?;
    let mut r = if opts.model == ModelKind::Auto {
        select::auto(cloud, opts, norm, start)
    } else {
        let prepared = FitData::new(cloud, norm, opts.seed);
        fit_kind(cloud, &prepared, opts, opts.model, norm, start)
    };
    r.report.support_plane = n_plane;
    r.report.sparse = n_sparse;
    r.report.outliers += n_plane + n_sparse;
    Ok(r)
}

/// Removes the points that `mask` marks, unless fewer than [`MIN_POINTS`] would remain or what
/// remains has no extent (a cloud of four distinct points, three of them taken for a plane);
/// returns how many were removed.
fn set_aside(points: &mut Vec<Vec3>, mask: Option<Vec<bool>>) -> usize {
    let Some(mask) = mask else { return 0 };
    let n = mask.iter().filter(|x| **x).count();
    if n == 0 || points.len() - n < MIN_POINTS {
        return 0;
    }
    let kept: Vec<Vec3> = points
        .iter()
        .zip(&mask)
        .filter(|(_, &m)| !m)
        .map(|(p, _)| *p)
        .collect();
    if Normalization::of(&kept).is_none() {
        return 0;
    }
    *points = kept;
    n
}

/// Continues fitting from a given model (user units) on new data: one `refit` stage with every
/// parameter free and the genus tests on (e.g. a torus whose data now show no hole).
pub fn refit(
    initial: &Model,
    cloud: &PointCloud,
    opts: &FitOptions,
) -> Result<FitResult, FitError> {
    if cloud.len() < MIN_POINTS {
        return Err(FitError::TooFewPoints { got: cloud.len() });
    }
    initial
        .check()
        .map_err(|e| FitError::BadModel(e.to_string()))?;
    let norm = Normalization::of(cloud.points()).ok_or(FitError::Degenerate)?;
    let start = Instant::now();
    let data: Vec<Vec3> = cloud.points().iter().map(|p| norm.forward(p)).collect();
    let model = init::scale_model(initial, 1.0 / norm.scale, -norm.centroid / norm.scale);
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
    f.run_stage(Stage::Refit, &data, StageSet::All);
    f.genus_state.node_pull = false;
    f.run_stage(Stage::Final, &data, StageSet::All);
    Ok(f.finish(cloud, &data, norm, kind, start))
}

/// Fits one model family: [`fit_schedule`] with robust weights from the start, then `final` on
/// all the data (for `se+se` the [`nested_start`] too, kept as [`nested_replaces`] says). A fit
/// that ends worth retrying ([`restart::worth_retrying`]) is fitted again with plain springs
/// before `final` ([`Coarse::Plain`]), and that fit is kept when it is better on all the data
/// by both measures: a lower [`Fitter::score`] and a lower RMS. For se+st only as a candidate of
/// `auto`, whose comparison with se and se+se guards against a hole the data do not need
/// (measured with `--model se+st` alone: a one-view box became a torus; in `auto` one-view scans
/// of the gallery rings from 5 views × 3 scan seeds end genus 1 in 24 of 30, 20 before, and 20
/// one-view scans of genus-0 gallery shapes all stay genus 0).
///
/// Why: Cauchy weights take their scale from the fit's own median residual, so a part of the
/// object that a start misses is weighted as outliers and stays missed (measured: a one-view
/// tapered rod ended at 1.8 σ, 0.98 σ with plain springs; the YCB screwdriver's shaft, Chamfer
/// to the full truth 1.6 % → 0.55 % full and 2.0 % → 0.72 % one-view). Plain springs everywhere
/// lose elsewhere (measured: 3 of 12 one-view blend and tapered fits that the robust schedule
/// recovers ended at 3–20 σ), hence the choice. By the score alone the plain fit won on scans it
/// fits worse (measured: the YCB banana's RMS 1.97 % → 2.86 % of the diagonal), hence both.
fn fit_kind<'o>(
    cloud: &PointCloud,
    prepared: &FitData,
    opts: &'o FitOptions,
    kind: ModelKind,
    norm: Normalization,
    start: Instant,
) -> FitResult {
    let FitData {
        data,
        sub,
        index,
        floor,
        ..
    } = prepared;
    let (data, floor) = (data.as_slice(), *floor);
    // Starts are compared on the data's own noise scale (`restart::score`); se+st's keep the
    // robust RMS, which its genus rules were measured with.
    let rank_floor = if kind == ModelKind::SeSt { None } else { floor };
    let final_on = |mut f: Fitter<'o>, points: &[Vec3], index: &Arc<PointIndex>| {
        f.adopt_data_index(points, index.clone());
        f.matches.clear();
        f.genus_state.node_pull = false;
        f.run_stage(Stage::Final, points, StageSet::All);
        f
    };
    let on_all_data = |f: Fitter<'o>| final_on(f, data, index);
    // How many noise floors make a fit worth retrying (`restart::retry_floors`).
    let retry_at = restart::retry_floors(data.len());
    let schedule = |coarse| {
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
                // Compared on all the data, or on the comparison set of a large scan.
                let compare = prepared.compare();
                let d = f.distances();
                let (n, own) = match compare {
                    None => (on_all_data(n), d),
                    Some(c) => (
                        final_on(n, &c.points, &c.index),
                        c.idx.iter().map(|&i| d[i]).collect(),
                    ),
                };
                if n.stop.is_none() && nested_replaces(&n.distances(), &own, floor) {
                    f = match compare {
                        None => n,
                        Some(_) => on_all_data(n),
                    };
                }
            }
        }
        f
    };
    let mut f = schedule(Coarse::Robust);
    if opts.restarts
        && (kind != ModelKind::SeSt || opts.model == ModelKind::Auto)
        && f.stop.is_none()
        && restart::worth_retrying(&f.distances(), floor, retry_at)
    {
        let plain = schedule(Coarse::Plain);
        // A schedule that a global limit stopped before `final` has no full-data fit to compare.
        let complete = plain.stop.is_none();
        if complete && plain.score(floor) < f.score(floor) && plain.last_rms < f.last_rms {
            f = plain;
        }
    }
    f.finish(cloud, data, norm, kind, start)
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
    sub: &[Vec3],
    floor: Option<f64>,
    coarse: Coarse,
    start: Instant,
) -> Option<Fitter<'o>> {
    let mut f = fit_schedule(ModelKind::Se, opts, sub, floor, coarse, None, start);
    if f.stop.is_some() {
        return None;
    }
    let single = f.model.clone();
    f.model = init::nested_blend(&single, opts.knots)?;
    // The trace so far holds the single model's parameters: recorded as the blends with the
    // same surfaces, so that every record has the final layout.
    for t in &mut f.trace {
        let mut m = single.clone();
        m.set_params(&t.q);
        t.q = init::nested_blend(&m, opts.knots)?.params();
    }
    f.matches.clear();
    f.last_attach = None;
    // The same surface as the se fit's last attachment, so its RMS is the blend's.
    f.record(Stage::Split, "nested start: the se fit split into a blend");
    f.run_stage(Stage::Split, sub, StageSet::All);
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

/// The data of one fit in the fitting frame and what every model family's fit reads of them:
/// the candidate subset, the k-d tree over all the data (for the noise floor and the fitter that
/// runs `final`) and their noise floor ([`restart::noise_floor`]). Built once per fit and
/// shared by `auto`'s candidates.
struct FitData {
    /// All the data, normalised.
    data: Vec<Vec3>,
    /// The candidate subset ([`subset_indices`]).
    sub: Vec<Vec3>,
    /// k-d tree over `data`.
    index: Arc<PointIndex>,
    /// Noise floor of `data`.
    floor: Option<f64>,
    /// The seed of the subset and of the comparison set.
    seed: u64,
    /// The comparison set ([`FitData::compare`]), built on first use.
    compare: OnceLock<Option<CompareSet>>,
}

/// A seeded random [`COMPARE_MAX`] of the data ([`sample_indices`]) with its k-d tree.
struct CompareSet {
    /// Indices into the data, sorted.
    idx: Vec<usize>,
    /// The data at `idx`.
    points: Vec<Vec3>,
    /// k-d tree over `points`.
    index: Arc<PointIndex>,
}

/// Most data the nested start's `final` runs on before it is compared with the blend's own fit
/// (`nested_replaces`): the score of 20 000 data is known to about 0.5 % (the RMS of m
/// Gaussian residuals has a relative standard error of 1/√(2m)), far closer than the fits that
/// are compared differ, and `final` on all of a large scan is the fit's costliest stage. The
/// kept fit then runs `final` on all the data.
pub const COMPARE_MAX: usize = 20_000;

impl FitData {
    fn new(cloud: &PointCloud, norm: Normalization, seed: u64) -> Self {
        let data: Vec<Vec3> = cloud.points().iter().map(|p| norm.forward(p)).collect();
        let sub = subset_indices(data.len(), seed)
            .into_iter()
            .map(|i| data[i])
            .collect();
        let index = Arc::new(PointIndex::new(&data));
        let floor = restart::noise_floor(&data, &index);
        Self {
            data,
            sub,
            index,
            floor,
            seed,
            compare: OnceLock::new(),
        }
    }

    /// Where the nested start is compared with the blend's own fit: a seeded [`COMPARE_MAX`] of
    /// the data when there are more, `None` for all the data (built on first use: only `se+se`
    /// asks).
    fn compare(&self) -> Option<&CompareSet> {
        self.compare
            .get_or_init(|| {
                let n = self.data.len();
                (n > COMPARE_MAX).then(|| {
                    let idx = sample_indices(n, COMPARE_MAX, self.seed.wrapping_add(1));
                    let points: Vec<Vec3> = idx.iter().map(|&i| self.data[i]).collect();
                    let index = Arc::new(PointIndex::new(&points));
                    CompareSet { idx, points, index }
                })
            })
            .as_ref()
    }
}

/// How the data are weighted in the stages before `final` of the default solver (the paper's
/// dynamics always use plain springs there, see [`stage::StageRun::start`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Coarse {
    /// The fit's robust weights ([`FitOptions::robust`]).
    Robust,
    /// Plain springs: every datum pulls with weight 1.
    Plain,
}

/// The schedule up to `final` on the subset `sub`: every candidate start through the cheap
/// stages, the best through `shape`, and with `restarts` = `Some(k)` a best whose score is
/// above k noise floors restarted from turned frames ([`restart::worth_retrying`]).
fn fit_schedule<'o>(
    kind: ModelKind,
    opts: &'o FitOptions,
    sub: &[Vec3],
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
        .map(|(rot, a)| initial_model(kind, opts, rot, a));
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
    sub: &[Vec3],
    coarse: Coarse,
    start: Instant,
) -> Fitter<'o> {
    let mut f = Fitter::new(model, opts, start);
    f.coarse = coarse;
    f.genus_state.node_pull = kind == ModelKind::SeSt && opts.genus_change;
    f.record_initial(sub);
    f.run_stage(Stage::Rough, sub, StageSet::Rough);
    if opts.taper || opts.bend {
        f.run_stage(Stage::Deform, sub, StageSet::Deform);
    }
    if kind == ModelKind::SeSt {
        f.copy_sizes_to_torus();
    }
    if kind != ModelKind::Se {
        f.run_stage(Stage::Blend, sub, StageSet::Blend);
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
    sub: &[Vec3],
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
fn best_after_shape<'o>(starts: Vec<Fitter<'o>>, sub: &[Vec3], floor: Option<f64>) -> Fitter<'o> {
    let shaped: Vec<(f64, Fitter<'o>)> = starts
        .into_par_iter()
        .map(|mut f| {
            f.run_stage(Stage::Shape, sub, StageSet::All);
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

/// What the caches over a data set are keyed by: the slice's address and length (the data of a
/// fit do not move or change while it runs).
fn data_key(data: &[Vec3]) -> (usize, usize) {
    (data.as_ptr() as usize, data.len())
}

/// Most points in the candidate subset (beyond the paper, which uses 1/10 of any cloud): the
/// subset only picks the start and shapes the model roughly for `final`, and 2000 points pin a
/// model of ≤ 31 parameters well; beyond 20 000 points the search then costs the same for any n
/// and only `final` grows with n (measured on the 100k bench: 24.5 s → 4.1 s, rms 1.11e-2 →
/// 1.05e-2 for noise σ = 1e-2). Clouds of ≤ 20 000 points are unaffected.
pub const SUBSET_MAX: usize = 2000;

/// A seeded random 1/10 of the indices (at least min(n, 200), at most [`SUBSET_MAX`]), sorted.
fn subset_indices(n: usize, seed: u64) -> Vec<usize> {
    sample_indices(n, (n / 10).max(n.min(200)).min(SUBSET_MAX), seed)
}

/// A seeded random k of the indices 0..n (all of them for k ≥ n), sorted.
fn sample_indices(n: usize, k: usize, seed: u64) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..n).collect();
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    idx.shuffle(&mut r);
    idx.truncate(k);
    idx.sort_unstable();
    idx
}

/// The paper's initialisation (spec §6.7) at a candidate pose: unit-frame sizes, ε = 1, α ≡ 0,
/// closed hole, identity deformation.
fn initial_model(
    kind: ModelKind,
    opts: &FitOptions,
    rot: nalgebra::UnitQuaternion<f64>,
    a: [f64; 3],
) -> Model {
    let se = Superellipsoid {
        a1: a[0],
        a2: a[1],
        a3: a[2],
        eps1: 1.0,
        eps2: 1.0,
    };
    let alpha = || BlendFunction::constant(opts.knots, 0.0).expect("knots validated by FitOptions");
    let shape = match kind {
        ModelKind::Se | ModelKind::Auto => Shape::Single {
            s1: Primitive::Superellipsoid(se),
        },
        ModelKind::SeSe => Shape::Blend {
            s1: Primitive::Superellipsoid(Superellipsoid::sphere(1.0)),
            s2: Primitive::Superellipsoid(se),
            alpha: alpha(),
        },
        ModelKind::SeSt => Shape::Blend {
            s1: Primitive::Supertoroid(Supertoroid::closed(1.0, 1.0)),
            s2: Primitive::Superellipsoid(se),
            alpha: alpha(),
        },
    };
    Model {
        pose: Pose::new(Vec3::zeros(), rot),
        shape,
        deformation: (opts.taper || opts.bend).then_some(Deformation::IDENTITY),
        genus: Genus::Zero,
        displacements: None,
    }
}

/// One iteration as recorded during the fit (normalised units).
#[derive(Debug, Clone)]
pub(crate) struct TraceEntry {
    pub(crate) stage: Stage,
    /// RMS over the data in use.
    pub(crate) rms: f64,
    pub(crate) genus: Genus,
    /// The parameter vector.
    pub(crate) q: Vec<f64>,
    pub(crate) event: Option<String>,
    /// Set on the last record of a stage: why the stage ended.
    pub(crate) stage_end: Option<StageEnd>,
}

/// One finished stage (normalised units).
#[derive(Debug, Clone)]
pub(crate) struct StageRecord {
    pub(crate) stage: Stage,
    pub(crate) iterations: usize,
    /// Data used.
    pub(crate) points: usize,
    /// RMS at the end.
    pub(crate) rms: f64,
    pub(crate) end: StageEnd,
}

/// Data slice (address, length), parameters, genus, grid, plain springs, node pulls.
type AttachKey = ((usize, usize), Vec<f64>, Genus, NodeGrid, bool, bool);

/// The stateful fitter (one model, one schedule).
#[derive(Clone)]
pub(crate) struct Fitter<'o> {
    pub(crate) model: Model,
    pub(crate) grid: NodeGrid,
    pub(crate) opts: &'o FitOptions,
    pub(crate) matches: Vec<Option<Match>>,
    pub(crate) iterations: usize,
    pub(crate) trace: Vec<TraceEntry>,
    pub(crate) stages: Vec<StageRecord>,
    pub(crate) events: Vec<GenusEvent>,
    pub(crate) stop: Option<StopReason>,
    pub(crate) last_rms: f64,
    /// Robust-weighted RMS (what candidate starts are compared by: outliers do not decide).
    pub(crate) last_wrms: f64,
    /// Plain springs (no robust down-weighting) while a hole is being pulled open: the data that
    /// pull it are far from the closed model and would otherwise be treated as outliers.
    pub(crate) plain_springs: bool,
    /// How the data are weighted before `final` ([`Coarse`]).
    coarse: Coarse,
    /// Node graph of `grid` for node-mode mesh walks (rebuilt after a refold).
    graph: Option<NodeGraph>,
    /// The last [`Self::attach`] result with the state it was computed for (reused by the
    /// report, which would otherwise redo the stage's last correspondence search).
    last_attach: Option<(AttachKey, Vec<Attached>)>,
    /// Cached k-d tree over the data in use, keyed by the slice's address and length.
    data_index: Option<((usize, usize), Arc<PointIndex>)>,
    /// Cached median data spacing ([`view::data_spacing`]), keyed as `data_index`.
    data_spacing: Option<((usize, usize), f64)>,
    pub(crate) genus_state: genus::GenusState,
    start: Instant,
}

impl<'o> Fitter<'o> {
    fn new(model: Model, opts: &'o FitOptions, start: Instant) -> Self {
        let grid = NodeGrid::new(opts.grid.0, opts.grid.1, model.genus)
            .expect("grid validated by FitOptions");
        Self {
            model,
            grid,
            opts,
            matches: Vec::new(),
            iterations: 0,
            trace: Vec::new(),
            stages: Vec::new(),
            events: Vec::new(),
            stop: None,
            last_rms: f64::INFINITY,
            last_wrms: f64::INFINITY,
            plain_springs: false,
            coarse: Coarse::Robust,
            graph: None,
            last_attach: None,
            data_index: None,
            data_spacing: None,
            genus_state: genus::GenusState::default(),
            start,
        }
    }

    /// Indices of the parameters that `set` moves ([`StageSet::frees`]), without the
    /// deformations the options leave off and those fixed by the genus constraints.
    fn active(&self, set: StageSet) -> Vec<usize> {
        let rough = if matches!(self.model.shape, Shape::Blend { .. }) {
            Part::S2
        } else {
            Part::S1
        };
        let fixed = genus::fixed_params(&self.model);
        param_ids(&self.model)
            .into_iter()
            .enumerate()
            .filter(|(_, id)| {
                id.switched_on(self.opts.taper, self.opts.bend)
                    && set.frees(id.group(), rough)
                    && !fixed.contains(id)
            })
            .map(|(i, _)| i)
            .collect()
    }

    fn out_of_budget(&mut self) -> bool {
        if self.iterations >= self.opts.max_iterations {
            self.stop = Some(StopReason::IterationLimit);
        } else if self
            .opts
            .max_seconds
            .is_some_and(|s| self.start.elapsed().as_secs_f64() > s)
        {
            self.stop = Some(StopReason::TimeLimit);
        }
        self.stop.is_some()
    }

    /// Current matches with robust weights.
    pub(crate) fn attach(&mut self, data: &[Vec3], refresh: bool) -> Vec<Attached> {
        let nodes = self.grid.node_positions(&self.model);
        self.update_matches(data, refresh, &nodes);
        self.weigh(data, nodes, refresh)
    }

    /// Updates every datum's match for the current model ([`correspond::correspond_at`]);
    /// `nodes` are the model's node positions.
    fn update_matches(&mut self, data: &[Vec3], refresh: bool, nodes: &[Vec3]) {
        // Node mode walks from each datum's previous node; a new folding (or the first use)
        // builds the graph and answers this iteration by the k-d tree.
        let walk = self.opts.correspondence == Correspondence::Node
            && match &self.graph {
                Some(g) if g.grid() == self.grid => true,
                _ => {
                    self.graph = Some(NodeGraph::new(self.grid));
                    false
                }
            };
        correspond::correspond_at(
            &self.model,
            self.grid,
            nodes,
            data,
            self.opts.correspondence,
            &mut self.matches,
            refresh,
            self.graph.as_ref().filter(|_| walk),
        );
    }

    /// The current matches with robust weights, the genus rules' and the visibility rules'
    /// pulls (`nodes`: the model's node positions); with `refresh`, kept as the last attachment.
    fn weigh(&mut self, data: &[Vec3], nodes: Vec<Vec3>, refresh: bool) -> Vec<Attached> {
        let dists: Vec<f64> = self
            .matches
            .iter()
            .map(|m| m.map_or(0.0, |m| m.dist))
            .collect();
        let robust = if self.plain_springs {
            Robust::None
        } else {
            self.opts.robust
        };
        let weights = robust_weights(&dists, robust);
        self.last_rms = rms(&dists);
        let wsum: f64 = weights.iter().sum();
        self.last_wrms = (dists
            .iter()
            .zip(&weights)
            .map(|(d, w)| w * d * d)
            .sum::<f64>()
            / wsum.max(1e-300))
        .sqrt();
        let mut out: Vec<Attached> = data
            .iter()
            .zip(&self.matches)
            .zip(weights)
            .map(|((z, m), w)| Attached {
                z: *z,
                m: m.expect("matched"),
                w,
            })
            .collect();
        if self.genus_state.node_pull {
            let only_unexplained = self.genus_state.only_unexplained(self.model.genus);
            let index = self.data_index(data);
            out.extend(genus::unclaimed_node_pulls(
                &self.model,
                self.grid,
                data,
                &index,
                &self.matches,
                only_unexplained,
            ));
        }
        // Not for se+st: its node pulls are the genus module's (`genus::unclaimed_node_pulls`),
        // measured with the genus rules; adding these took the one-view ring grid from 8 of 8
        // to 7 of 8 (one hidden half pulled off: Chamfer 0.083).
        let torus_part = matches!(
            &self.model.shape,
            Shape::Blend {
                s1: Primitive::Supertoroid(_),
                ..
            }
        );
        if self.opts.visibility && !torus_part {
            out.extend(self.visibility_pulls(data, nodes));
        }
        if refresh {
            self.last_attach = Some((self.attach_key(data), out.clone()));
        }
        out
    }

    /// What an attachment depends on besides the previous matches.
    fn attach_key(&self, data: &[Vec3]) -> AttachKey {
        (
            data_key(data),
            self.model.params(),
            self.model.genus,
            self.grid,
            self.plain_springs,
            self.genus_state.node_pull,
        )
    }

    /// [`Self::attach`] with refresh, or its last result when nothing it depends on has changed
    /// since (the model after a stage's closing attachment).
    fn attach_current(&mut self, data: &[Vec3]) -> Vec<Attached> {
        match &self.last_attach {
            Some((_, a)) if self.attach_is_current(data) => a.clone(),
            _ => self.attach(data, true),
        }
    }

    /// Whether the last attachment was computed for the current state and `data`.
    fn attach_is_current(&self, data: &[Vec3]) -> bool {
        self.matches.len() == data.len()
            && self
                .last_attach
                .as_ref()
                .is_some_and(|(k, _)| *k == self.attach_key(data))
    }

    /// The pulls of the visibility rules ([`view`]): every node farther than [`view::LEASH`]
    /// from the data, and on a one-view scan every node the sensor would have seen without a
    /// datum near it. `nodes` are the model's node positions.
    fn visibility_pulls(&mut self, data: &[Vec3], nodes: Vec<Vec3>) -> Vec<Attached> {
        let mesh = self.grid.trimesh_at(nodes);
        let index = self.data_index(data);
        let mut out = view::far_node_pulls(&mesh.vertices, self.grid, data, &index, view::LEASH);
        let Some(v) = view::estimate(self.grid, &mesh.normals, &self.matches) else {
            return out;
        };
        let key = data_key(data);
        let spacing = match self.data_spacing {
            Some((k, s)) if k == key => s,
            _ => {
                let s = view::data_spacing(data, &index);
                self.data_spacing = Some((key, s));
                s
            }
        };
        let reach = view::SPACING_K * spacing + genus::unexplained_threshold(&self.matches);
        out.extend(view::unseen_front_pulls(
            &v,
            &view::NodeMesh {
                nodes: &mesh.vertices,
                normals: &mesh.normals,
                faces: &mesh.faces,
                grid: self.grid,
            },
            data,
            &index,
            reach,
        ));
        out
    }

    /// Distances of the data from their current matches.
    fn distances(&self) -> Vec<f64> {
        self.matches
            .iter()
            .map(|m| m.map_or(0.0, |m| m.dist))
            .collect()
    }

    /// How starts are ranked: the [`restart::score`] of the current matches on the noise
    /// floor, or without one the robust RMS.
    fn score(&self, floor: Option<f64>) -> f64 {
        match floor {
            Some(f) => restart::score(&self.distances(), f),
            None => self.last_wrms,
        }
    }

    /// Takes `index`, built over `data`, as the cached k-d tree of `data`.
    fn adopt_data_index(&mut self, data: &[Vec3], index: Arc<PointIndex>) {
        self.data_index = Some((data_key(data), index));
    }

    /// A k-d tree over `data`, built once per data set (the data do not move; rebuilding it every
    /// iteration was the node pulls' main cost).
    pub(crate) fn data_index(&mut self, data: &[Vec3]) -> Arc<PointIndex> {
        let key = data_key(data);
        match &self.data_index {
            Some((k, idx)) if *k == key => idx.clone(),
            _ => {
                let idx = Arc::new(PointIndex::new(data));
                self.data_index = Some((key, idx.clone()));
                idx
            }
        }
    }

    /// Records the starting state as trace entry 0 (stage `initial`), so that the trace (and the
    /// report's first frame) shows the model before any step.
    fn record_initial(&mut self, data: &[Vec3]) {
        self.attach(data, true);
        self.record(Stage::Initial, "initial model");
        self.matches.clear();
    }

    /// Appends the current state (last RMS, genus, parameters) to the trace as a record of
    /// `stage` marked with `event`.
    fn record(&mut self, stage: Stage, event: &str) {
        self.push_trace(stage, Some(event.into()));
    }

    /// Appends the current state to the trace as a record of `stage` with `event`.
    fn push_trace(&mut self, stage: Stage, event: Option<String>) {
        self.trace.push(TraceEntry {
            stage,
            rms: self.last_rms,
            genus: self.model.genus,
            q: self.model.params(),
            event,
            stage_end: None,
        });
    }

    /// Runs one stage until converged, its budget, or a global limit ([`stage::run`]).
    fn run_stage(&mut self, stage: Stage, data: &[Vec3], set: StageSet) {
        stage::run(self, stage, set, data, self.opts.max_stage_iterations);
    }

    /// Spec §6.6 heuristic: the supertoroid starts with the rough spheroid's extents.
    fn copy_sizes_to_torus(&mut self) {
        if let Shape::Blend {
            s1: Primitive::Supertoroid(t),
            s2,
            ..
        } = &mut self.model.shape
        {
            let q = s2.params();
            (t.a1, t.a2, t.a3) = (q[0], q[1], q[2]);
        }
    }

    /// Final figures in user units.
    fn finish(
        mut self,
        cloud: &PointCloud,
        data: &[Vec3],
        norm: Normalization,
        kind: ModelKind,
        start: Instant,
    ) -> FitResult {
        // The report's matches: the last attachment's (or a fresh one), refined to the exact
        // closest points, and kept as the attachment the standard errors are computed from.
        let nodes = self.grid.node_positions(&self.model);
        if !self.attach_is_current(data) {
            self.update_matches(data, true, &nodes);
        }
        correspond::refine_with_ladder(&self.model, self.grid, data, &mut self.matches);
        let normals = crate::mesh::vertex_normals(&nodes, &self.grid.faces());
        self.weigh(data, nodes, true);
        let s = norm.scale;
        let d: Vec<f64> = self
            .matches
            .iter()
            .map(|m| m.map_or(0.0, |m| m.dist) * s)
            .collect();
        let n = d.len() as f64;
        let coverage = {
            let fine = NodeGrid::new(COVERAGE_MESH, COVERAGE_MESH, self.model.genus)
                .expect("a valid resolution")
                .to_trimesh(&self.model);
            let index = self.data_index(data);
            Coverage {
                data_to_surface: d.iter().sum::<f64>() / n.max(1.0),
                surface_to_data: view::surface_to_data(&fine, &index) * s,
                view_strength: view::view_strength(self.grid, &normals, &self.matches),
            }
        };
        let mse = d.iter().map(|x| x * x).sum::<f64>() / n;
        let rms = mse.sqrt();
        let diag = bbox_diagonal(cloud.points());
        let scale_med = 1.4826 * median(&d);
        let outliers = d
            .iter()
            .filter(|&&x| x > 3.0 * 2.5 * scale_med.max(1e-300))
            .count();
        let parameters = self.parameter_report(data, norm);
        let user = norm.to_user(&self.model);
        let trace = self
            .trace
            .iter()
            .enumerate()
            .map(|(i, t)| trace_record(&self.model, i, t, s, norm))
            .collect();
        let report = FitReport {
            model: kind.name().into(),
            genus: self.model.genus.into(),
            points: cloud.len(),
            dropped: 0,
            outliers,
            support_plane: 0,
            sparse: 0,
            rms,
            rms_pct: 100.0 * rms / diag.max(1e-300),
            mse_pct: 100.0 * mse / (s * s),
            iterations: self.iterations,
            seconds: start.elapsed().as_secs_f64(),
            stop_reason: self.stop.unwrap_or(StopReason::Converged),
            solver: match self.opts.solver {
                Solver::Lm => "lm".into(),
                Solver::Dynamics => "dynamics".into(),
            },
            parameters,
            shape_parameters: self.model.shape.n_params(),
            stages: self
                .stages
                .iter()
                .map(|r| StageReport {
                    name: r.stage.name().into(),
                    iterations: r.iterations,
                    points: r.points,
                    rms: r.rms * s,
                    end: Some(r.end),
                })
                .collect(),
            genus_events: self.events.clone(),
            candidates: Vec::new(),
            selected_by: None,
        };
        FitResult {
            model: user,
            grid: self.grid,
            report,
            trace,
            coverage,
        }
    }

    /// Named parameters (user units) with standard errors `sqrt(σ² (H⁺)_ii)`, σ² = Σ r²/(m − p).
    fn parameter_report(&mut self, data: &[Vec3], norm: Normalization) -> Vec<ParamReport> {
        let attached = self.attach_current(data);
        let active = self.active(StageSet::All);
        let (h, _, e) =
            solver::normal_equations(&self.model, &attached, &active, Residual::Projected);
        let dof = (attached.len() as f64 - active.len() as f64).max(1.0);
        let sigma2 = 2.0 * e / dof;
        let cov = solver::pseudo_inverse(&h) * sigma2;
        let user = norm.to_user(&self.model);
        let names = user.param_names();
        let values = user.params();
        names
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let unit = param_unit(n);
                let k = active.iter().position(|&a| a == i);
                let factor = if unit == "length" { norm.scale } else { 1.0 };
                ParamReport {
                    name: n.clone(),
                    value: values[i],
                    std_error: k.map(|k| cov[(k, k)].max(0.0).sqrt() * factor),
                    unit: unit.into(),
                }
            })
            .collect()
    }
}

/// The trace record of entry `t` (iteration `iteration`) in user units (`s`: the length scale),
/// on `model`'s layout.
fn trace_record(
    model: &Model,
    iteration: usize,
    t: &TraceEntry,
    s: f64,
    norm: Normalization,
) -> TraceRecord {
    let (g, q) = (t.genus, &t.q);
    let mut m = model.clone();
    let c_ends;
    let holes;
    if m.params().len() == q.len() {
        m.set_params(q);
        m.genus = g;
    }
    match &m.shape {
        Shape::Blend { s1, alpha, .. } => {
            let c = alpha.controls();
            c_ends = Some([c[0], c[c.len() - 1]]);
            holes = match s1 {
                Primitive::Supertoroid(t) => Some([t.a4, t.a5]),
                _ => None,
            };
        }
        Shape::Single { s1 } => {
            c_ends = None;
            holes = match s1 {
                Primitive::Supertoroid(t) => Some([t.a4, t.a5]),
                _ => None,
            };
        }
    }
    TraceRecord {
        iteration,
        stage: t.stage.name().into(),
        rms: t.rms * s,
        genus: g.into(),
        c_ends,
        holes,
        event: t.event.clone(),
        stage_end: t.stage_end,
        params: norm.to_user(&m).params(),
    }
}

/// The unit of a layout parameter: `length`, `rad` or `1`.
pub fn param_unit(name: &str) -> &'static str {
    if init::is_length(name) {
        "length"
    } else if name.starts_with("blend.knot") {
        "rad"
    } else {
        "1"
    }
}

/// Cauchy weights (or all ones).
fn robust_weights(d: &[f64], r: Robust) -> Vec<f64> {
    match r {
        Robust::None => vec![1.0; d.len()],
        Robust::Cauchy { k } => {
            let c = (k * 1.4826 * median(d)).max(1e-9);
            d.iter().map(|x| 1.0 / (1.0 + (x / c).powi(2))).collect()
        }
    }
}

/// The median of `d` (the upper one for an even count; 0 for none).
pub(crate) fn median(d: &[f64]) -> f64 {
    if d.is_empty() {
        return 0.0;
    }
    let mut v = d.to_vec();
    let mid = v.len() / 2;
    let (_, m, _) = v.select_nth_unstable_by(mid, f64::total_cmp);
    *m
}

/// Closest-point distance of every point to the surface of `model` (user units), searched from
/// the nearest node of a 33×33 mesh and refined from its seed ladders
/// ([`correspond::refine_with_ladder`]).
pub fn surface_distances(model: &Model, points: &[Vec3]) -> Vec<f64> {
    let grid = NodeGrid::new(33, 33, model.genus).expect("valid grid");
    let mut m = Vec::new();
    correspond::correspond(
        model,
        grid,
        points,
        Correspondence::Surface,
        &mut m,
        true,
        None,
    );
    correspond::refine_with_ladder(model, grid, points, &mut m);
    m.iter().map(|m| m.map_or(f64::NAN, |m| m.dist)).collect()
}

/// RMS closest-point distance from `points` to the surface of `model` (user units).
pub fn surface_rms(model: &Model, points: &[Vec3]) -> f64 {
    rms(&surface_distances(model, points))
}

/// Root mean square of distances `d` (0 for none).
fn rms(d: &[f64]) -> f64 {
    (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt()
}

/// Length of the bounding-box diagonal.
pub fn bbox_diagonal(p: &[Vec3]) -> f64 {
    let lo = p.iter().fold(Vec3::repeat(f64::INFINITY), |a, x| a.inf(x));
    let hi = p
        .iter()
        .fold(Vec3::repeat(f64::NEG_INFINITY), |a, x| a.sup(x));
    (hi - lo).norm()
}

pub mod select {
    //! `--model auto`: fit `se`, `se+se` and `se+st`, keep the lowest Bayesian information
    //! criterion `BIC = m ln(e²) + p ln m` (m points, p = the paper's shape-parameter count
    //! plus the deformation parameters switched on),
    //! which charges each extra parameter ln m against the gain in the error e. The default
    //! model.
    //!
    //! The error e is the RMS of the data-to-model distances on a one-view scan, and the
    //! two-sided distance ([`Coverage::two_sided`]: the mean of the data-to-model and the
    //! model-to-data distances) on a scan that every candidate sees as all round
    //! ([`Coverage::view_strength`] ≤ [`view::VIEW_MIN`]). The data-to-model error cannot see
    //! model surface that no datum supports (a brim, an inward fold, a blend's second component
    //! grown where no data are); on a scan seen all round every part of the true surface has
    //! data near it, so the two-sided distance charges for such surface, while on one view the
    //! hidden side has no data by nature. Measured on the 9 full YCB scans (Chamfer of the
    //! `--mesh` output to the full truth): mean 1.55 → 1.03 % of the diagonal (README,
    //! `selected_by`).
    //!
    //! When the options switch no deformation on, a fourth candidate is `se` with bending
    //! ([`BENT_SE`]): curved objects (a banana, a bent rod) are one bent superellipsoid, which no
    //! undeformed family is. Its p counts the bend's 3 parameters too (every candidate's p counts
    //! the deformation parameters its options switch on). Measured: one-view scans of the
    //! gallery's bent rod from 6 random poses 1 → 6 of 6 within 1.2 σ and Chamfer 0.1 of the
    //! size; YCB Chamfer mean 1.41 → 1.32 % (banana full 2.08 → 0.52 %, the rest within 0.01).
    //! Its cost is high where bending cannot explain the data, because the fit is then poor and
    //! restarts: the 2k bench 1.26 → 2.9 s, the 23 real 2k scans 2.79 → 4.25 s on average.
    //! Without its restarts the bent rod passed 4 of 6 (bench 1.55 s); started from the `se`
    //! candidate's fit (bend 0, both x axes) 1 of 6.

    use super::*;

    /// The report's model name of `auto`'s bent candidate: `se` fitted with `--deform bend`.
    pub const BENT_SE: &str = "se+bend";

    /// How many deformation parameters `opts` switch on (taper 2, bend 3).
    fn deformation_parameters(opts: &FitOptions) -> usize {
        param::deformation_ids()
            .filter(|id| id.switched_on(opts.taper, opts.bend))
            .count()
    }

    /// Runs the candidates and returns the chosen fit with every candidate's figures.
    pub fn auto(
        cloud: &PointCloud,
        opts: &FitOptions,
        norm: Normalization,
        start: Instant,
    ) -> FitResult {
        // The limits are for the whole fit: each candidate gets what the ones before it left,
        // and a candidate that a limit stops ends the search.
        let prepared = FitData::new(cloud, norm, opts.seed);
        let mut results: Vec<FitResult> = Vec::new();
        // The parameter count p each candidate is charged for.
        let mut charged: Vec<usize> = Vec::new();
        let mut left = opts.max_iterations;
        let mut stop = None;
        let mut kinds = vec![
            (ModelKind::Se, false),
            (ModelKind::SeSe, false),
            (ModelKind::SeSt, false),
        ];
        if !opts.taper && !opts.bend {
            kinds.push((ModelKind::Se, true));
        }
        for (k, bent) in kinds {
            let o = FitOptions {
                max_iterations: left,
                ..opts.clone()
            }
            .with_deform(opts.taper, opts.bend || bent);
            let mut r = fit_kind(cloud, &prepared, &o, k, norm, start);
            if bent {
                r.report.model = BENT_SE.into();
            }
            left = left.saturating_sub(r.report.iterations);
            let limited = r.report.stop_reason != StopReason::Converged;
            if limited {
                stop = Some(r.report.stop_reason);
            }
            charged.push(r.report.shape_parameters + deformation_parameters(&o));
            results.push(r);
            if limited || left == 0 {
                break;
            }
        }
        let m = cloud.len() as f64;
        // The BIC of an error figure e (input units) for a candidate charged for p parameters.
        let bic_of = |e: f64, p: usize| {
            m * (e * e / (norm.scale * norm.scale)).max(1e-300).ln() + p as f64 * m.ln()
        };
        let candidates: Vec<CandidateReport> = results
            .iter()
            .zip(&charged)
            .map(|(r, &p)| CandidateReport {
                model: r.report.model.clone(),
                genus: r.report.genus,
                rms: r.report.rms,
                parameters: p,
                bic: bic_of(r.report.rms, p),
                two_sided: r.coverage.two_sided(),
                two_sided_bic: bic_of(r.coverage.two_sided(), p),
                surface_to_data: r.coverage.surface_to_data,
            })
            .collect();
        let all_round = results
            .iter()
            .all(|r| r.coverage.view_strength <= view::VIEW_MIN);
        let score = |c: &CandidateReport| if all_round { c.two_sided_bic } else { c.bic };
        let best = (0..results.len())
            .min_by(|&a, &b| score(&candidates[a]).total_cmp(&score(&candidates[b])))
            .expect("at least one candidate");
        let mut chosen = results.swap_remove(best);
        chosen.report.iterations += results.iter().map(|r| r.report.iterations).sum::<usize>();
        if let Some(reason) = stop {
            chosen.report.stop_reason = reason;
        }
        chosen.report.candidates = candidates;
        chosen.report.selected_by = Some(if all_round { "two_sided_bic" } else { "bic" }.into());
        chosen.report.seconds = start.elapsed().as_secs_f64();
        chosen
    }
}
