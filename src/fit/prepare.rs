//! What every model family's fit reads of the data: clutter set aside, the data in the fitting
//! frame, the candidate subset, the k-d tree, the noise floor and the comparison set.

use super::error::FitError;
use super::init::Normalization;
use super::limits::MIN_POINTS;
use super::options::FitOptions;
use super::{clutter, extent, restart, view};
use crate::cloud::PointCloud;
use crate::math::Vec3;
use crate::query::nearest::PointIndex;
use rand::seq::SliceRandom;
use rand::SeedableRng;
use std::borrow::Cow;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Instant;

/// The input as the fit takes it: refused when a fit cannot work with it ([`extent::check`]),
/// and moved to the origin when it lies far from it ([`extent::centring_shift`]). Returns the
/// cloud to fit and the shift that [`super::FitResult::translate`] adds back to the result.
pub(crate) fn checked(cloud: &PointCloud) -> Result<(Cow<'_, PointCloud>, Option<Vec3>), FitError> {
    if cloud.len() < MIN_POINTS {
        return Err(FitError::TooFewPoints { got: cloud.len() });
    }
    let shift = extent::centring_shift(cloud.points());
    let cloud = match shift {
        Some(t) => Cow::Owned(
            PointCloud::from_points_dropping_nonfinite(
                cloud.points().iter().map(|p| p - t).collect(),
            )
            .0,
        ),
        None => Cow::Borrowed(cloud),
    };
    extent::check(cloud.points())?;
    Ok((cloud, shift))
}

/// Points set aside before fitting ([`set_clutter_aside`]).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SetAside {
    /// Points of a support plane.
    pub(crate) plane: usize,
    /// Isolated points.
    pub(crate) sparse: usize,
    /// The step the time limit cut (`support_plane` or `sparse_points`), if it cut one.
    pub(crate) cut: Option<&'static str>,
}

/// Sets a support plane (a table) aside first: it is structure, not noise (see [`clutter`]);
/// then the isolated points (stray returns) of what is left, as `opts` ask. Returns the points
/// kept and what was set aside. The time limit of `opts` (counted from `start`) can cut either
/// search: a cut step sets nothing aside, no step runs after it, and [`SetAside::cut`] names it.
pub(crate) fn set_clutter_aside(
    cloud: &PointCloud,
    opts: &FitOptions,
    start: Instant,
) -> (PointCloud, SetAside) {
    let mut pts = cloud.points().to_vec();
    let mut out = SetAside::default();
    let stop = || opts.time_up(start);
    if opts.remove_support_plane {
        opts.progress.say(|| "looking for a support plane".into());
        match clutter::support_plane(&pts, opts.seed, stop) {
            Ok(mask) => out.plane = set_aside(&mut pts, mask),
            Err(clutter::Stopped) => out.cut = Some("support_plane"),
        }
    }
    if opts.remove_sparse_points && out.cut.is_none() {
        opts.progress.say(|| "looking for isolated points".into());
        match clutter::sparse_points(&pts, stop) {
            Ok(mask) => out.sparse = set_aside(&mut pts, Some(mask)),
            Err(clutter::Stopped) => out.cut = Some("sparse_points"),
        }
    }
    (PointCloud::from_points_dropping_nonfinite(pts).0, out)
}

/// Removes the points that `mask` marks, unless fewer than [`MIN_POINTS`] would remain or what
/// remains could not be fitted ([`extent::check`]: e.g. a few distinct points left beside a
/// plane); returns how many were removed.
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
    if extent::check(&kept).is_err() {
        return 0;
    }
    *points = kept;
    n
}

/// One data set of a fit in the fitting frame (all the data, the candidate subset, the
/// comparison set) with what is computed over it once, on first use, and shared by every fitter
/// that runs on it: its k-d tree and its median spacing. Caches are keyed by its [`DataSet::id`],
/// unique per data set made in this process.
pub(crate) struct DataSet {
    id: u64,
    points: Vec<Vec3>,
    index: OnceLock<Arc<PointIndex>>,
    spacing: OnceLock<f64>,
}

impl DataSet {
    /// The data set of `points`.
    pub(crate) fn new(points: Vec<Vec3>) -> Self {
        static NEXT: AtomicU64 = AtomicU64::new(0);
        Self {
            id: NEXT.fetch_add(1, Ordering::Relaxed),
            points,
            index: OnceLock::new(),
            spacing: OnceLock::new(),
        }
    }

    /// The data set of `points` with `index`, a k-d tree already built over them.
    pub(crate) fn with_index(points: Vec<Vec3>, index: Arc<PointIndex>) -> Self {
        let d = Self::new(points);
        assert!(
            d.index.set(index).is_ok(),
            "a new data set has no index yet"
        );
        d
    }

    /// What identifies the data set in the fitter's caches.
    pub(crate) fn id(&self) -> u64 {
        self.id
    }

    /// The k-d tree over the points (built once; the data do not move while a fit runs).
    pub(crate) fn index(&self) -> Arc<PointIndex> {
        self.index
            .get_or_init(|| Arc::new(PointIndex::new(&self.points)))
            .clone()
    }

    /// The median data spacing ([`view::data_spacing`]), computed once.
    pub(crate) fn spacing(&self) -> f64 {
        *self
            .spacing
            .get_or_init(|| view::data_spacing(&self.points, &self.index()))
    }
}

impl std::ops::Deref for DataSet {
    type Target = [Vec3];

    fn deref(&self) -> &[Vec3] {
        &self.points
    }
}

/// The data of one fit in the fitting frame and what every model family's fit reads of them:
/// the candidate subset, the k-d tree over all the data (for the noise floor and the fitter that
/// runs `final`) and their noise floor ([`restart::noise_floor`]). Built once per fit and
/// shared by `auto`'s candidates.
pub(crate) struct FitData {
    /// All the data, normalised.
    pub(crate) data: DataSet,
    /// The candidate subset ([`subset_indices`]).
    pub(crate) sub: DataSet,
    /// Noise floor of `data`.
    pub(crate) floor: Option<f64>,
    /// The seed of the subset and of the comparison set.
    pub(crate) seed: u64,
    /// The comparison set ([`FitData::compare`]), built on first use.
    pub(crate) compare: OnceLock<Option<CompareSet>>,
}

/// A seeded random [`COMPARE_MAX`] of the data ([`sample_indices`]) with its k-d tree.
pub(crate) struct CompareSet {
    /// Indices into the data, sorted.
    pub(crate) idx: Vec<usize>,
    /// The data at `idx`.
    pub(crate) points: DataSet,
}

/// Most data the nested start's `final` runs on before it is compared with the blend's own fit
/// (`nested_replaces`): the score of 20 000 data is known to about 0.5 % (the RMS of m
/// Gaussian residuals has a relative standard error of 1/√(2m)), far closer than the fits that
/// are compared differ, and `final` on all of a large scan is the fit's costliest stage. The
/// kept fit then runs `final` on all the data.
pub const COMPARE_MAX: usize = 20_000;

/// A fit that the time limit ended, or that reaches its report after the limit, computes the
/// report's figures on a seeded sample of this many data when it has more
/// (`Fitter::finish`): the report's closest points are the costliest of them (about 10 µs of
/// CPU per point, measured on 500 000: 50 s for 5 million points), and the RMS of 20 000
/// residuals is known to about 0.5 % ([`COMPARE_MAX`]).
pub const REPORT_SAMPLE: usize = 20_000;

impl FitData {
    /// The fit data of `cloud` in the frame of `norm`. The k-d tree of all the data and their
    /// noise floor are skipped when the time limit of `opts` has passed since `start` and the
    /// report will take a sample ([`REPORT_SAMPLE`]): a fit that cannot run skips their cost
    /// (a second for 2 million points).
    pub(crate) fn new(
        cloud: &PointCloud,
        norm: Normalization,
        opts: &FitOptions,
        start: Instant,
    ) -> Self {
        let seed = opts.seed;
        opts.progress
            .say(|| "preparing the data (subset, k-d tree, noise floor)".into());
        let data: Vec<Vec3> = cloud.points().iter().map(|p| norm.forward(p)).collect();
        let sub = subset_indices(data.len(), seed)
            .into_iter()
            .map(|i| data[i])
            .collect();
        let (data, floor) = if opts.time_up(start) && data.len() > REPORT_SAMPLE {
            (DataSet::new(data), None)
        } else {
            let index = Arc::new(PointIndex::new(&data));
            let data = DataSet::with_index(data, index);
            let floor = noise_floor_of(&data, seed);
            (data, floor)
        };
        Self {
            data,
            sub: DataSet::new(sub),
            floor,
            seed,
            compare: OnceLock::new(),
        }
    }

    /// Where the nested start is compared with the blend's own fit: a seeded [`COMPARE_MAX`] of
    /// the data when there are more, `None` for all the data (built on first use: only `se+se`
    /// asks).
    pub(crate) fn compare(&self) -> Option<&CompareSet> {
        self.compare
            .get_or_init(|| {
                let n = self.data.len();
                (n > COMPARE_MAX).then(|| {
                    let idx = sample_indices(n, COMPARE_MAX, self.seed.wrapping_add(1));
                    let points: Vec<Vec3> = idx.iter().map(|&i| self.data[i]).collect();
                    let index = Arc::new(PointIndex::new(&points));
                    let points = DataSet::with_index(points, index);
                    CompareSet { idx, points }
                })
            })
            .as_ref()
    }
}

/// Most data the noise floor is measured on ([`noise_floor_of`]).
pub const FLOOR_SAMPLE: usize = 2000;

/// The noise floor of `data` ([`restart::noise_floor`]) at a fixed density: on all the data up
/// to [`FLOOR_SAMPLE`], otherwise on a seeded random FLOOR_SAMPLE of them.
///
/// Why: the floor fits a plane to a datum's [`restart::FLOOR_K`] nearest neighbours, and on a
/// dense scan that neighbourhood spans less than the noise, so the floor reads low (measured
/// floor / σ on the gallery's shapes at 2 000, 20 000 and 100 000 points: one-view box 0.83,
/// 0.65, 0.42; full-surface sphere 1.10, 0.84, 0.78). A correct fit of a dense scan then read as
/// poor and was fitted again in vain: the 100k bench bullet's `se+se` spent 27 of its 38 s in
/// a plain-spring rerun that was not kept (docs/decisions.md, "The noise floor of dense scans").
/// Scans of up to FLOOR_SAMPLE data are measured as before, bit for bit.
pub(crate) fn noise_floor_of(data: &DataSet, seed: u64) -> Option<f64> {
    if data.len() <= FLOOR_SAMPLE {
        return restart::noise_floor(data, &data.index());
    }
    let sample: Vec<Vec3> = sample_indices(data.len(), FLOOR_SAMPLE, seed.wrapping_add(3))
        .into_iter()
        .map(|i| data[i])
        .collect();
    restart::noise_floor(&sample, &PointIndex::new(&sample))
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
pub(crate) fn sample_indices(n: usize, k: usize, seed: u64) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..n).collect();
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    idx.shuffle(&mut r);
    idx.truncate(k);
    idx.sort_unstable();
    idx
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A plane z = 0 over [−1, 1]² with Gaussian noise σ in z, n points.
    fn noisy_plane(n: usize, sigma: f64, seed: u64) -> DataSet {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        DataSet::new(
            (0..n)
                .map(|_| {
                    let (x, y) = (r.random_range(-1.0..1.0), r.random_range(-1.0..1.0));
                    Vec3::new(x, y, sigma * crate::synth::gauss(&mut r))
                })
                .collect(),
        )
    }

    /// The noise floor is measured at a fixed density: on 100 000 points of a noisy plane it
    /// reads as on 2 000 points of it (within 15 %), while the floor of all 100 000 reads low
    /// (below 0.7 of it: their neighbourhoods span about the noise); up to [`FLOOR_SAMPLE`]
    /// points it is the floor of all of them, bit for bit.
    #[test]
    fn the_noise_floor_does_not_depend_on_the_density() {
        let sigma = 0.01;
        let sparse = noisy_plane(FLOOR_SAMPLE, sigma, 1);
        let at_2k = noise_floor_of(&sparse, 0).unwrap();
        let all_2k = restart::noise_floor(&sparse, &sparse.index()).unwrap();
        assert_eq!(at_2k.to_bits(), all_2k.to_bits());
        let dense = noisy_plane(100_000, sigma, 2);
        let sampled = noise_floor_of(&dense, 0).unwrap();
        let all = restart::noise_floor(&dense, &dense.index()).unwrap();
        assert!((sampled / at_2k - 1.0).abs() < 0.15, "{sampled} vs {at_2k}");
        assert!(all < 0.7 * at_2k, "{all} vs {at_2k}");
    }

    /// A plane of 300 distinct points with three distinct points (40 copies each) above it: the
    /// support-plane rule marks exactly the plane, but what would remain (three distinct points)
    /// could not be fitted, so nothing is set aside, and the cloud is fitted (before: the plane
    /// was set aside and three points "fitted").
    #[test]
    fn a_support_plane_is_kept_when_what_remains_could_not_be_fitted() {
        let mut pts: Vec<Vec3> = (0..300)
            .map(|i| {
                Vec3::new(
                    (i % 20) as f64 * 0.2 - 2.0,
                    (i / 20) as f64 * 0.27 - 2.0,
                    0.0,
                )
            })
            .collect();
        for top in [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.2, 0.1, 0.8),
            Vec3::new(-0.1, 0.2, 0.6),
        ] {
            pts.extend(std::iter::repeat_n(top, 40));
        }
        let mask = clutter::support_plane(&pts, 0, || false)
            .unwrap()
            .expect("a support plane");
        assert!(mask[..300].iter().all(|m| *m) && !mask[300..].iter().any(|m| *m));
        let mut kept = pts.clone();
        assert_eq!(set_aside(&mut kept, Some(mask)), 0);
        assert_eq!(kept, pts);
        let cloud = PointCloud::from_points_dropping_nonfinite(pts).0;
        let opts = FitOptions::DEFAULT.with_model(super::super::ModelKind::Se);
        let r = super::super::fit(&cloud, &opts).unwrap();
        assert_eq!(r.report.support_plane, 0);
        assert!(r.report.rms.is_finite());
    }
}
