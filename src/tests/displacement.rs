//! Local displacements (spec §5.3–5.4): finite differences of the d block and of B with d ≠ 0,
//! closed-form oracles (d = 0, constant d, exact nodal values), the membrane stiffness and refolding.

use super::fd::{check_model_at, close, random_displacements, random_model, rng};
use crate::displacement::{
    element_matrices, membrane_stiffness, membrane_stiffness_scalar, Displacements,
};
use crate::math::Vec3;
use crate::mesh::NodeGrid;
use crate::model::{Genus, Model};
use crate::primitive::Uv;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};

/// A random model (any of the four kinds, deformed or not) that always carries displacements.
fn displaced_model(r: &mut ChaCha8Rng, trial: usize) -> Model {
    let mut m = random_model(r, trial, trial.is_multiple_of(3));
    m.displacements = Some(random_displacements(r, m.genus));
    m
}

fn random_vec(r: &mut ChaCha8Rng) -> Vec3 {
    Vec3::from_fn(|_, _| r.random_range(-1.0..1.0))
}

#[test]
fn displacement_and_rotation_columns_match_fd_at_random_points() {
    let mut r = rng(31);
    for trial in 0..200 {
        let m = displaced_model(&mut r, trial);
        let u = r.random_range(-FRAC_PI_2 + 0.01..FRAC_PI_2 - 0.01);
        let v = r.random_range(-PI..PI);
        check_model_at(&m, u, v, 1e-6, 2e-5);
    }
}

#[test]
fn displacement_columns_match_fd_near_poles_seams_and_the_merged_row() {
    let mut r = rng(32);
    // Pole cells (genus 0), the joined row (genus 1: u → ±π/2 approach the same nodes), the v seam.
    let us = [-FRAC_PI_2 + 1e-3, FRAC_PI_2 - 1e-3, 1e-3, -PI / 4.0 - 1e-3];
    let vs = [PI - 1e-3, -PI + 1e-3, 1e-3, -FRAC_PI_2 + 1e-3];
    for trial in 0..60 {
        let m = displaced_model(&mut r, trial);
        for &u in &us {
            for &v in &vs {
                check_model_at(&m, u, v, 1e-7, 1e-4);
            }
        }
    }
}

#[test]
fn zero_displacements_change_nothing() {
    let mut r = rng(33);
    let (mut j0, mut j1) = (Vec::new(), Vec::new());
    for trial in 0..60 {
        let mut m = random_model(&mut r, trial, trial % 2 == 0);
        m.displacements = None;
        let mut md = m.clone();
        let grid = random_displacements(&mut r, m.genus).grid();
        md.displacements = Some(Displacements::zeros(grid));
        let n = m.params().len();
        assert_eq!(md.params().len(), n + 3 * grid.n_nodes());
        assert_eq!(md.param_names()[n], "d.0.x");
        for _ in 0..10 {
            let uv = Uv::new(
                r.random_range(-FRAC_PI_2..FRAC_PI_2),
                r.random_range(-PI..PI),
            );
            let (a, b) = (m.eval(&uv, &mut j0), md.eval(&uv, &mut j1));
            assert_eq!(a, b, "position and tangents");
            assert_eq!(j0[..], j1[..n], "every other column");
            assert_eq!(m.tangents(&uv), md.tangents(&uv));
            assert_eq!(m.body_position(&uv), md.body_position(&uv));
            // The d block is R·N_k: its columns sum to R per component.
            let rm = m.pose.rotation_matrix();
            for c in 0..3 {
                let sum: Vec3 = j1[n + c..].iter().step_by(3).sum();
                assert!((sum - rm.column(c)).norm() < 1e-14, "Σ_k N_k = 1");
            }
            let nonzero = j1[n..].iter().filter(|c| c.norm() > 0.0).count();
            assert!(nonzero <= 12, "at most the 4 cell nodes × 3");
        }
    }
}

#[test]
fn constant_displacement_translates_the_body_shape() {
    let mut r = rng(34);
    for trial in 0..60 {
        let mut m = random_model(&mut r, trial, trial % 2 == 1);
        m.displacements = None;
        let c = random_vec(&mut r);
        let grid = random_displacements(&mut r, m.genus).grid();
        let mut md = m.clone();
        md.displacements = Some(Displacements::from_fn(grid, |_| c));
        let rm = m.pose.rotation_matrix();
        for _ in 0..10 {
            let uv = Uv::new(
                r.random_range(-FRAC_PI_2..FRAC_PI_2),
                r.random_range(-PI..PI),
            );
            let (a, b) = (m.tangents(&uv), md.tangents(&uv));
            assert!((b.body - (a.body + c)).norm() < 1e-14, "p = s + c");
            assert!((b.x - (a.x + rm * c)).norm() < 1e-13, "x shifted by R c");
            assert!(
                (b.xu - a.xu).norm() < 1e-12 * (1.0 + a.xu.norm()),
                "d_u = 0"
            );
            assert!(
                (b.xv - a.xv).norm() < 1e-12 * (1.0 + a.xv.norm()),
                "d_v = 0"
            );
        }
    }
}

#[test]
fn interpolation_is_exact_at_every_grid_point() {
    let mut r = rng(35);
    for genus in [Genus::Zero, Genus::One] {
        for _ in 0..20 {
            let d = random_displacements(&mut r, genus);
            let g = d.grid();
            for i in 0..g.nu() {
                for j in 0..g.nv() {
                    let want = d.values()[g.node_id(i, j)];
                    assert_eq!(d.value(&g.uv(i, j)), want, "grid point ({i}, {j})");
                }
            }
            // Pole rows are one point for every v (genus 0), the joined rows agree (genus 1).
            for _ in 0..10 {
                let v = r.random_range(-PI..PI);
                let (s, n) = (
                    d.value(&Uv::new(-FRAC_PI_2, v)),
                    d.value(&Uv::new(FRAC_PI_2, v)),
                );
                match genus {
                    Genus::Zero => {
                        assert_eq!(s, d.values()[0]);
                        assert_eq!(n, d.values()[g.n_nodes() - 1]);
                    }
                    Genus::One => {
                        assert!((s - n).norm() < 1e-15);
                        // u wraps with period π on the torus folding.
                        let du = r.random_range(0.0..0.5);
                        let (a, b) = (
                            d.value(&Uv::new(FRAC_PI_2 + du, v)),
                            d.value(&Uv::new(-FRAC_PI_2 + du, v)),
                        );
                        assert!((a - b).norm() < 1e-12, "genus 1 wraps in u");
                    }
                }
                // The v seam: v = −π and v = π are the same point.
                let u = r.random_range(-FRAC_PI_2..FRAC_PI_2);
                let (a, b) = (d.value(&Uv::new(u, -PI)), d.value(&Uv::new(u, PI)));
                assert!((a - b).norm() < 1e-15);
            }
        }
    }
}

#[test]
fn element_matrices_and_membrane_stiffness() {
    let (me, ke) = element_matrices(0.3, 0.7);
    let total: f64 = me.iter().flatten().sum();
    assert!((total - 0.3 * 0.7).abs() < 1e-15, "Σ M_e = cell area");
    for a in 0..4 {
        assert!(
            ke[a].iter().sum::<f64>().abs() < 1e-15,
            "K_e row sums are 0"
        );
        for b in 0..4 {
            assert_eq!(ke[a][b], ke[b][a]);
            assert_eq!(me[a][b], me[b][a]);
        }
    }
    for (nu, nv, genus) in [(4, 4, Genus::Zero), (7, 9, Genus::Zero), (6, 5, Genus::One)] {
        let g = NodeGrid::new(nu, nv, genus).unwrap();
        let k = membrane_stiffness(&g, 1.3, 0.4);
        assert_eq!(k.nrows(), 3 * g.n_nodes());
        assert!((&k - k.transpose()).norm() == 0.0, "symmetric");
        let ev = k.clone().symmetric_eigen().eigenvalues;
        assert!(ev.min() > 0.0, "positive definite for w0 > 0");
        let k1 = membrane_stiffness(&g, 1.0, 0.0);
        let ev1 = k1.clone().symmetric_eigen().eigenvalues;
        assert!(ev1.min() > -1e-12, "positive semi-definite for w0 = 0");
        let ks = membrane_stiffness_scalar(&g, 1.0, 0.0);
        for a in 0..g.n_nodes() {
            assert!(ks.row(a).sum().abs() < 1e-12, "assembled row sums are 0");
        }
        let c = Vec3::new(0.3, -1.2, 2.0);
        let d = Displacements::from_fn(g, |_| c);
        assert!(
            d.energy(1.0, 0.0).abs() < 1e-12,
            "a constant field has no energy"
        );
        let area = 2.0 * PI * PI;
        assert!((d.energy(0.0, 1.0) - 0.5 * area * c.norm_squared()).abs() < 1e-11);
        let q = nalgebra::DVector::from_vec(d.params());
        assert!((q.dot(&(&k1 * &q))).abs() < 1e-12, "qᵀ K_dd q = 0");
    }
}

/// `E_d = ½ ∫ w1 (‖d_u‖² + ‖d_v‖²) + w0 ‖d‖²` by 2×2 Gauss quadrature per cell (exact for the
/// bilinear field), through the interpolation — independent of the element matrices.
fn energy_by_quadrature(d: &Displacements, w1: f64, w0: f64) -> f64 {
    let g = d.grid();
    let (hu, hv) = (PI / (g.nu() - 1) as f64, 2.0 * PI / (g.nv() - 1) as f64);
    let gp = [0.5 - 0.5 / 3f64.sqrt(), 0.5 + 0.5 / 3f64.sqrt()];
    let mut e = 0.0;
    for i in 0..g.nu() - 1 {
        for j in 0..g.nv() - 1 {
            for a in gp {
                for b in gp {
                    let u = -FRAC_PI_2 + (i as f64 + a) * hu;
                    let v = -PI + (j as f64 + b) * hv;
                    let x = d.eval(&Uv::new(u, v));
                    let f =
                        w1 * (x.du.norm_squared() + x.dv.norm_squared()) + w0 * x.d.norm_squared();
                    e += 0.25 * hu * hv * f;
                }
            }
        }
    }
    0.5 * e
}

#[test]
fn membrane_energy_equals_the_integral() {
    let mut r = rng(36);
    for trial in 0..20 {
        let genus = if trial % 2 == 0 {
            Genus::Zero
        } else {
            Genus::One
        };
        let d = random_displacements(&mut r, genus);
        for (w1, w0) in [(1.0, 0.0), (0.0, 1.0), (0.7, 2.5)] {
            let a = d.energy(w1, w0);
            let b = energy_by_quadrature(&d, w1, w0);
            assert!((a - b).abs() < 1e-12 * (1.0 + b), "{a} vs {b}");
        }
    }
}

#[test]
fn refold_means_merged_nodes_and_copies_split_ones() {
    let mut r = rng(37);
    for _ in 0..20 {
        let d0 = random_displacements(&mut r, Genus::Zero);
        let g0 = d0.grid();
        let (nu, nv) = (g0.nu(), g0.nv());
        let d1 = d0.refold(g0.refold(Genus::One));
        let g1 = d1.grid();
        assert_eq!(d1.values().len(), g1.n_nodes());
        let poles = (d0.values()[0] + d0.values()[g0.n_nodes() - 1]) / 2.0;
        for i in 0..nu {
            for j in 0..nv {
                let got = d1.values()[g1.node_id(i, j)];
                if i == 0 || i == nu - 1 {
                    assert!(
                        (got - poles).norm() < 1e-15,
                        "joined row = mean of the poles"
                    );
                } else {
                    assert_eq!(got, d0.values()[g0.node_id(i, j)], "interior copied");
                }
            }
        }
        // Torus → sphere: both poles get the mean of the joined row; the interior is copied.
        let back = d1.refold(g0);
        let row = (0..nv - 1)
            .map(|j| d1.values()[g1.node_id(0, j)])
            .sum::<Vec3>()
            / (nv - 1) as f64;
        assert!((back.values()[0] - row).norm() < 1e-15);
        assert!((back.values()[g0.n_nodes() - 1] - row).norm() < 1e-15);
        assert_eq!(
            back.values()[1..g0.n_nodes() - 1],
            d0.values()[1..g0.n_nodes() - 1]
        );
        // Equal poles (the pinched state): sphere → torus → sphere is the identity.
        let mut eq = d0.clone();
        let last = g0.n_nodes() - 1;
        eq.values_mut()[last] = eq.values()[0];
        assert_eq!(eq.refold(g1).refold(g0), eq);
        assert_eq!(
            d0.refold(g0),
            d0,
            "refolding onto the same grid changes nothing"
        );
        // Another resolution resamples: a constant field stays constant.
        let c = random_vec(&mut r);
        let k = Displacements::from_fn(g0, |_| c);
        let fine = NodeGrid::new(nu + 3, nv + 2, Genus::One).unwrap();
        assert!(k
            .refold(fine)
            .values()
            .iter()
            .all(|v| (v - c).norm() < 1e-14));
    }
}

#[test]
fn displaced_meshes_stay_closed_and_follow_the_nodes() {
    let mut r = rng(38);
    for trial in 0..20 {
        let m = displaced_model(&mut r, trial);
        let g = m.displacements.as_ref().unwrap().grid();
        let plain = Model {
            displacements: None,
            ..m.clone()
        };
        let rm = m.pose.rotation_matrix();
        for id in 0..g.n_nodes() {
            let uv = g.node_uv(id);
            let want = plain.position(&uv) + rm * m.displacements.as_ref().unwrap().values()[id];
            assert!(close(&m.position(&uv), &want, 1e-13), "node {id}");
        }
        let mesh = g.to_trimesh(&m);
        let chi = if m.genus == Genus::Zero { 2 } else { 0 };
        assert_eq!(mesh.euler_characteristic(), chi);
    }
}
