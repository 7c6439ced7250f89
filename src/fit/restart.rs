//! Restarts when the best start is poor (beyond the paper).
//!
//! The candidate starts (principal axes, [`super::init::candidate_frames`]) are built from the
//! data's second moments. On a one-view scan those describe the visible cap, not the object: the
//! object's axes may be tilted out of the image plane by any angle, and every start can settle
//! in a wrong basin (measured: one-view scans of tapered and bent shapes from random poses ended
//! at 3–5 σ in 5 of 24 cases, while the same fits started from the true model reach 1 σ).
//!
//! Whether a fit is poor is read off the data themselves: their noise floor ([`noise_floor`]) is
//! what a correct model leaves. When the best start's score is above [`RETRY`] times that
//! floor ([`retry_floors`]: [`POOR`] times it on scans denser than the thresholds were measured
//! on), the best model is restarted with its frame turned about each of its axes by ±[`TILT`]
//! and by twice that ([`tilted`]), through the same stages, and the best of all is kept. Fits at the
//! noise floor cost nothing more.

use crate::math::Vec3;
use crate::model::Model;
use crate::query::nearest::PointIndex;
use nalgebra::UnitQuaternion;
use rayon::prelude::*;

/// Neighbours of a datum in its local plane fit.
pub const FLOOR_K: usize = 12;

/// At most this many data are probed for the noise floor (evenly spread over the cloud).
pub const FLOOR_PROBES: usize = 1000;

/// A fit is poor when its robust RMS exceeds this many noise floors: a correct fit leaves about
/// one (the floor measures the scatter normal to the surface, which is what the RMS measures).
pub const POOR: f64 = 1.5;

/// A fit is fitted again (restarted from turned frames, rerun with plain springs) when its
/// [`score`] exceeds this many noise floors ([`worth_retrying`]): stricter than [`POOR`], which
/// judges whether a fit explains its data. A retry is kept only when it fits the data better
/// (a retried correct fit mostly costs time). The noise floor of one view is 0.83–0.99 σ
/// (measured on one-view scans of the gallery's ten shapes, 6 views each; 0.85–1.47 σ seen all
/// round, where curvature adds to it), so a correct one-view fit leaves about 1.0–1.2 floors,
/// and a fit at 1.25–1.5 floors is 1.1–1.5 σ off: a wrong basin as often as noise. Measured
/// on one-view `se+se` fits of the light bulb, 12 views: within 1.2 σ in 9 → 11 of 12 (with
/// [`POOR`] as the trigger, views 1 and 4 ended at 1.45 and 1.26 σ without a retry).
pub const RETRY: f64 = 1.25;

/// A restart replaces the best start only when its score is below this fraction of the best's:
/// on the subset, scores within a few per cent are a tie, and a tie goes to the start (measured:
/// on a full cylinder scan whose subset fits all missed the flat ends, a restart won by 0.1 %
/// and its final fit ended at 11 σ where the start's reaches 1 σ).
pub const GAIN: f64 = 0.9;

/// The angle of the restarts' turns (radians): half of a right angle. Each axis is turned by
/// ±TILT (an axis tilted out of the image plane) and by 2·TILT (two axes swapped; measured: a
/// one-view bent rod fitted with its long axis on the wrong model axis, 4 σ, is recovered only
/// by the quarter turn).
pub const TILT: f64 = std::f64::consts::FRAC_PI_4;

/// The data's noise floor: the median, over up to [`FLOOR_PROBES`] data, of the RMS distance of
/// a datum's [`FLOOR_K`] nearest neighbours from their least-squares plane (√ of the least
/// eigenvalue of their covariance). On a smooth surface sampled densely this is the noise normal
/// to the surface (curvature adds `κ h²/8` for spacing h); `None` for fewer than FLOOR_K + 1 data.
pub fn noise_floor(data: &[Vec3], index: &PointIndex) -> Option<f64> {
    if data.len() <= FLOOR_K {
        return None;
    }
    let stride = data.len().div_ceil(FLOOR_PROBES);
    let spread: Vec<f64> = data
        .par_iter()
        .step_by(stride)
        .map(|p| {
            let nn = index.k_nearest(p, FLOOR_K + 1);
            let pts: Vec<Vec3> = nn.iter().map(|&(i, _)| data[i]).collect();
            let least = super::init::covariance(&pts).symmetric_eigenvalues().min();
            least.max(0.0).sqrt()
        })
        .collect();
    let m = crate::math::stats::median(&spread);
    (m.is_finite() && m > 0.0).then_some(m)
}

/// A datum farther from the model than this many noise floors costs the same in [`score`] as
/// one this far: it is left unexplained, whether it is an outlier or data the model misses.
pub const CAP: f64 = 3.0;

/// How well a model explains data at distances `d`, on the data's own scale: the root mean of
/// `min(d², (CAP·floor)²)`. Unlike the fit's robust RMS, whose Cauchy scale follows the fit's
/// own median residual, it does not reward a model for leaving part of the data unexplained
/// (measured: a one-view bullet whose blend missed a quarter of its data had a robust RMS of
/// 0.9 σ and an RMS of 3.8 σ, and won the start comparison). Outliers cost every candidate
/// the same.
pub fn score(d: &[f64], floor: f64) -> f64 {
    let cap = (CAP * floor).powi(2);
    let n = d.len().max(1) as f64;
    (d.iter().map(|x| (x * x).min(cap)).sum::<f64>() / n).sqrt()
}

/// A datum farther than this many noise floors from the model is unexplained: Gaussian noise
/// puts a residual there with odds below 1e-6 (the floor underestimates σ by ≈ 13 %).
pub const UNEXPLAINED_AT: f64 = 6.0;

/// A fit also counts as poor when more than this fraction of the data are unexplained
/// ([`UNEXPLAINED_AT`]): a model that misses a part of the object leaves that part there,
/// however small it is (measured: a one-view bullet fit missing a spike, 1.5 % of its data at
/// 30–40 σ, had a score of 1.16 floors, as correct fits have, 1.0–1.3).
pub const UNEXPLAINED: f64 = 0.01;

/// Whether a fit whose data lie at distances `d` is poor against the noise floor: its
/// [`score`] is above [`POOR`] floors, or more than [`UNEXPLAINED`] of the data are unexplained
/// (always false without a floor).
pub fn is_poor(d: &[f64], floor: Option<f64>) -> bool {
    worth_retrying(d, floor, POOR)
}

/// Most data of a scan whose fits are retried from [`RETRY`] floors; beyond, from [`POOR`].
pub const RETRY_MAX_POINTS: usize = 2000;

/// The floors above which a fit of `n` data is worth retrying: [`RETRY`] up to
/// [`RETRY_MAX_POINTS`] data, [`POOR`] beyond. Measured when the floor was taken on all the
/// data, where it read low on dense scans (floor / σ on the gallery's shapes at 2 000, 20 000
/// and 100 000 points: one-view box 0.83, 0.65, 0.42; full-surface sphere 1.10, 0.84, 0.78):
/// with [`RETRY`] for every size the 100k bench's correct fit (1.0 σ) was retried in vain, 8.8
/// → 14.5 s. The floor is now measured at 2000 points whatever the density
/// (`prepare::noise_floor_of`); the rule is kept, not re-measured with it.
pub fn retry_floors(n: usize) -> f64 {
    if n <= RETRY_MAX_POINTS {
        RETRY
    } else {
        POOR
    }
}

/// Whether a fit whose data lie at distances `d` is worth fitting again (the restarts from
/// turned frames, the plain-spring rerun): its [`score`] is above `floors` noise floors
/// ([`retry_floors`]), or more than [`UNEXPLAINED`] of the data are unexplained (always false
/// without a floor). [`is_poor`] is this at [`POOR`] floors.
pub fn worth_retrying(d: &[f64], floor: Option<f64>, floors: f64) -> bool {
    floor.is_some_and(|f| {
        let far = d.iter().filter(|&&x| x > UNEXPLAINED_AT * f).count();
        score(d, f) > floors * f || far as f64 > UNEXPLAINED * d.len() as f64
    })
}

/// The restarts of `best`: its pose turned by ±[`TILT`] and by 2·TILT about each of its own axes
/// (9 models).
pub fn tilted(best: &Model) -> Vec<Model> {
    let mut out = Vec::new();
    for axis in [Vec3::x_axis(), Vec3::y_axis(), Vec3::z_axis()] {
        for angle in [TILT, -TILT, 2.0 * TILT] {
            let mut m = best.clone();
            let turn = UnitQuaternion::from_axis_angle(&axis, angle);
            m.pose = crate::pose::Pose::new(m.pose.c(), m.pose.quaternion() * turn);
            out.push(m);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitive::{Primitive, Superellipsoid};
    use crate::synth;

    /// Closed form: a unit sphere with Gaussian noise σ (locally a plane: its curvature adds
    /// κh²/8 ≈ 1e-4 at 4000 samples) has a noise floor of about σ; the least-eigenvalue estimate
    /// of k = 12 points is biased low by about √((k−3)/k) = 0.87, so within 0.6–1.25 σ.
    #[test]
    fn the_noise_floor_of_a_noisy_sphere_is_its_noise() {
        let m = Model::single(Primitive::Superellipsoid(Superellipsoid::sphere(1.0)));
        for sigma in [0.005, 0.02] {
            let pts: Vec<Vec3> = synth::sample_surface(&m, 4000, sigma, 7)
                .unwrap()
                .into_iter()
                .map(|s| s.point)
                .collect();
            let idx = PointIndex::new(&pts);
            let f = noise_floor(&pts, &idx).unwrap();
            assert!(f > 0.6 * sigma && f < 1.25 * sigma, "σ {sigma}: floor {f}");
        }
    }

    #[test]
    fn restarts_turn_the_frame_and_keep_the_rest() {
        let mut m = Model::single(Primitive::Superellipsoid(Superellipsoid::sphere(1.0)));
        m.pose = crate::pose::Pose::new(Vec3::new(1.0, 2.0, 3.0), UnitQuaternion::identity());
        let t = tilted(&m);
        assert_eq!(t.len(), 9);
        for (k, r) in t.iter().enumerate() {
            assert_eq!(r.pose.c(), m.pose.c());
            assert_eq!(r.shape, m.shape);
            let angle = r.pose.quaternion().angle_to(&m.pose.quaternion());
            let want = if k % 3 == 2 { 2.0 * TILT } else { TILT };
            assert!((angle - want).abs() < 1e-12, "{angle}");
        }
        let at = |x: f64| vec![x; 100];
        assert!(!is_poor(&at(1.6), None));
        assert!(is_poor(&at(1.6), Some(1.0)) && !is_poor(&at(1.4), Some(1.0)));
        // Between RETRY and POOR floors a fit of a 2k scan is retried but explains its data; a
        // dense scan's is not retried.
        let (small, dense) = (retry_floors(2000), retry_floors(2001));
        assert!(worth_retrying(&at(1.3), Some(1.0), small) && !is_poor(&at(1.3), Some(1.0)));
        assert!(!worth_retrying(&at(1.3), Some(1.0), dense));
        assert!(!worth_retrying(&at(1.2), Some(1.0), small));
        assert!(!worth_retrying(&at(9.0), None, small));
        let mut few_far = at(1.0);
        few_far[..2].fill(10.0);
        assert!(is_poor(&few_far, Some(1.0)) && worth_retrying(&few_far, Some(1.0), small));
        few_far[1] = 1.0;
        assert!(!is_poor(&few_far, Some(1.0)));
    }

    #[test]
    fn the_score_caps_each_datum_at_cap_floors() {
        let d = [0.0, 1.0, 100.0];
        let want = ((1.0 + CAP * CAP) / 3.0).sqrt();
        assert!((score(&d, 1.0) - want).abs() < 1e-12);
        // Below the cap it is the plain RMS.
        assert!((score(&d[..2], 1.0) - 0.5f64.sqrt()).abs() < 1e-12);
    }
}
