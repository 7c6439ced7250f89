//! The report's `summary` (the model in words) and the `determination` of each parameter,
//! against closed forms: gallery models of known kinds and sizes, a known rotation, a blend
//! whose α crosses ½ at a known u, tori of known holes; the undetermined flag on a fit where it
//! must fire (ε of a sharp cube on its bound) and one where it must not (an ellipsoid).

use blendfit::cloud::PointCloud;
use blendfit::fit::determined::{determination, range};
use blendfit::fit::summary::{
    curve, describe, half_crossings, level_span, se_kind, summarize, Curve, PartKind, KIND_TOL,
};
use blendfit::fit::transition::transition_report;
use blendfit::fit::{Determination, FitOptions, ModelKind};
use blendfit::gallery::by_name;
use blendfit::model::Model;
use blendfit::pose::Pose;
use nalgebra::{UnitQuaternion, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};
use std::process::Command;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

fn assert_dims(got: [f64; 3], want: [f64; 3]) {
    for k in 0..3 {
        assert!(close(got[k], want[k], 1e-9), "{got:?} vs {want:?}");
    }
}

#[test]
fn gallery_box_cylinder_and_sphere_read_as_such_with_their_full_extents() {
    // box: semi-axes 0.5, 0.8, 0.3, ε1 = ε2 = 0.1 → full extents 1.0 × 1.6 × 0.6.
    let s = summarize(&by_name("box").unwrap());
    assert_eq!(s.parts.len(), 1);
    assert_eq!(s.parts[0].kind, PartKind::BoxLike);
    assert_dims(s.parts[0].dimensions, [1.0, 1.6, 0.6]);
    assert_dims(s.dimensions, [1.0, 1.6, 0.6]);
    assert!(!s.parts[0].tapered && !s.parts[0].bent);
    // cylinder: 0.6, 0.6, 1.2, ε1 = 0.1 (flat ends), ε2 = 1 (round section).
    let s = summarize(&by_name("cylinder").unwrap());
    assert_eq!(s.parts[0].kind, PartKind::CylinderLike);
    assert_dims(s.parts[0].dimensions, [1.2, 1.2, 2.4]);
    // sphere of radius 1.
    let s = summarize(&by_name("sphere").unwrap());
    assert_eq!(s.parts[0].kind, PartKind::SphereLike);
    assert_dims(s.parts[0].dimensions, [2.0, 2.0, 2.0]);
    assert!(s.transitions.is_empty());
    // An ellipsoid whose sizes differ by more than KIND_TOL is not a sphere.
    assert_eq!(se_kind(1.0, 1.0, [1.0, 1.0, 1.5]), PartKind::EllipsoidLike);
    assert_eq!(se_kind(1.0, 1.0, [1.0, 1.0, 1.05]), PartKind::SphereLike);
    assert_eq!(se_kind(2.0, 1.0, [1.0, 1.0, 1.0]), PartKind::DiamondLike);
    assert_eq!(se_kind(0.1, 2.0, [1.0, 0.5, 1.0]), PartKind::DiamondLike);
    // A diamond section of equal semi-axes is a square turned 45°: a box.
    assert_eq!(se_kind(0.1, 2.0, [1.0, 1.0, 1.0]), PartKind::BoxLike);
    assert_eq!(se_kind(0.5, 0.5, [1.0, 1.0, 1.0]), PartKind::Rounded);
}

/// The radius on the diagonal of the superellipse `|x|^(2/ε) + |y|^(2/ε) = 1`, found by
/// bisection on the implicit equation (not by the closed form the classification uses).
fn diagonal_radius(eps: f64) -> f64 {
    let f = |t: f64| 2.0 * t.powf(2.0 / eps) - 1.0;
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if f(m) < 0.0 {
            lo = m;
        } else {
            hi = m;
        }
    }
    2f64.sqrt() * lo
}

#[test]
fn an_exponent_is_square_round_or_diamond_where_its_curve_is_within_tol_of_that_shape() {
    let r2 = 2f64.sqrt();
    for k in 1..=400 {
        let eps = 0.1 + 1.9 * k as f64 / 400.0;
        let r = diagonal_radius(eps);
        let (sq, round, diamond) = (
            r2 - r <= KIND_TOL * r2 + 1e-12,
            (r - 1.0).abs() <= KIND_TOL + 1e-12,
            r - 1.0 / r2 <= KIND_TOL + 1e-12,
        );
        let c = curve(eps);
        let strict = |x: f64| x.abs() > 1e-6; // away from a threshold
        if strict(r2 - r - KIND_TOL * r2) && strict((r - 1.0).abs() - KIND_TOL) {
            assert_eq!(c == Curve::Square, sq, "ε = {eps}: {c:?}, r = {r}");
            assert_eq!(c == Curve::Round, round, "ε = {eps}: {c:?}, r = {r}");
        }
        if strict(r - 1.0 / r2 - KIND_TOL) {
            assert_eq!(c == Curve::Diamond, diamond, "ε = {eps}: {c:?}, r = {r}");
        }
    }
    assert_eq!(curve(0.1), Curve::Square);
    assert_eq!(curve(1.0), Curve::Round);
    assert_eq!(curve(2.0), Curve::Diamond);
    assert_eq!(curve(0.5), Curve::Between);
}

#[test]
fn a_known_rotation_gives_its_matrix_axis_and_euler_angles() {
    // 90° about x: the model's z-axis points along −y.
    let mut m = by_name("cylinder").unwrap();
    let q = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2);
    m.pose = Pose::new(Vector3::new(1.0, 2.0, 3.0), q);
    let s = summarize(&m);
    let want = [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]];
    for (row, want) in s.rotation_matrix.iter().zip(want) {
        assert_dims(*row, want);
    }
    assert_dims(s.axis, [0.0, -1.0, 0.0]);
    assert_dims(s.euler_zyx_deg, [0.0, 0.0, 90.0]);
    // Dimensions are along the model's own axes: unchanged by the pose.
    assert_dims(s.parts[0].dimensions, [1.2, 1.2, 2.4]);

    // R = Rz(30°) Ry(20°) Rx(10°) reads back as [30, 20, 10].
    let rot = |axis, deg: f64| UnitQuaternion::from_axis_angle(&axis, deg.to_radians());
    let q =
        rot(Vector3::z_axis(), 30.0) * rot(Vector3::y_axis(), 20.0) * rot(Vector3::x_axis(), 10.0);
    m.pose = Pose::new(Vector3::zeros(), q);
    let s = summarize(&m);
    assert_dims(s.euler_zyx_deg, [30.0, 20.0, 10.0]);
    let r = q.to_rotation_matrix();
    assert_dims(s.axis, (r * Vector3::z()).into());
    // Gimbal lock: pitch 90°.
    m.pose = Pose::new(
        Vector3::zeros(),
        rot(Vector3::z_axis(), 40.0) * rot(Vector3::y_axis(), 90.0),
    );
    let s = summarize(&m);
    assert!(
        close(s.euler_zyx_deg[1], 90.0, 1e-6),
        "{:?}",
        s.euler_zyx_deg
    );
    assert!(
        close(s.euler_zyx_deg[0], 40.0, 1e-6),
        "{:?}",
        s.euler_zyx_deg
    );
}

/// The bullet's α (`gallery::half_blend`: 9 uniform knots, controls 0,0,0,0,½,1,…) is
/// `(2s + 1)/4` on the span [−π/8, 0] (s its local parameter: controls c3 = 0, c4 = ½, c5 = 1
/// of the uniform quadratic basis), so it crosses ½ at s = ½, u = −π/16. There the sphere s1
/// (a3 = 1, ε1 = 1) is at z = sin u and the cylinder s2 (a3 = 2, ε1 = 0.1) at
/// z = −2 |sin u|^0.1, and the blend at their mean.
#[test]
fn a_blend_turns_from_one_part_into_the_other_where_alpha_crosses_one_half() {
    let mut m = by_name("bullet").unwrap();
    let u = -PI / 16.0;
    let z = 0.5 * u.sin() - 0.5 * 2.0 * u.sin().abs().powf(0.1);
    for pose in [
        Pose::IDENTITY,
        Pose::new(
            Vector3::new(3.0, -1.0, 2.0),
            UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1),
        ),
    ] {
        m.pose = pose;
        let s = summarize(&m);
        assert_eq!(s.transitions.len(), 1, "{:?}", s.transitions);
        let t = &s.transitions[0];
        assert!(close(t.u, u, 1e-12), "{} vs {u}", t.u);
        assert!(close(t.at, z, 1e-9), "{} vs {z}", t.at);
        assert_eq!((t.above.as_str(), t.below.as_str()), ("s1", "s2"));
        assert_eq!(s.parts[0].kind, PartKind::SphereLike);
        assert_eq!(s.parts[1].kind, PartKind::CylinderLike);
        let text = describe(&s, "m").join("\n");
        assert!(
            text.contains("sphere-like (s1) above -0.9468, cylinder-like (s2) below, transition"),
            "{text}"
        );
    }
}

/// The bullet's α (as above) reaches 0.1 on the span [−π/4, −π/8], where it is s²/4 (controls
/// 0, 0, ½), at s = √0.4, and 0.9 on [0, π/8], where it is (3 + 2s − s²)/4 (controls ½, 1, 1),
/// at s = 1 − √0.4. The width is the distance along the axis between the blend's surface at
/// those two u: z(u) = α sin u + (1 − α) · 2 sgn(sin u) |sin u|^0.1.
#[test]
fn a_blends_transition_width_is_the_axial_length_of_its_10_to_90_percent_span() {
    let m = by_name("bullet").unwrap();
    let span = PI / 8.0;
    let (u10, u90) = (
        -PI / 4.0 + 0.4f64.sqrt() * span,
        (1.0 - 0.4f64.sqrt()) * span,
    );
    let z =
        |u: f64, a: f64| a * u.sin() + (1.0 - a) * 2.0 * u.sin().signum() * u.sin().abs().powf(0.1);
    let width = z(u90, 0.9) - z(u10, 0.1);
    let s = summarize(&m);
    let t = &s.transitions[0];
    assert!(close(t.width, width, 1e-9), "{} vs {width}", t.width);
    let text = describe(&s, "m").join("\n");
    // 4 significant digits: the width is between 1 and 10 (the sphere's radius is 1).
    assert!((1.0..10.0).contains(&width), "{width}");
    assert!(
        text.contains(&format!("transition {width:.3} wide")),
        "{text}"
    );
}

#[test]
fn the_10_to_90_percent_span_is_found_for_any_alpha_and_stops_at_the_ends() {
    // A ramp of slope 1 crossing ½ at 0.3: levels 0.1 and 0.9 at 0.3 ∓ 0.4.
    let line = |u: f64| (0.5 + (u - 0.3)).clamp(0.0, 1.0);
    let (lo, hi) = level_span(&line, 0.3);
    assert!(close(lo, -0.1, 1e-12) && close(hi, 0.7, 1e-12), "{lo} {hi}");
    // Falling, and so shallow that neither level is reached: the span is the whole axis.
    let shallow = |u: f64| 0.5 - 0.1 * u;
    assert_eq!(level_span(&shallow, 0.0), (-FRAC_PI_2, FRAC_PI_2));
    // The bump's second crossing: its span stops at the step, not at the first crossing.
    let bump = |u: f64| if (-0.5..0.7).contains(&u) { 0.9 } else { 0.1 };
    let (lo, hi) = level_span(&bump, 0.7);
    assert!(close(lo, 0.7, 1e-12) && close(hi, 0.7, 1e-12), "{lo} {hi}");
}

/// A `--blend transition` model: the summary's width is the report's `transition.width`
/// (both the axial length of the same 10–90 % span).
#[test]
fn a_transitions_summary_width_is_its_reports_width() {
    use blendfit::blend::{BlendFunction, Direction, Shape, Transition};
    let mut m = by_name("bullet").unwrap();
    if let Shape::Blend { alpha, .. } = &mut m.shape {
        *alpha =
            BlendFunction::Transition(Transition::new(Direction::Rising, 0.2, 0.9, 0.4).unwrap());
    }
    let r = transition_report(&m).unwrap();
    let s = summarize(&m);
    assert_eq!(s.transitions.len(), 1);
    let t = &s.transitions[0];
    assert!(close(t.at, r.location, 1e-9), "{} vs {}", t.at, r.location);
    assert!(close(t.width, r.width, 1e-9), "{} vs {}", t.width, r.width);
    assert!(t.width > 0.0);
}

#[test]
fn alpha_crossings_are_found_for_any_alpha_function() {
    let line = |u: f64| (0.5 + (u - 0.3)).clamp(0.0, 1.0);
    let c = half_crossings(&line);
    assert_eq!(c.len(), 1);
    assert!(close(c[0], 0.3, 1e-12), "{c:?}");
    // A bump above ½ between −0.5 and 0.7: two crossings, in order.
    let bump = |u: f64| if (-0.5..0.7).contains(&u) { 0.9 } else { 0.1 };
    let c = half_crossings(&bump);
    assert_eq!(c.len(), 2, "{c:?}");
    assert!(close(c[0], -0.5, 1e-12) && close(c[1], 0.7, 1e-12), "{c:?}");
    assert!(half_crossings(&|_| 1.0).is_empty());
}

#[test]
fn a_torus_reads_as_a_ring_with_its_hole_diameters() {
    // gallery torus: a1 = a2 = 1, a4 = a5 = 2.3: hole diameter 2 · 1.3 / 3.3.
    let s = summarize(&by_name("torus").unwrap());
    assert_eq!(s.parts[0].kind, PartKind::Ring);
    let h = s.parts[0].hole_diameters.unwrap();
    assert!(
        close(h[0], 2.6 / 3.3, 1e-12) && close(h[1], 2.6 / 3.3, 1e-12),
        "{h:?}"
    );
    assert_dims(s.parts[0].dimensions, [2.0, 2.0, 0.6]);
    assert!(s.transitions.is_empty(), "α ≡ 1: {:?}", s.transitions);
    // asymmetric: a1 1.2, a4 3 → 1.2; a2 0.9, a5 1.6 → 2 · 0.9 · 0.6 / 2.6.
    let s = summarize(&by_name("asymmetric_torus").unwrap());
    let h = s.parts[0].hole_diameters.unwrap();
    assert!(
        close(h[0], 1.2, 1e-12) && close(h[1], 1.08 / 2.6, 1e-12),
        "{h:?}"
    );
    assert!(describe(&s, "mm")[0]
        .contains("ring, 2.400 × 1.800 × 0.5000 mm (x × y × z), hole 1.200 × 0.4154 mm"));
    // The pinched sphere's supertoroid is closed (genus 0).
    let s = summarize(&by_name("pinched_sphere").unwrap());
    assert_eq!(s.parts[0].kind, PartKind::ClosedRing);
    assert!(s.parts[0].hole_diameters.is_none());
}

#[test]
fn tapering_and_bending_show_when_the_deformation_says_so() {
    // taper 0.6 > KIND_TOL; the ends of the tapered part are 1 ± 0.6 times as wide.
    let s = summarize(&by_name("tapered").unwrap());
    assert!(s.parts[0].tapered && !s.parts[0].bent);
    // The wide end is wider than the undeformed part (2 a1 = 1.2).
    assert!(s.parts[0].dimensions[0] > 1.2 * 1.2, "{:?}", s.parts[0]);
    // bend 0.4 cos(π ζ / 2) over ζ ∈ [−1, 1] moves the axis by 0.4 > 0.1 · a1 = 0.03.
    let s = summarize(&by_name("bent").unwrap());
    assert!(s.parts[0].bent && !s.parts[0].tapered);
    assert!(describe(&s, "m")[0].ends_with(", bent"));
    let mut m: Model = by_name("bent").unwrap();
    m.deformation.as_mut().unwrap().bend_amount = 0.002; // 0.002 < 0.03
    assert!(!summarize(&m).parts[0].bent);
}

#[test]
fn the_determination_rule_fires_on_bounds_and_wide_errors_only() {
    let eps = range("s1.eps1", 2.0);
    assert_eq!(determination(0.1, Some(0.01), eps), Determination::OnBound);
    assert_eq!(determination(2.0, Some(0.01), eps), Determination::OnBound);
    assert_eq!(
        determination(0.5, Some(0.01), eps),
        Determination::Determined
    );
    // 2σ = 2 > 1.9 = the width of [0.1, 2].
    assert_eq!(determination(0.5, Some(1.0), eps), Determination::WideError);
    // Controls in [0, 1]: ± 1.2 (the demo) is wider than the range.
    let c = range("blend.c3", 2.0);
    assert_eq!(determination(0.3, Some(1.2), c), Determination::WideError);
    assert_eq!(determination(0.3, Some(0.2), c), Determination::Determined);
    // A size: 1.24891 ± 2.18285 (the demo) reaches 0.
    let a = range("s1.a3", 1.0);
    assert_eq!(
        determination(1.24891, Some(2.18285), a),
        Determination::WideError
    );
    assert_eq!(
        determination(1.24891, Some(0.1), a),
        Determination::Determined
    );
    assert_eq!(determination(1.0, None, a), Determination::Fixed);
    // A quaternion component of ±1 is the unit norm, not a clamp: w = 1 is the identity.
    let w = range("rotation.w", 1.0);
    assert_eq!(determination(1.0, Some(0.01), w), Determination::Determined);
    assert_eq!(determination(0.5, Some(1.5), w), Determination::WideError);
    // The centre has no bounds.
    assert_eq!(range("center.x", 1.0), None);
    assert_eq!(
        determination(5.0, Some(1e6), None),
        Determination::Determined
    );
    assert!(Determination::OnBound.is_undetermined() && Determination::WideError.is_undetermined());
    assert!(!Determination::Fixed.is_undetermined());
}

/// `n` points on the surface of the cube [−1, 1]³ (sharp edges: no superellipsoid of ε ≥ 0.1
/// fits them better than one of ε = 0.1).
fn cube_points(n: usize) -> Vec<Vector3<f64>> {
    let mut s: u64 = 12345;
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let face = (next() * 6.0) as usize % 6;
            let (a, b) = (2.0 * next() - 1.0, 2.0 * next() - 1.0);
            let sign = if face.is_multiple_of(2) { 1.0 } else { -1.0 };
            match face / 2 {
                0 => Vector3::new(sign, a, b),
                1 => Vector3::new(a, sign, b),
                _ => Vector3::new(a, b, sign),
            }
        })
        .collect()
}

fn cloud(pts: Vec<Vector3<f64>>) -> PointCloud {
    PointCloud::from_points_dropping_nonfinite(pts).0
}

#[test]
fn a_sharp_cube_leaves_its_exponents_on_their_bound_and_reads_as_a_box() {
    let opts = FitOptions::DEFAULT.with_model(ModelKind::Se);
    let r = blendfit::fit::fit(&cloud(cube_points(1500)), &opts).unwrap();
    let det = |name: &str| {
        let p = r.report.parameters.iter().find(|p| p.name == name).unwrap();
        (p.value, p.determination)
    };
    // The flat sides want ε1 → 0: held at its bound 0.1. (ε2 goes to 0.1 too, or to 2 with the
    // frame turned 45°: a diamond section of equal semi-axes is the same square.)
    assert_eq!(
        det("s1.eps1").1,
        Determination::OnBound,
        "{:?}",
        det("s1.eps1")
    );
    assert_eq!(det("s1.a3").1, Determination::Determined);
    let s = &r.report.summary;
    let p = &s.parts[0];
    assert_eq!(p.kind, PartKind::BoxLike, "{p:?}");
    let side = if p.section_turned {
        2.0 * 2f64.sqrt()
    } else {
        2.0
    };
    for (got, want) in p.dimensions.iter().zip([side, side, 2.0]) {
        assert!(close(*got, want, 0.05), "{p:?}");
    }
}

#[test]
fn an_ellipsoid_fit_has_every_parameter_determined() {
    let truth = blendfit::model::Model::single(blendfit::primitive::Primitive::Superellipsoid(
        blendfit::primitive::Superellipsoid {
            a1: 1.0,
            a2: 0.7,
            a3: 0.5,
            eps1: 0.8,
            eps2: 0.9,
        },
    ));
    let pts: Vec<_> = blendfit::synth::sample_surface(&truth, 1500, 0.002, 3)
        .unwrap()
        .iter()
        .map(|s| s.point)
        .collect();
    let opts = FitOptions::DEFAULT.with_model(ModelKind::Se);
    let r = blendfit::fit::fit(&cloud(pts), &opts).unwrap();
    for p in &r.report.parameters {
        assert_eq!(p.determination, Determination::Determined, "{p:?}");
    }
    assert_eq!(r.report.summary.parts[0].kind, PartKind::EllipsoidLike);
    let d = r.report.summary.parts[0].dimensions;
    let mut got = d.to_vec();
    got.sort_by(f64::total_cmp);
    assert!(
        close(got[0], 1.0, 0.02) && close(got[1], 1.4, 0.02) && close(got[2], 2.0, 0.02),
        "{d:?}"
    );
}

/// With `auto`, the stage rows are every candidate's, each naming it, and add up to the
/// report's `iterations` (before: the kept candidate's rows only, 218 of 752).
#[test]
fn auto_stage_rows_name_their_candidate_and_add_up_to_the_iterations() {
    let pts: Vec<_> = blendfit::synth::sample_surface(&by_name("sphere").unwrap(), 400, 0.005, 2)
        .unwrap()
        .iter()
        .map(|s| s.point)
        .collect();
    let r = blendfit::fit::fit(&cloud(pts), &FitOptions::DEFAULT).unwrap();
    let rep = &r.report;
    assert!(rep.candidates.len() > 1);
    let sum: usize = rep.stages.iter().map(|s| s.iterations).sum();
    assert_eq!(sum, rep.iterations);
    for c in &rep.candidates {
        assert!(
            rep.stages.iter().any(|s| s.candidate == c.model),
            "no stage of {}",
            c.model
        );
    }
    assert!(rep
        .stages
        .iter()
        .all(|s| rep.candidates.iter().any(|c| c.model == s.candidate)));
    let json = serde_json::to_value(rep).unwrap();
    assert!(json["stages"][0]["candidate"].is_string());
    assert!(json["summary"]["parts"][0]["kind"].is_string());
    assert!(json["parameters"][0]["determination"].is_string());
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_blendfit"))
}

/// `fit`'s text shows the model in words, "undetermined" for the cube's exponents, the stage
/// table with why its RMS can differ; nothing it prints cites what a user lacks.
#[test]
fn fit_text_reads_the_model_and_cites_nothing_the_user_lacks() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("summary-cli");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let xyz = dir.join("cube.xyz");
    let text: String = cube_points(800)
        .iter()
        .map(|p| format!("{} {} {}\n", p.x, p.y, p.z))
        .collect();
    std::fs::write(&xyz, text).unwrap();
    let out = bin()
        .args(["fit", "--model", "se", "-q"])
        .arg(&xyz)
        .output()
        .unwrap();
    assert!(out.status.success());
    let out = bin()
        .args(["fit", "--model", "se"])
        .arg(&xyz)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = String::from_utf8(out.stdout).unwrap();
    assert!(s.contains("s1: box-like, "), "{s}");
    assert!(s.contains("(intrinsic Z-Y-X)"), "{s}");
    let eps = s
        .lines()
        .find(|l| l.trim_start().starts_with("s1.eps1"))
        .unwrap();
    assert!(eps.contains("undetermined"), "{eps}");
    assert!(s.contains("the rms above is over all points"), "{s}");
    let mut all = s;
    for sub in [
        "fit",
        "demo",
        "experiments",
        "batch",
        "sample",
        "render",
        "mesh",
        "gallery",
    ] {
        let h = bin().args([sub, "--help"]).output().unwrap();
        all += &String::from_utf8_lossy(&h.stdout);
    }
    for bad in ["spec §", "../shared", "shared/data"] {
        assert!(!all.contains(bad), "user-facing text cites {bad:?}");
    }
}
