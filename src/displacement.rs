//! Local displacements d at the nodes of the folded mesh (paper eq. 2, spec §5.3–5.4):
//! `p = s + d`, `x = c + R(s + d)`.
//!
//! One body-frame vector `d_k ∈ R³` per node of a folded [`NodeGrid`], interpolated bilinearly over
//! the grid cells in material coordinates:
//!
//! `d(u, v) = Σ_k N_k(u, v) d_k`,
//!
//! where on the cell `[u_i, u_{i+1}] × [v_j, v_{j+1}]` with local coordinates
//! `σ = (u − u_i)/h_u`, `τ = (v − v_j)/h_v` ∈ [0, 1] (`h_u = π/(N_u−1)`, `h_v = 2π/(N_v−1)`) the four
//! corner weights are `(1−σ)(1−τ), σ(1−τ), στ, (1−σ)τ` for the grid points
//! `(i, j), (i+1, j), (i+1, j+1), (i, j+1)`, mapped to node ids through the fold map φ. Pole cells
//! are degenerate quads whose merged corners share a node id (their weights add up), v wraps at the
//! seam, and a genus-1 grid wraps in u, so the field is continuous on the folded surface.
//!
//! The membrane stiffness `K_dd` of the "loaded membrane" energy
//! `E_d = ½ ∫_Ω w1 (‖d_u‖² + ‖d_v‖²) + w0 ‖d‖² du dv` is assembled by [`membrane_stiffness`].

use crate::math::angle::wrap_pi;
use crate::math::Vec3;
use crate::mesh::{Genus, NodeGrid};
use crate::primitive::Uv;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// Why nodal displacements are invalid ([`Displacements::check`]); the message names the field
/// (`displacements.d…`) as [`crate::model::ModelError`] does, which wraps it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DisplacementError {
    /// The number of vectors is not the grid's node count.
    #[error(
        "displacements.d: {found} vectors, but a {}x{} grid of genus {} has {} nodes",
        grid.nu(),
        grid.nv(),
        u8::from(grid.genus()),
        grid.n_nodes()
    )]
    Count {
        /// Vectors given.
        found: usize,
        /// The grid they were given for.
        grid: NodeGrid,
    },
    /// A component is NaN or infinite.
    #[error("displacements.d[{node}][{component}] = {value}: must be finite")]
    NotFinite {
        /// Node id.
        node: usize,
        /// Component (0 = x, 1 = y, 2 = z).
        component: usize,
        /// The offending value.
        value: f64,
    },
}

/// Nodal displacements on a folded node grid (body frame, user length units).
///
/// Serialized as `{ "nu": …, "nv": …, "d": [[x, y, z], …] }` with `d` in node-id order; the genus
/// is not written — it is the one whose node count equals the number of vectors (the counts of
/// genus 0 and 1 always differ), and [`crate::model::Model::check`] requires the model's genus.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "RawDisplacements", into = "RawDisplacements")]
pub struct Displacements {
    grid: NodeGrid,
    d: Vec<Vec3>,
}

/// The model-file form: `{ "nu": 17, "nv": 17, "d": [[x, y, z], …] }` (one vector per node id).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDisplacements {
    nu: usize,
    nv: usize,
    d: Vec<[f64; 3]>,
}

impl TryFrom<RawDisplacements> for Displacements {
    type Error = String;
    /// The genus is not stored: it is the one whose node count equals `d.len()` (the two counts
    /// `(N_u−2)(N_v−1)+2` and `(N_u−1)(N_v−1)` differ for every N_v ≥ 4). [`crate::model::Model::check`]
    /// then requires it to be the model's genus.
    fn try_from(r: RawDisplacements) -> Result<Self, String> {
        let grid0 =
            NodeGrid::new(r.nu, r.nv, Genus::Zero).map_err(|e| format!("displacements: {e}"))?;
        let grid1 = grid0.refold(Genus::One);
        let grid = [grid0, grid1]
            .into_iter()
            .find(|g| g.n_nodes() == r.d.len())
            .ok_or_else(|| {
                format!(
                    "displacements.d: {} vectors, but a {}x{} grid has {} nodes (genus 0) or {} (genus 1)",
                    r.d.len(),
                    r.nu,
                    r.nv,
                    grid0.n_nodes(),
                    grid1.n_nodes()
                )
            })?;
        let d = r.d.into_iter().map(Vec3::from).collect();
        Ok(Self { grid, d })
    }
}

impl From<Displacements> for RawDisplacements {
    fn from(d: Displacements) -> Self {
        Self {
            nu: d.grid.nu(),
            nv: d.grid.nv(),
            d: d.d.iter().map(|v| [v.x, v.y, v.z]).collect(),
        }
    }
}

/// The interpolation weights of one material point: the four corners of its grid cell.
///
/// `d(u, v) = Σ_c n[c]·d_{nodes[c]}`, `d_u = Σ_c n_u[c]·d_{nodes[c]}`, `d_v = Σ_c n_v[c]·d_{nodes[c]}`.
/// A node id may appear twice (the merged corners of a pole cell); its weights then add up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellWeights {
    /// Node ids of the corners `(i, j), (i+1, j), (i+1, j+1), (i, j+1)`.
    pub nodes: [usize; 4],
    /// Shape-function values N_k(u, v) ∈ [0, 1]; they sum to 1.
    pub n: [f64; 4],
    /// ∂N_k/∂u (per radian); they sum to 0.
    pub n_u: [f64; 4],
    /// ∂N_k/∂v (per radian); they sum to 0.
    pub n_v: [f64; 4],
}

impl CellWeights {
    /// Puts the summed weight of two corners that share a node into corner `a`.
    fn merge(&mut self, a: usize, b: usize, n: f64, n_u: f64) {
        (self.n[a], self.n_u[a], self.n_v[a]) = (n, n_u, 0.0);
        (self.n[b], self.n_u[b], self.n_v[b]) = (0.0, 0.0, 0.0);
    }
}

/// The interpolated displacement at one material point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplacementEval {
    /// d(u, v) (body frame).
    pub d: Vec3,
    /// ∂d/∂u.
    pub du: Vec3,
    /// ∂d/∂v.
    pub dv: Vec3,
    /// The weights, i.e. the non-zero blocks of `S(u) = [N_1 I₃, …, N_n I₃]`.
    pub weights: CellWeights,
}

/// Snaps a grid coordinate to the nearest integer when rounding alone can explain the gap, so
/// that a node's own grid point gets the weights exactly (1, 0, 0, 0).
fn snap(x: f64) -> f64 {
    let r = x.round();
    if (x - r).abs() <= 1e-12 * (1.0 + x.abs()) {
        r
    } else {
        x
    }
}

/// Cell index and local coordinate of a grid coordinate `x ∈ [0, n−1]`.
fn cell_of(x: f64, n: usize) -> (usize, f64) {
    let i = (x.floor().max(0.0) as usize).min(n - 2);
    (i, x - i as f64)
}

impl Displacements {
    /// Zero displacements on `grid` (d ≡ 0: the model's geometry is unchanged).
    pub fn zeros(grid: NodeGrid) -> Self {
        Self {
            grid,
            d: vec![Vec3::zeros(); grid.n_nodes()],
        }
    }

    /// Displacements `d[id]` for every node id of `grid`; the count must be `grid.n_nodes()` and
    /// every component finite. Errors name the field (`displacements.d…`).
    pub fn new(grid: NodeGrid, d: Vec<Vec3>) -> Result<Self, DisplacementError> {
        let out = Self { grid, d };
        out.check()?;
        Ok(out)
    }

    /// A field sampled from `f(u, v)` at each node's representative material point (not
    /// validated: [`Self::check`] or [`crate::model::Model::check`] rejects non-finite values).
    pub fn from_fn(grid: NodeGrid, f: impl Fn(&Uv) -> Vec3) -> Self {
        let d = (0..grid.n_nodes()).map(|id| f(&grid.node_uv(id))).collect();
        Self { grid, d }
    }

    /// Validates the count (`= grid.n_nodes()`) and finiteness; the error names the field.
    pub fn check(&self) -> Result<(), DisplacementError> {
        let want = self.grid.n_nodes();
        if self.d.len() != want {
            return Err(DisplacementError::Count {
                found: self.d.len(),
                grid: self.grid,
            });
        }
        for (id, v) in self.d.iter().enumerate() {
            for (c, x) in v.iter().enumerate() {
                if !x.is_finite() {
                    return Err(DisplacementError::NotFinite {
                        node: id,
                        component: c,
                        value: *x,
                    });
                }
            }
        }
        Ok(())
    }

    /// The node grid the displacements live on.
    pub fn grid(&self) -> NodeGrid {
        self.grid
    }

    /// The nodal vectors d_k, indexed by node id.
    pub fn values(&self) -> &[Vec3] {
        &self.d
    }

    /// Mutable nodal vectors, indexed by node id.
    pub fn values_mut(&mut self) -> &mut [Vec3] {
        &mut self.d
    }

    /// Number of parameters, 3·(number of nodes).
    pub fn n_params(&self) -> usize {
        3 * self.d.len()
    }

    /// Parameter names `d.{id}.x`, `d.{id}.y`, `d.{id}.z` in node-id order.
    pub fn param_names(&self) -> Vec<String> {
        (0..self.d.len())
            .flat_map(|id| ["x", "y", "z"].map(|c| format!("d.{id}.{c}")))
            .collect()
    }

    /// The parameters `(d_0x, d_0y, d_0z, d_1x, …)`.
    pub fn params(&self) -> Vec<f64> {
        self.d.iter().flat_map(|v| [v.x, v.y, v.z]).collect()
    }

    /// Sets the parameters from a slice of length [`Self::n_params`] (order of [`Self::params`]).
    pub fn set_params(&mut self, q: &[f64]) {
        assert_eq!(q.len(), self.n_params(), "displacement parameter count");
        for (v, c) in self.d.iter_mut().zip(q.chunks_exact(3)) {
            *v = Vec3::new(c[0], c[1], c[2]);
        }
    }

    /// Replaces non-finite components by 0 (the projection of spec §6.5; d is otherwise free).
    pub fn project(&mut self) {
        for x in self.d.iter_mut().flat_map(|v| v.iter_mut()) {
            if !x.is_finite() {
                *x = 0.0;
            }
        }
    }

    /// The cell weights at (u, v). u is clamped to [−π/2, π/2] for genus 0 and wrapped with period
    /// π for genus 1; v is wrapped to (−π, π]. Grid points get exact weights (1, 0, 0, 0).
    pub fn weights(&self, uv: &Uv) -> CellWeights {
        let (nu, nv) = (self.grid.nu(), self.grid.nv());
        let (hu, hv) = (PI / (nu - 1) as f64, 2.0 * PI / (nv - 1) as f64);
        let x = (uv.u.theta + FRAC_PI_2) / hu;
        let x = match self.grid.genus() {
            Genus::Zero => x.clamp(0.0, (nu - 1) as f64),
            Genus::One => x.rem_euclid((nu - 1) as f64),
        };
        let (i, s) = cell_of(snap(x), nu);
        let (j, t) = cell_of(snap((wrap_pi(uv.v.theta) + PI) / hv), nv);
        let nodes =
            [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)].map(|(a, b)| self.grid.node_id(a, b));
        let mut w = CellWeights {
            nodes,
            n: [(1.0 - s) * (1.0 - t), s * (1.0 - t), s * t, (1.0 - s) * t],
            n_u: [-(1.0 - t), 1.0 - t, t, -t].map(|w| w / hu),
            n_v: [-(1.0 - s), -s, s, 1.0 - s].map(|w| w / hv),
        };
        // A pole cell: its merged corners get their summed weight in closed form (1 − σ or σ,
        // v-independent), so a pole is exactly d_pole for every v.
        if nodes[0] == nodes[3] {
            w.merge(0, 3, 1.0 - s, -1.0 / hu);
        }
        if nodes[1] == nodes[2] {
            w.merge(1, 2, s, 1.0 / hu);
        }
        w
    }

    /// d(u, v) = Σ N_k d_k only.
    pub fn value(&self, uv: &Uv) -> Vec3 {
        let w = self.weights(uv);
        (0..4).fold(Vec3::zeros(), |a, c| a + self.d[w.nodes[c]] * w.n[c])
    }

    /// d, d_u, d_v and the weights at (u, v).
    pub fn eval(&self, uv: &Uv) -> DisplacementEval {
        let w = self.weights(uv);
        let sum = |n: &[f64; 4]| (0..4).fold(Vec3::zeros(), |a, c| a + self.d[w.nodes[c]] * n[c]);
        DisplacementEval {
            d: sum(&w.n),
            du: sum(&w.n_u),
            dv: sum(&w.n_v),
            weights: w,
        }
    }

    /// The same field on another folding (or resolution) of the grid (spec §5.3, §8.4 step 3).
    ///
    /// Each node of `new_grid` gets the mean, over the grid points (i, j) it merges (seam column
    /// counted once), of the old field at (i, j). At the same resolution this is exactly "merged
    /// nodes take the mean of the displacements merged, split nodes copy": sphere → torus gives
    /// every joined-row node the mean of the two poles; torus → sphere gives both poles the mean of
    /// the joined row. At another resolution the old field is interpolated bilinearly.
    pub fn refold(&self, new_grid: NodeGrid) -> Self {
        let same = (new_grid.nu(), new_grid.nv()) == (self.grid.nu(), self.grid.nv());
        let n = new_grid.n_nodes();
        // Per new node: the sum, the count, and the common value if every member equals it (so
        // that copies are exact, not a rounded mean of equal values).
        let mut acc: Vec<(Vec3, usize, Option<Vec3>)> = vec![(Vec3::zeros(), 0, None); n];
        for i in 0..new_grid.nu() {
            for j in 0..new_grid.nv() - 1 {
                let old = if same {
                    self.d[self.grid.node_id(i, j)]
                } else {
                    self.value(&new_grid.uv(i, j))
                };
                let a = &mut acc[new_grid.node_id(i, j)];
                a.2 = if a.1 == 0 || a.2 == Some(old) {
                    Some(old)
                } else {
                    None
                };
                a.0 += old;
                a.1 += 1;
            }
        }
        let d = acc
            .into_iter()
            .map(|(s, k, same)| same.unwrap_or(s / k as f64))
            .collect();
        Self { grid: new_grid, d }
    }

    /// The deformation energy `E_d = ½ qᵀ K_dd q` (q = [`Self::params`]) of spec §5.3.
    pub fn energy(&self, w1: f64, w0: f64) -> f64 {
        let k = membrane_stiffness_scalar(&self.grid, w1, w0);
        let mut e = 0.0;
        for a in 0..self.d.len() {
            for b in 0..self.d.len() {
                e += k[(a, b)] * self.d[a].dot(&self.d[b]);
            }
        }
        0.5 * e
    }
}

/// Element matrices `(M_e, K_e)` of one h_u × h_v cell, local node order (0,0), (h_u,0),
/// (h_u,h_v), (0,h_v) (spec §5.3): `M_e = ∫ N_a N_b`, `K_e = ∫ (∂_u N_a ∂_u N_b + ∂_v N_a ∂_v N_b)`,
///
/// ```text
/// M_e = (h_u h_v / 36)·[[4,2,1,2],[2,4,2,1],[1,2,4,2],[2,1,2,4]]
/// K_e = (h_v/(6h_u))·[[2,−2,−1,1],[−2,2,1,−1],[−1,1,2,−2],[1,−1,−2,2]]
///     + (h_u/(6h_v))·[[2,1,−1,−2],[1,2,−2,−1],[−1,−2,2,1],[−2,−1,1,2]]
/// ```
///
/// Domain: h_u, h_v > 0. Scalar matrices; the 3-D blocks are their Kronecker product with I₃.
pub fn element_matrices(hu: f64, hv: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    const M: [[f64; 4]; 4] = [
        [4., 2., 1., 2.],
        [2., 4., 2., 1.],
        [1., 2., 4., 2.],
        [2., 1., 2., 4.],
    ];
    const KU: [[f64; 4]; 4] = [
        [2., -2., -1., 1.],
        [-2., 2., 1., -1.],
        [-1., 1., 2., -2.],
        [1., -1., -2., 2.],
    ];
    const KV: [[f64; 4]; 4] = [
        [2., 1., -1., -2.],
        [1., 2., -2., -1.],
        [-1., -2., 2., 1.],
        [-2., -1., 1., 2.],
    ];
    let (m, ku, kv) = (hu * hv / 36.0, hv / (6.0 * hu), hu / (6.0 * hv));
    let mut me = [[0.0; 4]; 4];
    let mut ke = [[0.0; 4]; 4];
    for a in 0..4 {
        for b in 0..4 {
            me[a][b] = m * M[a][b];
            ke[a][b] = ku * KU[a][b] + kv * KV[a][b];
        }
    }
    (me, ke)
}

/// The scalar membrane stiffness `K = Σ_cells (w1 K_e + w0 M_e)` (n × n, n = `grid.n_nodes()`),
/// assembled through the fold map φ; `K_dd = K ⊗ I₃`. Domain: w1, w0 ≥ 0 (then K is symmetric
/// positive semi-definite; positive definite if w0 > 0).
pub fn membrane_stiffness_scalar(grid: &NodeGrid, w1: f64, w0: f64) -> DMatrix<f64> {
    let (nu, nv) = (grid.nu(), grid.nv());
    let (me, ke) = element_matrices(PI / (nu - 1) as f64, 2.0 * PI / (nv - 1) as f64);
    let n = grid.n_nodes();
    let mut k = DMatrix::zeros(n, n);
    for i in 0..nu - 1 {
        for j in 0..nv - 1 {
            let ids =
                [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)].map(|(a, b)| grid.node_id(a, b));
            for a in 0..4 {
                for b in 0..4 {
                    k[(ids[a], ids[b])] += w1 * ke[a][b] + w0 * me[a][b];
                }
            }
        }
    }
    k
}

/// The membrane stiffness `K_dd = Σ_cells (w1 K_e + w0 M_e) ⊗ I₃` of spec §5.3 over the 3n
/// displacement dofs in parameter order (`3·id + c`, c = x, y, z), so that `E_d = ½ qᵀ K_dd q`
/// for q = [`Displacements::params`]. Domain: w1, w0 ≥ 0.
pub fn membrane_stiffness(grid: &NodeGrid, w1: f64, w0: f64) -> DMatrix<f64> {
    let k = membrane_stiffness_scalar(grid, w1, w0);
    let n = k.nrows();
    let mut out = DMatrix::zeros(3 * n, 3 * n);
    for a in 0..n {
        for b in 0..n {
            for c in 0..3 {
                out[(3 * a + c, 3 * b + c)] = k[(a, b)];
            }
        }
    }
    out
}
