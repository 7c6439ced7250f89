//! What a fit reports: parameters with standard errors, error figures, iterations, why it stopped.
//!
//! Error metrics (defined once; the README repeats them):
//! * `rms` — RMS of the closest-point distance from every valid datum to the fitted surface, in
//!   input units;
//! * `rms_pct` — `rms` as a percentage of the input's bounding-box diagonal;
//! * `mse_pct` — `100 · mean(r²) / S²`, S² the mean squared distance of the data from
//!   their centroid (unexplained variance, %).

use super::summary::Summary;
use serde::{Deserialize, Serialize};

/// One named parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamReport {
    /// Layout name, e.g. `s2.a1`.
    pub name: String,
    /// Value in user units.
    pub value: f64,
    /// Standard error from the normal matrix at convergence (user units); null if fixed.
    pub std_error: Option<f64>,
    /// Unit: the input's length unit (its symbol, e.g. `m`, when the input states it, else
    /// `length`), `rad`, or `1` (dimensionless).
    pub unit: String,
    /// Whether the data determine it ([`super::determined`]): `determined`, `fixed`, or
    /// undetermined as `on_bound` or `wide_error`.
    #[serde(default)]
    pub determination: Determination,
}

/// Whether the data determine a parameter (the rule: [`super::determined`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Determination {
    /// The data determine it: `value ± std_error` is a one-sigma interval inside its range.
    #[default]
    Determined,
    /// Not fitted (`std_error` null).
    Fixed,
    /// Undetermined: it sits on a bound of its allowed range, held there by the constraint.
    OnBound,
    /// Undetermined: `value ± std_error` is wider than its allowed range (for a size: reaches 0).
    WideError,
}

impl Determination {
    /// `on_bound` or `wide_error`: shown as "undetermined" instead of `± std_error`.
    pub fn is_undetermined(self) -> bool {
        matches!(self, Determination::OnBound | Determination::WideError)
    }
}

/// Why a stage ended (the report's `stages[].end`, the trace's `stage_end`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StageEnd {
    /// The model came to rest (dynamics) or the energy stopped falling (LM).
    Converged,
    /// Three steps in a row were rejected.
    NoProgress,
    /// The stage used its iteration budget
    /// ([`FitOptions::max_stage_iterations`](super::options::FitOptions::max_stage_iterations)).
    IterationCap,
    /// The fit's iteration limit (`--max-iterations`) ended it.
    IterationLimit,
    /// The fit's time limit (`--max-seconds`) ended it.
    TimeLimit,
}

/// One stage of the schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageReport {
    /// Stage name (`rough`, `blend`, `hole`, `final`).
    pub name: String,
    /// Iterations spent.
    pub iterations: usize,
    /// Data used.
    pub points: usize,
    /// RMS residual at the end of the stage (input units).
    pub rms: f64,
    /// Why the stage ended.
    #[serde(default)]
    pub end: Option<StageEnd>,
    /// The model family whose fit the stage belongs to: with `auto`, each candidate's stages
    /// are listed in the order they ran, the kept one's those whose `candidate` is `model`;
    /// otherwise the family fitted.
    #[serde(default)]
    pub candidate: String,
}

/// A genus switch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenusEvent {
    /// Global iteration.
    pub iteration: usize,
    /// Stage in which it happened.
    pub stage: String,
    /// New genus.
    pub genus: u8,
    /// What triggered it (control values, hole sizes, forces).
    pub trigger: String,
    /// Largest node displacement caused by the refold itself, relative to the model size.
    pub refold_jump: f64,
}

/// Why the fit stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// Every stage converged or used its iteration budget.
    Converged,
    /// `--max-iterations` ended it.
    IterationLimit,
    /// `--max-seconds` ended it.
    TimeLimit,
}

/// A candidate of `--model auto`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CandidateReport {
    /// Model family (`se`, `se+se`, `se+st`, or `se+bend`: `se` with bending,
    /// [`crate::fit::BENT_SE`]).
    pub model: String,
    /// Genus at the end.
    pub genus: u8,
    /// RMS (input units).
    pub rms: f64,
    /// Number of parameters the criteria charge for: the shape parameters (paper's "# Parm":
    /// q_s1, q_s2, q_b) plus the deformation parameters switched on (taper 2, bend 3).
    pub parameters: usize,
    /// Bayesian information criterion `m ln(mean r²/S²) + p ln m` (S the RMS radius of the data).
    pub bic: f64,
    /// Symmetric mean distance between the data and the model's surface, input units
    /// ([`crate::fit::Coverage::two_sided`]).
    pub two_sided: f64,
    /// The BIC with `two_sided` for the RMS, `m ln(two_sided²/S²) + p ln m`: what `auto`
    /// chooses by on a scan seen all round.
    pub two_sided_bic: f64,
    /// Mean distance from the model's surface to the nearest datum, input units
    /// ([`crate::fit::Coverage::surface_to_data`]).
    pub surface_to_data: f64,
}

/// The fit report (`--json` prints it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    /// Model family fitted (`auto` names the candidate it kept, `se+bend` among them).
    pub model: String,
    /// Final genus.
    pub genus: u8,
    /// Valid points used.
    pub points: usize,
    /// Points dropped (non-finite coordinates).
    pub dropped: usize,
    /// Points whose final residual exceeds 3 robust scales, plus the support-plane and sparse
    /// points set aside before fitting (treated as outliers).
    pub outliers: usize,
    /// Points of a support plane (a table under the object) set aside before fitting; not in
    /// `points`, `rms` or `mse_pct`. 0 when none was found or `--keep-planes` was given.
    pub support_plane: usize,
    /// Isolated points (stray returns far from every other point, `fit::clutter::sparse_points`)
    /// set aside before fitting; like `support_plane`, not in `points`, `rms` or `mse_pct`.
    /// 0 with `--keep-sparse`.
    #[serde(default)]
    pub sparse: usize,
    /// RMS point-to-surface distance (input units).
    pub rms: f64,
    /// RMS as % of the input bounding-box diagonal.
    pub rms_pct: f64,
    /// MSE (%): `100 · mean(r²) / S²`, S² the mean squared distance of the data from their
    /// centroid.
    pub mse_pct: f64,
    /// Total iterations: the sum of the `stages` rows' (with `auto`, of every candidate).
    pub iterations: usize,
    /// Fit time (s).
    pub seconds: f64,
    /// Why it stopped.
    pub stop_reason: StopReason,
    /// Solver used.
    pub solver: String,
    /// Named parameters.
    pub parameters: Vec<ParamReport>,
    /// Shape parameter count (the paper's "# Parm").
    pub shape_parameters: usize,
    /// The schedule's stages.
    pub stages: Vec<StageReport>,
    /// Genus switches.
    pub genus_events: Vec<GenusEvent>,
    /// The fitted model in words: each part's kind and dimensions, the axis and rotation, and
    /// where a blend turns from one part into the other ([`super::summary`]).
    #[serde(default)]
    pub summary: Summary,
    /// The transition's location and width (`--blend transition` only, `fit::transition`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transition: Option<super::transition::TransitionReport>,
    /// Candidates (auto only).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub candidates: Vec<CandidateReport>,
    /// The candidates' field `auto` chose by (auto only): `two_sided_bic` on a scan seen all
    /// round, `bic` on one view.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selected_by: Option<String>,
    /// The data's noise floor (input units): the median RMS scatter of a datum's 12 nearest
    /// neighbours about their plane, what a correct model leaves. Absent for 12 data or fewer
    /// and for data without scatter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_floor: Option<f64>,
    /// Where a limit (`stop_reason`) ended the fit: a step of the preparation (`support_plane`,
    /// `sparse_points`, `prepare`), a stage (`rough`, `deform`, `blend`, `shape`, `split`,
    /// `final`, `refit`), or `report` (the fit had ended when the time limit passed, and the
    /// report's figures come from a sample, see `warnings`); `auto` names the candidate first
    /// (`se+se final`), or the candidate not started (`before se+st`). Absent when the fit
    /// converged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopped_in: Option<String>,
    /// What is wrong with the fit or how a limit cut it, in words; empty when nothing is. The
    /// thresholds: more than 25 % of the data outliers, or the RMS of the data that are not
    /// outliers above 3 noise floors.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Share of the model's surface (per cent of its area) farther from every datum than 6
    /// noise floors plus 3 data spacings: surface no datum supports (a spike, a brim, a bulge).
    /// On a one-view scan only the surface the sensor would have seen counts: what faces it
    /// and is not hidden by the model. See `fit::support`.
    #[serde(default)]
    pub unsupported_area_pct: f64,
    /// Share of the model's surface (per cent of its area) that turns inside out or lies inside
    /// the model's own solid, where the surface cuts through itself.
    #[serde(default)]
    pub folded_area_pct: f64,
    /// The largest distance from the surface counted by `unsupported_area_pct` to its nearest
    /// datum (input units).
    #[serde(default)]
    pub max_excursion: f64,
    /// The length unit of the input's coordinates, and so of every length here (`m`, `mm`,
    /// … as `blendfit::io::normalise_units` spells it), from the input's header or
    /// `--units`; null when unknown (lengths are then in the input's own, unnamed unit).
    #[serde(default)]
    pub units: Option<String>,
}

impl FitReport {
    /// Records the input's length unit: `units`, each length parameter's `unit` (`length`
    /// becomes the unit's symbol; with `None`, it stays `length`), and the warnings' lengths
    /// ("input units" becomes the unit).
    pub fn set_units(&mut self, units: Option<String>) {
        if let Some(u) = &units {
            for p in &mut self.parameters {
                if p.unit == "length" {
                    p.unit.clone_from(u);
                }
            }
            // The warnings give lengths in "input units" (`fit::quality`): name the unit.
            for w in &mut self.warnings {
                *w = w.replace("input units", u);
            }
        }
        self.units = units;
    }
}

/// One line of `--trace`: the state after one iteration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceRecord {
    /// Global iteration.
    pub iteration: usize,
    /// Stage name.
    pub stage: String,
    /// RMS over the data in use (input units).
    pub rms: f64,
    /// Genus.
    pub genus: u8,
    /// First and last control values (pinch indicators), if blended.
    pub c_ends: Option<[f64; 2]>,
    /// Hole sizes (a4, a5) of a supertoroid component, if any.
    pub holes: Option<[f64; 2]>,
    /// Event text, if something happened (genus switch, stage start).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub event: Option<String>,
    /// On the last record of a stage: why the stage ended.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stage_end: Option<StageEnd>,
    /// The part of an object (`fit --parts`) this record is of (0 = the part that claims the
    /// most data); absent in the trace of a one-model fit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub part: Option<usize>,
    /// The model (user units) at this iteration.
    pub params: Vec<f64>,
}
