//! Objects of several parts: the union of blended models (a mug is a body and a handle).
//!
//! Each part is a [`Model`] of its own (pose, shapes, α, deformations, genus); the object is the
//! solid union of the parts. Its surface is the part of each part's surface that lies inside no
//! other part ([`outer_faces`]), and its genus is that of the union's surface, counted on a
//! voxel grid ([`union_genus`]).

pub mod fit;
pub mod segment;
pub mod synth;

use crate::math::Vec3;
use crate::mesh::{GridError, NodeGrid, TriMesh};
use crate::model::{Model, ModelError};
use crate::query::nearest::PointIndex;

/// An object: the solid union of one or more parts, each a blended model in the same frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    /// The parts (at least one).
    pub parts: Vec<Model>,
}

impl Object {
    /// The object of these parts.
    pub fn new(parts: Vec<Model>) -> Self {
        Self { parts }
    }

    /// Validates every part ([`Model::check`]); the error names the part.
    pub fn check(&self) -> Result<(), (usize, ModelError)> {
        self.parts
            .iter()
            .enumerate()
            .try_for_each(|(k, m)| m.check().map_err(|e| (k, e)))
    }

    /// Each part's mesh on an `nu × nv` node grid, joined into one mesh with the part index of
    /// each face ([`joined`]).
    pub fn to_trimesh(&self, nu: usize, nv: usize) -> Result<(TriMesh, Vec<u32>), GridError> {
        Ok(joined(&part_meshes(&self.parts, nu, nv)?))
    }

    /// Genus of the union's surface ([`union_genus`], on 33 × 33 node meshes of the parts).
    pub fn genus(&self) -> u8 {
        let meshes = part_meshes(&self.parts, 33, 33).expect("a valid resolution");
        union_genus(&self.parts, &meshes)
    }
}

/// Each part's surface as a triangle mesh on an `nu × nv` node grid folded for its genus.
pub fn part_meshes(parts: &[Model], nu: usize, nv: usize) -> Result<Vec<TriMesh>, GridError> {
    parts
        .iter()
        .map(|m| Ok(NodeGrid::new(nu, nv, m.genus)?.to_trimesh(m)))
        .collect()
}

/// For each point, the part nearest to it (index into `parts`) and its distance, by exact
/// closest points ([`crate::query::surface::surface_distances`]); `None` where no part gives a
/// finite distance. Each datum of an object is claimed by its nearest part.
pub fn nearest_parts(parts: &[Model], points: &[Vec3]) -> Vec<Option<(usize, f64)>> {
    let each: Vec<Vec<f64>> = parts
        .iter()
        .map(|m| crate::query::surface::surface_distances(m, points))
        .collect();
    (0..points.len())
        .map(|i| {
            (0..parts.len())
                .map(|k| (k, each[k][i]))
                .filter(|(_, d)| d.is_finite())
                .min_by(|a, b| a.1.total_cmp(&b.1))
        })
        .collect()
}

/// The parts' meshes written as one mesh, with the part index of each face (what `--mesh`
/// writes for an object: one closed mesh per part, together).
pub fn joined(meshes: &[TriMesh]) -> (TriMesh, Vec<u32>) {
    let mut out = TriMesh::default();
    let mut part_of_face = Vec::new();
    for (k, m) in meshes.iter().enumerate() {
        let base = out.vertices.len() as u32;
        out.vertices.extend_from_slice(&m.vertices);
        out.faces
            .extend(m.faces.iter().map(|f| f.map(|i| i + base)));
        part_of_face.extend(std::iter::repeat_n(k as u32, m.faces.len()));
    }
    // Normals only when every part has them (one per vertex or none).
    if meshes.iter().all(|m| m.normals.len() == m.vertices.len()) {
        out.normals = meshes.iter().flat_map(|m| m.normals.clone()).collect();
    }
    (out, part_of_face)
}

/// For each part, for each face of its mesh: whether the face's centroid lies inside no other
/// part (the face belongs to the union's surface). With one part every face is outer.
pub fn outer_faces(meshes: &[TriMesh]) -> Vec<Vec<bool>> {
    use rayon::prelude::*;
    meshes
        .iter()
        .enumerate()
        .map(|(k, m)| {
            m.faces
                .par_iter()
                .map(|f| {
                    let c = centroid(m, f);
                    !meshes
                        .iter()
                        .enumerate()
                        .any(|(j, other)| j != k && other.contains(&c))
                })
                .collect()
        })
        .collect()
}

fn centroid(m: &TriMesh, f: &[u32; 3]) -> Vec3 {
    f.iter().map(|&i| m.vertices[i as usize]).sum::<Vec3>() / 3.0
}

/// Mean distance from the union's surface to the nearest datum, area-weighted: the faces of
/// each part's mesh that [`outer_faces`] keeps, each weighted by its area (0 when no face is
/// kept). The model-to-data half of the two-sided distance for an object.
pub fn union_surface_to_data(meshes: &[TriMesh], index: &PointIndex) -> f64 {
    let outer = outer_faces(meshes);
    let (sum, area) = meshes
        .iter()
        .zip(&outer)
        .fold((0.0, 0.0), |(s, a), (m, keep)| {
            let (ms, ma) = crate::fit::view::face_distance_sums(m, index, |k| keep[k]);
            (s + ms, a + ma)
        });
    if area > 0.0 {
        sum / area
    } else {
        0.0
    }
}

/// Voxels along the longest side of the box [`union_genus`] counts on.
pub const GENUS_VOXELS: usize = 64;

/// Pieces of an overlap of two parts are not counted below this share of the smaller part's
/// voxels, nor below 8 voxels: the specks where two surfaces graze, or that a folded surface
/// (which has no well-defined inside) leaves.
pub const MIN_OVERLAP_SHARE: f64 = 0.01;

/// The genus of the union's surface, `g = c − P + Σ gₚ + Σ kᵢⱼ`: P parts of genus gₚ (their
/// own, [`Model::genus`]), `c` connected pieces of the union, and `kᵢⱼ` connected pieces of the
/// overlap of parts i and j. This is `c − χ` for the solid union (χ by inclusion–exclusion,
/// each part's solid χ = 1 − gₚ and each overlap piece a ball, triple overlaps ignored): a
/// ball with a ring handle dipping into it is genus 1, three balls touching in a row 0, two
/// tori apart 2. The solids are voxelised on a grid of [`GENUS_VOXELS`] cubes along the longest
/// side of the parts' bounding box (a cube is in a part when the part's mesh winds round its
/// centre along a z-column, whichever way), then grown by one cube so that a part thinner than
/// a cube stays one piece; pieces are cubes meeting at a face, an edge or a corner,
/// and overlap pieces under [`MIN_OVERLAP_SHARE`] of the smaller part are not counted.
/// Clamped at 0.
pub fn union_genus(parts: &[Model], meshes: &[TriMesh]) -> u8 {
    let Some(grid) = VoxelGrid::of(meshes) else {
        return 0;
    };
    let solids: Vec<Vec<bool>> = meshes.iter().map(|m| grid.dilate(&grid.fill(m))).collect();
    let union: Vec<bool> = (0..solids[0].len())
        .map(|i| solids.iter().any(|s| s[i]))
        .collect();
    let mut g = grid.components(&union, 1) as i64 - parts.len() as i64;
    g += parts
        .iter()
        .map(|m| i64::from(u8::from(m.genus)))
        .sum::<i64>();
    let sizes: Vec<usize> = solids
        .iter()
        .map(|s| s.iter().filter(|&&x| x).count())
        .collect();
    for i in 0..solids.len() {
        for j in i + 1..solids.len() {
            let both: Vec<bool> = solids[i]
                .iter()
                .zip(&solids[j])
                .map(|(a, b)| *a && *b)
                .collect();
            let smaller = sizes[i].min(sizes[j]);
            let min = ((MIN_OVERLAP_SHARE * smaller as f64).ceil() as usize).max(8);
            g += grid.components(&both, min) as i64;
        }
    }
    g.clamp(0, u8::MAX as i64) as u8
}

/// Where the vertical line through (x, y) crosses triangle (a, b, c): its height and whether the
/// face looks up. Points on an edge count (barycentric coordinates down to −1e-12), so that a
/// line through an edge meets at least one of its two faces; a face seen edge-on is missed.
fn column_crossing(x: f64, y: f64, [a, b, c]: [Vec3; 3]) -> Option<(f64, bool)> {
    let det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let l1 = ((x - a.x) * (c.y - a.y) - (c.x - a.x) * (y - a.y)) / det;
    let l2 = ((b.x - a.x) * (y - a.y) - (x - a.x) * (b.y - a.y)) / det;
    let eps = -1e-12;
    if l1 < eps || l2 < eps || 1.0 - l1 - l2 < eps {
        return None;
    }
    Some((a.z + l1 * (b.z - a.z) + l2 * (c.z - a.z), det > 0.0))
}

/// A regular grid of cubes over the parts' bounding box, one cube of margin around it.
struct VoxelGrid {
    lo: Vec3,
    h: f64,
    n: [usize; 3],
}

impl VoxelGrid {
    fn of(meshes: &[TriMesh]) -> Option<Self> {
        let mut it = meshes.iter().flat_map(|m| m.vertices.iter());
        let first = *it.next()?;
        let (lo, hi) = it.fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
        let side = (hi - lo).amax();
        if !(side > 0.0 && side.is_finite()) {
            return None;
        }
        let h = side / GENUS_VOXELS as f64;
        let n = [0, 1, 2].map(|a| ((hi[a] - lo[a]) / h).ceil() as usize + 2);
        Some(Self {
            lo: lo - Vec3::repeat(h),
            h,
            n,
        })
    }

    fn index(&self, i: usize, j: usize, k: usize) -> usize {
        (i * self.n[1] + j) * self.n[2] + k
    }

    /// Which cubes are in: along each z-column through cube centres, the crossings of every
    /// part's mesh sorted (two within 1e-9 cube of each other on faces that face the same way,
    /// where the column runs through an edge, once), and the cubes where the column's winding
    /// number is not 0 in.
    fn fill(&self, m: &TriMesh) -> Vec<bool> {
        let nz = self.n[2];
        let mut solid = vec![false; self.n[0] * self.n[1] * nz];
        for (col, mut ts) in self.column_crossings(m).into_iter().enumerate() {
            ts.sort_by(|a, b| a.0.total_cmp(&b.0));
            // A column through an edge meets both its faces at one height: counted once
            // where they face the same way (not at a rim, where it enters and leaves).
            ts.dedup_by(|b, a| b.0 - a.0 < 1e-9 * self.h && a.1 == b.1);
            // The winding number along the column: +1 through a face looking down (into the
            // solid), −1 through one looking up; in wherever it is not 0, so that a fold (two
            // layers of one surface) or a part turned inside out leaves no gap.
            let mut winding = 0i32;
            for w in ts.windows(2) {
                winding += if w[0].1 { -1 } else { 1 };
                let first = ((w[0].0 / self.h - 0.5).ceil().max(0.0)) as usize;
                let last = ((w[1].0 / self.h - 0.5).floor()).min(nz as f64 - 1.0);
                if winding != 0 && last >= 0.0 && first <= last as usize {
                    solid[col * nz + first..=col * nz + last as usize].fill(true);
                }
            }
        }
        solid
    }

    /// Per z-column through cube centres (column `i · ny + j`): the heights above the grid's
    /// floor where it crosses `m`'s faces, each with whether the face looks up.
    fn column_crossings(&self, m: &TriMesh) -> Vec<Vec<(f64, bool)>> {
        let [nx, ny, _] = self.n;
        let centre = |i: usize| self.h * (i as f64 + 0.5);
        // The columns whose centres lie within [l, u] (offsets from the floor) along an axis.
        let range = |l: f64, u: f64, n: usize| {
            let first = ((l / self.h - 0.5).ceil().max(0.0)) as usize;
            let last = ((u / self.h - 0.5).floor().min(n as f64 - 1.0)) as isize;
            first..(last + 1).max(0) as usize
        };
        let mut columns: Vec<Vec<(f64, bool)>> = vec![Vec::new(); nx * ny];
        for f in &m.faces {
            let [a, b, c] = f.map(|i| m.vertices[i as usize]);
            let (lo, hi) = (a.inf(&b).inf(&c) - self.lo, a.sup(&b).sup(&c) - self.lo);
            for i in range(lo.x, hi.x, nx) {
                for j in range(lo.y, hi.y, ny) {
                    let (x, y) = (self.lo.x + centre(i), self.lo.y + centre(j));
                    if let Some((z, up)) = column_crossing(x, y, [a, b, c]) {
                        columns[i * ny + j].push((z - self.lo.z, up));
                    }
                }
            }
        }
        columns
    }

    /// The solid grown by one cube (every cube meeting one of it at a face, an edge or a corner).
    fn dilate(&self, solid: &[bool]) -> Vec<bool> {
        let [nx, ny, nz] = self.n;
        let mut out = solid.to_vec();
        for i in 0..nx {
            for j in 0..ny {
                for k in 0..nz {
                    if !solid[self.index(i, j, k)] {
                        continue;
                    }
                    for a in i.saturating_sub(1)..(i + 2).min(nx) {
                        for b in j.saturating_sub(1)..(j + 2).min(ny) {
                            for c in k.saturating_sub(1)..(k + 2).min(nz) {
                                out[self.index(a, b, c)] = true;
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// Connected pieces of the solid of at least `min` cubes, cubes meeting at a face, an edge
    /// or a corner.
    fn components(&self, solid: &[bool], min: usize) -> usize {
        let [nx, ny, nz] = self.n;
        let mut seen = vec![false; solid.len()];
        let mut count = 0;
        let mut stack = Vec::new();
        for start in 0..solid.len() {
            if !solid[start] || seen[start] {
                continue;
            }
            let mut size = 0;
            seen[start] = true;
            stack.push(start);
            while let Some(id) = stack.pop() {
                size += 1;
                let (i, j, k) = (id / (ny * nz), (id / nz) % ny, id % nz);
                for di in -1i64..=1 {
                    for dj in -1i64..=1 {
                        for dk in -1i64..=1 {
                            let (a, b, c) = (i as i64 + di, j as i64 + dj, k as i64 + dk);
                            if a < 0 || b < 0 || c < 0 {
                                continue;
                            }
                            let (a, b, c) = (a as usize, b as usize, c as usize);
                            if a >= nx || b >= ny || c >= nz {
                                continue;
                            }
                            let nb = self.index(a, b, c);
                            if solid[nb] && !seen[nb] {
                                seen[nb] = true;
                                stack.push(nb);
                            }
                        }
                    }
                }
            }
            count += usize::from(size >= min);
        }
        count
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gallery;
    use crate::pose::Pose;

    fn placed(name: &str, at: [f64; 3], scale: f64) -> Model {
        let m = gallery::by_name(name).unwrap();
        let m = crate::fit::init::scale_model(&m, scale, Vec3::zeros());
        Model {
            pose: Pose {
                center: at,
                ..m.pose
            },
            ..m
        }
    }

    fn genus_of(parts: &[Model]) -> u8 {
        union_genus(parts, &part_meshes(parts, 33, 33).unwrap())
    }

    #[test]
    fn genus_of_one_part_is_its_own() {
        assert_eq!(genus_of(&[placed("sphere", [0.0; 3], 1.0)]), 0);
        assert_eq!(genus_of(&[placed("torus", [0.0; 3], 1.0)]), 1);
        assert_eq!(genus_of(&[placed("box", [0.0; 3], 1.0)]), 0);
    }

    #[test]
    fn genus_of_a_union_counts_its_handles() {
        // Three balls in a row, each overlapping the next: one piece, genus 0.
        let row = [
            placed("sphere", [0.0, 0.0, 0.0], 1.0),
            placed("sphere", [0.0, 0.0, 1.6], 0.75),
            placed("sphere", [0.0, 0.0, 2.7], 0.5),
        ];
        assert_eq!(genus_of(&row), 0);
        // Two separate balls: two pieces of genus 0.
        let apart = [
            placed("sphere", [0.0; 3], 1.0),
            placed("sphere", [3.0, 0.0, 0.0], 1.0),
        ];
        assert_eq!(genus_of(&apart), 0);
        // A ball with a torus dipping into it on one side (a mug's handle): genus 1.
        let handle = [
            placed("sphere", [0.0; 3], 1.0),
            placed("torus", [1.3, 0.0, 0.0], 0.5),
        ];
        assert_eq!(genus_of(&handle), 1);
        // (It does dip in: some of the torus's surface lies inside the ball.)
        let meshes = part_meshes(&handle, 33, 33).unwrap();
        assert!(outer_faces(&meshes)[1].iter().any(|&k| !k));
        // Two tori apart: genus 1 each, 2 in all.
        let tori = [
            placed("torus", [0.0; 3], 1.0),
            placed("torus", [3.0, 0.0, 0.0], 1.0),
        ];
        assert_eq!(genus_of(&tori), 2);
    }

    #[test]
    fn a_part_thinner_than_a_voxel_is_one_piece() {
        // A disc 0.004 thick (a tenth of a voxel) through a ball: one piece, genus 0.
        let disc = Model::single(crate::primitive::Primitive::Superellipsoid(
            crate::primitive::Superellipsoid {
                a1: 1.6,
                a2: 1.6,
                a3: 0.002,
                eps1: 0.5,
                eps2: 1.0,
            },
        ));
        let parts = [placed("sphere", [0.0; 3], 1.0), disc];
        assert_eq!(genus_of(&parts), 0);
    }

    #[test]
    fn faces_inside_another_part_are_not_outer() {
        // Two unit balls whose centres are 1 apart: about a third of each sphere's area
        // lies inside the other (the cap beyond the plane x = 0.5 has area 2π·0.5·… of 4π
        // times (1 − 0.5)/2 = 1/4 of the sphere).
        let parts = [
            placed("sphere", [0.0; 3], 1.0),
            placed("sphere", [1.0, 0.0, 0.0], 1.0),
        ];
        let meshes = part_meshes(&parts, 65, 65).unwrap();
        let outer = outer_faces(&meshes);
        for (m, keep) in meshes.iter().zip(&outer) {
            let (mut inner, mut all) = (0.0, 0.0);
            for (f, &k) in m.faces.iter().zip(keep) {
                let [a, b, c] = f.map(|i| m.vertices[i as usize]);
                let w = 0.5 * (b - a).cross(&(c - a)).norm();
                all += w;
                if !k {
                    inner += w;
                }
            }
            // A cap of height h = 0.5 on a unit sphere has area 2πh, a quarter of 4π.
            assert!((inner / all - 0.25).abs() < 0.02, "{}", inner / all);
        }
    }

    #[test]
    fn joined_meshes_keep_each_part_closed_and_labelled() {
        let parts = [
            placed("sphere", [0.0; 3], 1.0),
            placed("torus", [3.0, 0.0, 0.0], 1.0),
        ];
        let meshes = part_meshes(&parts, 17, 17).unwrap();
        let (m, ids) = joined(&meshes);
        assert_eq!(m.faces.len(), ids.len());
        assert_eq!(m.euler_characteristic(), 2);
        assert_eq!(
            ids.iter().filter(|&&k| k == 1).count(),
            meshes[1].faces.len()
        );
        assert!(
            (m.signed_volume() - meshes[0].signed_volume() - meshes[1].signed_volume()).abs()
                < 1e-9
        );
    }
}
