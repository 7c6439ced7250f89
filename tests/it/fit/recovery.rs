//! Recovery tests: data from `synth` (sampler), noise 0.5 % of the model size, random poses.

use super::{scan, surface_chamfer};
use blendfit::fit::{fit, FitOptions, FitResult, ModelKind, Solver};
use blendfit::gallery::by_name;
use blendfit::model::Model;
use blendfit::pose::Pose;
use blendfit::primitive::{Primitive, Superellipsoid};
use nalgebra::{UnitQuaternion, Vector3};

fn posed(mut m: Model, seed: u64) -> Model {
    let s = seed as f64;
    let axis = Vector3::new((s * 1.7).sin(), (s * 2.3).cos(), (s * 0.9).sin());
    m.pose = Pose::new(
        Vector3::new(s.sin() * 3.0, -2.0, 5.0),
        UnitQuaternion::from_scaled_axis(axis * 1.3),
    );
    m
}

/// The reported value of the named parameter (user units).
fn param(r: &FitResult, name: &str) -> f64 {
    r.report
        .parameters
        .iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("no parameter {name}"))
        .value
}

/// Noise σ per coordinate gives a point-to-surface RMS of about σ (the normal component), so a
/// correct fit has RMS ≈ σ; the acceptance bound is 1.2 σ.
fn assert_rms_near_noise(rms: f64, sigma: f64, what: &str) {
    assert!(
        rms < 1.2 * sigma,
        "{what}: rms {rms:.5} vs noise σ {sigma:.5} (bound 1.2 σ)"
    );
}

#[test]
fn superellipsoid_recovered_from_random_poses() {
    for seed in 0..3 {
        let truth = posed(
            Model::single(Primitive::Superellipsoid(Superellipsoid {
                a1: 1.0,
                a2: 0.6,
                a3: 1.6,
                eps1: 0.5,
                eps2: 0.8,
            })),
            seed,
        );
        let cloud = scan(&truth, 2000, None, 0.005, seed);
        let r = fit(
            &cloud,
            &FitOptions::DEFAULT
                .with_model(ModelKind::Se)
                .with_seed(seed),
        )
        .unwrap();
        assert_rms_near_noise(r.report.rms, 0.005 * truth.size(), "se");
        // Sizes: the sorted semi-axes match within 3 % (axis order may be permuted by symmetry).
        // With 0.5 % noise on 2000 points the semi-axes are determined to well under 1 %; 3 %
        // still fails a fit that traded size for squareness (a common local minimum).
        let q = r.model.params();
        let mut got = [q[7], q[8], q[9]];
        got.sort_by(f64::total_cmp);
        for (g, t) in got.iter().zip([0.6, 1.0, 1.6]) {
            assert!((g - t).abs() < 0.03 * t, "semi-axis {g} vs {t}");
        }
    }
}

#[test]
fn bullet_blend_recovered_full_surface() {
    let truth = posed(by_name("bullet").unwrap(), 4);
    let cloud = scan(&truth, 2000, None, 0.005, 4);
    let r = fit(&cloud, &FitOptions::DEFAULT.with_model(ModelKind::SeSe)).unwrap();
    assert_rms_near_noise(r.report.rms, 0.005 * truth.size(), "bullet");
}

/// Measured before the trust radius and the `deform` stage: rms 13–23 σ (a taper step slid every
/// datum along its tangent plane). Six random poses now recover it at ≈ 1.0 σ.
#[test]
fn tapered_shape_recovered_with_deformation() {
    for seed in 0..6 {
        let truth = posed(by_name("tapered").unwrap(), seed);
        let cloud = scan(&truth, 2000, None, 0.005, seed);
        let r = fit(
            &cloud,
            &FitOptions::DEFAULT
                .with_model(ModelKind::Se)
                .with_deform(true, false)
                .with_seed(seed),
        )
        .unwrap();
        assert_rms_near_noise(r.report.rms, 0.005 * truth.size(), "tapered");
        // The truth: a = (0.6, 0.6, 1.3), ε1 = 0.5, |t1| = |t2| = 0.6 (the sign goes with the
        // direction of the fitted z axis). 2000 points at 0.5 % noise fix them well within 5 %.
        let p = |n: &str| param(&r, n);
        for (n, t) in [
            ("s1.a1", 0.6),
            ("s1.a2", 0.6),
            ("s1.a3", 1.3),
            ("s1.eps1", 0.5),
        ] {
            assert!(
                (p(n) - t).abs() < 0.05 * t,
                "seed {seed}: {n} {} vs {t}",
                p(n)
            );
        }
        for n in ["deform.taper_x", "deform.taper_y"] {
            assert!((p(n).abs() - 0.6).abs() < 0.05, "seed {seed}: {n} {}", p(n));
        }
    }
}

/// Measured with the energy stall test and Cauchy weights in every stage: the integrator stopped
/// at rms 5–11 σ on this ε = 0.1 cylinder for 2 of these 4 subset seeds; it now runs until the
/// model is at rest, on plain springs until `final`.
#[test]
fn dynamics_solver_also_converges() {
    let truth = posed(by_name("cylinder").unwrap(), 1);
    let cloud = scan(&truth, 1500, None, 0.005, 1);
    for seed in 0..4 {
        let mut o = FitOptions::DEFAULT
            .with_model(ModelKind::Se)
            .with_solver(Solver::Dynamics)
            .with_seed(seed);
        o.max_stage_iterations = 600; // the explicit integrator needs more, smaller steps
        let r = fit(&cloud, &o).unwrap();
        eprintln!(
            "dynamics seed {seed}: {} iterations, rms {:.5}",
            r.report.iterations, r.report.rms
        );
        // The explicit integrator is slower to converge: allow 1.5 σ.
        assert!(
            r.report.rms < 1.5 * 0.005 * truth.size(),
            "seed {seed}: dynamics rms {}",
            r.report.rms
        );
    }
}

#[test]
fn single_view_box_is_not_a_flat_shell() {
    let truth = posed(by_name("box").unwrap(), 3);
    let view = [0.3, -0.5, 1.0];
    let cloud = scan(&truth, 2000, Some(view), 0.005, 3);
    let r = fit(&cloud, &FitOptions::DEFAULT.with_model(ModelKind::Se)).unwrap();
    let c = surface_chamfer(&truth, &r.model) / truth.size();
    // A flattened shell misses the hidden half: its distance is ~ the box depth (≥ 0.3 of the size).
    eprintln!(
        "single-view box: chamfer {c:.4} of size, rms {:.5}",
        r.report.rms
    );
    assert!(
        c < 0.1,
        "chamfer to the full true surface {c:.4} of the model size"
    );
}

fn check_bent(truth: &Model, seed: u64) {
    let cloud = scan(truth, 2000, None, 0.005, seed);
    let r = fit(
        &cloud,
        &FitOptions::DEFAULT
            .with_model(ModelKind::Se)
            .with_deform(false, true),
    )
    .unwrap();
    assert_rms_near_noise(r.report.rms, 0.005 * truth.size(), "bent");
    // Bend magnitude |b1| = 0.4 (its sign goes with the rotation about z), extent b3 = 0.5.
    let p = |n: &str| param(&r, n);
    assert!(
        (p("deform.bend_amount").abs() - 0.4).abs() < 0.04,
        "b1 {}",
        p("deform.bend_amount")
    );
    assert!(
        (p("deform.bend_extent") - 0.5).abs() < 0.05,
        "b3 {}",
        p("deform.bend_extent")
    );
}

/// Measured before the seed nudge of `closest_point`: 4 of 6 poses (data matched to the equator
/// row of nodes stayed there, 4–6 σ).
#[test]
fn bent_shape_recovered_from_random_poses() {
    for seed in 0..6 {
        check_bent(&posed(by_name("bent").unwrap(), seed), seed);
    }
}

/// The recovery checks of a one-view scan: the visible data fitted to the noise level (1.2 σ),
/// the parameters close to the truth where one view determines them
/// ([`one_view_parameter_error`]), and the hidden half not flattened (Chamfer to the full true surface below 10 % of the model
/// size, as for the box above; a flat shell misses it by about the depth, ≥ 30 %). The view is a
/// different direction for each pose. Returns why it failed, if it did.
fn one_view_failure(name: &str, shape: &Model, opts: &FitOptions, seed: u64) -> Option<String> {
    let truth = posed(shape.clone(), seed);
    let s = seed as f64;
    let view = [(s * 2.1).cos(), (s * 1.3).sin(), 0.6];
    let cloud = scan(&truth, 2000, Some(view), 0.005, seed);
    let r = fit(&cloud, &opts.clone().with_seed(seed)).unwrap();
    let c = surface_chamfer(&truth, &r.model) / truth.size();
    let rms = r.report.rms / (0.005 * truth.size());
    eprintln!("one-view {name} pose {seed}: rms/σ {rms:.2}, chamfer {c:.4} of the size");
    if rms >= 1.2 || c >= 0.1 {
        return Some(format!(
            "{name} pose {seed}: rms/σ {rms:.2}, chamfer {c:.4}"
        ));
    }
    one_view_parameter_error(name, &truth, &r).map(|e| format!("{name} pose {seed}: {e}"))
}

/// The parameters of a one-view fit against the truth, for the shapes whose parameters one
/// view determines. The superellipsoid: center within 2 % of the size, sorted semi-axes within
/// 3 % (as the full-surface test: the axis order may be permuted by symmetry), ε within 0.05.
/// The bent rod: the visible half carries the bend, so |b1| = 0.4 within 20 % and the extent
/// b3 = 0.5 within 10 % (the full-surface test: 10 % each). Not checked: the bullet blend's
/// (not identifiable, see the README) and the tapered shape's (measured: pose 0 takes the
/// hidden end for a blunter one, taper 0.25 against 0.6, at 1.01 σ and Chamfer 0.068).
fn one_view_parameter_error(name: &str, truth: &Model, r: &FitResult) -> Option<String> {
    let (q, t) = (r.model.params(), truth.params());
    let sizes = |q: &[f64]| {
        let mut a = [q[7], q[8], q[9]];
        a.sort_by(f64::total_cmp);
        a
    };
    let off = |got: f64, want: f64, tol: f64| (got - want).abs() > tol;
    match name {
        "se" => {
            let center = (0..3).map(|k| (q[k] - t[k]).powi(2)).sum::<f64>().sqrt();
            let axes = sizes(&q)
                .iter()
                .zip(sizes(&t))
                .any(|(g, w)| off(*g, w, 0.03 * w));
            let eps = off(q[10], t[10], 0.05) || off(q[11], t[11], 0.05);
            (center > 0.02 * truth.size() || axes || eps)
                .then(|| format!("parameters {q:.3?} vs {t:.3?}"))
        }
        "bent" => {
            let b1 = param(r, "deform.bend_amount").abs();
            let b3 = param(r, "deform.bend_extent");
            (off(b1, 0.4, 0.08) || off(b3, 0.5, 0.05)).then(|| format!("b1 {b1:.3}, b3 {b3:.3}"))
        }
        _ => None,
    }
}

/// Asserts [`one_view_failure`] finds nothing over 6 poses of each case.
fn assert_one_view_recovered(cases: &[(&str, Model, FitOptions)]) {
    let mut failures = Vec::new();
    for (name, shape, opts) in cases {
        failures.extend((0..6).filter_map(|seed| one_view_failure(name, shape, opts, seed)));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn one_view_se() -> Model {
    Model::single(Primitive::Superellipsoid(Superellipsoid {
        a1: 1.0,
        a2: 0.6,
        a3: 1.6,
        eps1: 0.5,
        eps2: 0.8,
    }))
}

/// One-view scans of a superellipsoid and of the bent shape from 6 random poses and views each.
/// Measured before the visibility pulls and restarts (`fit::view`, `fit::restart`): se 5 of 6
/// (one ran away to the size bound, Chamfer 2.0 of the size), bent 1 of 6; now 12 of 12 at
/// ≤ 1.04 σ, Chamfer ≤ 0.008 of the size.
#[test]
fn single_view_superellipsoid_and_bent_shape_recovered_from_random_poses() {
    let cases = [
        (
            "se",
            one_view_se(),
            FitOptions::DEFAULT.with_model(ModelKind::Se),
        ),
        (
            "bent",
            by_name("bent").unwrap(),
            FitOptions::DEFAULT
                .with_model(ModelKind::Se)
                .with_deform(false, true),
        ),
    ];
    assert_one_view_recovered(&cases);
}

/// The default `auto`, without `--deform`, fits one-view scans of the bent rod with its bent
/// candidate (`se+bend`) and recovers them as `--model se --deform bend` does (the test above,
/// with its bounds). Measured over 6 poses before the candidate: 1 of 6 (the undeformed
/// families leave the bend at 1.1–2.2 σ or Chamfer up to 0.21 of the size).
#[test]
fn auto_fits_a_one_view_bent_rod_with_its_bent_candidate() {
    let shape = by_name("bent").unwrap();
    let mut failures = Vec::new();
    for seed in 0..3 {
        let truth = posed(shape.clone(), seed);
        let s = seed as f64;
        let view = [(s * 2.1).cos(), (s * 1.3).sin(), 0.6];
        let cloud = scan(&truth, 2000, Some(view), 0.005, seed);
        let r = fit(&cloud, &FitOptions::DEFAULT.with_seed(seed)).unwrap();
        let c = surface_chamfer(&truth, &r.model) / truth.size();
        let rms = r.report.rms / (0.005 * truth.size());
        eprintln!(
            "auto, one-view bent pose {seed}: {}, rms/σ {rms:.2}, chamfer {c:.4}",
            r.report.model
        );
        if r.report.model != blendfit::fit::BENT_SE || rms >= 1.2 || c >= 0.1 {
            failures.push(format!(
                "pose {seed}: {} rms/σ {rms:.2} chamfer {c:.4}",
                r.report.model
            ));
        } else if let Some(e) = one_view_parameter_error("bent", &truth, &r) {
            failures.push(format!("pose {seed}: {e}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// One-view scans of the tapered shape from 6 random poses and views. Measured before the
/// plain-spring schedule (`fit::fit_kind`): 5 of 6 (pose 1 settled with its tapered end missed,
/// 1.8 σ); before the visibility pulls and restarts 2 of 6.
#[test]
fn single_view_tapered_shape_recovered_from_random_poses() {
    let cases = [(
        "tapered",
        by_name("tapered").unwrap(),
        FitOptions::DEFAULT
            .with_model(ModelKind::Se)
            .with_deform(true, false),
    )];
    assert_one_view_recovered(&cases);
}

/// One-view scans of the bullet blend, 6 random poses and views. Measured before the nested
/// start (`fit::nested_start`: the `se` fit split into a blend): 3 of 6 (pose 1 missed the
/// dome's rim, 3.8 σ; pose 5 bulged its hidden half, 1.6 σ and Chamfer 0.47; pose 0 closed the
/// unseen flat base round, Chamfer 0.115), before the visibility pulls and restarts 1 of 6.
/// Over poses 0–17 the nested start takes it from 13 to 16 of 18 (pose 7 ends at 1.22 σ, pose
/// 12 at 3.4 σ; started from the true model they reach 0.99 and 1.03 σ).
#[test]
fn single_view_blend_recovered_from_random_poses() {
    let cases = [(
        "bullet",
        by_name("bullet").unwrap(),
        FitOptions::DEFAULT.with_model(ModelKind::SeSe),
    )];
    assert_one_view_recovered(&cases);
}

/// On a scan of more than `COMPARE_MAX` points `final` runs on a seeded `COMPARE_MAX` of them
/// (where the nested start is compared too), and the kept fit, whichever it is, ends with
/// `polish` on all the data, at most `POLISH_ITERATIONS` iterations, as close to them as the
/// noise allows.
#[test]
fn a_large_scan_ends_with_polish_on_all_its_points() {
    use blendfit::fit::{COMPARE_MAX, POLISH_ITERATIONS};
    let truth = posed(by_name("light_bulb").unwrap(), 2);
    let cloud = scan(&truth, COMPARE_MAX + 5000, None, 0.005, 2);
    let r = fit(&cloud, &FitOptions::DEFAULT.with_model(ModelKind::SeSe)).unwrap();
    // The fitted data: the scan without what was set aside before fitting.
    let n = cloud.len() - r.report.support_plane - r.report.sparse;
    assert!(n > COMPARE_MAX, "{n}");
    let stages: Vec<(&str, usize, usize)> = r
        .report
        .stages
        .iter()
        .map(|s| (s.name.as_str(), s.points, s.iterations))
        .collect();
    let k = stages.len();
    let (name, points, iterations) = stages[k - 1];
    assert_eq!((name, points), ("polish", n), "{stages:?}");
    assert!(iterations <= POLISH_ITERATIONS, "{stages:?}");
    assert_eq!(
        (stages[k - 2].0, stages[k - 2].1),
        ("final", COMPARE_MAX),
        "{stages:?}"
    );
    assert!(
        stages.iter().all(|s| s.0 != "final" || s.1 == COMPARE_MAX),
        "{stages:?}"
    );
    assert_rms_near_noise(r.report.rms, 0.005 * truth.size(), "25k light bulb");
}

/// The nested start is what recovers the one-view bullet of pose 1 (seen from its flat base):
/// the kept fit comes from it (its `split` stage is in the report) and is closer to the data
/// than the best fit without it (measured: 1.03 σ against 3.8 σ, the dome's rim missed).
#[test]
fn the_nested_start_recovers_a_one_view_blend_its_own_starts_miss() {
    let seed = 1;
    let truth = posed(by_name("bullet").unwrap(), seed);
    let s = seed as f64;
    let cloud = scan(
        &truth,
        2000,
        Some([(s * 2.1).cos(), (s * 1.3).sin(), 0.6]),
        0.005,
        seed,
    );
    let opts = FitOptions::DEFAULT
        .with_model(ModelKind::SeSe)
        .with_seed(seed);
    let with = fit(&cloud, &opts).unwrap();
    let without = fit(&cloud, &opts.clone().with_nested_start(false)).unwrap();
    let stages = |r: &FitResult| {
        r.report
            .stages
            .iter()
            .map(|s| s.name.clone())
            .collect::<Vec<_>>()
    };
    assert!(
        stages(&with).contains(&"split".to_string()),
        "{:?}",
        stages(&with)
    );
    assert!(
        !stages(&without).contains(&"split".to_string()),
        "{:?}",
        stages(&without)
    );
    let sigma = 0.005 * truth.size();
    assert!(
        with.report.rms < 1.2 * sigma && with.report.rms < without.report.rms,
        "rms {} with, {} without the nested start (σ {sigma})",
        with.report.rms,
        without.report.rms
    );
}

/// A one-view fit that ends between `RETRY` (1.25) and `POOR` (1.5) noise floors explains its
/// data, but is fitted again (restarts, plain springs), and the retry finds the basin: light
/// bulb blends seen from the views of poses 1 and 4 end within 1.2 σ and Chamfer 0.1 of the
/// size. (Measured with `POOR` as the trigger: 1.45 σ and 1.26 σ, with no retry; one view's
/// noise floor is 0.83–0.99 σ, so a correct fit leaves 1.0–1.2 floors.)
#[test]
fn a_one_view_fit_short_of_the_noise_floor_is_retried() {
    let shape = by_name("light_bulb").unwrap();
    let opts = FitOptions::DEFAULT.with_model(ModelKind::SeSe);
    let failures: Vec<String> = [1, 4]
        .into_iter()
        .filter_map(|seed| one_view_failure("light bulb", &shape, &opts, seed))
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
