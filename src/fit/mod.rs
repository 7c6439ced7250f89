//! Physics-based fitting of blended models to range data (paper §4–5, spec §6–§9).
//!
//! [`fit`] is the one-shot entry point. Pipeline:
//! 1. normalise the data (unit RMS radius, spec §6.7);
//! 2. for each candidate start (`init::candidate_frames`): `rough` (pose + s2 sizes) →
//!    `blend` (+ blending function) on a seeded 1/10 subset (at most [`SUBSET_MAX`] points);
//!    then `shape` (everything) for all starts of `se` and `se+st`, or for the
//!    [`SHAPE_STARTS`] `se+se` starts with the lowest robust subset RMS;
//! 3. keep the candidate with the lowest robust subset RMS and run `final` with all data;
//!    for `se+se` also fit the nested start (the `se` fit split into a blend,
//!    `init::nested_blend`) through `final`, and keep it when it explains the data better
//!    (`nested_start`);
//! 4. map back to user units, compute error figures and standard errors.
//!
//! Each iteration: correspondences (`correspond`) → frozen-match step (`solver::step`) →
//! projection onto the constraints → genus test (`trial::check`, the rules of `genus`).
//!
//! The modules in layers, bottom up: each imports only from the lines above its own, never from
//! this module (`tests/it/layering.rs` checks that their imports have no cycle).
//! 1. `options`, `limits`, `summary`, `param`: options, fixed limits, the model in words
//!    ([`summary`], on the model alone), parameter ids, `Stage` and `StageSet`; no sibling
//!    imports; then `report` (report types, with [`StageEnd`]) and `determined` (whether the
//!    data determine a parameter);
//! 2. `error`, `init`, `correspond`: [`FitError`]; starts and normalisation; closest points;
//! 3. `extent`, `clutter`, `restart`, `solver`: the data checks, clutter, the noise floor and
//!    restarts, the step;
//! 4. `view`, `quality`: the visibility pulls; the report's warnings;
//! 5. `prepare`: the data a fit runs on (checked, clutter set aside, `DataSet`, `FitData`);
//! 6. `genus`: the genus rules on a model and its `GenusState` (no fitter);
//! 7. `fitter`: the state of one fit and how the data attach to it;
//! 8. `trial`: the genus rules applied to a fitter, and the hole trial as data;
//! 9. `stage`: `StageRun`, one stage an iteration at a time (it runs a trial's stages);
//! 10. `result`, then `schedule`, then `select`: the one report builder, the stages of each
//!     start, `auto`;
//! 11. this module: [`fit`] and the public re-exports.

pub(crate) mod clutter;
pub(crate) mod correspond;
pub mod determined;
mod error;
pub mod extent;
mod fitter;
pub(crate) mod genus;
pub(crate) mod init;
mod limits;
pub mod options;
mod param;
pub(crate) mod prepare;
pub(crate) mod quality;
pub mod report;
pub(crate) mod restart;
mod result;
mod schedule;
pub(crate) mod select;
pub(crate) mod solver;
mod stage;
pub mod summary;
pub mod support;
pub mod transition;
mod trial;
pub(crate) mod view;

pub use crate::cloud::bbox_diagonal;
pub use crate::query::surface::{surface_distances, surface_rms};
pub use error::FitError;
pub use fitter::MATCH_BLOCK;
pub use limits::{A_MAX, A_MIN, MIN_POINTS};
pub use options::{
    Correspondence, FitOptions, ModelKind, OptionError, Progress, Robust, Solver, TransitionTrial,
    BLEND_NAMES,
};
pub use prepare::{COMPARE_MAX, REPORT_SAMPLE, SUBSET_MAX};
pub use report::{Determination, FitReport, StageEnd, StopReason, TraceRecord};
pub use result::{param_unit, Coverage, FitResult};
pub use schedule::{refit, POLISH_ITERATIONS, SHAPE_STARTS};
pub use select::{BENT_SE, SESE_TRANSITION};
pub use stage::{FINAL_REFRESH, REST_MOVE, STALL_PATIENCE, STALL_TOL};
pub use summary::{summarize, Summary};

use crate::cloud::PointCloud;
use init::Normalization;
use std::time::Instant;

/// Fits `cloud` with `opts`. Deterministic for a given input and seed.
pub fn fit(cloud: &PointCloud, opts: &FitOptions) -> Result<FitResult, FitError> {
    // The whole fit runs on a thread of the rayon pool: its many small parallel loops are then
    // split among the pool's threads from within, instead of each being handed over to the pool
    // from outside and waited for (measured: 2k bullet fit, 1 thread, 199 → 191 ms CPU).
    rayon::scope(|_| fit_inner(cloud, opts))
}

fn fit_inner(cloud: &PointCloud, opts: &FitOptions) -> Result<FitResult, FitError> {
    let start = Instant::now();
    // Data a fit cannot work with are refused, and data far from the origin moved to it.
    let (cloud, shift) = prepare::checked(cloud)?;
    let (kept, set_aside) = prepare::set_clutter_aside(&cloud, opts, start);
    let cloud = &kept;
    let norm = Normalization::of(cloud.points()).ok_or(FitError::Degenerate)?;
    let (fitted, selection) = if opts.model == ModelKind::Auto {
        let (f, s) = select::auto(cloud, opts, norm, start);
        (f, Some(s))
    } else {
        let prepared = prepare::FitData::new(cloud, norm, opts, start);
        let f = schedule::fit_kind(cloud, &prepared, opts, opts.model, norm, start);
        (f, None)
    };
    let mut r = result::build(fitted, set_aside, selection, opts, start);
    if let Some(t) = shift {
        r.translate(t);
    }
    Ok(r)
}
