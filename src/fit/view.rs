//! What the data say about where the model is *not* (beyond the paper).
//!
//! The paper's data forces only pull the model toward the data. Where no datum is, the model is
//! free, and a fit can grow into empty space without cost: the visible cap of a squarish
//! superellipsoid fits the flank of an ellipsoid ten times its size about as well as the true
//! shape. Measured before these rules, with Chamfer distance to the full true surface (% of its
//! diagonal, `../shared/tools/score_mesh.py`) on the 18 YCB scans of `../shared/data/real`:
//! 0.4–91 %, above 25 % on 11 of them, full scans included (a blend's second component ballooned
//! where no data are); and one-view synthetic scans ran away to the `A_MAX` size bound.
//!
//! Two rules add weak node pulls (weight [`PULL_WEIGHT`], as the genus module's) toward the
//! nearest datum, each only where a correct model feels none, so neither biases a correct fit:
//!
//! * **Leash** ([`far_node_pulls`]): no node may lie farther than [`LEASH`] RMS radii of the data
//!   from every datum. A scan sees at least one side of the object, and the hidden side of a
//!   convex part lies within about two RMS radii of what was seen (a sphere seen from one side:
//!   its far pole is √2·R from the rim, and the cap's RMS radius is 0.75 R, so 1.9); the bound
//!   leaves room for parts seen end-on.
//! * **Free space** ([`unseen_front_pulls`]): a range sensor sees every surface that faces it
//!   unless something hides it. Model surface that faces the sensor, is not hidden by the model
//!   itself, and has no datum near it is surface the sensor would have seen and did not.
//!
//! Not for se+st models: their node pulls are the genus module's, with which its rules were
//! measured.
//!
//! The sensor's direction is not in the data files; it is read off the model ([`estimate`]): the
//! mean outward normal at the data's matches. On a closed surface sampled all round it is close
//! to 0 (∮ n dA = 0); on one view it points at the sensor, with length 2/3 for a sphere seen
//! orthographically (density ∝ cos θ: ∫cos²θ / ∫cos θ over a hemisphere). A scan counts as one
//! view when that length exceeds [`VIEW_MIN`]. Distances are measured in 3-D, so perspective
//! cameras need no model of their own.

use super::correspond::Match;
use super::solver::Attached;
use crate::math::Vec3;
use crate::mesh::NodeGrid;
use crate::query::nearest::PointIndex;

/// Least length of the mean outward normal at the data for a scan to count as one view: midway
/// between a closed surface sampled all round (≈ 0) and a sphere seen from one side (2/3).
pub const VIEW_MIN: f64 = 0.35;

/// A node faces the sensor when the angle between its normal and the view direction is below 60°
/// (cos > 0.5): farther round, the surface is seen at grazing angles and sparsely sampled even
/// where it exists.
pub const FRONT_COS: f64 = 0.5;

/// A front-facing node is unseen when its nearest datum is farther than this many data spacings
/// (median distance between a datum and its nearest neighbour) plus the unexplained-residual
/// threshold: a surface the sensor saw has a datum within about one spacing of every point.
pub const SPACING_K: f64 = 3.0;

/// Weight of a node's pull relative to a datum's spring (as the genus module's node pulls):
/// weak, so that wherever data are they dominate.
pub const PULL_WEIGHT: f64 = 0.1;

/// Farthest a node may lie from every datum, in RMS radii of the data about their centroid (the
/// fitting frame's unit, [`crate::fit::init::Normalization`]); see the module doc.
pub const LEASH: f64 = 3.0;

/// The pull of node `id` at `x` toward datum `z` at distance `d` = |z − x|, with weight `w`
/// (`None` when they coincide).
pub(crate) fn node_pull(
    grid: NodeGrid,
    id: usize,
    x: Vec3,
    z: Vec3,
    d: f64,
    w: f64,
) -> Option<Attached> {
    let uv = grid.node_uv(id);
    (d > 0.0).then(|| Attached {
        w,
        z,
        m: Match {
            u: uv.u.theta,
            v: uv.v.theta,
            dist: d,
            dir: (z - x) / d,
        },
    })
}

/// The model's node mesh at one instant: positions, outward normals, triangles, folding.
#[derive(Debug, Clone, Copy)]
pub struct NodeMesh<'a> {
    /// Node positions (index = node id).
    pub nodes: &'a [Vec3],
    /// Outward unit normals of the nodes.
    pub normals: &'a [Vec3],
    /// Triangles over the node ids.
    pub faces: &'a [[u32; 3]],
    /// The folding the ids refer to.
    pub grid: NodeGrid,
}

/// The sensor's direction as read off the model, with its confidence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Unit direction from the object toward the sensor.
    pub dir: Vec3,
    /// Length of the mean outward normal at the data, in [0, 1].
    pub strength: f64,
}

/// The view of a one-view scan: the mean of the outward node normals nearest to each datum's
/// match, if its length exceeds [`VIEW_MIN`]; `None` for scans seen all round (or no matches).
pub fn estimate(grid: NodeGrid, normals: &[Vec3], matches: &[Option<Match>]) -> Option<View> {
    let mean = mean_normal(grid, normals, matches)?;
    let strength = mean.norm();
    (strength > VIEW_MIN && strength.is_finite()).then(|| View {
        dir: mean / strength,
        strength,
    })
}

/// The mean of the outward node normals nearest to each datum's match (None without matches).
fn mean_normal(grid: NodeGrid, normals: &[Vec3], matches: &[Option<Match>]) -> Option<Vec3> {
    let (sum, n) = matches
        .iter()
        .flatten()
        .fold((Vec3::zeros(), 0usize), |(s, n), m| {
            (s + normals[grid.nearest_node(m.u, m.v)], n + 1)
        });
    (n > 0).then(|| sum / n as f64)
}

/// Length of the mean outward node normal at the data's matches (see [`estimate`]): about 0
/// for a scan seen all round, 2/3 for a sphere seen from one side; 0 without matches.
pub fn view_strength(grid: NodeGrid, normals: &[Vec3], matches: &[Option<Match>]) -> f64 {
    mean_normal(grid, normals, matches)
        .map(|m| m.norm())
        .filter(|s| s.is_finite())
        .unwrap_or(0.0)
}

/// Mean distance from the model's surface to the nearest datum, area-weighted: over the faces of
/// `mesh`, `Σ A_f d(c_f) / Σ A_f` with c_f the face's centroid. The other half of a Chamfer
/// distance between data and model: surface the data do not support (a brim, a fold, a second
/// component grown where no datum is) raises it, while the data-to-model distance cannot see it.
pub fn surface_to_data(mesh: &crate::mesh::TriMesh, index: &PointIndex) -> f64 {
    let (sum, area) = face_distance_sums(mesh, index, |_| true);
    if area > 0.0 {
        sum / area
    } else {
        0.0
    }
}

/// Over the faces `keep` keeps (by index): Σ area · distance from the face's centroid to the
/// nearest datum, and Σ area (faces of non-finite area or distance left out). Their ratio is
/// [`surface_to_data`].
pub fn face_distance_sums(
    mesh: &crate::mesh::TriMesh,
    index: &PointIndex,
    keep: impl Fn(usize) -> bool,
) -> (f64, f64) {
    let (mut sum, mut area) = (0.0, 0.0);
    for (_, f) in mesh.faces.iter().enumerate().filter(|(k, _)| keep(*k)) {
        let [a, b, c] = f.map(|k| mesh.vertices[k as usize]);
        let w = 0.5 * (b - a).cross(&(c - a)).norm();
        if let Some((_, d2)) = index.nearest(&((a + b + c) / 3.0)) {
            if w.is_finite() && d2.is_finite() {
                sum += w * d2.sqrt();
                area += w;
            }
        }
    }
    (sum, area)
}

/// Median distance from a datum to its nearest other datum (the upper median; 0 for fewer than
/// 2 data).
pub fn data_spacing(data: &[Vec3], index: &PointIndex) -> f64 {
    let d: Vec<f64> = data
        .iter()
        .filter_map(|p| index.k_nearest(p, 2).get(1).map(|&(_, d2)| d2.sqrt()))
        .collect();
    crate::math::stats::median(&d)
}

/// Whether the ray `origin + t·dir`, t > 0, crosses triangle (a, b, c) (Möller–Trumbore).
fn ray_hits(origin: &Vec3, dir: &Vec3, tri: [Vec3; 3]) -> bool {
    ray_distance(origin, dir, tri).is_some()
}

pub(crate) use crate::mesh::ray_distance;

/// Whether node `id` is hidden from the sensor by the model's own mesh: the ray from it toward
/// the sensor crosses a triangle that does not touch it.
fn hidden(id: usize, nodes: &[Vec3], faces: &[[u32; 3]], dir: &Vec3) -> bool {
    let x = nodes[id];
    faces
        .iter()
        .filter(|f| !f.contains(&(id as u32)))
        .any(|f| ray_hits(&x, dir, f.map(|i| nodes[i as usize])))
}

/// Pulls toward the nearest datum for every node that faces the sensor ([`FRONT_COS`]), is not
/// hidden by the model, and has no datum within `reach` (see [`SPACING_K`]).
pub fn unseen_front_pulls(
    view: &View,
    mesh: &NodeMesh,
    data: &[Vec3],
    index: &PointIndex,
    reach: f64,
) -> Vec<Attached> {
    let mut out = Vec::new();
    for (id, x) in mesh.nodes.iter().enumerate() {
        if mesh.normals[id].dot(&view.dir) <= FRONT_COS {
            continue;
        }
        let Some((k, d2)) = index.nearest(x) else {
            continue;
        };
        let d = d2.sqrt();
        if d <= reach || hidden(id, mesh.nodes, mesh.faces, &view.dir) {
            continue;
        }
        out.extend(node_pull(mesh.grid, id, *x, data[k], d, PULL_WEIGHT));
    }
    out
}

/// Pulls toward the nearest datum for every node farther than `leash` from all data.
pub fn far_node_pulls(
    nodes: &[Vec3],
    grid: NodeGrid,
    data: &[Vec3],
    index: &PointIndex,
    leash: f64,
) -> Vec<Attached> {
    let mut out = Vec::new();
    for (id, x) in nodes.iter().enumerate() {
        let Some((k, d2)) = index.nearest(x) else {
            continue;
        };
        let d = d2.sqrt();
        if d > leash {
            out.extend(node_pull(grid, id, *x, data[k], d, PULL_WEIGHT));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::correspond::{correspond, Match};
    use crate::fit::Correspondence;
    use crate::mesh::TriMesh;
    use crate::model::{Genus, Model};
    use crate::primitive::{Primitive, Superellipsoid};
    use crate::synth;

    /// Data covering the upper half of a unit sphere densely: the lower half's distance to the
    /// nearest datum is the chord to the equator at the same azimuth, `2 sin(φ/2)` at latitude
    /// −φ, whose area mean over the lower half is `2∫₀^{π/2} sin(φ/2) cos φ dφ = (4/3)(√2 − 1)`;
    /// with the upper half at ≈ 0 the mean is `(2/3)(√2 − 1)` = 0.2761. All round it is ≈ 0
    /// (below 0.01: the data spacing is about 0.02).
    #[test]
    fn surface_to_data_sees_the_surface_no_datum_supports() {
        let (m, _, _) = unit_sphere();
        let mesh = NodeGrid::new(65, 65, Genus::Zero).unwrap().to_trimesh(&m);
        let all = points(synth::sample_surface(&m, 40_000, 0.0, 1).unwrap());
        let upper: Vec<Vec3> = all.iter().copied().filter(|p| p.z >= 0.0).collect();
        let half = surface_to_data(&mesh, &PointIndex::new(&upper));
        let whole = surface_to_data(&mesh, &PointIndex::new(&all));
        assert!((half - 0.2761).abs() < 0.01, "half sphere: {half}");
        assert!(whole < 0.01, "whole sphere: {whole}");
    }

    fn unit_sphere() -> (Model, NodeGrid, TriMesh) {
        let m = Model::single(Primitive::Superellipsoid(Superellipsoid::sphere(1.0)));
        let g = NodeGrid::new(17, 17, Genus::Zero).unwrap();
        let t = g.to_trimesh(&m);
        (m, g, t)
    }

    fn points(s: Vec<synth::Sample>) -> Vec<Vec3> {
        s.into_iter().map(|s| s.point).collect()
    }

    fn matches(m: &Model, g: NodeGrid, data: &[Vec3]) -> Vec<Option<Match>> {
        let mut out = Vec::new();
        correspond(m, g, data, Correspondence::Surface, &mut out, true, None);
        out
    }

    fn mesh(t: &TriMesh, g: NodeGrid) -> NodeMesh<'_> {
        NodeMesh {
            nodes: &t.vertices,
            normals: &t.normals,
            faces: &t.faces,
            grid: g,
        }
    }

    #[test]
    fn a_ray_hits_a_triangle_in_front_only() {
        let tri = [
            Vec3::new(-1.0, -1.0, 1.0),
            Vec3::new(2.0, -1.0, 1.0),
            Vec3::new(-1.0, 2.0, 1.0),
        ];
        let up = Vec3::z();
        assert!(ray_hits(&Vec3::zeros(), &up, tri));
        assert!(!ray_hits(&Vec3::zeros(), &-up, tri));
        assert!(!ray_hits(&Vec3::new(3.0, 3.0, 0.0), &up, tri));
        assert!(!ray_hits(&Vec3::new(0.0, 0.0, 2.0), &up, tri));
    }

    /// Closed form: a sphere sampled all round has a mean normal near 0 (no view); seen from one
    /// side, the mean normal points at the sensor with length 2/3 (orthographic sampling).
    #[test]
    fn the_view_of_a_one_sided_scan_points_at_the_sensor() {
        let (m, g, t) = unit_sphere();
        let all = points(synth::sample_surface(&m, 2000, 0.0, 1).unwrap());
        assert!(estimate(g, &t.normals, &matches(&m, g, &all)).is_none());
        let toward = Vec3::new(1.0, 2.0, -0.5).normalize();
        let one = points(synth::sample_view(&m, 2000, toward.into(), 0.0, 2).unwrap());
        let v = estimate(g, &t.normals, &matches(&m, g, &one)).expect("one view");
        assert!(v.dir.dot(&toward) > 0.99, "dir {:?}", v.dir);
        assert!((v.strength - 2.0 / 3.0).abs() < 0.05, "{}", v.strength);
    }

    /// Seen from +z, the back of a sphere is hidden by its front and its front is not.
    #[test]
    fn the_back_of_a_sphere_is_hidden_from_its_front() {
        let (_, g, t) = unit_sphere();
        let up = Vec3::z();
        let (mut front, mut back) = (0, 0);
        for id in 0..g.n_nodes() {
            let h = hidden(id, &t.vertices, &t.faces, &up);
            let z = t.vertices[id].z;
            if z > 0.2 {
                assert!(!h, "front node {id} at z = {z} hidden");
                front += 1;
            }
            if z < -0.2 {
                assert!(h, "back node {id} at z = {z} not hidden");
                back += 1;
            }
        }
        assert!(front > 20 && back > 20);
    }

    /// A sphere model whose front hemisphere is scanned feels no free-space pull; data on only a
    /// small cap of the front leave the rest of the front unseen, and those nodes are pulled
    /// (toward the cap), while the back (hidden) never is.
    #[test]
    fn only_front_surface_without_data_is_pulled() {
        let (m, g, t) = unit_sphere();
        let up = Vec3::z();
        let view = View {
            dir: up,
            strength: 2.0 / 3.0,
        };
        let half = points(synth::sample_view(&m, 2000, up.into(), 0.0, 3).unwrap());
        let idx = PointIndex::new(&half);
        let reach = SPACING_K * data_spacing(&half, &idx);
        assert!(unseen_front_pulls(&view, &mesh(&t, g), &half, &idx, reach).is_empty());
        let cap: Vec<Vec3> = half.into_iter().filter(|p| p.z > 0.95).collect();
        let idx = PointIndex::new(&cap);
        let reach = SPACING_K * data_spacing(&cap, &idx);
        let pulls = unseen_front_pulls(&view, &mesh(&t, g), &cap, &idx, reach);
        assert!(!pulls.is_empty());
        for p in &pulls {
            let id = g.nearest_node(p.m.u, p.m.v);
            let x = t.vertices[id];
            assert!(
                t.normals[id].dot(&up) > FRONT_COS,
                "node {id} is not front-facing"
            );
            assert!(p.z.z > 0.95 && (p.z - x).norm() > reach);
            assert!((p.m.dir.norm() - 1.0).abs() < 1e-12 && p.w == PULL_WEIGHT);
        }
    }

    /// The leash pulls exactly the nodes farther than it from every datum.
    #[test]
    fn the_leash_pulls_only_far_nodes() {
        let (m, g, t) = unit_sphere();
        let all = points(synth::sample_surface(&m, 500, 0.0, 4).unwrap());
        let idx = PointIndex::new(&all);
        assert!(far_node_pulls(&t.vertices, g, &all, &idx, LEASH).is_empty());
        // Data on one pole only: nodes within the leash of the pole (all, on a unit sphere) are
        // left alone; with a leash of 1, the far hemisphere is pulled.
        let pole = vec![Vec3::new(0.0, 0.0, 1.0)];
        let idx = PointIndex::new(&pole);
        assert!(far_node_pulls(&t.vertices, g, &pole, &idx, LEASH).is_empty());
        let pulls = far_node_pulls(&t.vertices, g, &pole, &idx, 1.0);
        let want = t
            .vertices
            .iter()
            .filter(|x| (*x - pole[0]).norm() > 1.0)
            .count();
        assert_eq!(pulls.len(), want);
        assert!(pulls.iter().all(|p| p.m.dist > 1.0 && p.z == pole[0]));
    }
}
