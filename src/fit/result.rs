//! The result of a fit: the model in user units, the report (built here, once) and the trace.

use super::fitter::{Fitter, TraceEntry};
use super::init::{self, Normalization};
use super::options::{FitOptions, ModelKind, Solver};
use super::param::StageSet;
use super::prepare::{sample_indices, DataSet, SetAside, REPORT_SAMPLE};
use super::report::{
    CandidateReport, FitReport, GenusEvent, ParamReport, StageEnd, StageReport, StopReason,
    TraceRecord,
};
use super::solver::{self, Residual};
use super::support::{self, Support};
use super::view;
use super::{correspond, determined, quality, summary};
use crate::blend::Shape;
use crate::cloud::{bbox_diagonal, PointCloud};
use crate::math::stats::{median, MAD_TO_SIGMA};
use crate::mesh::{GridError, NodeGrid, TriMesh};
use crate::model::Model;
use crate::primitive::Primitive;
use std::time::Instant;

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

impl FitResult {
    /// The fitted surface as a triangle mesh on an `nu × nv` node grid folded for the fitted
    /// genus (what `blendfit fit --mesh` writes; 65 × 65 there). Fails for a resolution that no
    /// grid has ([`crate::mesh::GridError`]).
    pub fn mesh_at(&self, nu: usize, nv: usize) -> Result<TriMesh, GridError> {
        Ok(NodeGrid::new(nu, nv, self.grid.genus())?.to_trimesh(&self.model))
    }

    /// Moves a fit made on data translated by −`t` back by `t` ([`super::extent::centring_shift`]):
    /// the model's centre, the report's `center.*` parameters and every trace record's (the
    /// centre comes first in every layout, [`Model::param_names`]). Every other figure is
    /// translation-invariant.
    pub(crate) fn translate(&mut self, t: crate::math::Vec3) {
        self.model.pose.center = (self.model.pose.c() + t).into();
        for (p, x) in self.report.parameters.iter_mut().zip(t.iter()) {
            debug_assert!(p.name.starts_with("center."));
            p.value += x;
        }
        for rec in &mut self.trace {
            for (q, x) in rec.params.iter_mut().zip(t.iter()) {
                *q += x;
            }
        }
    }
}

/// How a fitted model and its data cover each other (input units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coverage {
    /// Mean distance from a datum to the model (the report's `rms` is the root mean square).
    pub data_to_surface: f64,
    /// Mean distance from the model's surface to the nearest datum, area-weighted
    /// (`view::surface_to_data` on a [`crate::mesh::SEARCH_RESOLUTION`]² node mesh of the model).
    pub surface_to_data: f64,
    /// Length of the mean outward normal at the data's matches (`view::view_strength`): about 0
    /// for a scan seen all round, above `view::VIEW_MIN` for one view.
    pub view_strength: f64,
}

impl Coverage {
    /// The symmetric mean distance between data and model, `(data_to_surface +
    /// surface_to_data) / 2` (a Chamfer distance between the data and the model's surface).
    pub fn two_sided(&self) -> f64 {
        0.5 * (self.data_to_surface + self.surface_to_data)
    }
}

/// One model family's finished fit in user units, before its report ([`build`]).
pub(crate) struct Fitted {
    pub(crate) model: Model,
    pub(crate) grid: NodeGrid,
    pub(crate) trace: Vec<TraceRecord>,
    pub(crate) coverage: Coverage,
    pub(crate) figures: Figures,
}

/// What the report says of one fitter's fit alone (the [`FitReport`] fields of the same names).
pub(crate) struct Figures {
    pub(crate) model: &'static str,
    pub(crate) genus: u8,
    pub(crate) points: usize,
    /// Outliers among `points` (without the points set aside).
    pub(crate) outliers: usize,
    pub(crate) rms: f64,
    pub(crate) rms_pct: f64,
    pub(crate) mse_pct: f64,
    pub(crate) iterations: usize,
    pub(crate) stop_reason: StopReason,
    pub(crate) solver: &'static str,
    pub(crate) parameters: Vec<ParamReport>,
    pub(crate) shape_parameters: usize,
    pub(crate) stages: Vec<StageReport>,
    pub(crate) genus_events: Vec<GenusEvent>,
    /// The noise floor of the data (input units).
    pub(crate) noise_floor: Option<f64>,
    /// Data farther from the model than the data's noise explains ([`quality::discarded`]).
    pub(crate) discarded: usize,
    /// Where a limit stopped the fitter.
    pub(crate) stopped_in: Option<String>,
    /// The fit's own warnings ([`quality::floor_warning`], [`quality::sample_warning`]).
    pub(crate) warnings: Vec<String>,
    /// Surface no datum supports and folded surface ([`support::measure`]), excursion in
    /// input units.
    pub(crate) support: Support,
}

/// What `auto` chose by ([`super::select::auto`]).
pub(crate) struct Selection {
    pub(crate) candidates: Vec<CandidateReport>,
    pub(crate) selected_by: &'static str,
    /// Iterations of every candidate together.
    pub(crate) iterations: usize,
    /// The stages of every candidate, in the order they ran (each row names its candidate).
    pub(crate) stages: Vec<StageReport>,
    /// The limit that ended the search, if one did.
    pub(crate) stop: Option<StopReason>,
    /// Where it ended it: the candidate (and its stage), or the candidate not started.
    pub(crate) stopped_in: Option<String>,
}

/// The one place a [`FitReport`] is built: the kept fit's figures, the points set aside, and
/// with `auto` its selection; `seconds` since `start`; the warnings ([`quality`]). `dropped` is
/// 0 here: what was dropped is known to the reader of the file
/// ([`crate::io::LoadedCloud::dropped_nonfinite`]).
pub(crate) fn build(
    fitted: Fitted,
    set_aside: SetAside,
    selection: Option<Selection>,
    opts: &FitOptions,
    start: Instant,
) -> FitResult {
    let f = fitted.figures;
    let mut warnings = f.warnings;
    // Isolated points set aside count as outliers; a support plane is structure.
    warnings.extend(quality::outlier_warning(
        f.discarded + set_aside.sparse,
        f.points + set_aside.sparse,
    ));
    warnings.extend(quality::support_warnings(&f.support));
    let (candidates, selected_by, iterations, stages, stop_reason, stopped_in) = match selection {
        Some(s) => (
            s.candidates,
            Some(s.selected_by.to_string()),
            s.iterations,
            s.stages,
            s.stop.unwrap_or(f.stop_reason),
            if s.stop.is_some() {
                s.stopped_in
            } else {
                f.stopped_in
            },
        ),
        None => (
            Vec::new(),
            None,
            f.iterations,
            f.stages,
            f.stop_reason,
            f.stopped_in,
        ),
    };
    let mut report = FitReport {
        model: f.model.into(),
        genus: f.genus,
        points: f.points,
        dropped: 0,
        outliers: f.outliers + set_aside.plane + set_aside.sparse,
        support_plane: set_aside.plane,
        sparse: set_aside.sparse,
        rms: f.rms,
        rms_pct: f.rms_pct,
        mse_pct: f.mse_pct,
        iterations,
        seconds: start.elapsed().as_secs_f64(),
        stop_reason,
        solver: f.solver.into(),
        parameters: f.parameters,
        shape_parameters: f.shape_parameters,
        stages,
        genus_events: f.genus_events,
        summary: summary::summarize(&fitted.model),
        transition: super::transition::transition_report(&fitted.model),
        candidates,
        selected_by,
        noise_floor: f.noise_floor,
        stopped_in,
        warnings,
        unsupported_area_pct: f.support.unsupported_area_pct,
        folded_area_pct: f.support.folded_area_pct,
        max_excursion: f.support.max_excursion,
        units: None,
    };
    if let Some(step) = set_aside.cut {
        report.stop_reason = StopReason::TimeLimit;
        report.stopped_in = Some(step.into());
    }
    report
        .warnings
        .extend(quality::limit_warning(&report, opts));
    FitResult {
        model: fitted.model,
        grid: fitted.grid,
        report,
        trace: fitted.trace,
        coverage: fitted.coverage,
    }
}

/// A datum counts as an outlier in the report beyond this many Cauchy scales `c` (the robust
/// weight has fallen to 0.1 there). The scale is that of [`FitOptions::DEFAULT_CAUCHY_K`]
/// whatever `--robust` says.
pub const OUTLIER_K: f64 = 3.0;

/// Node mesh resolution of [`Coverage::surface_to_data`].
const COVERAGE_MESH: usize = crate::mesh::SEARCH_RESOLUTION;

impl Fitter<'_> {
    /// The fit's final figures in user units ([`Fitted`]).
    pub(crate) fn finish(
        mut self,
        cloud: &PointCloud,
        data: &DataSet,
        norm: Normalization,
        kind: ModelKind,
        floor: Option<f64>,
    ) -> Fitted {
        // Past the time limit, large data are reported on a sample (`REPORT_SAMPLE`).
        let late = self.stop == Some(StopReason::TimeLimit) || self.opts.time_up(self.start);
        let sampled = late && data.len() > REPORT_SAMPLE;
        let sample: DataSet;
        let mut warnings = Vec::new();
        let total = data.len();
        let data = if sampled {
            let seed = self.opts.seed.wrapping_add(2);
            sample = DataSet::new(
                sample_indices(total, REPORT_SAMPLE, seed)
                    .into_iter()
                    .map(|i| data[i])
                    .collect(),
            );
            self.matches.clear();
            self.last_attach = None;
            self.stop.get_or_insert(StopReason::TimeLimit);
            warnings.push(quality::sample_warning(REPORT_SAMPLE, total));
            &sample
        } else {
            data
        };
        self.opts
            .progress
            .say(|| format!("report ({} points)", data.len()));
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
        // The coverage and the spurious-surface figures, both on one mesh of the model.
        let fine = NodeGrid::new(COVERAGE_MESH, COVERAGE_MESH, self.model.genus)
            .expect("a valid resolution")
            .to_trimesh(&self.model);
        let index = data.index();
        let coverage = Coverage {
            data_to_surface: d.iter().sum::<f64>() / n.max(1.0),
            surface_to_data: view::surface_to_data(&fine, &index) * s,
            view_strength: view::view_strength(self.grid, &normals, &self.matches),
        };
        let sight = view::estimate(self.grid, &normals, &self.matches);
        let measured = support::measure(
            &fine,
            &index,
            sight.as_ref(),
            support::reach(floor, data.spacing()),
        );
        let support = Support {
            max_excursion: measured.max_excursion * s,
            ..measured
        };
        let mse = d.iter().map(|x| x * x).sum::<f64>() / n;
        let rms = mse.sqrt();
        let diag = bbox_diagonal(cloud.points());
        let scale_med = MAD_TO_SIGMA * median(&d);
        let outlier_at = OUTLIER_K * FitOptions::DEFAULT_CAUCHY_K * scale_med.max(1e-300);
        let mut outliers = d.iter().filter(|&&x| x > outlier_at).count();
        let noise_floor = floor.map(|f| f * s);
        let mut discarded = quality::discarded(&d, noise_floor);
        if sampled {
            // The sample's counts, scaled to all the data.
            let scale = |k: usize| (k as f64 * total as f64 / data.len() as f64).round() as usize;
            outliers = scale(outliers);
            discarded = scale(discarded);
        }
        warnings.extend(quality::floor_warning(&d, outlier_at, noise_floor));
        // Where a limit stopped the fitter: the first stage it ended, else the report's sample.
        let stopped_in = self
            .stages
            .iter()
            .find(|r| matches!(r.end, StageEnd::TimeLimit | StageEnd::IterationLimit))
            .map(|r| r.stage.name().to_string())
            .or_else(|| sampled.then(|| "report".to_string()));
        let parameters = self.parameter_report(data, norm);
        let user = norm.to_user(&self.model);
        let trace = self
            .trace
            .iter()
            .enumerate()
            .map(|(i, t)| trace_record(&self.model, i, t, s, norm))
            .collect();
        let name = match kind {
            ModelKind::Se if self.opts.bend && !self.opts.taper => super::options::BENT_SE,
            k => k.name(),
        };
        let figures = Figures {
            model: name,
            genus: self.model.genus.into(),
            points: cloud.len(),
            outliers,
            rms,
            rms_pct: 100.0 * rms / diag.max(1e-300),
            mse_pct: 100.0 * mse / (s * s),
            iterations: self.iterations,
            stop_reason: self.stop.unwrap_or(StopReason::Converged),
            solver: match self.opts.solver {
                Solver::Lm => "lm",
                Solver::Dynamics => "dynamics",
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
                    candidate: name.into(),
                })
                .collect(),
            genus_events: self.events.clone(),
            noise_floor,
            discarded,
            stopped_in,
            warnings,
            support,
        };
        Fitted {
            model: user,
            grid: self.grid,
            trace,
            coverage,
            figures,
        }
    }

    /// Named parameters (user units) with standard errors `sqrt(σ² (H⁺)_ii)`, σ² = Σ r²/(m − p).
    pub(crate) fn parameter_report(
        &mut self,
        data: &DataSet,
        norm: Normalization,
    ) -> Vec<ParamReport> {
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
                let std_error = k.map(|k| cov[(k, k)].max(0.0).sqrt() * factor);
                ParamReport {
                    name: n.clone(),
                    value: values[i],
                    std_error,
                    unit: unit.into(),
                    determination: determined::determination(
                        values[i],
                        std_error,
                        determined::range(n, norm.scale),
                    ),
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
            let (c0, cl) = alpha.ends();
            c_ends = Some([c0, cl]);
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
        part: None,
        params: norm.to_user(&m).params(),
    }
}

/// The unit of a layout parameter: `length`, `rad` or `1`.
pub fn param_unit(name: &str) -> &'static str {
    if init::is_length(name) {
        "length"
    } else if name.starts_with("blend.knot") || name == "blend.u0" {
        "rad"
    } else {
        "1"
    }
}
