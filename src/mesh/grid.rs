//! The node mesh over material coordinates (spec §2.4, paper Fig. 5).
//!
//! An `N_u × N_v` grid `u_i = −π/2 + iπ/(N_u−1)`, `v_j = −π + 2πj/(N_v−1)` is folded into a tube
//! (column N_v−1 ≡ column 0), then either into a **sphere** (row 0 → south pole, row N_u−1 → north
//! pole) or a **torus** (row N_u−1 ≡ row 0). Node counts: `(N_u−2)(N_v−1) + 2` and `(N_u−1)(N_v−1)`;
//! the triangulation has Euler characteristic 2 and 0. Grid indices, not node ids, are what the
//! fitter stores, so refolding ([`NodeGrid::refold`]) keeps every record valid.

use super::TriMesh;
use crate::math::{Angle, Vec3};
use crate::primitive::Uv;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// Smallest number of u rows: 4, so that a torus folding has three distinct rows.
pub const MIN_NU: usize = 4;
/// Smallest number of v columns (N_v − 1 = 3 distinct columns).
pub const MIN_NV: usize = 4;
/// Largest grid side accepted (keeps meshes below ~16 M nodes).
pub const MAX_SIDE: usize = 4096;

/// Topological genus of the model's surface: 0 (sphere-like) or 1 (torus-like).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "u8", into = "u8")]
pub enum Genus {
    /// Genus 0: the node mesh is folded as a sphere (poles merged).
    Zero,
    /// Genus 1: the node mesh is folded as a torus (rows u = ±π/2 joined).
    One,
}

impl TryFrom<u8> for Genus {
    type Error = String;
    fn try_from(g: u8) -> Result<Self, String> {
        match g {
            0 => Ok(Genus::Zero),
            1 => Ok(Genus::One),
            _ => Err(format!("genus must be 0 or 1, got {g}")),
        }
    }
}

impl From<Genus> for u8 {
    fn from(g: Genus) -> u8 {
        match g {
            Genus::Zero => 0,
            Genus::One => 1,
        }
    }
}

/// A folded node grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NodeGrid {
    nu: usize,
    nv: usize,
    genus: Genus,
}

/// Why a grid resolution is invalid.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("resolution {nu}x{nv}: need NU in {MIN_NU}..={MAX_SIDE} and NV in {MIN_NV}..={MAX_SIDE}")]
pub struct GridError {
    /// Requested N_u.
    pub nu: usize,
    /// Requested N_v.
    pub nv: usize,
}

impl NodeGrid {
    /// A grid of `nu × nv` nodes folded for `genus`.
    pub fn new(nu: usize, nv: usize, genus: Genus) -> Result<Self, GridError> {
        if !(MIN_NU..=MAX_SIDE).contains(&nu) || !(MIN_NV..=MAX_SIDE).contains(&nv) {
            return Err(GridError { nu, nv });
        }
        Ok(Self { nu, nv, genus })
    }

    /// N_u.
    pub fn nu(&self) -> usize {
        self.nu
    }
    /// N_v.
    pub fn nv(&self) -> usize {
        self.nv
    }
    /// The folding.
    pub fn genus(&self) -> Genus {
        self.genus
    }

    /// The same grid folded for another genus (spec §8.4 step 3).
    pub fn refold(&self, genus: Genus) -> Self {
        Self { genus, ..*self }
    }

    /// Number of distinct nodes.
    pub fn n_nodes(&self) -> usize {
        match self.genus {
            Genus::Zero => (self.nu - 2) * (self.nv - 1) + 2,
            Genus::One => (self.nu - 1) * (self.nv - 1),
        }
    }

    /// Fold map φ(i, j) → node id.
    pub fn node_id(&self, i: usize, j: usize) -> usize {
        let m = self.nv - 1;
        let j = j % m;
        match self.genus {
            Genus::Zero if i == 0 => 0,
            Genus::Zero if i == self.nu - 1 => self.n_nodes() - 1,
            Genus::Zero => 1 + (i - 1) * m + j,
            Genus::One => (i % (self.nu - 1)) * m + j,
        }
    }

    /// The representative grid index (i, j) of a node (spec §2.4: poles (0, 0) and (N_u−1, 0);
    /// the genus-1 merged row at i = N_u−1; the seam column at j = N_v−1).
    pub fn representative(&self, id: usize) -> (usize, usize) {
        let m = self.nv - 1;
        let seam = |j: usize| if j == 0 { self.nv - 1 } else { j };
        match self.genus {
            Genus::Zero if id == 0 => (0, 0),
            Genus::Zero if id == self.n_nodes() - 1 => (self.nu - 1, 0),
            Genus::Zero => (1 + (id - 1) / m, seam((id - 1) % m)),
            Genus::One => {
                let i = id / m;
                (if i == 0 { self.nu - 1 } else { i }, seam(id % m))
            }
        }
    }

    /// u_i as an exact angle.
    pub fn u(&self, i: usize) -> Angle {
        let d = (self.nu - 1) as i64;
        Angle::grid(2 * i as i64 - d, 2 * d)
    }

    /// v_j as an exact angle.
    pub fn v(&self, j: usize) -> Angle {
        let d = (self.nv - 1) as i64;
        Angle::grid(2 * j as i64 - d, d)
    }

    /// Material point of grid index (i, j).
    pub fn uv(&self, i: usize, j: usize) -> Uv {
        Uv {
            u: self.u(i),
            v: self.v(j),
        }
    }

    /// The node whose grid point is nearest to (u, v) in parameter space: indices
    /// `i = round((u + π/2)(N_u−1)/π)`, `j = round((v + π)(N_v−1)/(2π))`, clamped to the grid,
    /// then folded ([`Self::node_id`]).
    pub fn nearest_node(&self, u: f64, v: f64) -> usize {
        let i = ((u + FRAC_PI_2) / PI * (self.nu - 1) as f64).round() as usize;
        let j = ((v + PI) / (2.0 * PI) * (self.nv - 1) as f64).round() as usize;
        self.node_id(i.min(self.nu - 1), j.min(self.nv - 1))
    }

    /// Material point of a node (its representative).
    pub fn node_uv(&self, id: usize) -> Uv {
        let (i, j) = self.representative(id);
        self.uv(i, j)
    }

    /// Triangles, outward for the `s_v × s_u` convention; pole triangles with a repeated vertex dropped.
    pub fn faces(&self) -> Vec<[u32; 3]> {
        let mut faces = Vec::with_capacity(2 * (self.nu - 1) * (self.nv - 1));
        for i in 0..self.nu - 1 {
            for j in 0..self.nv - 1 {
                let [a, b, c, d] = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)]
                    .map(|(i, j)| self.node_id(i, j) as u32);
                for t in [[a, c, b], [a, d, c]] {
                    if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                        faces.push(t);
                    }
                }
            }
        }
        faces
    }

    /// Node adjacency lists (neighbours through triangle edges), sorted.
    pub fn adjacency(&self) -> Vec<Vec<u32>> {
        let mut adj = vec![Vec::new(); self.n_nodes()];
        for f in self.faces() {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                adj[a as usize].push(b);
                adj[b as usize].push(a);
            }
        }
        for a in &mut adj {
            a.sort_unstable();
            a.dedup();
        }
        adj
    }

    /// The closed triangle mesh with the given node positions ([`Self::node_positions`]).
    pub fn trimesh_at(&self, vertices: Vec<Vec3>) -> TriMesh {
        let faces = self.faces();
        let normals = vertex_normals(&vertices, &faces);
        TriMesh {
            vertices,
            normals,
            faces,
        }
    }
}

/// Area-weighted vertex normals (unit; zero-area neighbourhoods give (0, 0, 0)).
pub fn vertex_normals(vertices: &[Vec3], faces: &[[u32; 3]]) -> Vec<Vec3> {
    let mut n = vec![Vec3::zeros(); vertices.len()];
    for f in faces {
        let [a, b, c] = f.map(|i| vertices[i as usize]);
        let fnorm = (b - a).cross(&(c - a));
        for &i in f {
            n[i as usize] += fnorm;
        }
    }
    for v in &mut n {
        let l = v.norm();
        *v = if l > 0.0 && l.is_finite() {
            *v / l
        } else {
            Vec3::zeros()
        };
    }
    n
}
