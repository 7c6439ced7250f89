//! Fitting: recovery on synthetic scans made with the sampler (not the fitter's code path),
//! Jacobian-driven properties, real data, bad input, determinism.

mod real;
mod recovery;
mod robustness;
mod select;
mod support;

pub(crate) use robustness::sphere_among_outliers;

use blendfit::cloud::PointCloud;
use blendfit::model::Model;
use blendfit::synth;

/// A scan of `model`: full surface, or one view; Gaussian noise σ = `noise_frac` × model size.
pub(crate) fn scan(
    model: &Model,
    n: usize,
    view: Option<[f64; 3]>,
    noise_frac: f64,
    seed: u64,
) -> PointCloud {
    let sigma = noise_frac * model.size();
    let s = match view {
        Some(v) => synth::sample_view(model, n, v, sigma, seed).unwrap(),
        None => synth::sample_surface(model, n, sigma, seed).unwrap(),
    };
    PointCloud::from_points_dropping_nonfinite(s.into_iter().map(|s| s.point).collect()).0
}

/// Symmetric mean nearest-neighbour (Chamfer) distance between two point sets (the measure of
/// `../shared/tools/score_mesh.py`, which the team's evaluation uses).
pub(crate) fn chamfer(a: &[nalgebra::Vector3<f64>], b: &[nalgebra::Vector3<f64>]) -> f64 {
    let one = |x: &[nalgebra::Vector3<f64>], y: &[nalgebra::Vector3<f64>]| {
        let idx = blendfit::query::nearest::PointIndex::new(y);
        x.iter()
            .map(|p| idx.nearest(p).unwrap().1.sqrt())
            .sum::<f64>()
            / x.len() as f64
    };
    0.5 * (one(a, b) + one(b, a))
}

/// Symmetric RMS point-to-surface distance between two models' surfaces (no sampling floor):
/// 3000 area-uniform samples of each, measured to the other's exact surface by closest point.
pub(crate) fn surface_chamfer(a: &Model, b: &Model) -> f64 {
    let pa: Vec<_> = synth::sample_surface(a, 3000, 0.0, 21)
        .unwrap()
        .into_iter()
        .map(|s| s.point)
        .collect();
    let pb: Vec<_> = synth::sample_surface(b, 3000, 0.0, 22)
        .unwrap()
        .into_iter()
        .map(|s| s.point)
        .collect();
    0.5 * (blendfit::fit::surface_rms(b, &pa) + blendfit::fit::surface_rms(a, &pb))
}
