//! Mesh tests (spec §10 item 31): counts, Euler characteristic, manifoldness, orientation,
//! exact poles — over a grid of shapes including ε = 0.1 and the pinched state.

use crate::blend::{Shape, Spline};
use crate::mesh::{NodeGrid, TriMesh};
use crate::model::{Genus, Model};
use crate::primitive::{Primitive, Superellipsoid, Supertoroid};
use std::collections::HashMap;

fn assert_closed_manifold(m: &TriMesh, chi: i64) {
    assert_eq!(m.euler_characteristic(), chi);
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    for f in &m.faces {
        for k in 0..3 {
            *directed.entry((f[k], f[(k + 1) % 3])).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &directed {
        assert_eq!(n, 1, "directed edge used once (consistent orientation)");
        assert_eq!(
            directed.get(&(b, a)),
            Some(&1),
            "every edge shared by exactly two faces"
        );
    }
    assert!(m.signed_volume() > 0.0, "outward orientation");
}

/// No two vertices at the same position: the fold merged every pole and seam copy.
fn assert_no_duplicate_vertices(m: &TriMesh) {
    let mut seen = std::collections::HashSet::new();
    for v in &m.vertices {
        let key = v.map(|x| if x == 0.0 { 0u64 } else { x.to_bits() });
        assert!(
            seen.insert((key.x, key.y, key.z)),
            "duplicated vertex {v:?}"
        );
    }
}

fn shapes() -> Vec<Model> {
    let mut out = Vec::new();
    for &e in &[0.1, 0.5, 1.0, 1.9] {
        let se = Superellipsoid {
            a1: 1.0,
            a2: 0.7,
            a3: 1.4,
            eps1: e,
            eps2: e,
        };
        out.push(Model::single(Primitive::Superellipsoid(se)));
        let st = Supertoroid {
            a1: 1.0,
            a2: 1.2,
            a3: 0.4,
            a4: 2.5,
            a5: 3.0,
            eps1: e,
            eps2: e,
        };
        out.push(Model::single(Primitive::Supertoroid(st)));
        let mut alpha = Spline::constant(9, 0.0).unwrap();
        let mut q = alpha.params();
        q[5] = 1.0;
        alpha.set_params(&q);
        out.push(Model {
            shape: Shape::Blend {
                s1: Primitive::Superellipsoid(Superellipsoid::sphere(1.0)),
                s2: Primitive::Superellipsoid(se),
                alpha: alpha.into(),
            },
            ..Model::single(Primitive::Superellipsoid(se))
        });
    }
    out
}

#[test]
fn folded_meshes_are_closed_oriented_manifolds() {
    for m in shapes() {
        for (nu, nv) in [(17, 17), (16, 12), (4, 4), (40, 9)] {
            let g = NodeGrid::new(nu, nv, m.genus).unwrap();
            let mesh = g.to_trimesh(&m);
            assert_eq!(mesh.vertices.len(), g.n_nodes());
            let chi = if m.genus == Genus::Zero { 2 } else { 0 };
            assert_closed_manifold(&mesh, chi);
            assert_no_duplicate_vertices(&mesh);
        }
    }
}

#[test]
fn node_counts_and_exact_poles() {
    let g = NodeGrid::new(17, 17, Genus::Zero).unwrap();
    assert_eq!(g.n_nodes(), 15 * 16 + 2);
    assert_eq!(g.refold(Genus::One).n_nodes(), 16 * 16);
    assert_eq!(
        g.refold(Genus::One).refold(Genus::Zero),
        g,
        "refold is reversible"
    );
    let m = Model::single(Primitive::Superellipsoid(Superellipsoid {
        a1: 1.0,
        a2: 1.0,
        a3: 2.0,
        eps1: 0.1,
        eps2: 0.1,
    }));
    let mesh = g.to_trimesh(&m);
    assert_eq!(mesh.vertices[0], crate::math::Vec3::new(0.0, 0.0, -2.0));
    assert_eq!(
        mesh.vertices[g.n_nodes() - 1],
        crate::math::Vec3::new(0.0, 0.0, 2.0)
    );
}

#[test]
fn pinched_sphere_mesh_is_still_a_sphere_and_refolds_seamlessly() {
    let m = Model {
        shape: Shape::Blend {
            s1: Primitive::Supertoroid(Supertoroid::closed(1.0, 0.5)),
            s2: Primitive::Superellipsoid(Superellipsoid::sphere(1.0)),
            alpha: Spline::constant(9, 1.0).unwrap().into(),
        },
        ..Model::single(Primitive::Superellipsoid(Superellipsoid::sphere(1.0)))
    };
    let g0 = NodeGrid::new(17, 17, Genus::Zero).unwrap();
    assert_closed_manifold(&g0.to_trimesh(&m), 2);
    let g1 = g0.refold(Genus::One);
    let p0: Vec<_> = (0..17)
        .flat_map(|i| (0..17).map(move |j| (i, j)))
        .map(|(i, j)| m.position(&g0.uv(i, j)))
        .collect();
    let p1: Vec<_> = (0..17)
        .flat_map(|i| (0..17).map(move |j| (i, j)))
        .map(|(i, j)| m.position(&g1.uv(i, j)))
        .collect();
    assert_eq!(p0, p1, "refolding moves no grid point");
    // Every node of the torus folding is where the sphere folding had it.
    for id in 0..g1.n_nodes() {
        let (i, j) = g1.representative(id);
        assert_eq!(m.position(&g1.node_uv(id)), m.position(&g0.uv(i, j)));
    }
}

/// The node positions, computed with shared row and column trigonometry, are `Model::position`
/// at each node's material point bit for bit (random models of every kind, deformed or not,
/// with displacements).
#[test]
fn node_positions_equal_the_model_positions_at_the_nodes() {
    let mut r = crate::tests::fd::rng(12);
    for trial in 0..24 {
        let m = crate::tests::fd::random_model(&mut r, trial, trial % 2 == 0);
        for (nu, nv) in [(17, 17), (5, 9)] {
            let g = NodeGrid::new(nu, nv, m.genus).unwrap();
            for (id, p) in g.node_positions(&m).iter().enumerate() {
                let want = m.position(&g.node_uv(id));
                assert_eq!(p.map(f64::to_bits), want.map(f64::to_bits), "{trial} {id}");
            }
        }
    }
}

/// `TriMesh::area_samples` draws faces by area and points uniformly in them: of two triangles
/// of areas 1/2 and 3/2 the first gets 1/4 of 40 000 samples (binomial σ = 0.2 %), every sample
/// lies in its triangle, and the first triangle's samples have their mean at its centroid
/// (1/3, 1/3) within 0.01 (σ of a coordinate's mean ≈ 0.24/√10 000).
#[test]
fn area_samples_are_uniform_by_area() {
    use nalgebra::Vector3;
    let mesh = TriMesh {
        vertices: vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(-1.0, 0.0, 0.0),
            Vector3::new(-1.0, -3.0, 0.0),
        ],
        normals: Vec::new(),
        // Legs 1 × 1 at the origin; legs 1 × 3 at (−1, 0), hypotenuse y = 3x.
        faces: vec![[0, 1, 2], [0, 4, 3]],
    };
    assert!((mesh.area() - 2.0).abs() < 1e-12, "{}", mesh.area());
    let s = mesh.area_samples(40_000, 5);
    assert_eq!(s.len(), 40_000);
    let first: Vec<_> = s.iter().filter(|p| p.x > 0.0 || p.y > 0.0).collect();
    let share = first.len() as f64 / s.len() as f64;
    assert!((share - 0.25).abs() < 0.01, "{share}");
    let eps = 1e-12;
    for p in &s {
        assert_eq!(p.z, 0.0);
        let in_first = p.x >= -eps && p.y >= -eps && p.x + p.y <= 1.0 + eps;
        let in_second = p.x >= -1.0 - eps && p.y <= eps && p.y >= 3.0 * p.x - eps;
        assert!(in_first || in_second, "{p:?}");
    }
    let mean = first.iter().fold(Vector3::zeros(), |m, p| m + **p) / first.len() as f64;
    assert!(
        (mean.x - 1.0 / 3.0).abs() < 0.01 && (mean.y - 1.0 / 3.0).abs() < 0.01,
        "{mean:?}"
    );
    assert!(TriMesh::default().area_samples(10, 1).is_empty());
}
