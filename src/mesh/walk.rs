//! Greedy mesh walk to the node nearest a point (the paper's nearest-node scheme carried across
//! iterations, §4.3): from a start node, repeatedly move to the neighbour closest to the point
//! while that neighbour is strictly closer than the current node.
//!
//! Each move strictly lowers the squared distance, so a walk ends, at a node none of whose
//! neighbours is closer (a local minimum of `‖x_k − z‖²` over the node graph). On a convex mesh
//! whose node graph is a fine triangulation that local minimum is the global nearest node for
//! points near the surface; elsewhere the caller bounds the steps and falls back to a k-d tree.

use super::{Genus, NodeGrid};
use crate::math::Vec3;

/// The node graph of a folded grid (8-neighbourhood through the folding), built once per folding.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeGraph {
    grid: NodeGrid,
    adj: Vec<Vec<u32>>,
}

/// Where a walk ended: node id, squared distance to the point, and the number of moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkEnd {
    /// Node id (local minimum of the distance over the graph).
    pub node: usize,
    /// Squared distance from the point to that node.
    pub d2: f64,
    /// Moves taken.
    pub steps: usize,
}

impl NodeGraph {
    /// The graph of `grid`: each grid point (i, j) is joined to its 8 grid neighbours
    /// (i ± 1, j ± 1) through the folding ([`NodeGrid::node_id`]: v periodic, u periodic in
    /// genus 1, rows 0 and N_u−1 each one pole in genus 0, so a pole neighbours its whole ring).
    /// Both diagonals, not just the triangulation's one, so that a coarse or stretched mesh
    /// has no spurious local minima along the missing diagonal.
    pub fn new(grid: NodeGrid) -> Self {
        let (nu, m) = (grid.nu() as i64, grid.nv() as i64 - 1);
        let mut adj = vec![Vec::new(); grid.n_nodes()];
        for i in 0..nu {
            for j in 0..m {
                let id = grid.node_id(i as usize, j as usize);
                for (di, dj) in [
                    (-1, -1),
                    (-1, 0),
                    (-1, 1),
                    (0, -1),
                    (0, 1),
                    (1, -1),
                    (1, 0),
                    (1, 1),
                ] {
                    let ii = match grid.genus() {
                        Genus::Zero if !(0..nu).contains(&(i + di)) => continue,
                        Genus::Zero => i + di,
                        Genus::One => (i + di).rem_euclid(nu - 1),
                    };
                    let nb = grid.node_id(ii as usize, (j + dj).rem_euclid(m) as usize);
                    if nb != id {
                        adj[id].push(nb as u32);
                    }
                }
            }
        }
        for a in &mut adj {
            a.sort_unstable();
            a.dedup();
        }
        Self { grid, adj }
    }

    /// The grid (resolution and folding) this graph belongs to.
    pub fn grid(&self) -> NodeGrid {
        self.grid
    }

    /// Sorted neighbour ids of `node`.
    pub fn neighbours(&self, node: usize) -> &[u32] {
        &self.adj[node]
    }

    /// Walks from `start` toward `z` over node positions `pos` (indexed by node id). Returns
    /// `None` when the walk would need more than `max_steps` moves (or `start`/`pos` do not fit
    /// the graph).
    pub fn walk(&self, pos: &[Vec3], start: usize, z: &Vec3, max_steps: usize) -> Option<WalkEnd> {
        if pos.len() != self.adj.len() || start >= pos.len() {
            return None;
        }
        let mut node = start;
        let mut d2 = (pos[node] - z).norm_squared();
        for steps in 0..=max_steps {
            let mut best = (node, d2);
            for &nb in &self.adj[node] {
                let e = (pos[nb as usize] - z).norm_squared();
                if e < best.1 {
                    best = (nb as usize, e);
                }
            }
            if best.0 == node {
                return Some(WalkEnd { node, d2, steps });
            }
            (node, d2) = best;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Model;
    use crate::primitive::{Primitive, Superellipsoid, Supertoroid};
    use crate::query::nearest::PointIndex;
    use rand::{Rng, SeedableRng};

    fn random_point(r: &mut impl Rng, scale: f64) -> Vec3 {
        Vec3::new(
            r.random_range(-scale..scale),
            r.random_range(-scale..scale),
            r.random_range(-scale..scale),
        )
    }

    /// Convex shapes, data near or outside the surface (random direction, 0.9–1.5 times the surface
    /// point's radius; deep inside, a long shape has two nearest sides):
    /// the walk from any start ends at the k-d tree's nearest node (equal distance; ties allowed).
    #[test]
    fn walk_finds_the_kd_nearest_node_on_convex_shapes() {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let shapes = [
            Superellipsoid::sphere(1.0),
            Superellipsoid {
                a1: 1.0,
                a2: 0.7,
                a3: 1.5,
                eps1: 1.0,
                eps2: 1.0,
            },
            Superellipsoid {
                a1: 0.8,
                a2: 1.0,
                a3: 0.6,
                eps1: 0.7,
                eps2: 0.8,
            },
        ];
        for (s, se) in shapes.into_iter().enumerate() {
            let m = Model::single(Primitive::Superellipsoid(se));
            for (nu, nv) in [(17, 17), (9, 13)] {
                let grid = NodeGrid::new(nu, nv, Genus::Zero).unwrap();
                let g = NodeGraph::new(grid);
                let pos = grid.node_positions(&m);
                let kd = PointIndex::new(&pos);
                for _ in 0..300 {
                    let dir = random_point(&mut r, 1.0);
                    if dir.norm() < 1e-3 {
                        continue;
                    }
                    let on = m.position(&crate::primitive::Uv::new(
                        (dir.z / dir.norm()).asin(),
                        dir.y.atan2(dir.x),
                    ));
                    let z = on * r.random_range(0.9..1.5);
                    let (_, want) = kd.nearest(&z).unwrap();
                    let start = r.random_range(0..pos.len());
                    let end = g.walk(&pos, start, &z, pos.len()).expect("walk ends");
                    assert!(
                        (end.d2 - want).abs() <= 1e-12 * (1.0 + want),
                        "shape {s} grid {nu}x{nv}: walk {} vs k-d {want} from {start}",
                        end.d2
                    );
                }
            }
        }
    }

    /// Any shape (here a supertoroid, genus 1, and a non-convex blend-free pinched one), any
    /// point: the walk ends at a node none of whose neighbours is closer, and never moves away.
    #[test]
    fn walk_always_ends_at_a_local_minimum() {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let models = [
            Model::single(Primitive::Supertoroid(Supertoroid {
                a1: 1.0,
                a2: 0.8,
                a3: 0.4,
                a4: 2.0,
                a5: 2.5,
                eps1: 0.5,
                eps2: 1.5,
            })),
            Model::single(Primitive::Superellipsoid(Superellipsoid {
                a1: 1.0,
                a2: 0.3,
                a3: 1.2,
                eps1: 1.9,
                eps2: 0.2,
            })),
        ];
        for m in &models {
            let grid = NodeGrid::new(17, 17, m.genus).unwrap();
            let g = NodeGraph::new(grid);
            let pos = grid.node_positions(m);
            for _ in 0..300 {
                let z = random_point(&mut r, 2.0);
                let start = r.random_range(0..pos.len());
                let end = g.walk(&pos, start, &z, pos.len()).expect("walk ends");
                assert!(end.d2 <= (pos[start] - z).norm_squared());
                for &nb in g.neighbours(end.node) {
                    assert!((pos[nb as usize] - z).norm_squared() >= end.d2);
                }
            }
        }
        // Too few steps allowed: no answer rather than a wrong one.
        let m = &models[1];
        let grid = NodeGrid::new(17, 17, m.genus).unwrap();
        let g = NodeGraph::new(grid);
        let pos = grid.node_positions(m);
        let south = 0;
        let north_z = pos[pos.len() - 1] * 1.1;
        assert!(g.walk(&pos, south, &north_z, 0).is_none());
        assert!(g.walk(&pos[1..], south, &north_z, 100).is_none());
    }

    /// The graph respects the folding: poles neighbour a whole ring in genus 0; every node has
    /// exactly 8 neighbours on the torus; the seam column and the torus' end rows are joined.
    #[test]
    fn graph_respects_the_folding() {
        let g0 = NodeGraph::new(NodeGrid::new(9, 13, Genus::Zero).unwrap());
        assert_eq!(g0.neighbours(0).len(), 12);
        let grid = g0.grid();
        let a = grid.node_id(3, 0);
        let b = grid.node_id(3, 11);
        assert!(g0.neighbours(a).contains(&(b as u32)));
        let g1 = NodeGraph::new(NodeGrid::new(9, 13, Genus::One).unwrap());
        for id in 0..g1.grid().n_nodes() {
            assert_eq!(g1.neighbours(id).len(), 8, "node {id}");
        }
        let (top, bottom) = (g1.grid().node_id(7, 4), g1.grid().node_id(0, 4));
        assert!(g1.neighbours(top).contains(&(bottom as u32)));
    }
}
