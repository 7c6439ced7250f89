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
//! `--mesh` output to the full truth): mean 1.55 → 1.03 % of the diagonal (docs/decisions.md,
//! `selected_by`).
//!
//! With `--blend auto` on a scan seen all round, or `--blend both` on every scan
//! ([`FitOptions::transition_trial`]), `se+se` is fitted with the transition blending function
//! too, as the candidate [`SESE_TRANSITION`] after the spline's, charged for its own (fewer)
//! parameters.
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

use super::init::Normalization;
use super::options::{FitOptions, ModelKind, TransitionTrial};
use super::prepare::FitData;
use super::report::CandidateReport;
use super::report::StopReason;
use super::result::{Fitted, Selection};
use super::schedule::fit_kind;
use super::{param, view};
use crate::cloud::PointCloud;
use std::time::Instant;

pub use super::options::BENT_SE;
use crate::blend::BlendKind;

/// `auto`'s name for its `se+se` candidate with the transition blending function.
pub const SESE_TRANSITION: &str = "se+se/transition";

/// How many deformation parameters `opts` switch on (taper 2, bend 3).
fn deformation_parameters(opts: &FitOptions) -> usize {
    param::deformation_ids()
        .filter(|id| id.switched_on(opts.taper, opts.bend))
        .count()
}

/// Runs the candidates and returns the chosen fit with what it was chosen by.
pub(crate) fn auto(
    cloud: &PointCloud,
    opts: &FitOptions,
    norm: Normalization,
    start: Instant,
) -> (Fitted, Selection) {
    // The limits are for the whole fit: each candidate gets what the ones before it left,
    // and a candidate that a limit stops ends the search.
    let prepared = FitData::new(cloud, norm, opts, start);
    let mut results: Vec<Fitted> = Vec::new();
    // The parameter count p each candidate is charged for.
    let mut charged: Vec<usize> = Vec::new();
    let mut left = opts.max_iterations;
    let mut stop = None;
    let mut kinds = vec![
        (ModelKind::Se, false, opts.blend),
        (ModelKind::SeSe, false, opts.blend),
        (ModelKind::SeSt, false, BlendKind::Spline),
    ];
    let transition = BlendKind::Transition;
    let trial = if opts.blend == transition {
        TransitionTrial::Never
    } else {
        opts.transition_trial
    };
    if trial == TransitionTrial::Always {
        kinds.insert(2, (ModelKind::SeSe, false, transition));
    }
    if !opts.taper && !opts.bend {
        kinds.push((ModelKind::Se, true, opts.blend));
    }
    let mut stopped_in = None;
    let mut count = kinds.len();
    let mut i = 0;
    while i < kinds.len() {
        let (k, bent, blend) = kinds[i];
        let name = if bent {
            BENT_SE
        } else if k == ModelKind::SeSe && blend == BlendKind::Transition {
            SESE_TRANSITION
        } else {
            k.name()
        };
        // No candidate starts after the time limit (the first always runs).
        if !results.is_empty() && opts.time_up(start) {
            stop = Some(StopReason::TimeLimit);
            stopped_in = Some(format!("before {name}"));
            break;
        }
        opts.progress
            .say(|| format!("auto: candidate {name} ({} of {count})", i + 1));
        let o = FitOptions {
            max_iterations: left,
            blend,
            ..opts.clone()
        }
        .with_deform(opts.taper, opts.bend || bent);
        let mut r = fit_kind(cloud, &prepared, &o, k, norm, start);
        r.figures.model = name;
        for s in &mut r.figures.stages {
            s.candidate = name.into();
        }
        left = left.saturating_sub(r.figures.iterations);
        let limited = r.figures.stop_reason != StopReason::Converged;
        if limited {
            stop = Some(r.figures.stop_reason);
            let at = r.figures.stopped_in.as_deref().unwrap_or("");
            stopped_in = Some(format!("{name} {at}").trim_end().to_string());
        }
        charged.push(r.figures.shape_parameters + deformation_parameters(&o));
        results.push(r);
        if limited || left == 0 {
            break;
        }
        // After the spline's se+se: the transition's, where every fit so far sees all round.
        if trial == TransitionTrial::AllRound
            && k == ModelKind::SeSe
            && blend == BlendKind::Spline
            && results
                .iter()
                .all(|r| r.coverage.view_strength <= view::VIEW_MIN)
        {
            kinds.insert(i + 1, (ModelKind::SeSe, false, transition));
            count += 1;
        }
        i += 1;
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
            model: r.figures.model.into(),
            genus: r.figures.genus,
            rms: r.figures.rms,
            parameters: p,
            bic: bic_of(r.figures.rms, p),
            two_sided: r.coverage.two_sided(),
            two_sided_bic: bic_of(r.coverage.two_sided(), p),
            surface_to_data: r.coverage.surface_to_data,
        })
        .collect();
    let all_round = !opts.one_sided_selection
        && results
            .iter()
            .all(|r| r.coverage.view_strength <= view::VIEW_MIN);
    let score = |c: &CandidateReport| if all_round { c.two_sided_bic } else { c.bic };
    let best = (0..results.len())
        .min_by(|&a, &b| score(&candidates[a]).total_cmp(&score(&candidates[b])))
        .expect("at least one candidate");
    let iterations = results.iter().map(|r| r.figures.iterations).sum::<usize>();
    let stages = results
        .iter()
        .flat_map(|r| r.figures.stages.iter().cloned())
        .collect();
    let chosen = results.swap_remove(best);
    let selection = Selection {
        candidates,
        selected_by: if all_round { "two_sided_bic" } else { "bic" },
        iterations,
        stages,
        stop,
        stopped_in,
    };
    (chosen, selection)
}
