//! Surface that no datum supports, and surface that turns inside out (issue 19's measures).
//!
//! A mean distance between data and model hides what a person sees first: a spike, a brim or a
//! bulge where the object is not, and folds where the surface cuts through itself. Three figures
//! over the faces of a triangle mesh of the fitted model make them visible:
//!
//! * **unsupported area** ([`Support::unsupported_area_pct`]): the share of the *counted* area
//!   whose nearest datum is farther than a reach ([`reach`]). On a scan seen all round all of
//!   the surface counts; on a one-view scan only the faces the sensor would have seen: those that
//!   face it (`view::FRONT_COS`, 60°) and that the model does not hide from it.
//! * **folded area** ([`Support::folded_area_pct`]): the share of all the area whose outer side
//!   is not outside. A face is folded when a point just off it along its outward normal has a
//!   winding number other than 0 with respect to the whole mesh: the surface there lies inside
//!   the model's own solid or is inside out. The winding number is the signed count of the
//!   crossings of a ray from that point (`winding`), exact for a closed mesh.
//! * **largest excursion** ([`Support::max_excursion`]): the largest distance from a counted
//!   face's centroid or corner to its nearest datum, in the mesh's units.
//!
//! The mesh's faces are counter-clockwise seen from outside ([`TriMesh`]). A fold hidden inside
//! the model's outer surface on all sides (a pocket) leaves every outer side outside and is not
//! counted: no view shows it.

use super::view::{self, View};
use crate::math::Vec3;
use crate::mesh::TriMesh;
use crate::query::nearest::PointIndex;
use bvh::aabb::{Aabb, Bounded};
use bvh::bounding_hierarchy::BHShape;
use bvh::bvh::Bvh;
use bvh::ray::Ray;
use nalgebra::Point3;
use rayon::prelude::*;

/// How many noise floors a datum may lie off the model and still support it: noise alone puts a
/// datum farther with odds below 1e-6 (as `restart::UNEXPLAINED_AT`).
pub const FLOORS: f64 = super::restart::UNEXPLAINED_AT;

/// How many data spacings (median nearest-neighbour distance) a point of a correct surface may
/// lie from every datum. A random (Poisson) sampling leaves a point farther than k median
/// spacings from every datum with probability `2^(−k²)` (`exp(−ρπr²)` with `ρπr_med² = ln 2`):
/// 1/16 of the area at k = 2, 1/512 at 3; an even sampling (farthest-point, a sensor's grid)
/// none beyond about one. The same as the free-space rule's `view::SPACING_K`.
pub const SPACINGS: f64 = view::SPACING_K;

/// The three figures of the module doc. Percentages are of area; the excursion is a length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Support {
    /// Share of the counted area farther than the reach from every datum, in per cent.
    pub unsupported_area_pct: f64,
    /// Share of all the area whose outer side is not outside, in per cent.
    pub folded_area_pct: f64,
    /// Largest distance from counted surface to its nearest datum (mesh units).
    pub max_excursion: f64,
}

/// The distance beyond which surface is unsupported: `FLOORS · floor + SPACINGS · spacing`
/// (the floor counts 0 when unknown).
pub fn reach(floor: Option<f64>, spacing: f64) -> f64 {
    FLOORS * floor.unwrap_or(0.0) + SPACINGS * spacing
}

/// One face of the mesh: its corners, centroid, area and outward unit normal (zero for a face
/// of no area, such as the pole triangles of a grid that merges a pole).
#[derive(Debug, Clone)]
struct Face {
    corners: [Vec3; 3],
    centroid: Vec3,
    area: f64,
    normal: Vec3,
    /// The face's index in the mesh.
    id: usize,
    /// Its node in the [`Bvh`].
    node: usize,
}

impl Bounded<f64, 3> for Face {
    fn aabb(&self) -> Aabb<f64, 3> {
        let [a, b, c] = self.corners;
        Aabb::with_bounds(
            Point3::from(a.inf(&b).inf(&c)),
            Point3::from(a.sup(&b).sup(&c)),
        )
    }
}

impl BHShape<f64, 3> for Face {
    fn set_bh_node_index(&mut self, index: usize) {
        self.node = index;
    }
    fn bh_node_index(&self) -> usize {
        self.node
    }
}

fn faces(mesh: &TriMesh) -> Vec<Face> {
    mesh.faces
        .iter()
        .enumerate()
        .map(|(id, f)| {
            let corners = f.map(|k| mesh.vertices[k as usize]);
            let [a, b, c] = corners;
            let cross = (b - a).cross(&(c - a));
            let twice = cross.norm();
            let ok = twice.is_finite() && twice > 0.0;
            Face {
                corners,
                centroid: (a + b + c) / 3.0,
                area: if ok { 0.5 * twice } else { 0.0 },
                normal: if ok { cross / twice } else { Vec3::zeros() },
                id,
                node: 0,
            }
        })
        .collect()
}

/// The faces of some area, with a bounding-volume hierarchy over them for ray casts.
struct Surface {
    faces: Vec<Face>,
    bvh: Bvh<f64, 3>,
}

impl Surface {
    fn new(mut faces: Vec<Face>) -> Self {
        faces.retain(|f| f.area > 0.0);
        let bvh = if faces.is_empty() {
            Bvh { nodes: Vec::new() }
        } else {
            Bvh::build(&mut faces)
        };
        Surface { faces, bvh }
    }

    /// The faces but `skip` that the ray `p + t·dir`, t > 0, crosses.
    fn crossed<'a>(&'a self, p: &Vec3, dir: &Vec3, skip: usize) -> impl Iterator<Item = &'a Face> {
        let ray = Ray::new(Point3::from(*p), *dir);
        let (p, dir) = (*p, *dir);
        self.bvh
            .traverse(&ray, &self.faces)
            .into_iter()
            .filter(move |g| g.id != skip && view::ray_distance(&p, &dir, g.corners).is_some())
    }
}

/// A point just off face `f` along its normal: a thousandth of the face's size, so that no other
/// sheet of the surface lies between it and the face.
fn just_outside(f: &Face) -> Vec3 {
    f.centroid + 1e-3 * f.area.sqrt() * f.normal
}

/// The winding number of the mesh at `p`, counted along the ray `p + t·dir` (t > 0): the number
/// of faces it leaves the solid through (`n·dir > 0`) minus those it enters through, skipping
/// face `skip`. 0 outside a closed outward mesh, 1 inside, −1 inside an inside-out one.
fn winding(p: &Vec3, dir: &Vec3, surface: &Surface, skip: usize) -> i64 {
    surface
        .crossed(p, dir, skip)
        .map(|g| if g.normal.dot(dir) > 0.0 { 1 } else { -1 })
        .sum()
}

/// A fixed tilt of the rays off the face normals, so that they do not run through the edges and
/// vertices that a grid mesh's symmetry lines up with them.
const TILT: [f64; 3] = [0.013_7, -0.007_3, 0.011_9];

/// Whether face `f`'s outer side is not outside ([`winding`] ≠ 0 just off it).
fn folded(f: &Face, surface: &Surface) -> bool {
    let dir = (f.normal + Vec3::from(TILT)).normalize();
    winding(&just_outside(f), &dir, surface, f.id) != 0
}

/// Whether a sensor in direction `dir` sees face `f`: the face turns toward it (normal · dir >
/// [`view::FRONT_COS`]) and no other face crosses the ray from just off it toward the sensor.
fn seen(f: &Face, surface: &Surface, dir: &Vec3) -> bool {
    f.normal.dot(dir) > view::FRONT_COS
        && surface
            .crossed(&just_outside(f), dir, f.id)
            .next()
            .is_none()
}

/// The figures of the module doc for `mesh` against the data of `index`, with the sensor's
/// direction `view` for a one-view scan (`None`: seen all round) and the support distance
/// `reach` ([`reach`]). All zero for a mesh of no area or without data.
pub fn measure(mesh: &TriMesh, index: &PointIndex, view: Option<&View>, reach: f64) -> Support {
    let surface = Surface::new(faces(mesh));
    let distance = |p: &Vec3| index.nearest(p).map_or(0.0, |(_, d2)| d2.sqrt());
    // Per face: (area, counted, folded, its largest distance, its centroid's distance).
    let per_face: Vec<(f64, bool, bool, f64, f64)> = surface
        .faces
        .par_iter()
        .map(|f| {
            let counted = view.is_none_or(|v| seen(f, &surface, &v.dir));
            let (far, centre) = if counted {
                let far = f.corners.iter().map(distance).fold(0.0, f64::max);
                let centre = distance(&f.centroid);
                (far.max(centre), centre)
            } else {
                (0.0, 0.0)
            };
            (f.area, counted, folded(f, &surface), far, centre)
        })
        .collect();
    let (mut counted, mut unsupported, mut folded_area, mut total) = (0.0, 0.0, 0.0, 0.0);
    let mut max = 0.0f64;
    for &(area, c, fold, far, centre) in &per_face {
        total += area;
        if fold {
            folded_area += area;
        }
        if c {
            counted += area;
            max = max.max(far);
            if centre > reach {
                unsupported += area;
            }
        }
    }
    let pct = |a: f64, of: f64| if of > 0.0 { 100.0 * a / of } else { 0.0 };
    Support {
        unsupported_area_pct: pct(unsupported, counted),
        folded_area_pct: pct(folded_area, total),
        max_excursion: max,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::NodeGrid;
    use crate::model::{Genus, Model};
    use crate::primitive::{Primitive, Superellipsoid};
    use crate::synth;

    fn sphere_mesh(n: usize) -> TriMesh {
        let m = Model::single(Primitive::Superellipsoid(Superellipsoid::sphere(1.0)));
        NodeGrid::new(n, n, Genus::Zero).unwrap().to_trimesh(&m)
    }

    fn sphere_points(n: usize) -> Vec<Vec3> {
        let m = Model::single(Primitive::Superellipsoid(Superellipsoid::sphere(1.0)));
        synth::sample_surface(&m, n, 0.0, 3)
            .unwrap()
            .into_iter()
            .map(|s| s.point)
            .collect()
    }

    /// Random data all over the sphere support all of it but their own holes: `2^(−9)` = 0.2 %
    /// of the area is farther than 3 median spacings from every datum ([`SPACINGS`]), and the
    /// largest hole of n random points has radius about `√(ln n / πρ)` = 0.044 here (ρ = n/4π).
    #[test]
    fn a_sphere_covered_by_data_is_supported_everywhere() {
        let data = sphere_points(20_000);
        let index = PointIndex::new(&data);
        let spacing = view::data_spacing(&data, &index);
        let s = measure(&sphere_mesh(33), &index, None, reach(None, spacing));
        assert!(s.unsupported_area_pct < 0.6, "{s:?}");
        assert_eq!(s.folded_area_pct, 0.0, "{s:?}");
        assert!(s.max_excursion < 0.06, "{s:?}");
    }

    /// Data on the upper half only, seen all round: a point at latitude −φ is `2 sin(φ/2)` from
    /// the nearest datum (the rim at its azimuth), so with reach r the area below latitude
    /// `−φ0 = −2 asin(r/2)` is unsupported: `(1 − sin φ0)/2` of the sphere. The largest
    /// excursion is the pole's, √2. Seen from +z the lower half is not counted at all.
    #[test]
    fn a_half_covered_sphere_has_the_closed_form_unsupported_area() {
        let data: Vec<Vec3> = sphere_points(40_000)
            .into_iter()
            .filter(|p| p.z >= 0.0)
            .collect();
        let index = PointIndex::new(&data);
        let mesh = sphere_mesh(65);
        let r = 0.5;
        let phi0 = 2.0 * (r / 2.0f64).asin();
        let want = 50.0 * (1.0 - phi0.sin());
        let all_round = measure(&mesh, &index, None, r);
        assert!(
            (all_round.unsupported_area_pct - want).abs() < 1.5,
            "{all_round:?} vs {want}"
        );
        assert!(
            (all_round.max_excursion - 2f64.sqrt()).abs() < 0.01,
            "{all_round:?}"
        );
        assert_eq!(all_round.folded_area_pct, 0.0);
        let up = View {
            dir: Vec3::z(),
            strength: 0.67,
        };
        let one_view = measure(&mesh, &index, Some(&up), r);
        assert_eq!(one_view.unsupported_area_pct, 0.0, "{one_view:?}");
        assert!(one_view.max_excursion < 0.05, "{one_view:?}");
    }

    /// An inside-out sphere is folded everywhere.
    #[test]
    fn an_inside_out_mesh_is_all_folded() {
        let mut mesh = sphere_mesh(33);
        for f in &mut mesh.faces {
            f.swap(1, 2);
        }
        let data = sphere_points(2000);
        let s = measure(&mesh, &PointIndex::new(&data), None, 0.1);
        assert!((s.folded_area_pct - 100.0).abs() < 1e-9, "{s:?}");
    }

    /// Two unit spheres one radius apart, as one mesh: each cuts through the other, and the cap
    /// of each inside the other (height 1/2, area π of 4π) is folded: 25 % of the area.
    #[test]
    fn surface_inside_the_solid_is_folded() {
        let a = sphere_mesh(65);
        let mut mesh = a.clone();
        let shift = Vec3::new(0.3, 0.8, 0.52).normalize();
        let base = mesh.vertices.len() as u32;
        mesh.vertices.extend(a.vertices.iter().map(|p| p + shift));
        mesh.faces
            .extend(a.faces.iter().map(|f| f.map(|k| k + base)));
        mesh.normals.clear();
        let data = sphere_points(2000);
        let s = measure(&mesh, &PointIndex::new(&data), None, 0.1);
        assert!((s.folded_area_pct - 25.0).abs() < 0.5, "{s:?}");
    }

    /// A spike of height h out of a covered sphere: unsupported, not folded, and the largest
    /// excursion is the spike's tip, h above the surface.
    #[test]
    fn a_spike_is_unsupported_but_not_folded() {
        let mut mesh = sphere_mesh(33);
        let top = mesh
            .vertices
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.z.total_cmp(&b.1.z))
            .map(|(k, _)| k)
            .unwrap();
        mesh.vertices[top] *= 1.5;
        let data = sphere_points(20_000);
        let index = PointIndex::new(&data);
        let spacing = view::data_spacing(&data, &index);
        let s = measure(&mesh, &index, None, reach(None, spacing));
        assert!(s.unsupported_area_pct > 0.0, "{s:?}");
        assert_eq!(s.folded_area_pct, 0.0, "{s:?}");
        assert!((s.max_excursion - 0.5).abs() < 0.01, "{s:?}");
    }
}
