//! Correspondences: which model point each datum pulls (spec §7).
//!
//! * [`Correspondence::Node`]: the nearest mesh node (k-d tree over the node positions, then a
//!   mesh walk from each datum's previous node, [`crate::mesh::walk`]).
//! * [`Correspondence::Surface`]: the closest surface point ([`crate::query::closest`]), found
//!   from the better of the previous iteration's (u, v) and the nearest node.

use super::options::Correspondence;
use crate::math::{Mat3, Vec3};
use crate::mesh::{NodeGraph, NodeGrid};
use crate::model::{Model, PointEval};
use crate::primitive::Uv;
use crate::query::closest::{closest_point_seeded, finish, Solve};
pub use crate::query::closest::{refine_with_ladder, Match};
use crate::query::nearest::PointIndex;
use rayon::prelude::*;
use std::sync::OnceLock;

/// Node positions and their index, rebuilt every iteration (a few hundred nodes: cheap). The
/// k-d tree is built on first use only (a mesh walk may answer every query).
pub struct NodeSearch<'a> {
    grid: NodeGrid,
    pos: &'a [Vec3],
    index: OnceLock<PointIndex>,
}

impl<'a> NodeSearch<'a> {
    /// The search over node positions `pos` ([`NodeGrid::node_positions`] of the model).
    pub fn new(grid: NodeGrid, pos: &'a [Vec3]) -> Self {
        Self {
            grid,
            pos,
            index: OnceLock::new(),
        }
    }

    /// Id and distance of the node nearest to `z` (k-d tree).
    pub fn nearest(&self, z: &Vec3) -> (usize, f64) {
        let index = self.index.get_or_init(|| PointIndex::new(self.pos));
        let (id, d2) = index.nearest(z).unwrap_or((0, 0.0));
        (id, d2.sqrt())
    }

    /// The nearest node found by a mesh walk from the node at (u0, v0), or by the k-d tree when
    /// the walk needs more than [`max_walk_steps`] moves. Returns (id, distance).
    pub fn walk_or_nearest(&self, graph: &NodeGraph, z: &Vec3, u0: f64, v0: f64) -> (usize, f64) {
        let start = self.grid.nearest_node(u0, v0);
        match graph.walk(self.pos, start, z, max_walk_steps(self.grid)) {
            Some(end) => (end.node, end.d2.sqrt()),
            None => self.nearest(z),
        }
    }
}

/// A node as a closest-point seed: its (u, v) and the model's tangents there, computed on first
/// use and shared by every datum seeded from it within one pass (the same values as computing
/// them per datum: `Model::tangents_in` at `Uv::new(u, v)` of the node's angles).
struct NodeSeeds<'a> {
    model: &'a Model,
    grid: NodeGrid,
    rot: Mat3,
    seeds: Vec<OnceLock<(f64, f64, PointEval)>>,
}

impl<'a> NodeSeeds<'a> {
    fn new(model: &'a Model, grid: NodeGrid) -> Self {
        Self {
            model,
            grid,
            rot: model.pose.rotation_matrix(),
            seeds: (0..grid.n_nodes()).map(|_| OnceLock::new()).collect(),
        }
    }

    /// (u, v) of node `id` and the model's tangents there.
    fn get(&self, id: usize) -> (f64, f64, PointEval) {
        *self.seeds[id].get_or_init(|| {
            let uv = self.grid.node_uv(id);
            let (u, v) = (uv.u.theta, uv.v.theta);
            (u, v, self.model.tangents_in(&self.rot, &Uv::new(u, v)))
        })
    }
}

/// Moves a mesh walk may take before the k-d tree answers instead: `(N_u + N_v)/4`, a quarter of
/// the way round the mesh (once the shape is rough a datum's node moves a step or two).
pub fn max_walk_steps(grid: NodeGrid) -> usize {
    (grid.nu() + grid.nv()) / 4
}

/// Updates every datum's match for `model`. `prev` holds the previous matches (warm start) and
/// is overwritten. With `refresh`, every datum also restarts from its nearest node and keeps the
/// closer result (a global re-anchoring); otherwise the nearest node is only the fallback when
/// the warm result is farther than that node.
///
/// Node mode with `walk` (the graph of `grid`): a datum with a previous match finds its node by a
/// mesh walk from the previous node ([`NodeSearch::walk_or_nearest`]), so an iteration costs
/// O(n + nodes) once the shape is rough; data without one use the k-d tree.
#[cfg(test)]
pub fn correspond(
    model: &Model,
    grid: NodeGrid,
    data: &[Vec3],
    mode: Correspondence,
    prev: &mut Vec<Option<Match>>,
    refresh: bool,
    walk: Option<&NodeGraph>,
) {
    let nodes = grid.node_positions(model);
    correspond_at(model, grid, &nodes, data, mode, prev, refresh, walk);
}

/// Updates every datum's match for `model` (as `correspond`, the form the tests call), with the
/// model's node positions given (the fitter's visibility rules use the same positions in the
/// same iteration: computed once).
#[allow(clippy::too_many_arguments)]
pub fn correspond_at(
    model: &Model,
    grid: NodeGrid,
    nodes: &[Vec3],
    data: &[Vec3],
    mode: Correspondence,
    prev: &mut Vec<Option<Match>>,
    refresh: bool,
    walk: Option<&NodeGraph>,
) {
    let search = NodeSearch::new(grid, nodes);
    let seeds = NodeSeeds::new(model, grid);
    let rot = seeds.rot;
    let walk = walk.filter(|g| g.grid() == grid);
    prev.resize(data.len(), None);
    let fitting = |z: &Vec3, uv: (f64, f64), e: Option<PointEval>| {
        closest_point_seeded(model, &rot, z, uv, e, Solve::Fitting)
    };
    prev.par_iter_mut().zip(data.par_iter()).for_each(|(m, z)| {
        *m = Some(match mode {
            Correspondence::Node => {
                let id = match (walk, *m) {
                    (Some(g), Some(old)) => search.walk_or_nearest(g, z, old.u, old.v).0,
                    _ => search.nearest(z).0,
                };
                let (nu, nv, e) = seeds.get(id);
                finish(&e, z, nu, nv)
            }
            Correspondence::Surface => {
                let (id, node_dist) = search.nearest(z);
                // Warm start from the previous match; the nearest node is the fallback when the
                // warm result is no better than that node (the model moved a lot).
                let warm = m.map(|old| fitting(z, (old.u, old.v), None));
                match warm {
                    Some(w) if !refresh && w.dist <= node_dist => w,
                    _ => {
                        let (nu, nv, e) = seeds.get(id);
                        let from_node = fitting(z, (nu, nv), Some(e));
                        match warm {
                            Some(w) if w.dist <= from_node.dist => w,
                            _ => from_node,
                        }
                    }
                }
            }
        });
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitive::{Primitive, Superellipsoid};
    use rand::{Rng, SeedableRng};

    /// Node mode on a convex shape that moves a little between iterations: matches found by mesh
    /// walks from the previous nodes are at the k-d tree's nearest node (same distance), and
    /// without previous matches the walk graph is not needed.
    #[test]
    fn node_walk_matches_equal_kd_matches_on_a_moving_convex_shape() {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let se = Superellipsoid {
            a1: 1.2,
            a2: 0.8,
            a3: 1.0,
            eps1: 0.8,
            eps2: 1.0,
        };
        let mut m = Model::single(Primitive::Superellipsoid(se));
        let grid = NodeGrid::new(17, 17, m.genus).unwrap();
        let graph = NodeGraph::new(grid);
        let data: Vec<Vec3> = (0..400)
            .map(|_| {
                let uv = Uv::new(r.random_range(-1.5..1.5), r.random_range(-3.1..3.1));
                m.position(&uv) * r.random_range(0.95..1.3)
            })
            .collect();
        let node_matches = |m: &Model, out: &mut Vec<Option<Match>>, walk: Option<&NodeGraph>| {
            correspond(m, grid, &data, Correspondence::Node, out, true, walk)
        };
        let mut walked = Vec::new();
        node_matches(&m, &mut walked, Some(&graph));
        for step in 0..5 {
            m.pose.center[0] += 0.03;
            m.pose.center[2] -= 0.02 * step as f64;
            let mut kd = Vec::new();
            node_matches(&m, &mut kd, None);
            node_matches(&m, &mut walked, Some(&graph));
            for (a, b) in walked.iter().zip(&kd) {
                let (a, b) = (a.unwrap(), b.unwrap());
                assert!(
                    (a.dist - b.dist).abs() <= 1e-12,
                    "step {step}: {a:?} vs {b:?}"
                );
            }
        }
    }

    /// A square-shouldered cylinder (ε1 = 0.1, ε2 = 1): data 0.01 outside the middle of its wall
    /// (|z| = 0.1–1.0) or its flat top (radius 0.05–0.6) are 0.01 from the surface, to within
    /// 5e−6 (there the wall's radius and the top's height differ from 1 and 2 by less). Those
    /// parts lie within 10⁻³ rad of the equator and pole rows (`sin(u)^0.1 = 0.5` at
    /// u = 10⁻³), where the nodes do not reach (measured: up to 0.35 from the node seeds). From
    /// the ladder seeds the distance is exact to 1e−4, and never larger than from the node
    /// seeds. The ranges end where `Angle`'s snap to a quarter turn (`SNAP_TOL` ≈ 1.8e−15 rad)
    /// begins: `SNAP_TOL^0.1` = 0.033 of a3 up the wall, or of the radius on the top.
    #[test]
    fn ladder_seeds_find_the_wall_and_the_cap_of_a_small_exponent() {
        let se = Superellipsoid {
            a1: 1.0,
            a2: 1.0,
            a3: 2.0,
            eps1: 0.1,
            eps2: 1.0,
        };
        let m = Model::single(Primitive::Superellipsoid(se));
        let grid = NodeGrid::new(17, 17, m.genus).unwrap();
        let mut data = Vec::new();
        for k in 0..24 {
            let t = k as f64 / 23.0;
            let phi = 0.5 * k as f64;
            let z = (0.1 + 0.9 * t) * if k % 2 == 0 { 1.0 } else { -1.0 };
            data.push(Vec3::new(1.01 * phi.cos(), 1.01 * phi.sin(), z));
            let r = 0.05 + 0.55 * t;
            data.push(Vec3::new(r * phi.cos(), r * phi.sin(), 2.01));
        }
        let mut plain = Vec::new();
        correspond(
            &m,
            grid,
            &data,
            Correspondence::Surface,
            &mut plain,
            true,
            None,
        );
        let mut refined = plain.clone();
        refine_with_ladder(&m, grid, &data, &mut refined);
        for (i, (p, r)) in plain.iter().zip(&refined).enumerate() {
            let (p, r) = (p.unwrap(), r.unwrap());
            assert!(r.dist <= p.dist, "datum {i}: {} > {}", r.dist, p.dist);
            assert!(
                (r.dist - 0.01).abs() < 1e-4,
                "datum {i} at {:?}: distance {} (node seeds {})",
                data[i],
                r.dist,
                p.dist
            );
        }
    }
}
