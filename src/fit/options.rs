//! Fitting options (lyon-style: a `DEFAULT` constant, `with_*` builders that validate).

use crate::blend::BlendKind;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// The report's model name of `se` fitted with bending alone (`--model se+bend`, `--model se
/// --deform bend`, and `auto`'s bent candidate).
pub const BENT_SE: &str = "se+bend";

/// When `auto` also fits `se+se` with the transition blending function
/// ([`FitOptions::transition_trial`]).
///
/// On scans seen all round the transition's fits have no spikes or brims where the spline's
/// do (the spurious-surface sweep with `Always`: full scans passing 26 → 34 of 36), while on
/// one view its fits go either way and `auto`'s data-only criterion cannot see a bad hidden
/// side (a one-view box 0.76 → 3.7 % Chamfer); hence `AllRound`. Why `Never` by default: on
/// the 23 real scans neither changes a kept fit but one, and both cost a third more time
/// (docs/decisions.md, "Both blends in auto").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TransitionTrial {
    /// Only the spline (or only the transition, with `--blend transition`).
    #[default]
    Never,
    /// When the `se` and `se+se` candidates both see the scan all round
    /// (`view_strength` ≤ `view::VIEW_MIN`, the test that picks `two_sided_bic`): `--blend
    /// auto`.
    AllRound,
    /// On every scan (`--blend both`).
    Always,
}

/// The values of `--blend` ([`FitOptions::with_blend_name`]).
pub const BLEND_NAMES: [&str; 4] = ["spline", "transition", "both", "auto"];

/// Which model family to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModelKind {
    /// One superellipsoid (`se`).
    Se,
    /// Two blended superellipsoids (`se+se`): light bulb, sphere/cylinder.
    SeSe,
    /// Supertoroid + superellipsoid blend (`se+st`), genus 0 at the start.
    SeSt,
    /// Fit the candidates and keep the one with the lowest BIC, of the two-sided data↔model
    /// distance on a scan seen all round and of the RMS on one view (see `fit::select`).
    Auto,
}

impl ModelKind {
    /// The CLI name.
    pub fn name(&self) -> &'static str {
        match self {
            ModelKind::Se => "se",
            ModelKind::SeSe => "se+se",
            ModelKind::SeSt => "se+st",
            ModelKind::Auto => "auto",
        }
    }

    /// Parses a CLI name.
    pub fn parse(s: &str) -> Option<Self> {
        [
            ModelKind::Se,
            ModelKind::SeSe,
            ModelKind::SeSt,
            ModelKind::Auto,
        ]
        .into_iter()
        .find(|k| k.name() == s)
    }
}

/// The integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Solver {
    /// The paper's zero-mass dynamics `D q̇ = f_q`, adaptive explicit Euler, Jacobi-scaled D.
    Dynamics,
    /// Levenberg–Marquardt on the same residuals and Jacobians.
    Lm,
}

/// How each datum finds the model point that it pulls.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Correspondence {
    /// Closest surface point by Gauss–Newton on (u, v), warm-started (spec §7.3).
    Surface,
    /// The paper's nearest node (k-d tree over the nodes) (spec §7.2).
    Node,
}

/// Robust data-force weights (iteratively reweighted), or none.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Robust {
    /// Plain springs: every datum pulls with weight 1.
    None,
    /// Cauchy weights `w = 1/(1 + (r/c)²)` with `c = k·1.4826·MAD(r)`; points with r > 3c count
    /// as outliers in the report.
    Cauchy {
        /// Scale multiplier k (default 2.5).
        k: f64,
    },
}

/// Why an option is invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{name} = {value}: {why}")]
pub struct OptionError {
    /// Option name as on the command line.
    pub name: &'static str,
    /// The value given.
    pub value: String,
    /// The valid range.
    pub why: &'static str,
}

/// Options of [`crate::fit::fit`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct FitOptions {
    /// Model family. Default value: `auto` (each family fitted, and `se` with bending, the
    /// lowest BIC kept): on the 18 YCB scans its fits are closer to the full true surface than
    /// `se+se`'s (Chamfer of the 65×65 output mesh, mean 1.32 % against 2.38 % of the
    /// diagonal), and only its `se+st` candidate can give a scan of a ring genus 1 (one-view
    /// gallery rings, 5 views × 3 seeds: 24 of 30), for 4–12× the time (the 23 real 2k scans
    /// 4.5 s against 1.0 s on average; the 2k bench 2.8 s against 0.24 s).
    pub model: ModelKind,
    /// Integrator. Default value: `lm` (fewer iterations for the same error, see docs/decisions.md).
    pub solver: Solver,
    /// Correspondence mode. Default value: `surface`.
    pub correspondence: Correspondence,
    /// Knot count L of the blending function. Default value: 9 (the paper's).
    pub knots: usize,
    /// The blending function of `se+se` (`--blend`): the spline with [`Self::knots`] knots, or
    /// one transition (location, width, character: `blend::transition`). `se+st` always uses the
    /// spline (its genus change pins the spline's end control values), also as a candidate of
    /// `auto`. Default value: spline.
    #[serde(default)]
    pub blend: BlendKind,
    /// When `auto` also fits `se+se` with the transition, as the candidate
    /// [`SESE_TRANSITION`](crate::fit::SESE_TRANSITION) (`--blend`: `auto` is
    /// [`TransitionTrial::AllRound`], `both` [`TransitionTrial::Always`], `spline` and
    /// `transition` [`TransitionTrial::Never`]). Default value: `Never`.
    #[serde(default)]
    pub transition_trial: TransitionTrial,
    /// Node mesh N_u × N_v. Default value: 17 × 17 (the paper's).
    pub grid: (usize, usize),
    /// Enable tapering. Default value: false.
    pub taper: bool,
    /// Enable bending. Default value: false.
    pub bend: bool,
    /// Random seed (data subset). Default value: 0.
    pub seed: u64,
    /// Cap on iterations per stage. Default value: 100.
    pub max_stage_iterations: usize,
    /// Cap on the total iteration count. Default value: 2000.
    pub max_iterations: usize,
    /// Wall-clock limit in seconds. Default value: none.
    pub max_seconds: Option<f64>,
    /// Robust weights. Default value: Cauchy with k = 2.5.
    pub robust: Robust,
    /// Allow the automatic genus change for `se+st`. Default value: true.
    pub genus_change: bool,
    /// Set a support plane (table) aside before fitting (`fit::clutter`). Default value: true.
    pub remove_support_plane: bool,
    /// Set isolated points aside before fitting (`fit::clutter::sparse_points`).
    /// Default value: true.
    pub remove_sparse_points: bool,
    /// On one-view scans, pull model surface that faces the sensor but has no data toward the
    /// data (`fit::view`). Default value: true.
    pub visibility: bool,
    /// Restart a poor best start from turned frames (`fit::restart`), and fit a poor
    /// result again with plain springs before `final` (`fit_kind` in [`crate::fit`](mod@crate::fit)). Default
    /// value: true.
    pub restarts: bool,
    /// For `se+se`, also fit from the nested start (the `se` fit split into a blend,
    /// `fit::init::nested_blend`) and keep that fit when it explains the data better
    /// (`fit_kind` in [`crate::fit`](mod@crate::fit)). Default value: true.
    pub nested_start: bool,
    /// Where the fit reports what it is doing ([`Progress`]). Default value: nowhere. Not
    /// serialised, and not compared.
    #[serde(skip)]
    pub progress: Progress,
    /// `auto` chooses by the data-to-model BIC even on a scan seen all round: for the parts of
    /// an object ([`crate::object::fit`]), whose surface inside another part no datum can
    /// support. Not serialised (what it changes is written as `selected_by`).
    #[serde(skip)]
    pub(crate) one_sided_selection: bool,
}

/// A callback that the fit tells what it is doing, in words (e.g. `looking for isolated
/// points`, `stage final (2000000 points), iteration 3`): `blendfit fit` shows them beside its
/// spinner on large inputs. Called from the fit's threads, often; it should return at once.
/// Two `Progress` values always compare equal: what is reported to does not change a fit.
#[derive(Clone, Default)]
pub struct Progress(Option<Arc<Report>>);

/// What a [`Progress`] calls.
type Report = dyn Fn(&str) + Send + Sync;

impl Progress {
    /// Reports nowhere.
    pub const NONE: Self = Self(None);

    /// Reports to `f`.
    pub fn new(f: impl Fn(&str) + Send + Sync + 'static) -> Self {
        Self(Some(Arc::new(f)))
    }

    /// Reports the message that `message` makes (made only when someone listens).
    pub(crate) fn say(&self, message: impl FnOnce() -> String) {
        if let Some(f) = &self.0 {
            f(&message());
        }
    }
}

impl std::fmt::Debug for Progress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "Progress(on)"
        } else {
            "Progress(off)"
        })
    }
}

impl PartialEq for Progress {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl FitOptions {
    /// Default knot count L of the blending function ([`FitOptions::knots`]).
    pub const DEFAULT_KNOTS: usize = 9;
    /// Default node mesh (nu, nv) ([`FitOptions::grid`]).
    pub const DEFAULT_GRID: (usize, usize) = (17, 17);
    /// Default scale factor k of the Cauchy weights (`c = k·1.4826·MAD`, [`Robust::Cauchy`]).
    pub const DEFAULT_CAUCHY_K: f64 = 2.5;
    /// Default iteration budget of one stage ([`FitOptions::max_stage_iterations`]).
    pub const DEFAULT_MAX_STAGE_ITERATIONS: usize = 100;
    /// Default iteration budget of the whole fit ([`FitOptions::max_iterations`]).
    pub const DEFAULT_MAX_ITERATIONS: usize = 2000;

    /// The defaults (each field's doc states its default).
    pub const DEFAULT: Self = Self {
        model: ModelKind::Auto,
        solver: Solver::Lm,
        correspondence: Correspondence::Surface,
        knots: Self::DEFAULT_KNOTS,
        blend: BlendKind::Spline,
        transition_trial: TransitionTrial::Never,
        grid: Self::DEFAULT_GRID,
        taper: false,
        bend: false,
        seed: 0,
        max_stage_iterations: Self::DEFAULT_MAX_STAGE_ITERATIONS,
        max_iterations: Self::DEFAULT_MAX_ITERATIONS,
        max_seconds: None,
        robust: Robust::Cauchy {
            k: Self::DEFAULT_CAUCHY_K,
        },
        genus_change: true,
        remove_support_plane: true,
        remove_sparse_points: true,
        visibility: true,
        restarts: true,
        nested_start: true,
        progress: Progress::NONE,
        one_sided_selection: false,
    };

    /// Sets the model family.
    pub fn with_model(mut self, m: ModelKind) -> Self {
        self.model = m;
        self
    }
    /// Sets the solver.
    pub fn with_solver(mut self, s: Solver) -> Self {
        self.solver = s;
        self
    }
    /// Sets the correspondence mode.
    pub fn with_correspondence(mut self, c: Correspondence) -> Self {
        self.correspondence = c;
        self
    }
    /// Sets the knot count L (3..=64).
    pub fn with_knots(mut self, l: usize) -> Result<Self, OptionError> {
        if !(3..=64).contains(&l) {
            return Err(OptionError {
                name: "--knots",
                value: l.to_string(),
                why: "must be in 3..=64",
            });
        }
        self.knots = l;
        Ok(self)
    }
    /// Sets the blending function of `se+se`; `transition` with `se+st` is an error (the
    /// genus change needs the spline), so set the model first.
    pub fn with_blend(mut self, b: BlendKind) -> Result<Self, OptionError> {
        if b == BlendKind::Transition && self.model == ModelKind::SeSt {
            return Err(OptionError {
                name: "--blend",
                value: b.name().to_string(),
                why: "is for se+se blends (without a genus change); se+st needs the spline",
            });
        }
        self.blend = b;
        Ok(self)
    }
    /// Sets the blending function and the transition trial from one `--blend` value
    /// ([`BLEND_NAMES`]): `spline` and `transition` are that blend alone, `both` the spline
    /// with [`TransitionTrial::Always`], `auto` the spline with [`TransitionTrial::AllRound`].
    /// The CLI, the Python package and the sweeps read `--blend` through this.
    pub fn with_blend_name(self, name: &str) -> Result<Self, OptionError> {
        let (kind, trial) = match name {
            "spline" => (BlendKind::Spline, TransitionTrial::Never),
            "transition" => (BlendKind::Transition, TransitionTrial::Never),
            "both" => (BlendKind::Spline, TransitionTrial::Always),
            "auto" => (BlendKind::Spline, TransitionTrial::AllRound),
            _ => {
                return Err(OptionError {
                    name: "--blend",
                    value: name.to_string(),
                    why: "must be spline, transition, both or auto",
                })
            }
        };
        self.with_blend(kind)?.with_transition_trial(trial)
    }
    /// Sets when `auto` also fits `se+se` with the transition ([`FitOptions::transition_trial`]);
    /// `Always` with any other model is an error (set the model first).
    pub fn with_transition_trial(mut self, t: TransitionTrial) -> Result<Self, OptionError> {
        if t == TransitionTrial::Always && self.model != ModelKind::Auto {
            return Err(OptionError {
                name: "--blend",
                value: "both".to_string(),
                why: "is for --model auto (which keeps the better se+se by its criterion)",
            });
        }
        self.transition_trial = t;
        Ok(self)
    }
    /// Sets the node mesh (each side in 4..=257).
    pub fn with_grid(mut self, nu: usize, nv: usize) -> Result<Self, OptionError> {
        if !(4..=257).contains(&nu) || !(4..=257).contains(&nv) {
            return Err(OptionError {
                name: "--grid",
                value: format!("{nu}x{nv}"),
                why: "each side must be in 4..=257",
            });
        }
        self.grid = (nu, nv);
        Ok(self)
    }
    /// Enables tapering and/or bending.
    pub fn with_deform(mut self, taper: bool, bend: bool) -> Self {
        self.taper = taper;
        self.bend = bend;
        self
    }
    /// Sets the seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Sets the total iteration cap (≥ 1).
    pub fn with_max_iterations(mut self, n: usize) -> Result<Self, OptionError> {
        if n == 0 {
            return Err(OptionError {
                name: "--max-iterations",
                value: n.to_string(),
                why: "must be >= 1",
            });
        }
        self.max_iterations = n;
        Ok(self)
    }
    /// Sets the time limit (> 0 s).
    pub fn with_max_seconds(mut self, s: f64) -> Result<Self, OptionError> {
        if !(s > 0.0 && s.is_finite()) {
            return Err(OptionError {
                name: "--max-seconds",
                value: s.to_string(),
                why: "must be a positive number of seconds",
            });
        }
        self.max_seconds = Some(s);
        Ok(self)
    }
    /// Sets the robust weighting.
    pub fn with_robust(mut self, r: Robust) -> Self {
        self.robust = r;
        self
    }
    /// Enables or disables setting a support plane aside.
    pub fn with_support_plane_removal(mut self, on: bool) -> Self {
        self.remove_support_plane = on;
        self
    }

    /// Enables or disables setting isolated points aside.
    pub fn with_sparse_point_removal(mut self, on: bool) -> Self {
        self.remove_sparse_points = on;
        self
    }

    /// Enables or disables the free-space pulls of one-view scans.
    pub fn with_visibility(mut self, on: bool) -> Self {
        self.visibility = on;
        self
    }

    /// Enables or disables the nested start of `se+se`.
    pub fn with_nested_start(mut self, on: bool) -> Self {
        self.nested_start = on;
        self
    }

    /// Enables or disables the restarts of a poor fit.
    pub fn with_restarts(mut self, on: bool) -> Self {
        self.restarts = on;
        self
    }

    /// Enables or disables the automatic genus change.
    pub fn with_genus_change(mut self, on: bool) -> Self {
        self.genus_change = on;
        self
    }
    /// Whether the time limit (`max_seconds`) has passed since `start`.
    pub(crate) fn time_up(&self, start: std::time::Instant) -> bool {
        self.max_seconds
            .is_some_and(|s| start.elapsed().as_secs_f64() > s)
    }

    /// Reports what the fit is doing to `progress`.
    pub fn with_progress(mut self, progress: Progress) -> Self {
        self.progress = progress;
        self
    }
}

impl Default for FitOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each `--blend` value sets the blend and the trial it names; `both` needs `auto`; an
    /// unknown name is an error naming the flag and the value.
    #[test]
    fn every_blend_name_sets_its_blend_and_trial() {
        let d = FitOptions::DEFAULT;
        let set = |n: &str| {
            d.clone()
                .with_blend_name(n)
                .map(|o| (o.blend, o.transition_trial))
        };
        assert_eq!(
            set("spline"),
            Ok((BlendKind::Spline, TransitionTrial::Never))
        );
        assert_eq!(
            set("transition"),
            Ok((BlendKind::Transition, TransitionTrial::Never))
        );
        assert_eq!(
            set("both"),
            Ok((BlendKind::Spline, TransitionTrial::Always))
        );
        assert_eq!(
            set("auto"),
            Ok((BlendKind::Spline, TransitionTrial::AllRound))
        );
        for n in BLEND_NAMES {
            assert!(set(n).is_ok(), "{n}");
        }
        let e = set("bspline").unwrap_err();
        assert_eq!((e.name, e.value.as_str()), ("--blend", "bspline"));
        let se_se = d.with_model(ModelKind::SeSe);
        assert!(se_se.clone().with_blend_name("both").is_err());
        assert!(se_se.with_blend_name("auto").is_ok());
    }
}
