//! The stateful fitter: one model with its matches, trace and caches, and how the data attach
//! to it (correspondence, robust weights, the genus and visibility pulls).

use super::correspond::{self, Match};
use super::options::{Correspondence, FitOptions, Robust};
use super::param::{param_ids, Part, Stage, StageSet};
use super::prepare::DataSet;
use super::report::GenusEvent;
use super::report::{StageEnd, StopReason};
use super::solver::Attached;
use super::{genus, restart, view};
use crate::blend::Shape;
use crate::math::stats::{median, rms, MAD_TO_SIGMA};
use crate::math::Vec3;
use crate::mesh::{NodeGraph, NodeGrid};
use crate::model::{Genus, Model};
use crate::primitive::Primitive;
use std::time::Instant;

/// Under a time limit, data beyond this many are matched in blocks of this size with the limit
/// asked between them (`Fitter::attach_in_time`): one block is about 0.1 s of closest-point
/// solves on two cores, so an iteration on millions of points cannot run on long past the limit.
/// Subsets (at most [`super::SUBSET_MAX`]) and scans of up to this size are matched in one pass.
pub const MATCH_BLOCK: usize = 16_384;

/// How the data are weighted in the stages before `final` of the default solver (the paper's
/// dynamics always use plain springs there, see [`StageRun::start`](super::stage::StageRun::start)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Coarse {
    /// The fit's robust weights ([`FitOptions::robust`]).
    Robust,
    /// Plain springs: every datum pulls with weight 1.
    Plain,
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

/// Data set ([`DataSet::id`]), parameters, genus, grid, plain springs, node pulls.
type AttachKey = (u64, Vec<f64>, Genus, NodeGrid, bool, bool);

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
    pub(crate) coarse: Coarse,
    /// Node graph of `grid` for node-mode mesh walks (rebuilt after a refold).
    pub(crate) graph: Option<NodeGraph>,
    /// The last [`Self::attach`] result with the state it was computed for (reused by the
    /// report, which would otherwise redo the stage's last correspondence search).
    pub(crate) last_attach: Option<(AttachKey, Vec<Attached>)>,
    pub(crate) genus_state: genus::GenusState,
    pub(crate) start: Instant,
}

impl<'o> Fitter<'o> {
    pub(crate) fn new(model: Model, opts: &'o FitOptions, start: Instant) -> Self {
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
            genus_state: genus::GenusState::default(),
            start,
        }
    }

    /// Indices of the parameters that `set` moves ([`StageSet::frees`]), without the
    /// deformations the options leave off and those fixed by the genus constraints.
    pub(crate) fn active(&self, set: StageSet) -> Vec<usize> {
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

    pub(crate) fn out_of_budget(&mut self) -> bool {
        if self.iterations >= self.opts.max_iterations {
            self.stop = Some(StopReason::IterationLimit);
        } else if self.opts.time_up(self.start) {
            self.stop = Some(StopReason::TimeLimit);
        }
        self.stop.is_some()
    }

    /// Current matches with robust weights.
    pub(crate) fn attach(&mut self, data: &DataSet, refresh: bool) -> Vec<Attached> {
        let nodes = self.grid.node_positions(&self.model);
        self.update_matches(data, refresh, &nodes);
        self.weigh(data, nodes, refresh)
    }

    /// [`Self::attach`] that the time limit can cut on large data
    /// ([`Self::update_matches_until`]): `None`, with the stop recorded and no matches, when it
    /// struck.
    pub(crate) fn attach_in_time(
        &mut self,
        data: &DataSet,
        refresh: bool,
    ) -> Option<Vec<Attached>> {
        let nodes = self.grid.node_positions(&self.model);
        if !self.update_matches_until(data, refresh, &nodes) {
            self.last_attach = None;
            self.stop = Some(StopReason::TimeLimit);
            return None;
        }
        Some(self.weigh(data, nodes, refresh))
    }

    /// [`Self::update_matches`] under the time limit: with a limit and more than
    /// [`MATCH_BLOCK`] data, the data are matched in blocks of that size with the limit asked
    /// before each (each datum's match is its own, so the matches are those of one pass).
    /// Returns false when the limit struck; the matches are then cleared.
    fn update_matches_until(&mut self, data: &[Vec3], refresh: bool, nodes: &[Vec3]) -> bool {
        if self.opts.max_seconds.is_none() || data.len() <= MATCH_BLOCK {
            self.update_matches(data, refresh, nodes);
            return true;
        }
        let walk = self.node_walk();
        self.matches.resize(data.len(), None);
        for (k, block) in data.chunks(MATCH_BLOCK).enumerate() {
            if self.opts.time_up(self.start) {
                self.matches.clear();
                return false;
            }
            let range = k * MATCH_BLOCK..k * MATCH_BLOCK + block.len();
            let mut matches = self.matches[range.clone()].to_vec();
            correspond::correspond_at(
                &self.model,
                self.grid,
                nodes,
                block,
                self.opts.correspondence,
                &mut matches,
                refresh,
                self.graph.as_ref().filter(|_| walk),
            );
            self.matches[range].copy_from_slice(&matches);
        }
        true
    }

    /// Whether node-mode matching walks the node graph this pass: node mode walks from each
    /// datum's previous node; a new folding (or the first use) builds the graph and answers
    /// this pass by the k-d tree.
    fn node_walk(&mut self) -> bool {
        self.opts.correspondence == Correspondence::Node
            && match &self.graph {
                Some(g) if g.grid() == self.grid => true,
                _ => {
                    self.graph = Some(NodeGraph::new(self.grid));
                    false
                }
            }
    }

    /// Updates every datum's match for the current model ([`correspond::correspond_at`]);
    /// `nodes` are the model's node positions.
    pub(crate) fn update_matches(&mut self, data: &[Vec3], refresh: bool, nodes: &[Vec3]) {
        let walk = self.node_walk();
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
    pub(crate) fn weigh(
        &mut self,
        data: &DataSet,
        nodes: Vec<Vec3>,
        refresh: bool,
    ) -> Vec<Attached> {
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
            let index = data.index();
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
    pub(crate) fn attach_key(&self, data: &DataSet) -> AttachKey {
        (
            data.id(),
            self.model.params(),
            self.model.genus,
            self.grid,
            self.plain_springs,
            self.genus_state.node_pull,
        )
    }

    /// [`Self::attach`] with refresh, or its last result when nothing it depends on has changed
    /// since (the model after a stage's closing attachment).
    pub(crate) fn attach_current(&mut self, data: &DataSet) -> Vec<Attached> {
        match &self.last_attach {
            Some((_, a)) if self.attach_is_current(data) => a.clone(),
            _ => self.attach(data, true),
        }
    }

    /// Whether the last attachment was computed for the current state and `data`.
    pub(crate) fn attach_is_current(&self, data: &DataSet) -> bool {
        self.matches.len() == data.len()
            && self
                .last_attach
                .as_ref()
                .is_some_and(|(k, _)| *k == self.attach_key(data))
    }

    /// The pulls of the visibility rules ([`view`]): every node farther than [`view::LEASH`]
    /// from the data, and on a one-view scan every node the sensor would have seen without a
    /// datum near it. `nodes` are the model's node positions.
    pub(crate) fn visibility_pulls(&mut self, data: &DataSet, nodes: Vec<Vec3>) -> Vec<Attached> {
        let mesh = self.grid.trimesh_at(nodes);
        let index = data.index();
        let mut out = view::far_node_pulls(&mesh.vertices, self.grid, data, &index, view::LEASH);
        let Some(v) = view::estimate(self.grid, &mesh.normals, &self.matches) else {
            return out;
        };
        let spacing = data.spacing();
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
    pub(crate) fn distances(&self) -> Vec<f64> {
        self.matches
            .iter()
            .map(|m| m.map_or(0.0, |m| m.dist))
            .collect()
    }

    /// How starts are ranked: the [`restart::score`] of the current matches on the noise
    /// floor, or without one the robust RMS.
    pub(crate) fn score(&self, floor: Option<f64>) -> f64 {
        match floor {
            Some(f) => restart::score(&self.distances(), f),
            None => self.last_wrms,
        }
    }

    /// Records the starting state as trace entry 0 (stage `initial`), so that the trace (and the
    /// report's first frame) shows the model before any step.
    pub(crate) fn record_initial(&mut self, data: &DataSet) {
        self.attach(data, true);
        self.record(Stage::Initial, "initial model");
        self.matches.clear();
    }

    /// Appends the current state (last RMS, genus, parameters) to the trace as a record of
    /// `stage` marked with `event`.
    pub(crate) fn record(&mut self, stage: Stage, event: &str) {
        self.push_trace(stage, Some(event.into()));
    }

    /// Appends the current state to the trace as a record of `stage` with `event`.
    pub(crate) fn push_trace(&mut self, stage: Stage, event: Option<String>) {
        self.trace.push(TraceEntry {
            stage,
            rms: self.last_rms,
            genus: self.model.genus,
            q: self.model.params(),
            event,
            stage_end: None,
        });
    }

    /// Spec §6.6 heuristic: the supertoroid starts with the rough spheroid's extents.
    pub(crate) fn copy_sizes_to_torus(&mut self) {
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
}

/// Cauchy weights (or all ones).
fn robust_weights(d: &[f64], r: Robust) -> Vec<f64> {
    match r {
        Robust::None => vec![1.0; d.len()],
        Robust::Cauchy { k } => {
            let c = (k * MAD_TO_SIGMA * median(d)).max(1e-9);
            d.iter().map(|x| 1.0 / (1.0 + (x / c).powi(2))).collect()
        }
    }
}
