//! Clutter that is not an outlier: the support plane an object stands on (a table seen by a
//! depth camera). Robust weights cannot reject it — a quarter of the cloud lying on one plane is
//! structure, not noise — so it is found and set aside before fitting (beyond the paper).
//!
//! A plane counts as a support plane when all of:
//! 1. RANSAC (seeded) finds it holding between [`MIN_FRACTION`] and [`MAX_FRACTION`] of the
//!    points within τ = [`TOL`] × bounding-box diagonal;
//! 2. the remaining points (the object) lie on one side of it (at least 95 % above −τ);
//! 3. it reaches beyond the object: at least half of its points lie outside the object's
//!    footprint (the disc around the object's projection onto the plane, radius 1.1 × its
//!    largest distance). A face of a box or the flat of a plate lies inside its own object's
//!    footprint, so it is kept;
//! 4. its points are planar ([`is_thin`]): their RMS distance from their least-squares plane is
//!    at most [`THIN`] times their RMS spread along the narrower in-plane axis. The slab of
//!    half-width τ can hold a whole compact object when τ is large, as it is on a wide scene
//!    (measured: of two unit spheres 200 apart, τ = 1.0 held one whole sphere, which was set
//!    aside as a "plane").

use crate::math::Vec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Inlier distance, as a fraction of the bounding-box diagonal.
pub const TOL: f64 = 0.005;
/// A support plane holds at least this fraction of the points.
pub const MIN_FRACTION: f64 = 0.08;
/// … and at most this fraction (the object must remain).
pub const MAX_FRACTION: f64 = 0.8;
/// RANSAC hypotheses.
pub const TRIES: usize = 300;
/// A support plane's points are at most this thick relative to their width ([`is_thin`]): 0.2.
/// A compact object held whole by the slab is about as thick as it is wide (a ball: 1); a plane
/// is as thick as its noise, at most τ/√3 even for points that fill the slab, while it reaches
/// beyond the object's footprint, many τ wide (the table of the fit's robustness test, 3.6
/// wide with noise of RMS 0.005: about 0.005/(3.6/√12) ≈ 0.005). The factor 5 from a ball leaves
/// room for flattened objects lying in the slab.
pub const THIN: f64 = 0.2;

/// A search that a time limit ended before it finished (its partial answer is not used).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stopped;

/// The mask of support-plane points (`true` = clutter), or `None` when there is no such plane.
/// `stop` is asked before each RANSAC hypothesis (each costs one pass over the points); the
/// search ends with [`Stopped`] when it says so.
pub fn support_plane(
    points: &[Vec3],
    seed: u64,
    stop: impl Fn() -> bool,
) -> Result<Option<Vec<bool>>, Stopped> {
    let n = points.len();
    if n < 30 {
        return Ok(None);
    }
    let diag = crate::cloud::bbox_diagonal(points);
    let tol = TOL * diag;
    let mut r = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_7ab1e);
    let mut best: Option<(usize, Vec<bool>)> = None;
    for _ in 0..TRIES {
        if stop() {
            return Err(Stopped);
        }
        let [a, b, c] = [0; 3].map(|_| points[r.random_range(0..n)]);
        let normal = (b - a).cross(&(c - a));
        if normal.norm() < 1e-12 * diag * diag {
            continue;
        }
        let nrm = normal.normalize();
        let off = nrm.dot(&a);
        // In parallel: a count is exact in any order, and on millions of points the 300
        // passes are the step's cost.
        let count = points
            .par_iter()
            .filter(|p| (nrm.dot(p) - off).abs() <= tol)
            .count();
        let frac = count as f64 / n as f64;
        let better = best.as_ref().is_none_or(|(k, _)| count > *k);
        if better && (MIN_FRACTION..=MAX_FRACTION).contains(&frac) {
            let (nrm, off) = refine(points, nrm, off, tol);
            if let Some(mask) = supports(points, nrm, off, tol) {
                best = Some((count, mask));
            }
        }
    }
    Ok(best.map(|(_, m)| m))
}

/// Least-squares plane through the inliers of `nrm·x = off` (twice): three noisy samples tilt
/// the hypothesis, and a tilted plane misses its far points.
fn refine(points: &[Vec3], mut nrm: Vec3, mut off: f64, tol: f64) -> (Vec3, f64) {
    for _ in 0..2 {
        let inl: Vec<Vec3> = points
            .iter()
            .filter(|p| (nrm.dot(p) - off).abs() <= tol)
            .copied()
            .collect();
        if inl.len() < 3 {
            break;
        }
        let (axes, _) = super::init::principal_axes(&inl);
        let c = inl.iter().fold(Vec3::zeros(), |s, p| s + p) / inl.len() as f64;
        nrm = axes.column(2).into_owned();
        off = nrm.dot(&c);
    }
    (nrm, off)
}

/// Criteria 2 and 3 for the plane `nrm·x = off`: the mask of its points if it is a support plane.
fn supports(points: &[Vec3], mut nrm: Vec3, mut off: f64, tol: f64) -> Option<Vec<bool>> {
    let on: Vec<bool> = points
        .iter()
        .map(|p| (nrm.dot(p) - off).abs() <= tol)
        .collect();
    let rest: Vec<&Vec3> = points
        .iter()
        .zip(&on)
        .filter(|(_, o)| !**o)
        .map(|(p, _)| p)
        .collect();
    if rest.is_empty() {
        return None;
    }
    // Orient the normal toward the object; the object must lie on that side.
    let above = rest.iter().filter(|p| nrm.dot(p) - off > 0.0).count();
    if above * 2 < rest.len() {
        (nrm, off) = (-nrm, -off);
    }
    let one_side = rest.iter().filter(|p| nrm.dot(p) - off > -tol).count();
    if (one_side as f64) < 0.95 * rest.len() as f64 {
        return None;
    }
    let flat = |p: &Vec3| p - nrm * (nrm.dot(p) - off);
    let centre = rest.iter().fold(Vec3::zeros(), |s, p| s + flat(p)) / rest.len() as f64;
    let reach = rest
        .iter()
        .map(|p| (flat(p) - centre).norm())
        .fold(0.0, f64::max)
        * 1.1;
    let plane: Vec<&Vec3> = points
        .iter()
        .zip(&on)
        .filter(|(_, o)| **o)
        .map(|(p, _)| p)
        .collect();
    let outside = plane
        .iter()
        .filter(|p| (flat(p) - centre).norm() > reach)
        .count();
    (outside * 2 >= plane.len() && is_thin(&plane)).then_some(on)
}

/// Criterion 4: whether `points` are planar: the RMS spread along their axis of least variance
/// (their RMS distance from their least-squares plane) is at most [`THIN`] times the RMS spread
/// along their middle axis (the narrower of the plane's two directions).
fn is_thin(points: &[&Vec3]) -> bool {
    let pts: Vec<Vec3> = points.iter().map(|p| **p).collect();
    let (_, sd) = super::init::principal_axes(&pts);
    sd[2] <= THIN * sd[1]
}

/// Points per block of [`sparse_points`]'s neighbour searches between two questions to its
/// `stop` (a few milliseconds of work).
pub const SPARSE_BLOCK: usize = 4096;

/// Neighbours in the sparse-point test.
pub const SPARSE_K: usize = 8;
/// A point is sparse when its mean distance to its [`SPARSE_K`] nearest neighbours exceeds this
/// many times the median of that distance over the cloud.
pub const SPARSE_FACTOR: f64 = 3.0;

/// The mask of isolated points (`true` = outlier): statistical outlier removal (Rusu et al.
/// 2008, PCL's `StatisticalOutlierRemoval`, with the median for the mean so that the outliers do
/// not set their own threshold). A surface sampled with spacing h has mean k-NN distance ≈ h
/// everywhere; a point floating in space (a flying pixel, a speck of dust, a stray return) is
/// many spacings from any other. Measured: with 20 % of the cloud uniform in the bounding
/// volume, the Cauchy weights alone let the stray points stretch a cylinder's rough fit to
/// 5× its length and the fit ended at 11× the clean fit's error.
///
/// `stop` is asked before each block of [`SPARSE_BLOCK`] points (searched in parallel); the
/// search ends with [`Stopped`] when it says so. The result is that of one pass: each point's
/// spread is its own.
pub fn sparse_points(points: &[Vec3], stop: impl Fn() -> bool) -> Result<Vec<bool>, Stopped> {
    let n = points.len();
    if n <= 2 * SPARSE_K {
        return Ok(vec![false; n]);
    }
    let index = crate::query::nearest::PointIndex::new(points);
    let spread = |p: &Vec3| {
        let nn = index.k_nearest(p, SPARSE_K + 1); // the point itself comes first
        nn.iter().skip(1).map(|(_, d2)| d2.sqrt()).sum::<f64>() / SPARSE_K as f64
    };
    let mut spread_of: Vec<f64> = Vec::with_capacity(n);
    for block in points.chunks(SPARSE_BLOCK) {
        if stop() {
            return Err(Stopped);
        }
        spread_of.par_extend(block.par_iter().map(spread));
    }
    let spread = spread_of;
    let limit = SPARSE_FACTOR * crate::math::stats::median(&spread);
    Ok(spread.iter().map(|&s| s > limit).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sphere_pts(n: usize, r: &mut ChaCha8Rng) -> Vec<Vec3> {
        (0..n)
            .map(|_| {
                let v = Vec3::new(
                    r.random_range(-1.0..1.0),
                    r.random_range(-1.0..1.0),
                    r.random_range(-1.0..1.0),
                );
                v.normalize() * 0.5 + Vec3::new(0.0, 0.0, 0.5)
            })
            .collect()
    }

    #[test]
    fn a_table_under_a_ball_is_found_and_a_box_face_is_not() {
        let mut r = ChaCha8Rng::seed_from_u64(1);
        let mut pts = sphere_pts(1000, &mut r);
        let table: Vec<Vec3> = (0..400)
            .map(|_| Vec3::new(r.random_range(-2.0..2.0), r.random_range(-2.0..2.0), 0.0))
            .collect();
        pts.extend_from_slice(&table);
        let mask = support_plane(&pts, 0, || false)
            .unwrap()
            .expect("table found");
        let on_table = mask[1000..].iter().filter(|m| **m).count();
        assert!(on_table > 380, "{on_table} of 400 table points");
        assert!(
            mask[..1000].iter().filter(|m| **m).count() < 30,
            "ball points kept"
        );
        // A box: six faces; each face lies inside the box's footprint.
        let mut boxp = Vec::new();
        for _ in 0..3000 {
            let mut p = Vec3::new(
                r.random_range(-1.0..1.0),
                r.random_range(-0.6..0.6),
                r.random_range(-0.4..0.4),
            );
            match r.random_range(0..3) {
                0 => p.x = if r.random() { 1.0 } else { -1.0 },
                1 => p.y = if r.random() { 0.6 } else { -0.6 },
                _ => p.z = if r.random() { 0.4 } else { -0.4 },
            }
            boxp.push(p);
        }
        assert!(
            support_plane(&boxp, 0, || false).unwrap().is_none(),
            "a box face is not clutter"
        );
        assert!(
            support_plane(&sphere_pts(1000, &mut r), 0, || false)
                .unwrap()
                .is_none(),
            "a ball alone has no plane"
        );
    }

    /// Two unit spheres 200 apart: the inlier slab (τ = 0.005 × 202 ≈ 1.0) holds one whole
    /// sphere, which is on one side of the plane through it and beyond the other's footprint
    /// (criteria 1–3); it is not planar (criterion 4). Before: one sphere was set aside.
    #[test]
    fn of_two_spheres_far_apart_neither_is_a_plane() {
        let mut r = ChaCha8Rng::seed_from_u64(3);
        let mut pts = sphere_pts(1000, &mut r);
        let far: Vec<Vec3> = sphere_pts(1000, &mut r)
            .into_iter()
            .map(|p| p + Vec3::new(100.0, 0.0, 0.0))
            .collect();
        pts.extend(far);
        let pts: Vec<Vec3> = pts.iter().map(|p| p * 2.0).collect(); // radius 1, 200 apart
        let tol = TOL * crate::fit::bbox_diagonal(&pts);
        assert!(tol > 1.0, "the slab holds a whole sphere: τ = {tol}");
        assert!(support_plane(&pts, 0, || false).unwrap().is_none());
        // The whole sphere passes criteria 2 and 3 through its centre's plane; only 4 refuses it.
        let (nrm, off) = (Vec3::x(), 0.0);
        let on: Vec<bool> = pts
            .iter()
            .map(|p| (nrm.dot(p) - off).abs() <= tol)
            .collect();
        assert!(on[..1000].iter().all(|o| *o) && !on[1000..].iter().any(|o| *o));
        let ball: Vec<&Vec3> = pts[..1000].iter().collect();
        assert!(!is_thin(&ball));
    }

    #[test]
    fn stray_points_are_sparse_and_surface_points_are_not() {
        // A sphere sampled on a Fibonacci lattice plus points scattered through its bounding box.
        let n = 1500;
        let mut pts: Vec<Vec3> = (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let phi = i as f64 * 2.399_963;
                Vec3::new(r * phi.cos(), r * phi.sin(), z)
            })
            .collect();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let strays: Vec<Vec3> = (0..150)
            .map(|_| {
                Vec3::new(
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                )
            })
            .filter(|p: &Vec3| (p.norm() - 1.0).abs() > 0.3)
            .collect();
        pts.extend(&strays);
        let mask = sparse_points(&pts, || false).unwrap();
        assert!(
            mask[..n].iter().all(|s| !s),
            "a surface point was called sparse"
        );
        let caught = mask[n..].iter().filter(|s| **s).count();
        assert!(
            caught * 10 >= strays.len() * 9,
            "{caught} of {} strays caught",
            strays.len()
        );
        assert!(
            sparse_points(&pts[..10], || false)
                .unwrap()
                .iter()
                .all(|s| !s),
            "tiny clouds are left alone"
        );
    }
}
