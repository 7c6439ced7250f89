//! What a fit's report warns about (beyond the paper): a fit can converge and still not explain
//! its data, e.g. a sphere among as many uniform outliers, whose `se` fit "converged" at 10 noise
//! floors with sizes 1.7–1.9 for radius 1. The warnings go into [`super::FitReport::warnings`].

use super::options::FitOptions;
use super::report::{FitReport, StopReason};
use super::restart::UNEXPLAINED_AT;

/// A fit warns when more than this share of its data are outliers ([`outlier_warning`]): a
/// quarter. The Cauchy weights take their scale from the median residual: with a share f of
/// outliers beyond every inlier, that median is the inliers' 1/(2(1 − f)) quantile, the 67th
/// percentile at f = ¼ (a scale 1.4× too wide for Gaussian noise), and at f = ½ it is an
/// outlier's, so the weights no longer tell the two apart.
pub const MAX_OUTLIER_SHARE: f64 = 0.25;

/// A fit warns when the RMS of the data it does not count as outliers exceeds this many noise
/// floors ([`floor_warning`]): 3. A correct fit leaves 1.0–1.2 floors on 2 000-point scans, and
/// up to 2.4 on dense ones, where the floor reads as low as 0.42 σ
/// ([`super::restart::retry_floors`]). Measured: the sphere among as many outliers 3.8 (`auto`)
/// to 10 floors (`se`); 12 of the 23 real 2k scans fitted with `auto`, objects no family takes
/// to their noise (docs/decisions.md, Warnings).
pub const FAR_FLOORS: f64 = 3.0;

/// A fit warns when more than this share (per cent) of the surface it should support has no
/// datum near it ([`support_warnings`], [`super::support`]): a tenth. A correct model of a
/// randomly sampled surface leaves about 0.2 % ([`super::support::SPACINGS`]).
pub const MAX_UNSUPPORTED_PCT: f64 = 10.0;

/// A fit warns when more than this share (per cent) of its surface is folded
/// ([`support_warnings`]): 1 %, about twenty faces of the measuring mesh (2 048 faces, one
/// 0.05 %), so that one stray face on a pinch does not fire it while a fold ring does.
pub const MAX_FOLDED_PCT: f64 = 1.0;

/// The warnings for surface no datum supports and for folds, each when its share exceeds
/// [`MAX_UNSUPPORTED_PCT`] or [`MAX_FOLDED_PCT`].
pub fn support_warnings(s: &super::support::Support) -> Vec<String> {
    let mut out = Vec::new();
    if s.unsupported_area_pct > MAX_UNSUPPORTED_PCT {
        out.push(format!(
            "{:.1} % of the model's surface has no datum near it (more than \
             {MAX_UNSUPPORTED_PCT} %), up to {:.4e} input units from the data: surface the scan \
             does not show (a bulge, a brim, a spike, or a side the sensor should have seen)",
            s.unsupported_area_pct, s.max_excursion
        ));
    }
    if s.folded_area_pct > MAX_FOLDED_PCT {
        out.push(format!(
            "{:.1} % of the model's surface is folded (turns inside out or cuts through \
             itself; more than {MAX_FOLDED_PCT} %): renders show it as back faces",
            s.folded_area_pct
        ));
    }
    out
}

/// How many of the data at distances `d` (input units) the fit leaves unexplained: those beyond
/// [`UNEXPLAINED_AT`] noise floors `floor` (input units; none without a floor). The robust
/// scale is no measure of it: on noise-free data it is the model's own approximation error (81
/// of a noise-free sphere's 300 points lay beyond 3 of its scales), and among many outliers the
/// outliers widen it until they count as inliers (of a sphere among as many uniform outliers,
/// 32 of 3968 data lay beyond 3 scales).
pub fn discarded(d: &[f64], floor: Option<f64>) -> usize {
    let Some(floor) = floor else { return 0 };
    d.iter().filter(|&&x| x > UNEXPLAINED_AT * floor).count()
}

/// The warning for `outliers` of `total` data (the data the fit discarded, [`discarded`], and
/// the isolated points set aside before it; a support plane is structure, not counted), when
/// they are more than [`MAX_OUTLIER_SHARE`] of the data.
pub fn outlier_warning(outliers: usize, total: usize) -> Option<String> {
    let share = outliers as f64 / total.max(1) as f64;
    (share > MAX_OUTLIER_SHARE).then(|| {
        format!(
            "{:.0} % of the data ({outliers} of {total}) are outliers (isolated points set aside, \
             or farther than {UNEXPLAINED_AT} noise floors from the model), more than {:.0} %: \
             the fit may follow clutter rather than the object, or miss part of it",
            100.0 * share,
            100.0 * MAX_OUTLIER_SHARE
        )
    })
}

/// The warning for a fit whose data lie at distances `d` from the model (input units), when the
/// RMS of those within `outlier_at` (the data it does not count as outliers) exceeds
/// [`FAR_FLOORS`] times the data's noise floor `floor` (input units; no warning without one).
pub fn floor_warning(d: &[f64], outlier_at: f64, floor: Option<f64>) -> Option<String> {
    let floor = floor?;
    let inliers: Vec<f64> = d.iter().copied().filter(|&x| x <= outlier_at).collect();
    let rms = crate::math::stats::rms(&inliers);
    let floors = rms / floor;
    (floors > FAR_FLOORS).then(|| {
        format!(
            "the model does not follow the data to their noise: the RMS of the data it does not \
             count as outliers, {rms:.4e}, is {floors:.1} noise floors (the data's own scatter, \
             {floor:.4e} input units), more than {FAR_FLOORS}, where a correct model leaves 1 to \
             2.4 (a shape the model family cannot take, a fit settled wrongly, or clutter)"
        )
    })
}

/// The warning for a fit that a limit ended ([`super::FitReport::stop_reason`] not
/// `converged`), saying which and where ([`super::FitReport::stopped_in`]). It holds no time:
/// the report's `seconds` has it, and a warning is the same on every run of a fit.
pub fn limit_warning(r: &FitReport, opts: &FitOptions) -> Option<String> {
    let limit = match r.stop_reason {
        StopReason::Converged => return None,
        StopReason::TimeLimit => format!(
            "the time limit ({} s, --max-seconds)",
            opts.max_seconds.unwrap_or(f64::NAN)
        ),
        StopReason::IterationLimit => format!(
            "the iteration limit ({}, --max-iterations)",
            opts.max_iterations
        ),
    };
    let at = r.stopped_in.as_deref().unwrap_or("the fit");
    Some(format!(
        "{limit} ended the fit in {at} after {} iterations: the model is the best one so far, \
         not a converged fit",
        r.iterations
    ))
}

/// The note for a report whose figures come from `sample` of `total` data ([`super::REPORT_SAMPLE`]).
pub fn sample_warning(sample: usize, total: usize) -> String {
    format!(
        "the time limit had passed when the fit ended: the report's figures (rms, outliers, \
         noise-floor comparison, standard errors) are over a seeded sample of {sample} of the \
         {total} points"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warnings_start_beyond_their_thresholds() {
        assert!(outlier_warning(25, 100).is_none());
        let w = outlier_warning(26, 100).unwrap();
        assert!(w.starts_with("26 % of the data (26 of 100)"), "{w}");
        // Outliers beyond `outlier_at` do not count; the rest are at 6 floors, then above.
        let mut d = vec![FAR_FLOORS; 90];
        d.extend([1e3; 10]);
        assert!(floor_warning(&d, 10.0, Some(1.0)).is_none());
        d[0] = UNEXPLAINED_AT + 1.0;
        assert!(floor_warning(&d, 10.0, Some(1.0)).is_some());
        assert!(floor_warning(&d, 10.0, None).is_none());
        // Discarded: beyond 6 floors (d[0] and the ten far ones), whatever the robust scale.
        assert_eq!(discarded(&d, Some(1.0)), 11);
        assert_eq!(discarded(&d, Some(0.4)), 100);
        assert_eq!(discarded(&d, None), 0);
    }

    /// The spurious-surface warnings fire past their thresholds only, each once, in single-spaced
    /// sentences that name the figure (before, a line break in the source left runs of spaces).
    #[test]
    fn support_warnings_fire_past_their_thresholds() {
        use crate::fit::support::Support;
        let s = |u, f| Support {
            unsupported_area_pct: u,
            folded_area_pct: f,
            max_excursion: 0.25,
        };
        assert!(support_warnings(&s(MAX_UNSUPPORTED_PCT, MAX_FOLDED_PCT)).is_empty());
        let w = support_warnings(&s(42.0, 3.5));
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w[0].starts_with("42.0 % of the model's surface has no datum near it"));
        assert!(w[0].contains("2.5000e-1 input units"), "{}", w[0]);
        assert!(w[1].starts_with("3.5 % of the model's surface is folded"));
        assert!(w.iter().all(|w| !w.contains("  ")), "{w:?}");
        assert_eq!(support_warnings(&s(0.0, 3.5)).len(), 1);
    }
}
