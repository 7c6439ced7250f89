//! Closed-form oracles for the geometry (spec §10 items 4–6, 8–11, 13, 16–18, 21, 22, 25–28).

use super::fd::{random_alpha, random_deform, random_model, random_se, random_st, rng};
use crate::blend::{Shape, Spline};
use crate::deform::Deformation;
use crate::math::Vec3;
use crate::model::{Genus, Model};
use crate::pose::Pose;
use crate::primitive::{Primitive, Superellipsoid, Supertoroid, Uv};
use rand::Rng;
use std::f64::consts::{FRAC_PI_2, PI};

fn grid_uv(n: usize) -> impl Iterator<Item = Uv> {
    (0..n).flat_map(move |i| {
        (0..n).map(move |j| {
            Uv::new(
                -FRAC_PI_2 + PI * i as f64 / (n - 1) as f64,
                -PI + 2.0 * PI * j as f64 / n as f64,
            )
        })
    })
}

#[test]
fn round_superellipsoid_is_a_sphere_and_ellipsoid() {
    let s = Superellipsoid::sphere(1.7);
    for uv in grid_uv(23) {
        let p = s.position(&uv);
        assert!((p.norm() - 1.7).abs() < 1e-12);
        assert!((s.normal(&uv) - p / 1.7).norm() < 1e-12, "normal = radial");
    }
    let e = Superellipsoid {
        a1: 0.5,
        a2: 2.0,
        a3: 1.3,
        eps1: 1.0,
        eps2: 1.0,
    };
    for uv in grid_uv(17) {
        let p = e.position(&uv);
        let f = (p.x / 0.5).powi(2) + (p.y / 2.0).powi(2) + (p.z / 1.3).powi(2);
        assert!((f - 1.0).abs() < 1e-12);
    }
}

#[test]
fn superellipsoid_implicit_form_poles_and_normals() {
    let mut r = rng(5);
    for _ in 0..100 {
        let s = random_se(&mut r);
        for uv in grid_uv(13) {
            let p = s.position(&uv);
            if p.norm() > 1e-9 {
                assert!((s.inside_outside(&p) - 1.0).abs() < 1e-8, "F(e) = 1");
            }
            let e = s.eval(&uv);
            let cross = e.dv.cross(&e.du);
            let n = s.normal(&uv);
            if cross.norm() > 1e-9 {
                assert!(
                    cross.normalize().dot(&n) > 1.0 - 1e-6,
                    "Barr normal ∥ e_v × e_u"
                );
            }
            assert!(n.dot(&p) >= -1e-12, "star-shaped: n·e ≥ 0");
        }
        for v in [-3.0, -1.0, 0.0, 0.7, PI] {
            assert_eq!(
                s.position(&Uv::new(FRAC_PI_2, v)),
                Vec3::new(0.0, 0.0, s.a3),
                "north pole is one point"
            );
            assert_eq!(
                s.position(&Uv::new(-FRAC_PI_2, v)),
                Vec3::new(0.0, 0.0, -s.a3)
            );
        }
        assert!((s.position(&Uv::new(0.0, 0.0)) - Vec3::new(s.a1, 0.0, 0.0)).norm() < 1e-15);
        assert!((s.position(&Uv::new(0.0, FRAC_PI_2)) - Vec3::new(0.0, s.a2, 0.0)).norm() < 1e-15);
    }
    // ε = 0.1: the pole is still exactly one point (spec §1.4.4).
    let sq = Superellipsoid {
        a1: 1.0,
        a2: 1.0,
        a3: 1.0,
        eps1: 0.1,
        eps2: 0.1,
    };
    assert_eq!(
        sq.position(&Uv::new(FRAC_PI_2, 0.3)),
        Vec3::new(0.0, 0.0, 1.0)
    );
}

#[test]
fn supertoroid_equators_pinch_and_circular_case() {
    let mut r = rng(9);
    for _ in 0..100 {
        let t = random_st(&mut r);
        for j in 0..16 {
            let v = -PI + 2.0 * PI * j as f64 / 16.0;
            let va = crate::math::Angle::new(v);
            let cv = crate::math::spow::spow(va.cos, t.eps2);
            let sv = crate::math::spow::spow(va.sin, t.eps2);
            let outer = t.position(&Uv::new(0.0, v));
            assert!(
                (outer - Vec3::new(t.a1 * cv, t.a2 * sv, 0.0)).norm() < 1e-12,
                "outer equator"
            );
            let top = t.position(&Uv::new(PI / 4.0, v));
            assert!((top.z - t.a3).abs() < 1e-12, "z(π/4) = a3");
            let inner = t.position(&Uv::new(FRAC_PI_2, v));
            let (hx, hy) = t.hole_half_widths();
            assert!(
                (inner - Vec3::new(hx * cv, hy * sv, 0.0)).norm() < 1e-12,
                "inner equator"
            );
            assert_eq!(
                t.position(&Uv::new(-FRAC_PI_2, v)),
                inner,
                "seam rows coincide"
            );
        }
        let closed = Supertoroid {
            a4: 1.0,
            a5: 1.0,
            ..t
        };
        for v in [-3.0, 0.1, 2.0, PI] {
            assert_eq!(
                closed.position(&Uv::new(FRAC_PI_2, v)),
                Vec3::zeros(),
                "pinch point is the origin"
            );
        }
    }
    // Circular torus: centre radius A h/(h+1), tube radius A/(h+1) (radial) and a3 (vertical).
    let (a, h) = (2.0, 3.0);
    let t = Supertoroid {
        a1: a,
        a2: a,
        a3: a / (h + 1.0),
        a4: h,
        a5: h,
        eps1: 1.0,
        eps2: 1.0,
    };
    for uv in grid_uv(19) {
        let p = t.position(&uv);
        let rho = (p.x * p.x + p.y * p.y).sqrt();
        let d = ((rho - a * h / (h + 1.0)).powi(2) + p.z * p.z).sqrt();
        assert!((d - a / (h + 1.0)).abs() < 1e-12);
        if let Some(n) = t.normal(&uv) {
            let centre = Vec3::new(p.x, p.y, 0.0) * (a * h / (h + 1.0) / rho);
            assert!(
                n.dot(&(p - centre).normalize()) > 1.0 - 1e-9,
                "outward normal"
            );
        }
    }
}

#[test]
fn deformation_oracles() {
    let t = Deformation::IDENTITY;
    let e = Vec3::new(0.3, -0.2, 0.5);
    assert_eq!(t.apply(&e, 1.0), e);
    let taper = Deformation {
        taper_x: 0.5,
        taper_y: -0.25,
        ..Deformation::IDENTITY
    };
    let p = taper.apply(&e, 1.0);
    assert!((p - Vec3::new(0.3 * 1.25, -0.2 * (1.0 - 0.125), 0.5)).norm() < 1e-15);
    let bend = Deformation {
        bend_amount: 0.2,
        bend_offset: 0.3,
        bend_extent: 0.7,
        ..Deformation::IDENTITY
    };
    let p = bend.apply(&e, 2.0);
    let beta = PI * 0.7 * (0.25 + 0.3);
    assert!((p - Vec3::new(0.3 + 0.2 * beta.cos(), -0.2, 0.5)).norm() < 1e-15);
    // Deformed a3 column equals (0, 0, ζ) (spec §3.1).
    let mut r = rng(2);
    for _ in 0..50 {
        let d = random_deform(&mut r);
        let s = Primitive::Superellipsoid(random_se(&mut r));
        let uv = Uv::new(r.random_range(-1.5..1.5), r.random_range(-3.0..3.0));
        let ev = s.eval(&uv);
        let de = d.deform_eval(&s, &ev);
        assert!((de.dparams[2] - Vec3::new(0.0, 0.0, ev.zeta)).norm() < 1e-12);
    }
}

#[test]
fn bspline_oracles() {
    let mut r = rng(4);
    for &l in &[2usize, 3, 4, 5, 9] {
        let a = Spline::constant(l, 0.37).unwrap();
        for k in 0..50 {
            let u = -FRAC_PI_2 + PI * k as f64 / 49.0;
            let e = a.eval(u);
            assert!((e.value - 0.37).abs() < 1e-14 && e.du.abs() < 1e-12);
            assert!(e.dknots.iter().all(|g| g.abs() < 1e-12));
        }
        if l < 3 {
            continue;
        }
        for _ in 0..20 {
            let a = random_alpha(&mut r, l);
            let c = a.controls();
            assert_eq!(a.value(-FRAC_PI_2), c[0], "end interpolation");
            assert!((a.value(FRAC_PI_2) - c[l]).abs() < 1e-15);
            let (lo, hi) = c
                .iter()
                .fold((1.0f64, 0.0f64), |(lo, hi), &x| (lo.min(x), hi.max(x)));
            for k in 0..100 {
                let u = -FRAC_PI_2 + PI * (k as f64 + 0.5) / 100.0;
                let e = a.eval(u);
                let sum: f64 = e.dcontrols.iter().sum();
                assert!((sum - 1.0).abs() < 1e-14, "partition of unity");
                assert!(e.dcontrols.iter().all(|w| *w >= -1e-15));
                assert!(
                    e.value >= lo - 1e-14 && e.value <= hi + 1e-14,
                    "convex hull"
                );
                assert!(
                    (e.value - cox_de_boor(&a, u)).abs() < 1e-12,
                    "de Boor = Cox–de Boor"
                );
            }
            // Greville linear precision.
            let g = a.greville();
            let lin = Spline::new(
                g.iter().map(|x| (x + FRAC_PI_2) / PI).collect(),
                a.knots().to_vec(),
            )
            .unwrap();
            for k in 0..30 {
                let u = -FRAC_PI_2 + PI * k as f64 / 29.0;
                assert!((lin.value(u) - (u + FRAC_PI_2) / PI).abs() < 1e-12);
            }
        }
    }
}

/// Independent evaluation of Σ c_i N_{i,2}(u) by the Cox–de Boor recursion.
fn cox_de_boor(a: &Spline, u: f64) -> f64 {
    let k = a.knots();
    let l = k.len();
    let mut t = vec![k[0], k[0]];
    t.extend_from_slice(k);
    t.extend([k[l - 1], k[l - 1]]);
    let n0 = |i: usize| if t[i] <= u && u < t[i + 1] { 1.0 } else { 0.0 };
    let div = |a: f64, b: f64| if b == 0.0 { 0.0 } else { a / b };
    let n1 = |i: usize| {
        div(u - t[i], t[i + 1] - t[i]) * n0(i) + div(t[i + 2] - u, t[i + 2] - t[i + 1]) * n0(i + 1)
    };
    let n2 = |i: usize| {
        div(u - t[i], t[i + 2] - t[i]) * n1(i) + div(t[i + 3] - u, t[i + 3] - t[i + 1]) * n1(i + 1)
    };
    a.controls()
        .iter()
        .enumerate()
        .map(|(i, c)| c * n2(i))
        .sum()
}

#[test]
fn double_knot_is_a_corner_and_sorting_is_harmless() {
    let knots = vec![-FRAC_PI_2, -0.5, 0.2, 0.2, 0.9, FRAC_PI_2];
    let a = Spline::new(vec![0.0, 0.1, 0.9, 0.2, 0.8, 0.3, 1.0], knots).unwrap();
    let h = 1e-9;
    assert!(
        (a.value(0.2 - h) - a.value(0.2 + h)).abs() < 1e-7,
        "continuous at a double knot"
    );
    assert!(
        (a.eval(0.2 - 1e-6).du - a.eval(0.2 + 1e-6).du).abs() > 0.1,
        "α' jumps at a double knot"
    );
    let e = a.eval(-0.5 + 1e-9).du - a.eval(-0.5 - 1e-9).du;
    assert!(e.abs() < 1e-6, "C1 at a simple knot");
    let mut b = a.clone();
    let mut q = b.params();
    let l = 6;
    q[l + 1..].reverse();
    b.set_params(&q);
    b.project();
    for k in 0..40 {
        let u = -1.5 + 3.0 * k as f64 / 39.0;
        assert!((a.value(u) - b.value(u)).abs() < 1e-15);
    }
    let tri = vec![-FRAC_PI_2, 0.1, 0.1, 0.1, FRAC_PI_2];
    assert!(
        Spline::new(vec![0.5; 6], tri).is_err(),
        "triple knot rejected"
    );
}

/// `Spline::linear` is the ramp (u + π/2)/π, exactly (Greville linear precision), for
/// every knot count, and a valid blending function (controls in [0, 1], ends 0 and 1).
#[test]
fn the_linear_blending_function_is_the_ramp() {
    for &l in &[2usize, 3, 5, 9, 17] {
        let a = Spline::linear(l).unwrap();
        a.check().unwrap();
        assert_eq!((a.controls()[0], a.controls()[l]), (0.0, 1.0));
        for k in 0..=60 {
            let u = -FRAC_PI_2 + PI * k as f64 / 60.0;
            let e = a.eval(u);
            assert!(
                (e.value - (u + FRAC_PI_2) / PI).abs() < 1e-14,
                "L {l}, u {u}"
            );
            assert!((e.du - 1.0 / PI).abs() < 1e-12, "L {l}, u {u}: α' {}", e.du);
        }
    }
}

#[test]
fn alpha_one_gives_s1_alpha_zero_gives_s2() {
    let mut r = rng(12);
    for trial in 0..60 {
        let s1 = if trial % 2 == 0 {
            Primitive::Superellipsoid(random_se(&mut r))
        } else {
            Primitive::Supertoroid(random_st(&mut r))
        };
        let s2 = Primitive::Superellipsoid(random_se(&mut r));
        let d = (trial % 3 == 0).then(|| random_deform(&mut r));
        for (c, want) in [(1.0, s1), (0.0, s2)] {
            let shape = Shape::Blend {
                s1,
                s2,
                alpha: Spline::constant(9, c).unwrap().into(),
            };
            let single = Shape::Single { s1: want };
            for uv in grid_uv(9) {
                let a = shape.position(&uv, d.as_ref());
                let b = single.position(&uv, d.as_ref());
                assert!((a - b).norm() < 1e-12);
            }
        }
        // Identical components: J_b = 0.
        let same = Shape::Blend {
            s1: s2,
            s2,
            alpha: random_alpha(&mut r, 5).into(),
        };
        let mut cols = Vec::new();
        same.eval(&Uv::new(0.3, 0.4), d.as_ref(), &mut cols);
        let nb = 9;
        assert!(cols[10..10 + nb].iter().all(|c| c.norm() < 1e-14));
    }
}

#[test]
fn pinched_blend_has_both_poles_at_the_origin() {
    let t = Supertoroid::closed(1.0, 0.6);
    let e = Superellipsoid::sphere(1.0);
    let m = |c: f64| Shape::Blend {
        s1: Primitive::Supertoroid(t),
        s2: Primitive::Superellipsoid(e),
        alpha: Spline::constant(9, c).unwrap().into(),
    };
    for v in [-3.0, 0.0, 1.0, PI] {
        assert_eq!(m(1.0).position(&Uv::new(FRAC_PI_2, v), None), Vec3::zeros());
        assert_eq!(
            m(1.0).position(&Uv::new(-FRAC_PI_2, v), None),
            Vec3::zeros()
        );
        let p = m(0.9).position(&Uv::new(FRAC_PI_2, v), None);
        assert!(
            (p - Vec3::new(0.0, 0.0, 0.1)).norm() < 1e-15,
            "poles at ±0.1·a3"
        );
    }
}

#[test]
fn pole_and_merged_row_jacobians() {
    // Genus 0: Λ at the pole is v-independent on every column except s1's a4, a5 (spec §10.26).
    let mut r = rng(21);
    for trial in 0..30 {
        let mut m = random_model(&mut r, 2 + (trial % 2), false);
        if let Shape::Blend {
            s1: Primitive::Supertoroid(t),
            ..
        } = &mut m.shape
        {
            (t.a4, t.a5) = (1.0, 1.0); // the genus-0 constraint
        }
        let names = m.param_names();
        let mut j0 = Vec::new();
        let mut j1 = Vec::new();
        for u in [FRAC_PI_2, -FRAC_PI_2] {
            m.eval(&Uv::new(u, 0.3), &mut j0);
            m.eval(&Uv::new(u, -2.1), &mut j1);
            for (k, n) in names.iter().enumerate() {
                if n == "s1.a4" || n == "s1.a5" {
                    continue;
                }
                assert!(
                    (j0[k] - j1[k]).norm() < 1e-12,
                    "{n} varies along the pole row"
                );
            }
        }
    }
}

#[test]
fn genus_one_merged_row_positions_and_jacobians_agree() {
    // st + se with c_0 = c_L = 1 (genus 1): s(−π/2, v) = s(π/2, v), and Λ is equal at both rows
    // on every column except blend.c0 and blend.cL (spec §10.27) — also deformed and displaced.
    let mut r = rng(27);
    let (mut ja, mut jb) = (Vec::new(), Vec::new());
    for trial in 0..60 {
        let mut m = random_model(&mut r, 3, trial % 2 == 0);
        m.genus = Genus::One;
        if let Some(alpha) = match &mut m.shape {
            Shape::Blend { alpha, .. } => alpha.as_spline_mut(),
            Shape::Single { .. } => None,
        } {
            let last = alpha.controls().len() - 1;
            alpha.set_control(0, 1.0);
            alpha.set_control(last, 1.0);
        }
        m.displacements =
            (trial % 3 == 0).then(|| super::fd::random_displacements(&mut r, Genus::One));
        assert!(m.check().is_ok(), "a valid genus-1 model: {:?}", m.check());
        let names = m.param_names();
        for _ in 0..8 {
            let v = r.random_range(-PI..PI);
            let (lo, hi) = (Uv::new(-FRAC_PI_2, v), Uv::new(FRAC_PI_2, v));
            assert_eq!(
                m.body_position(&lo),
                m.body_position(&hi),
                "s(−π/2, v) = s(π/2, v)"
            );
            let (a, b) = (m.eval(&lo, &mut ja), m.eval(&hi, &mut jb));
            assert_eq!(a.x, b.x);
            let last_c = format!(
                "blend.c{}",
                names.iter().filter(|n| n.starts_with("blend.c")).count() - 1
            );
            for (k, n) in names.iter().enumerate() {
                if n == "blend.c0" || *n == last_c {
                    continue;
                }
                assert!(
                    (ja[k] - jb[k]).norm() <= 1e-12 * (1.0 + ja[k].norm()),
                    "{n}: {:?} vs {:?}",
                    ja[k],
                    jb[k]
                );
            }
        }
    }
}

#[test]
fn rotation_matrix_and_b_matrix_identities() {
    let mut r = rng(8);
    for _ in 0..100 {
        let pose = random_pose_unit(&mut r);
        let rm = pose.rotation_matrix();
        assert!((rm.transpose() * rm - crate::math::Mat3::identity()).norm() < 1e-12);
        assert!((rm.determinant() - 1.0).abs() < 1e-12);
        let neg = Pose {
            rotation: pose.rotation.map(|x| -x),
            ..pose
        };
        assert!((neg.rotation_matrix() - rm).norm() < 1e-12, "R(θ) = R(−θ)");
        let p = Vec3::new(
            r.random_range(-1.0..1.0),
            r.random_range(-1.0..1.0),
            r.random_range(-1.0..1.0),
        );
        let b = pose.b_matrix(&rm, &pose.g_matrix(), &p);
        let th = nalgebra::Vector4::from(pose.rotation);
        assert!((b * th).norm() < 1e-12, "B θ = 0");
        let f = Vec3::new(0.3, -0.7, 1.1);
        let lhs = b.transpose() * f;
        let rhs = pose.g_matrix().transpose() * p.cross(&(rm.transpose() * f));
        assert!((lhs - rhs).norm() < 1e-12, "torque identity");
    }
}

fn random_pose_unit(r: &mut rand_chacha::ChaCha8Rng) -> Pose {
    super::fd::random_pose(r)
}

#[test]
fn model_validation_names_fields() {
    let mut m = Model::single(Primitive::Superellipsoid(Superellipsoid {
        eps1: 0.0,
        ..Superellipsoid::sphere(1.0)
    }));
    assert!(m.check().unwrap_err().to_string().contains("shape.s1.eps1"));
    m.shape = Shape::Single {
        s1: Primitive::Superellipsoid(Superellipsoid {
            a2: -1.0,
            ..Superellipsoid::sphere(1.0)
        }),
    };
    assert!(m.check().unwrap_err().to_string().contains("shape.s1.a2"));
    let mut t = Model::single(Primitive::Supertoroid(Supertoroid {
        a4: 0.5,
        ..Supertoroid::closed(1.0, 0.3)
    }));
    assert!(t.check().unwrap_err().to_string().contains("hole_x"));
    t.genus = Genus::Zero;
    t.shape = Shape::Single {
        s1: Primitive::Supertoroid(Supertoroid::closed(1.0, 0.3)),
    };
    assert!(t.check().is_err(), "a single supertoroid has genus 1");
}
