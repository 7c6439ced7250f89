//! Distances from points to a model's surface (closest points, user units).

use super::closest::{closest_point, refine_with_ladder, Match};
use super::nearest::PointIndex;
use crate::math::stats::rms;
use crate::math::Vec3;
use crate::mesh::{NodeGrid, SEARCH_RESOLUTION};
use crate::model::Model;
use rayon::prelude::*;

/// Closest-point distance of every point to the surface of `model` (user units), searched from
/// the nearest node of a [`SEARCH_RESOLUTION`]² mesh and refined from its seed ladders
/// ([`refine_with_ladder`]).
pub fn surface_distances(model: &Model, points: &[Vec3]) -> Vec<f64> {
    let grid =
        NodeGrid::new(SEARCH_RESOLUTION, SEARCH_RESOLUTION, model.genus).expect("valid grid");
    let nodes = grid.node_positions(model);
    let index = PointIndex::new(&nodes);
    let mut m: Vec<Option<Match>> = points
        .par_iter()
        .map(|z| {
            let (id, _) = index.nearest(z).unwrap_or((0, 0.0));
            let uv = grid.node_uv(id);
            Some(closest_point(model, z, uv.u.theta, uv.v.theta))
        })
        .collect();
    refine_with_ladder(model, grid, points, &mut m);
    m.iter().map(|m| m.map_or(f64::NAN, |m| m.dist)).collect()
}

/// RMS closest-point distance from `points` to the surface of `model` (user units).
pub fn surface_rms(model: &Model, points: &[Vec3]) -> f64 {
    rms(&surface_distances(model, points))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::{correspond, Correspondence};

    /// The distances equal those of the fitter's own correspondence (a fresh surface-mode match
    /// from the nearest node) refined from the ladders, bit for bit, on a blend and a torus.
    #[test]
    fn surface_distances_equal_the_fitters_fresh_matches_refined() {
        for name in ["bullet", "torus"] {
            let model = crate::gallery::by_name(name).expect("gallery model");
            let points: Vec<Vec3> = crate::synth::sample_surface(&model, 400, 0.05, 3)
                .expect("sample")
                .into_iter()
                .map(|s| s.point)
                .collect();
            let grid = NodeGrid::new(SEARCH_RESOLUTION, SEARCH_RESOLUTION, model.genus)
                .expect("valid grid");
            let mut m = Vec::new();
            let mode = Correspondence::Surface;
            correspond::correspond(&model, grid, &points, mode, &mut m, true, None);
            correspond::refine_with_ladder(&model, grid, &points, &mut m);
            let want: Vec<f64> = m.iter().map(|m| m.map_or(f64::NAN, |m| m.dist)).collect();
            assert_eq!(surface_distances(&model, &points), want, "{name}");
        }
    }
}
