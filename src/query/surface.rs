//! Distances from points to a model's surface (closest points, user units).

use crate::fit::correspond;
use crate::fit::Correspondence;
use crate::math::stats::rms;
use crate::math::Vec3;
use crate::mesh::{NodeGrid, SEARCH_RESOLUTION};
use crate::model::Model;

/// Closest-point distance of every point to the surface of `model` (user units), searched from
/// the nearest node of a [`SEARCH_RESOLUTION`]² mesh and refined from its seed ladders
/// ([`correspond::refine_with_ladder`]).
pub fn surface_distances(model: &Model, points: &[Vec3]) -> Vec<f64> {
    let grid =
        NodeGrid::new(SEARCH_RESOLUTION, SEARCH_RESOLUTION, model.genus).expect("valid grid");
    let mut m = Vec::new();
    correspond::correspond(
        model,
        grid,
        points,
        Correspondence::Surface,
        &mut m,
        true,
        None,
    );
    correspond::refine_with_ladder(model, grid, points, &mut m);
    m.iter().map(|m| m.map_or(f64::NAN, |m| m.dist)).collect()
}

/// RMS closest-point distance from `points` to the surface of `model` (user units).
pub fn surface_rms(model: &Model, points: &[Vec3]) -> f64 {
    rms(&surface_distances(model, points))
}
