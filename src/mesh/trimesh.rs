//! A plain indexed triangle mesh: what exporters write and the renderer draws.

use nalgebra::Vector3;

use crate::math::format::format_number;

/// Distinct f64 rounding steps a mesh's bounding-box diagonal must span for
/// [`TriMesh::check_f64`]: rounding moves a coordinate by at most half a step, so with 10 steps
/// no vertex is off by more than 5 % of the mesh's size; with fewer its shape is lost to
/// rounding. (The f32 formats `.stl` and `.glb` ask for 1000 f32 steps, since `.obj` and `.ply`
/// store f64 instead; f64 has no wider format to fall back on, so only a lost shape is refused.)
/// A unit sphere (diagonal 2√3) 1e15 from the origin spans 15.6 steps; 1e16 away its extent
/// along the offset rounds away, and what is left spans 1.3.
pub const F64_STEPS: f64 = 10.0;

/// Why a mesh cannot stand for a surface in f64 ([`TriMesh::check_f64`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MeshDefect {
    /// A vertex with a NaN or infinite coordinate: the surface reaches beyond the f64 range.
    #[error("vertex {index} {vertex:?} is not finite: the surface reaches beyond the f64 range")]
    NotFinite {
        /// The vertex's index.
        index: usize,
        /// Its coordinates.
        vertex: [f64; 3],
    },
    /// The vertices span fewer than [`F64_STEPS`] rounding steps: rounding has collapsed the
    /// shape (to one point when `diagonal` is 0).
    #[error(
        "it is {} across at coordinates up to {}, fewer than {F64_STEPS} f64 rounding steps of \
         {}: rounding has collapsed its shape",
        format_number(*diagonal),
        format_number(*largest),
        format_number(*step)
    )]
    Collapsed {
        /// The bounding-box diagonal.
        diagonal: f64,
        /// The largest |coordinate|.
        largest: f64,
        /// The f64 rounding step there.
        step: f64,
    },
}

/// An indexed triangle mesh in world coordinates.
///
/// Faces are counter-clockwise seen from outside (right-hand rule gives the outward normal).
/// `normals` is either empty or holds one unit normal per vertex.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions.
    pub vertices: Vec<Vector3<f64>>,
    /// Per-vertex unit normals (outward), or empty.
    pub normals: Vec<Vector3<f64>>,
    /// Triangles as vertex indices.
    pub faces: Vec<[u32; 3]>,
}

impl TriMesh {
    /// Euler characteristic V − E + F (edges counted once, undirected).
    pub fn euler_characteristic(&self) -> i64 {
        let mut edges = std::collections::HashSet::new();
        for f in &self.faces {
            for k in 0..3 {
                let (a, b) = (f[k], f[(k + 1) % 3]);
                edges.insert((a.min(b), a.max(b)));
            }
        }
        self.vertices.len() as i64 - edges.len() as i64 + self.faces.len() as i64
    }

    /// Whether the vertices can stand for a surface in f64: every coordinate finite, and the
    /// bounding-box diagonal at least [`F64_STEPS`] f64 rounding steps at the largest
    /// coordinate, `max(|c|·ε_f64, smallest subnormal)` (else rounding has collapsed the shape:
    /// a unit sphere centred at (1e308, 1e308, 1e308) meshes to one point, one centred at
    /// (1e16, 0, 0) to a handful of x values). An empty mesh passes.
    pub fn check_f64(&self) -> Result<(), MeshDefect> {
        if let Some((index, v)) = self
            .vertices
            .iter()
            .enumerate()
            .find(|(_, v)| !v.iter().all(|c| c.is_finite()))
        {
            return Err(MeshDefect::NotFinite {
                index,
                vertex: [v.x, v.y, v.z],
            });
        }
        let Some(first) = self.vertices.first() else {
            return Ok(());
        };
        let (lo, hi) = self
            .vertices
            .iter()
            .fold((*first, *first), |(lo, hi), v| (lo.inf(v), hi.sup(v)));
        let largest = lo.abs().max().max(hi.abs().max());
        let step = (largest * f64::EPSILON).max(f64::from_bits(1));
        // Half the diagonal, scaled so that it neither overflows (beyond f64::MAX) nor
        // underflows (its squares below the smallest subnormal).
        let d = hi / 2.0 - lo / 2.0;
        let m = d.amax();
        let half = if m > 0.0 { m * (d / m).norm() } else { 0.0 };
        if half >= F64_STEPS / 2.0 * step {
            return Ok(());
        }
        Err(MeshDefect::Collapsed {
            diagonal: 2.0 * half,
            largest,
            step,
        })
    }

    /// Total area of the faces.
    pub fn area(&self) -> f64 {
        self.faces.iter().map(|f| self.face_area(f)).sum()
    }

    fn face_area(&self, f: &[u32; 3]) -> f64 {
        let [a, b, c] = f.map(|i| self.vertices[i as usize]);
        0.5 * (b - a).cross(&(c - a)).norm()
    }

    /// `n` points uniform by area on the faces (a face drawn with probability ∝ its area, then
    /// a uniform point of it: barycentrics (r, t) uniform on the unit square, folded into the
    /// triangle where r + t > 1), from a ChaCha8 stream seeded with `seed`. Empty for a mesh of
    /// no (finite) area.
    pub fn area_samples(&self, n: usize, seed: u64) -> Vec<Vector3<f64>> {
        use rand::{Rng, SeedableRng};
        let mut cum = Vec::with_capacity(self.faces.len());
        let mut total = 0.0;
        for f in &self.faces {
            let a = self.face_area(f);
            total += if a.is_finite() { a } else { 0.0 };
            cum.push(total);
        }
        if !(total > 0.0 && total.is_finite()) {
            return Vec::new();
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let x = rng.random_range(0.0..total);
                let k = cum.partition_point(|&s| s <= x).min(self.faces.len() - 1);
                let [a, b, c] = self.faces[k].map(|i| self.vertices[i as usize]);
                let (mut r, mut t) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
                if r + t > 1.0 {
                    (r, t) = (1.0 - r, 1.0 - t);
                }
                a + r * (b - a) + t * (c - a)
            })
            .collect()
    }

    /// Signed enclosed volume (positive for a closed, outward-oriented mesh).
    pub fn signed_volume(&self) -> f64 {
        self.faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| self.vertices[i as usize]);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum()
    }
}

/// The parameter t > 0 at which the ray `origin + t·dir` crosses triangle (a, b, c)
/// (Möller–Trumbore), or `None` when it misses it or runs parallel to it (|det| < 1e-14).
pub fn ray_distance(
    origin: &Vector3<f64>,
    dir: &Vector3<f64>,
    [a, b, c]: [Vector3<f64>; 3],
) -> Option<f64> {
    let (e1, e2) = (b - a, c - a);
    let p = dir.cross(&e2);
    let det = e1.dot(&p);
    if det.abs() < 1e-14 {
        return None;
    }
    let s = origin - a;
    let u = s.dot(&p) / det;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(&e1);
    let v = dir.dot(&q) / det;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(&q) / det;
    (t > 0.0).then_some(t)
}

/// The ray direction [`TriMesh::contains`] casts: no axis, diagonal or simple ratio, so that a ray
/// from a point of a grid mesh's symmetry plane does not run along its edges.
const INSIDE_RAY: [f64; 3] = [0.286_482, 0.531_279, 0.797_321];

impl TriMesh {
    /// Whether `p` lies inside the closed mesh: the ray from `p` along a fixed oblique direction
    /// crosses its faces an odd number of times (the parity rule, right for any closed mesh
    /// that does not cross itself; a ray through an edge or vertex is rare and may miscount).
    pub fn contains(&self, p: &Vector3<f64>) -> bool {
        let dir = Vector3::from(INSIDE_RAY);
        let crossings = self
            .faces
            .iter()
            .filter(|f| ray_distance(p, &dir, f.map(|i| self.vertices[i as usize])).is_some())
            .count();
        crossings % 2 == 1
    }
}
