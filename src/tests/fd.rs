//! Finite-difference checks. Convention: central differences with step h (stated per test) and
//! the tolerance `|analytic − fd| ≤ tol·(1 + |analytic|)`, i.e. relative for large values.

use crate::blend::{Shape, Spline};
use crate::deform::Deformation;
use crate::displacement::Displacements;
use crate::math::Vec3;
use crate::mesh::NodeGrid;
use crate::model::{Genus, Model};
use crate::pose::Pose;
use crate::primitive::{Primitive, Superellipsoid, Supertoroid, Uv};
use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};

pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

pub fn close(a: &Vec3, b: &Vec3, tol: f64) -> bool {
    (a - b).norm() <= tol * (1.0 + a.norm())
}

pub fn random_se(r: &mut ChaCha8Rng) -> Superellipsoid {
    Superellipsoid {
        a1: r.random_range(0.2..3.0),
        a2: r.random_range(0.2..3.0),
        a3: r.random_range(0.2..3.0),
        eps1: r.random_range(0.1..2.0),
        eps2: r.random_range(0.1..2.0),
    }
}

pub fn random_st(r: &mut ChaCha8Rng) -> Supertoroid {
    Supertoroid {
        a1: r.random_range(0.2..3.0),
        a2: r.random_range(0.2..3.0),
        a3: r.random_range(0.2..3.0),
        a4: r.random_range(1.0..4.0),
        a5: r.random_range(1.0..4.0),
        eps1: r.random_range(0.1..2.0),
        eps2: r.random_range(0.1..2.0),
    }
}

pub fn random_alpha(r: &mut ChaCha8Rng, l: usize) -> Spline {
    let mut inner: Vec<f64> = (0..l - 2)
        .map(|_| r.random_range(-FRAC_PI_2 + 0.05..FRAC_PI_2 - 0.05))
        .collect();
    inner.sort_by(f64::total_cmp);
    let mut knots = vec![-FRAC_PI_2];
    knots.extend(inner);
    knots.push(FRAC_PI_2);
    let controls = (0..=l).map(|_| r.random_range(0.0..1.0)).collect();
    let mut b = Spline::new(controls, knots).expect("valid random blend");
    b.project();
    b
}

pub fn random_pose(r: &mut ChaCha8Rng) -> Pose {
    let axis = Vector3::new(
        r.random_range(-1.0..1.0),
        r.random_range(-1.0..1.0),
        r.random_range(-1.0..1.0),
    );
    let q = UnitQuaternion::from_scaled_axis(axis * 2.0);
    Pose::new(
        Vec3::new(
            r.random_range(-2.0..2.0),
            r.random_range(-2.0..2.0),
            r.random_range(-2.0..2.0),
        ),
        q,
    )
}

pub fn random_deform(r: &mut ChaCha8Rng) -> Deformation {
    Deformation {
        taper_x: r.random_range(-0.9..0.9),
        taper_y: r.random_range(-0.9..0.9),
        bend_amount: r.random_range(-0.5..0.5),
        bend_offset: r.random_range(-1.0..1.0),
        bend_extent: r.random_range(0.05..1.0),
    }
}

/// A random model of one of four kinds: se, st, se+se, st+se; with or without deformation.
pub fn random_model(r: &mut ChaCha8Rng, kind: usize, deform: bool) -> Model {
    let l = [3, 4, 5, 9][r.random_range(0..4)];
    let shape = match kind % 4 {
        0 => Shape::Single {
            s1: Primitive::Superellipsoid(random_se(r)),
        },
        1 => Shape::Single {
            s1: Primitive::Supertoroid(random_st(r)),
        },
        2 => Shape::Blend {
            s1: Primitive::Superellipsoid(random_se(r)),
            s2: Primitive::Superellipsoid(random_se(r)),
            alpha: random_alpha(r, l).into(),
        },
        _ => Shape::Blend {
            s1: Primitive::Supertoroid(random_st(r)),
            s2: Primitive::Superellipsoid(random_se(r)),
            alpha: random_alpha(r, l).into(),
        },
    };
    let genus = if kind % 4 == 1 {
        Genus::One
    } else {
        Genus::Zero
    };
    let pose = random_pose(r);
    let deformation = deform.then(|| random_deform(r));
    // One model in three carries random local displacements.
    let displacements = (r.random_range(0..3) == 0).then(|| random_displacements(r, genus));
    Model {
        pose,
        genus,
        shape,
        deformation,
        displacements,
    }
}

/// Random displacements (components in ±0.2) on a random grid (4..=12 × 4..=12) of `genus`.
pub fn random_displacements(r: &mut ChaCha8Rng, genus: Genus) -> Displacements {
    let grid = NodeGrid::new(r.random_range(4..=12), r.random_range(4..=12), genus)
        .expect("valid random grid");
    let d = (0..grid.n_nodes())
        .map(|_| Vec3::from_fn(|_, _| r.random_range(-0.2..0.2)))
        .collect();
    Displacements::new(grid, d).expect("finite random displacements")
}

/// Checks every Jacobian column and both tangents of `m` at (u, v) against central differences.
pub fn check_model_at(m: &Model, u: f64, v: f64, h: f64, tol: f64) {
    let mut jac = Vec::new();
    let uv = Uv::new(u, v);
    let e = m.eval(&uv, &mut jac);
    assert!(
        close(&e.x, &m.position(&uv), 1e-12),
        "eval and position agree"
    );
    let q = m.params();
    let names = m.param_names();
    assert_eq!(jac.len(), q.len());
    for k in 0..q.len() {
        let at = |d: f64| {
            let mut mm = m.clone();
            let mut qq = q.clone();
            qq[k] += d;
            mm.set_params(&qq);
            mm.position(&uv)
        };
        let fd = (at(h) - at(-h)) / (2.0 * h);
        assert!(
            close(&jac[k], &fd, tol),
            "column {} at u={u}, v={v}: analytic {:?} fd {:?}\nmodel {m:?}",
            names[k],
            jac[k],
            fd
        );
    }
    let fu = (m.position(&Uv::new(u + h, v)) - m.position(&Uv::new(u - h, v))) / (2.0 * h);
    let fv = (m.position(&Uv::new(u, v + h)) - m.position(&Uv::new(u, v - h))) / (2.0 * h);
    assert!(
        close(&e.xu, &fu, tol),
        "x_u at u={u} v={v}: {:?} vs {:?} {m:?}",
        e.xu,
        fu
    );
    assert!(
        close(&e.xv, &fv, tol),
        "x_v at u={u} v={v}: {:?} vs {:?}",
        e.xv,
        fv
    );
}

#[test]
fn model_jacobian_matches_fd_at_random_parameters() {
    let mut r = rng(7);
    for trial in 0..400 {
        let m = random_model(&mut r, trial, trial % 3 == 0);
        let u = r.random_range(-FRAC_PI_2 + 0.01..FRAC_PI_2 - 0.01);
        let v = r.random_range(-PI..PI);
        check_model_at(&m, u, v, 1e-6, 2e-5);
    }
}

#[test]
fn model_jacobian_matches_fd_near_poles_seams_and_singular_rows() {
    let mut r = rng(11);
    let us = [
        -FRAC_PI_2 + 1e-3,
        FRAC_PI_2 - 1e-3,
        1e-3,
        -1e-3,
        PI / 4.0 + 1e-3,
        -PI / 4.0 - 1e-3,
    ];
    let vs = [
        PI - 1e-3,
        -PI + 1e-3,
        1e-3,
        FRAC_PI_2 - 1e-3,
        -FRAC_PI_2 + 1e-3,
    ];
    for trial in 0..80 {
        let m = random_model(&mut r, trial, trial % 2 == 0);
        for &u in &us {
            for &v in &vs {
                // Near a singular row with ε ≪ 1, d/dθ varies like |x|^(ε−2): use a smaller step.
                check_model_at(&m, u, v, 1e-7, 1e-4);
            }
        }
    }
}

#[test]
fn knot_derivatives_match_fd_with_coincident_knots() {
    let mut r = rng(3);
    for &l in &[3usize, 4, 5, 9] {
        for _ in 0..50 {
            let mut a = random_alpha(&mut r, l);
            if l >= 5 {
                // Make a double knot (a C0 corner) and check derivatives away from it.
                let mut k = a.knots().to_vec();
                k[2] = k[3];
                a = Spline::new(a.controls().to_vec(), k).expect("double knot is valid");
            }
            let q = a.params();
            for _ in 0..20 {
                let u = r.random_range(-FRAC_PI_2..FRAC_PI_2);
                if a.knots().iter().any(|k| (k - u).abs() < 1e-4) {
                    continue;
                }
                let ev = a.eval(u);
                let h = 1e-7;
                for j in 0..l - 2 {
                    let at = |d: f64| {
                        let mut b = a.clone();
                        let mut qq = q.clone();
                        qq[l + 1 + j] += d;
                        b.set_params(&qq);
                        b.value(u)
                    };
                    let fd = (at(h) - at(-h)) / (2.0 * h);
                    assert!(
                        (ev.dknots[j] - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                        "L={l} knot {j} u={u}: {} vs {fd}",
                        ev.dknots[j]
                    );
                }
                for i in 0..=l {
                    let mut b = a.clone();
                    let mut qq = q.clone();
                    qq[i] += 1.0;
                    b.set_params(&qq);
                    let exact = b.value(u) - ev.value; // α is linear in c: the difference is the basis value
                    let an = if (ev.first_control..ev.first_control + 3).contains(&i) {
                        ev.dcontrols[i - ev.first_control]
                    } else {
                        0.0
                    };
                    assert!((an - exact).abs() < 1e-12, "dα/dc{i}");
                }
                let fdu = (a.value(u + h) - a.value(u - h)) / (2.0 * h);
                assert!((ev.du - fdu).abs() < 1e-5 * (1.0 + fdu.abs()), "α' at {u}");
            }
        }
    }
}
