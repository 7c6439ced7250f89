//! Sampling an object's surface: the union of placed models, as [`crate::synth`] samples one
//! model, and a small gallery of objects of several parts with known truth.

use super::{part_meshes, Object};
use crate::gallery::se;
use crate::math::Vec3;
use crate::mesh::NodeGrid;
use crate::model::Model;
use crate::primitive::{Primitive, Supertoroid};
use crate::synth::{sample_view, SampleError};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Node grid of the part meshes a full scan is drawn from (area-uniform on the mesh).
const SURFACE_RESOLUTION: usize = 257;
/// Node grid of the meshes that decide whether a sample lies inside another part or behind it.
const TEST_RESOLUTION: usize = 65;

/// `n` area-uniform samples of the union's surface with Gaussian noise σ: each part's surface
/// sampled in proportion to its area (uniform on a 257 × 257 node mesh of it), the samples inside
/// another part dropped, `n` of the rest chosen at random, then the noise added.
pub fn sample_union_surface(
    object: &Object,
    n: usize,
    sigma: f64,
    seed: u64,
) -> Result<Vec<Vec3>, SampleError> {
    sample_union(object, n, sigma, seed, None)
}

/// `n` hits of an orthographic scanner placed in direction `view` ([`sample_view`]) on the
/// union (fewer when its rays keep missing): each part scanned with a share in proportion to
/// its area, the hits inside another part or hidden behind one (the ray from the hit toward
/// the scanner crosses it) dropped, `n` of the rest chosen at random, then Gaussian noise σ
/// added.
pub fn sample_union_view(
    object: &Object,
    n: usize,
    view: [f64; 3],
    sigma: f64,
    seed: u64,
) -> Result<Vec<Vec3>, SampleError> {
    sample_union(object, n, sigma, seed, Some(view))
}

fn sample_union(
    object: &Object,
    n: usize,
    sigma: f64,
    seed: u64,
    view: Option<[f64; 3]>,
) -> Result<Vec<Vec3>, SampleError> {
    use rand::seq::SliceRandom;
    if !(sigma >= 0.0 && sigma.is_finite()) {
        return Err(SampleError::BadNoise(sigma));
    }
    let meshes = part_meshes(&object.parts, TEST_RESOLUTION, TEST_RESOLUTION)
        .expect("the test resolution is valid");
    // Parts overlap, so more are drawn than kept: at most three draws, each scaled up by
    // what the last one lost, then n of them chosen at random.
    let mut asked = n;
    let mut out = Vec::new();
    for _ in 0..3 {
        out = union_draw(object, &meshes, asked, seed, view)?;
        if out.len() >= n || out.is_empty() {
            break;
        }
        asked = (asked as f64 * 1.1 * n as f64 / out.len() as f64).ceil() as usize;
    }
    let mut r = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    out.shuffle(&mut r);
    out.truncate(n);
    for p in &mut out {
        *p = crate::synth::add_noise(*p, sigma, &mut r);
    }
    Ok(out)
}

/// Noise-free samples of each part in proportion to its area (`n` in all), less those inside
/// another part or (for a view) hidden behind one.
fn union_draw(
    object: &Object,
    meshes: &[crate::mesh::TriMesh],
    n: usize,
    seed: u64,
    view: Option<[f64; 3]>,
) -> Result<Vec<Vec3>, SampleError> {
    let areas: Vec<f64> = meshes.iter().map(|m| m.area()).collect();
    let total: f64 = areas.iter().sum();
    let dir = view.map(|v| Vec3::from(v).normalize());
    let mut out = Vec::with_capacity(n);
    for (k, part) in object.parts.iter().enumerate() {
        let nk = (n as f64 * areas[k] / total).round() as usize;
        let s = seed.wrapping_add(k as u64);
        let samples: Vec<Vec3> = match view {
            // Uniform on a fine mesh of the part: `sample_surface`'s draw, uniform in (u, v)
            // within each cell, leaves gaps where the squareness packs a cell's area near one
            // side (the wall of a flat-ended cylinder).
            None => {
                let fine = NodeGrid::new(SURFACE_RESOLUTION, SURFACE_RESOLUTION, part.genus)
                    .expect("a valid resolution");
                fine.to_trimesh(part).area_samples(nk, s)
            }
            Some(v) => sample_view(part, nk, v, 0.0, s)?
                .into_iter()
                .map(|s| s.point)
                .collect(),
        };
        let others = || meshes.iter().enumerate().filter(move |(j, _)| *j != k);
        out.extend(samples.into_iter().filter(|p| {
            others().all(|(_, m)| !m.contains(p))
                && dir.is_none_or(|d| others().all(|(_, m)| !hides(m, p, &d)))
        }));
    }
    Ok(out)
}

/// Whether the ray from `p` toward a scanner in direction `d` crosses mesh `m`.
fn hides(m: &crate::mesh::TriMesh, p: &Vec3, d: &Vec3) -> bool {
    m.faces
        .iter()
        .any(|f| crate::mesh::ray_distance(p, d, f.map(|i| m.vertices[i as usize])).is_some())
}

fn placed(p: Primitive, center: [f64; 3], rotation: [f64; 4]) -> Model {
    let mut m = Model::single(p);
    m.pose.center = center;
    m.pose.rotation = rotation;
    m
}

/// The quarter turn about x (a ring in the xy-plane stands up in the xz-plane).
const QUARTER_X: [f64; 4] = [
    std::f64::consts::FRAC_1_SQRT_2,
    std::f64::consts::FRAC_1_SQRT_2,
    0.0,
    0.0,
];
const NO_TURN: [f64; 4] = [1.0, 0.0, 0.0, 0.0];

/// Objects of several parts with known truth: (name, object).
/// - `cup`: a round-edged cylinder (radius 0.6, height 1.6) with a ring handle (outer radius
///   0.4, tube 0.12) standing in the xz-plane, its inner third inside the body;
/// - `hammer`: a thin cylinder (radius 0.08, length 1.6) and a box head (0.7 × 0.24 × 0.24)
///   across its top;
/// - `snowman`: three balls (radii 0.6, 0.45, 0.3) in a row, each overlapping the next.
pub fn objects() -> Vec<(&'static str, Object)> {
    let ring = Supertoroid {
        a1: 0.4,
        a2: 0.4,
        a3: 0.12,
        a4: 2.3,
        a5: 2.3,
        eps1: 1.0,
        eps2: 1.0,
    };
    let ball = |r: f64, z: f64| placed(se(r, r, r, 1.0, 1.0), [0.0, 0.0, z], NO_TURN);
    vec![
        (
            "cup",
            Object::new(vec![
                placed(se(0.6, 0.6, 0.8, 0.2, 1.0), [0.0; 3], NO_TURN),
                placed(Primitive::Supertoroid(ring), [0.75, 0.0, 0.0], QUARTER_X),
            ]),
        ),
        (
            "hammer",
            Object::new(vec![
                placed(se(0.08, 0.08, 0.8, 0.2, 1.0), [0.0; 3], NO_TURN),
                placed(se(0.35, 0.12, 0.12, 0.2, 0.2), [0.0, 0.0, 0.8], NO_TURN),
            ]),
        ),
        (
            "snowman",
            Object::new(vec![ball(0.6, 0.0), ball(0.45, 0.85), ball(0.3, 1.5)]),
        ),
    ]
}

/// An object of [`objects`] by name.
pub fn object_by_name(name: &str) -> Option<Object> {
    objects()
        .into_iter()
        .find(|(n, _)| *n == name)
        .map(|(_, o)| o)
}
