//! Fitting an object of several parts (`fit --parts auto|N`).
//!
//! 1. Fit one part to all the data ([`crate::fit()`]): `--parts 1` is exactly that fit.
//! 2. **Pieces** ([`super::segment::convex_pieces`]): the data split at their concave creases;
//!    the pieces holding at least [`PART_MIN_SHARE`] of the data (at most [`PARTS_MAX`],
//!    largest first) are the seeds of parts, and each is fitted on its own
//!    ([`crate::fit()`], `auto` or the model asked for).
//!    The part fits run without restarts: the object's joint refits and criterion judge them.
//! 3. **K parts** for K = 2, 3, …: the fits of the K largest pieces, every datum claimed by its
//!    nearest part, then [`ROUNDS`] times each part refitted ([`crate::fit::refit`]) to its
//!    claim and the data claimed again, so that the union explains the data.
//! 4. **Criterion:** as `auto` chooses a model family (`fit::select`), a part count
//!    is scored by `BIC = m ln(e²/D²) + p ln m` (m data, D their bounding-box diagonal): e is
//!    the RMS distance from a datum to its nearest part on a one-view scan, and the two-sided
//!    distance to the union (the mean of the data-to-union and the union's surface-to-data
//!    distances, [`super::union_surface_to_data`]) on a scan seen all round; p sums each
//!    part's charged parameters, plus 6 for the pose of every part after the first. `auto`
//!    keeps the count with the lowest criterion (every count the pieces allow is tried: the
//!    snowman's two parts explain it worse than one, its three better); `N` keeps N parts when
//!    the data have N pieces (fewer otherwise).

use super::{part_meshes, union_genus, union_surface_to_data};
use crate::cloud::PointCloud;
use crate::fit::{fit, refit, FitError, FitOptions, FitResult};
use crate::math::stats::rms;
use crate::math::Vec3;
use crate::mesh::SEARCH_RESOLUTION;
use crate::query::nearest::PointIndex;
use serde::Serialize;
use std::time::Instant;

/// The most parts `--parts auto` tries, and the most `--parts N` accepts.
pub const PARTS_MAX: usize = 4;
/// The smallest share of the data a piece must hold to seed a part.
pub const PART_MIN_SHARE: f64 = 0.05;
/// Rounds of joint refinement of each part count.
pub const ROUNDS: usize = 2;
/// Parameters a part's pose adds (translation 3, rotation 3).
const POSE_PARAMETERS: usize = 6;

/// How many parts to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PartCount {
    /// As many as lower the criterion (at most [`PARTS_MAX`]).
    Auto,
    /// Exactly this many (1 ..= [`PARTS_MAX`]), unless the data show no piece to split off.
    Exactly(usize),
}

impl ObjectFit {
    /// The parts' models.
    pub fn object(&self) -> super::Object {
        super::Object::new(self.parts.iter().map(|p| p.model.clone()).collect())
    }

    /// The parts' model kinds, comma-separated, the first part's first (`se,se+st`).
    pub fn kinds(&self) -> String {
        let kinds: Vec<&str> = self.parts.iter().map(|p| p.report.model.as_str()).collect();
        kinds.join(",")
    }

    /// The report of `fit --parts --json` (`units`: the input's length unit): the first part's
    /// report (the part that claims the most data) with `object` (the object's figures,
    /// [`ObjectReport`], and `units`) and `parts` (every part's report, the first included)
    /// added. With several parts kept, the top-level `points`, `rms`, `rms_pct`, `genus` (of
    /// the union) and `model` (the parts' kinds, comma-separated) are the object's, so that a
    /// script reading them reads the object; the top-level `seconds` is always the whole
    /// object fit's.
    pub fn json(&self, units: Option<&str>) -> serde_json::Value {
        let mut v = value(&self.parts[0].report);
        let o = &self.report;
        let mut object = value(o);
        object["units"] = units.into();
        v["seconds"] = o.seconds.into();
        if o.parts > 1 {
            v["points"] = o.points.into();
            v["rms"] = o.rms.into();
            v["rms_pct"] = o.rms_pct.into();
            v["genus"] = o.genus.into();
            v["model"] = self.kinds().into();
        }
        v["object"] = object;
        v["parts"] = self.parts.iter().map(|p| value(&p.report)).collect();
        v
    }
}

/// A report as JSON (plain data: numbers, strings, lists, which always serialise).
fn value<T: Serialize>(x: &T) -> serde_json::Value {
    serde_json::to_value(x).expect("a report always serialises")
}

impl std::str::FromStr for PartCount {
    type Err = String;
    /// `auto` or a count 1 ..= [`PARTS_MAX`].
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "auto" {
            return Ok(Self::Auto);
        }
        match s.parse::<usize>() {
            Ok(n) if (1..=PARTS_MAX).contains(&n) => Ok(Self::Exactly(n)),
            _ => Err(format!(
                "`{s}` is not a part count: give `auto` or a whole number from 1 to {PARTS_MAX}"
            )),
        }
    }
}

/// An object fitted as parts.
#[derive(Debug, Clone)]
pub struct ObjectFit {
    /// Each part's own fit, to the data it claims (its report's `points` and `rms` are those).
    pub parts: Vec<FitResult>,
    /// What the report says of the object as a whole.
    pub report: ObjectReport,
}

/// The object's figures (input units; the report's `object`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObjectReport {
    /// Parts kept.
    pub parts: usize,
    /// Genus of the union's surface ([`super::union_genus`]; of one part, its own).
    pub genus: u8,
    /// Data the parts explain (clutter set aside).
    pub points: usize,
    /// Data each part claims (its nearest part), in part order.
    pub part_points: Vec<usize>,
    /// RMS distance from a datum to its nearest part.
    pub rms: f64,
    /// The same as a percentage of the data's bounding-box diagonal.
    pub rms_pct: f64,
    /// The two-sided distance between the data and the union's surface.
    pub two_sided: f64,
    /// `bic` on a one-view scan, `two_sided_bic` on one seen all round.
    pub selected_by: &'static str,
    /// Each part count tried, in order.
    pub tried: Vec<PartCountReport>,
    /// The kept candidate's index in `tried`.
    pub kept: usize,
    /// Wall time of the whole object fit (s).
    pub seconds: f64,
}

/// The criterion of one part count.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PartCountReport {
    /// Number of parts.
    pub parts: usize,
    /// Parameters charged (`p`).
    pub parameters: usize,
    /// RMS distance from a datum to its nearest part.
    pub rms: f64,
    /// Two-sided distance between the data and the union.
    pub two_sided: f64,
    /// `m ln(rms²/D²) + p ln m`.
    pub bic: f64,
    /// `m ln(two_sided²/D²) + p ln m`.
    pub two_sided_bic: f64,
}

impl PartCountReport {
    /// `1 part`, `2 parts`, ….
    pub fn label(&self) -> String {
        let s = if self.parts == 1 { "" } else { "s" };
        format!("{} part{s}", self.parts)
    }
}

/// Parts fitted so far, with the data each claims.
struct Parts {
    fits: Vec<FitResult>,
    /// The part each datum is claimed by.
    owner: Vec<usize>,
    /// Each datum's distance to its part.
    dist: Vec<f64>,
}

/// Fits `cloud` as an object of `count` parts (see the module docs). `opts` apply to every
/// part; their time limit is the whole object fit's (each fit gets what is left).
pub fn fit_object(
    cloud: &PointCloud,
    opts: &FitOptions,
    count: PartCount,
) -> Result<ObjectFit, FitError> {
    let start = Instant::now();
    let whole = fit(cloud, opts)?;
    let data = explained_data(cloud, opts)?;
    let all_round = whole.coverage.view_strength <= crate::fit::view::VIEW_MIN;
    let index = PointIndex::new(&data);
    let one = Parts::claiming(vec![whole], &data);
    let mut search = Search {
        tried: vec![criterion(&one, &data, &index)],
        best: one,
        kept: 0,
        all_round,
        asked: match count {
            PartCount::Auto => None,
            PartCount::Exactly(n) => Some(n),
        },
    };
    let target = match count {
        PartCount::Auto => PARTS_MAX,
        PartCount::Exactly(n) => n,
    };
    let need = (PART_MIN_SHARE * data.len() as f64)
        .ceil()
        .max(crate::fit::MIN_POINTS as f64) as usize;
    let seeds: Vec<Vec<usize>> = super::segment::convex_pieces(&data, &index)
        .into_iter()
        .take_while(|p| p.len() >= need)
        .take(target)
        .collect();
    if seeds.len() >= 2 {
        let piece_fits = seeds
            .iter()
            .map(|piece| {
                let points = piece.iter().map(|&i| data[i]).collect();
                fit(&cloud_of(points), &part_options(opts, start))
            })
            .collect::<Result<Vec<_>, _>>()?;
        for k in 2..=seeds.len() {
            if opts.time_up(start) {
                break;
            }
            let claimed = Parts::claiming(piece_fits[..k].to_vec(), &data);
            let Some(next) = refine(claimed, &data, opts, start)? else {
                break;
            };
            let s = criterion(&next, &data, &index);
            search.offer(next, s);
        }
    }
    let Search {
        mut best,
        tried,
        kept,
        ..
    } = search;
    best.order_by_claim();
    let report = object_report(&best, tried, kept, &data, all_round, start);
    Ok(ObjectFit {
        parts: best.fits,
        report,
    })
}

/// The options of a part's fit: those of the object, with no clutter set aside (it already
/// is), no restarts (the object's joint refits and criterion judge the parts), the time the
/// object fit has left, and the family chosen by how well it explains its data alone (its
/// surface inside another part has no data by nature; the object's criterion sees the
/// union's surface).
fn part_options(opts: &FitOptions, start: Instant) -> FitOptions {
    FitOptions {
        remove_support_plane: false,
        remove_sparse_points: false,
        one_sided_selection: true,
        // Measured (docs/decisions.md, "Objects of several parts"): without the restarts the
        // part fits take about half the time, and the real scans' object fits are no worse.
        restarts: false,
        max_seconds: opts
            .max_seconds
            .map(|s| (s - start.elapsed().as_secs_f64()).max(f64::MIN_POSITIVE)),
        ..opts.clone()
    }
}

/// The part counts tried so far and the best.
struct Search {
    tried: Vec<PartCountReport>,
    best: Parts,
    /// `best`'s index in `tried`.
    kept: usize,
    all_round: bool,
    /// The count `--parts N` asks for (none for `auto`).
    asked: Option<usize>,
}

impl Search {
    /// The criterion that chooses: two-sided on a scan seen all round, else the data RMS's.
    fn pick(&self, t: &PartCountReport) -> f64 {
        if self.all_round {
            t.two_sided_bic
        } else {
            t.bic
        }
    }

    /// Records a candidate and keeps it when it beats the best so far: a candidate of the
    /// count asked for (`--parts N`) beats one of another count; otherwise the lower
    /// criterion wins.
    fn offer(&mut self, parts: Parts, score: PartCountReport) {
        let rank = |t: &PartCountReport| (self.asked.is_some_and(|n| n != t.parts), self.pick(t));
        let better = rank(&score) < rank(&self.tried[self.kept]);
        self.tried.push(score);
        if better {
            self.best = parts;
            self.kept = self.tried.len() - 1;
        }
    }
}

/// The object's report of the kept parts (`tried[kept]` is their criterion).
fn object_report(
    best: &Parts,
    tried: Vec<PartCountReport>,
    kept: usize,
    data: &[Vec3],
    all_round: bool,
    start: Instant,
) -> ObjectReport {
    let t = tried[kept].clone();
    let meshes = part_meshes(&models(best), SEARCH_RESOLUTION, SEARCH_RESOLUTION)
        .expect("the search resolution is valid");
    ObjectReport {
        parts: best.fits.len(),
        // One part's genus is its own (the voxels would only approximate it).
        genus: match best.fits.as_slice() {
            [one] => one.report.genus,
            _ => union_genus(&models(best), &meshes),
        },
        points: data.len(),
        part_points: (0..best.fits.len())
            .map(|k| best.owner.iter().filter(|&&o| o == k).count())
            .collect(),
        rms: t.rms,
        rms_pct: 100.0 * t.rms / crate::cloud::bbox_diagonal(data),
        two_sided: t.two_sided,
        selected_by: if all_round { "two_sided_bic" } else { "bic" },
        tried,
        kept,
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// The data a fit of `cloud` explains: its points less the clutter `opts` set aside (the same
/// points [`crate::fit()`] fits).
fn explained_data(cloud: &PointCloud, opts: &FitOptions) -> Result<Vec<Vec3>, FitError> {
    let (centred, shift) = crate::fit::prepare::checked(cloud)?;
    let (kept, _) = crate::fit::prepare::set_clutter_aside(&centred, opts, Instant::now());
    let t = shift.unwrap_or_else(Vec3::zeros);
    Ok(kept.points().iter().map(|p| p + t).collect())
}

fn models(p: &Parts) -> Vec<crate::model::Model> {
    models_of(&p.fits)
}

fn models_of(fits: &[FitResult]) -> Vec<crate::model::Model> {
    fits.iter().map(|f| f.model.clone()).collect()
}

fn cloud_of(points: Vec<Vec3>) -> PointCloud {
    PointCloud::from_points_dropping_nonfinite(points).0
}

impl Parts {
    /// The parts with every datum claimed by its nearest part.
    fn claiming(fits: Vec<FitResult>, data: &[Vec3]) -> Self {
        let (owner, dist) = super::nearest_parts(&models_of(&fits), data)
            .into_iter()
            .map(|n| n.unwrap_or((0, f64::INFINITY)))
            .unzip();
        Self { fits, owner, dist }
    }

    /// Reorders the parts by the data they claim, most first.
    fn order_by_claim(&mut self) {
        let n = self.fits.len();
        let count = |k: usize| self.owner.iter().filter(|&&o| o == k).count();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&k| std::cmp::Reverse(count(k)));
        let mut rank = vec![0; n];
        for (r, &k) in order.iter().enumerate() {
            rank[k] = r;
        }
        let mut ranked: Vec<(usize, FitResult)> = std::mem::take(&mut self.fits)
            .into_iter()
            .enumerate()
            .map(|(k, f)| (rank[k], f))
            .collect();
        ranked.sort_by_key(|(r, _)| *r);
        self.fits = ranked.into_iter().map(|(_, f)| f).collect();
        for o in &mut self.owner {
            *o = rank[*o];
        }
    }

    /// The data part `k` claims.
    fn claim(&self, k: usize, data: &[Vec3]) -> Vec<Vec3> {
        data.iter()
            .zip(&self.owner)
            .filter(|(_, &o)| o == k)
            .map(|(p, _)| *p)
            .collect()
    }
}

/// [`ROUNDS`] of joint refinement: each part refitted to the data it claims, then the data
/// claimed again; `None` when a part is left with too few data to fit.
fn refine(
    mut parts: Parts,
    data: &[Vec3],
    opts: &FitOptions,
    start: Instant,
) -> Result<Option<Parts>, FitError> {
    for _ in 0..ROUNDS {
        let mut fits = Vec::with_capacity(parts.fits.len());
        for (k, f) in parts.fits.iter().enumerate() {
            let claim = parts.claim(k, data);
            if claim.len() < crate::fit::MIN_POINTS {
                return Ok(None);
            }
            fits.push(refit(
                &f.model,
                &cloud_of(claim),
                &part_options(opts, start),
            )?);
        }
        parts = Parts::claiming(fits, data);
    }
    Ok(Some(parts))
}

/// The criterion of a set of parts (module docs, step 4).
fn criterion(p: &Parts, data: &[Vec3], index: &PointIndex) -> PartCountReport {
    let m = data.len() as f64;
    let diagonal = crate::cloud::bbox_diagonal(data).max(f64::MIN_POSITIVE);
    let meshes = part_meshes(&models(p), SEARCH_RESOLUTION, SEARCH_RESOLUTION)
        .expect("the search resolution is valid");
    let d: Vec<f64> = p.dist.iter().map(|d| d.min(diagonal)).collect();
    let to_data = union_surface_to_data(&meshes, index);
    let two_sided = 0.5 * (d.iter().sum::<f64>() / m + to_data);
    let e = rms(&d);
    let parameters: usize =
        p.fits.iter().map(charged).sum::<usize>() + POSE_PARAMETERS * (p.fits.len() - 1);
    let bic =
        |e: f64| m * (e * e / (diagonal * diagonal)).max(1e-300).ln() + parameters as f64 * m.ln();
    PartCountReport {
        parts: p.fits.len(),
        parameters,
        rms: e,
        two_sided,
        bic: bic(e),
        two_sided_bic: bic(two_sided),
    }
}

/// The parameters a part's fit is charged for: those `auto` charged its kept candidate, or
/// its shape parameters when it was fitted as one family.
fn charged(f: &FitResult) -> usize {
    let r = &f.report;
    r.candidates
        .iter()
        .find(|c| c.model == r.model && c.genus == r.genus)
        .map_or(r.shape_parameters, |c| c.parameters)
}
