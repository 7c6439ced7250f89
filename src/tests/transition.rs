//! The transition blending function (issue 22): finite differences of every analytic
//! derivative at random parameters, near the parameter limits, at the poles u = ±π/2 and on both
//! sides of the support's ends (the clamp's kinks); closed-form properties (α(u0) = 1/2, exact
//! 0 and 1 outside the support, the exact limits, the mirror between the directions, the level
//! inverse); the blend's Jacobian with a transition; the model file.

use super::fd::{check_model_at, random_se, rng};
use crate::blend::transition::{RHO_MAX, W_MAX, W_MIN};
use crate::blend::{BlendFunction, Direction, Shape, Transition};
use crate::model::{Genus, Model};
use crate::primitive::{Primitive, Supertoroid};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};

fn random_transition(r: &mut ChaCha8Rng) -> Transition {
    let dir = if r.random_bool(0.5) {
        Direction::Rising
    } else {
        Direction::Falling
    };
    Transition::new(
        dir,
        r.random_range(-FRAC_PI_2..FRAC_PI_2),
        r.random_range(W_MIN.ln()..W_MAX.ln()).exp().max(0.02),
        r.random_range(-RHO_MAX..RHO_MAX),
    )
    .unwrap()
}

/// Central differences (step h) of α in u and in each parameter (u0, ln w, ρ) at u, against
/// the analytic values, tolerance `tol·(1 + |analytic|)`. Callers keep u at least 1000 steps (in
/// x = s(u − u0)/w + ½) from the support's ends, where T ~ x^p has unbounded higher derivatives
/// for p < 3, so the central difference's error stays below 1e-6 relative.
fn check_at(t: &Transition, u: f64, h: f64, tol: f64) {
    let e = t.eval(u);
    assert_eq!(e.value, t.value(u));
    assert_eq!((e.value, e.du), t.value_du(u));
    assert!(
        (0.0..=1.0).contains(&e.value),
        "{t:?} u={u}: α = {}",
        e.value
    );
    let q = t.params();
    for k in 0..3 {
        let at = |d: f64| {
            let mut b = *t;
            let mut qq = q;
            qq[k] += d;
            b.set_params(&qq);
            b.value(u)
        };
        let fd = (at(h) - at(-h)) / (2.0 * h);
        assert!(
            (e.dparams[k] - fd).abs() <= tol * (1.0 + e.dparams[k].abs()),
            "{} at u={u}, {t:?}: analytic {} fd {fd}",
            Transition::param_names()[k],
            e.dparams[k]
        );
    }
    // In u, only inside the domain (α clamps u to [−π/2, π/2]).
    if u.abs() < FRAC_PI_2 - h {
        let fd = (t.value(u + h) - t.value(u - h)) / (2.0 * h);
        assert!(
            (e.du - fd).abs() <= tol * (1.0 + e.du.abs()),
            "du at u={u}, {t:?}: analytic {} fd {fd}",
            e.du
        );
    }
}

#[test]
fn transition_derivatives_match_fd_at_random_parameters() {
    let mut r = rng(220);
    for _ in 0..300 {
        let t = random_transition(&mut r);
        let (lo, hi) = t.support();
        let mut n = 0;
        while n < 10 {
            let u = r.random_range(-FRAC_PI_2..FRAC_PI_2);
            let h = 1e-6 * t.w.min(1.0);
            // The ends are the next test's.
            if (u - lo).abs().min((u - hi).abs()) < 1e-3 * t.w {
                continue;
            }
            check_at(&t, u, h, 1e-5);
            n += 1;
        }
    }
}

/// Near the limits: the smallest and largest width, the extreme characters, the location at an
/// end, u at the poles ±π/2 (and just inside them), and u just inside and just outside each end
/// of the support (δ = 1e-3 w and 0.1 w from it; outside, every derivative is exactly 0).
#[test]
fn transition_derivatives_match_fd_near_the_limits_and_poles() {
    let poles = [-FRAC_PI_2, -FRAC_PI_2 + 1e-4, FRAC_PI_2 - 1e-4, FRAC_PI_2];
    for dir in [Direction::Rising, Direction::Falling] {
        for w in [W_MIN * 1.01, 0.01, 1.0, W_MAX * 0.99] {
            for rho in [-RHO_MAX * 0.99, 0.0, RHO_MAX * 0.99] {
                for u0 in [-FRAC_PI_2, -0.3, FRAC_PI_2] {
                    let t = Transition::new(dir, u0, w, rho).unwrap();
                    let h = 1e-6 * w.min(1.0);
                    let mut us = poles.to_vec();
                    us.extend([u0, u0 + 0.25 * w, u0 - 2.0 * w]);
                    for edge in [u0 - 0.5 * w, u0 + 0.5 * w] {
                        for d in [1e-3 * w, 0.1 * w] {
                            us.extend([edge - d, edge + d]);
                        }
                    }
                    for u in us {
                        let u = u.clamp(-FRAC_PI_2, FRAC_PI_2);
                        check_at(&t, u, h, 1e-5);
                    }
                }
            }
        }
    }
}

/// At the support's ends (the clamp's kinks) α is C¹: the analytic derivatives are exactly 0
/// just outside, and from inside, at distance y (in x = s(u − u0)/w + ½) from the end, the quotient
/// `min(α, 1 − α) / y` is below the bound `y^{p−1} / (1 − y)^p` that `T(y) ≤ (y / (1 − y))^p`
/// gives, so α's one-sided slope goes to 0 like y^{p−1}. y is recomputed from the rounded u.
#[test]
fn the_transition_is_c1_at_the_ends_of_its_support() {
    let mut r = rng(227);
    for _ in 0..200 {
        let t = random_transition(&mut r);
        let (lo, hi) = t.support();
        let p = 1.0 + t.character.exp();
        for (edge, inward) in [(lo, 1.0), (hi, -1.0)] {
            if edge.abs() >= FRAC_PI_2 {
                continue;
            }
            // Just outside (1e-9 w beyond the rounded edge) every derivative is exactly 0.
            let e = t.eval(edge - inward * 1e-9 * t.w);
            assert_eq!((e.du, e.dparams), (0.0, [0.0; 3]), "{t:?} at {edge}");
            let mut prev = f64::INFINITY;
            for h in [1e-3, 1e-5, 1e-7] {
                let u = edge + inward * h * t.w;
                let x = t.direction.sign() * (u - t.u0) / t.w + 0.5;
                let y = x.min(1.0 - x);
                let a = t.value(u);
                let q = a.min(1.0 - a) / y;
                let bound = y.powf(p - 1.0) / (1.0 - y).powf(p);
                // + 2.3e-16 / y: the rounding of 1 − α (and of α near 1) near x = 1.
                let slack = f64::EPSILON / y;
                assert!(
                    q <= bound * (1.0 + 1e-9) + slack,
                    "{t:?} h={h}: {q} > {bound}"
                );
                assert!(q <= prev, "{t:?}: the quotient does not shrink with h");
                prev = q;
            }
        }
    }
}

/// α is exactly 0 on one side of the support `[u0 − w/2, u0 + w/2]` and exactly 1 on the other
/// (so the blend skips a component there), strictly between inside it.
#[test]
fn the_transition_is_exactly_0_or_1_outside_its_support() {
    let mut r = rng(228);
    for _ in 0..200 {
        let t = random_transition(&mut r);
        let (lo, hi) = t.support();
        let rising = t.direction == Direction::Rising;
        for k in 0..=200 {
            let u = -FRAC_PI_2 + PI * k as f64 / 200.0;
            let a = t.value(u);
            if u <= lo {
                assert_eq!(a, if rising { 0.0 } else { 1.0 }, "{t:?} u={u}");
            } else if u >= hi {
                assert_eq!(a, if rising { 1.0 } else { 0.0 }, "{t:?} u={u}");
            } else {
                assert!(a > 0.0 && a < 1.0, "{t:?} u={u}: {a}");
            }
        }
    }
}

/// α(u0) = 1/2 for every character and direction (the centring c(ν)); α stays in [0, 1] and is
/// monotone in the stated direction.
#[test]
fn the_transition_is_centred_and_monotone() {
    let mut r = rng(221);
    for _ in 0..200 {
        let t = random_transition(&mut r);
        assert!(
            (t.value(t.u0) - 0.5).abs() < 1e-12,
            "{t:?}: {}",
            t.value(t.u0)
        );
        let s = t.direction.sign();
        let mut prev = t.value(-FRAC_PI_2);
        for k in 1..=400 {
            let a = t.value(-FRAC_PI_2 + PI * k as f64 / 400.0);
            assert!((0.0..=1.0).contains(&a));
            assert!(s * (a - prev) >= -1e-15, "{t:?}: not monotone at {k}");
            prev = a;
        }
    }
}

/// The limits: w → 0 is the step at u0 (exactly 0 and 1 beyond w/2 from u0, for every
/// character), w → ∞ the constant 1/2 (within p·|u − u0|/w: T's largest slope is p, at x = ½).
#[test]
fn the_transition_limits_are_a_step_and_a_constant() {
    for rho in [-RHO_MAX, 0.0, RHO_MAX] {
        let step = Transition::new(Direction::Rising, 0.2, W_MIN, rho).unwrap();
        for (u, want) in [
            (0.19, 0.0),
            (0.21, 1.0),
            (-FRAC_PI_2, 0.0),
            (FRAC_PI_2, 1.0),
        ] {
            assert_eq!(step.value(u), want, "ρ={rho} u={u}");
        }
        let fall = Transition {
            direction: Direction::Falling,
            ..step
        };
        assert!(fall.value(0.19) == 1.0 && fall.value(0.21) == 0.0);
        let flat = Transition::new(Direction::Rising, 0.2, W_MAX, rho).unwrap();
        let p = 1.0 + rho.exp();
        for u in [-FRAC_PI_2, 0.0, FRAC_PI_2] {
            let bound = p * (u - 0.2_f64).abs() / W_MAX + 1e-12;
            assert!(
                (flat.value(u) - 0.5).abs() <= bound,
                "{u}: {}",
                flat.value(u)
            );
        }
    }
}

/// A falling transition is the rising one mirrored about u0: α_f(u) = α_r(2 u0 − u).
#[test]
fn falling_is_rising_mirrored() {
    let mut r = rng(222);
    for _ in 0..100 {
        let mut t = random_transition(&mut r);
        t.u0 = t.u0.clamp(-0.3, 0.3);
        let rise = Transition {
            direction: Direction::Rising,
            ..t
        };
        let fall = Transition {
            direction: Direction::Falling,
            ..t
        };
        for k in 0..=50 {
            let u = -1.2 + 2.4 * k as f64 / 50.0;
            let m = 2.0 * t.u0 - u;
            if m.abs() <= FRAC_PI_2 {
                assert!((fall.value(u) - rise.value(m)).abs() < 1e-12);
            }
        }
    }
}

/// `level(p)` inverts α: α(level(p)) = p wherever the level lies in the domain.
#[test]
fn level_inverts_the_transition() {
    let mut r = rng(223);
    for _ in 0..200 {
        let t = random_transition(&mut r);
        for p in [0.1, 0.5, 0.9, 0.01] {
            let u = t.level(p);
            if u.abs() < FRAC_PI_2 {
                assert!((t.value(u) - p).abs() < 1e-9, "{t:?} p={p}: {}", t.value(u));
            }
        }
        let (lo, hi) = t.span_10_90();
        // x_90 − x_10 = σ(ln 9 / p) − σ(−ln 9 / p) = tanh(ln 9 / (2p)), inside the support.
        let p = 1.0 + t.character.exp();
        assert!(
            (hi - lo - t.w * (9f64.ln() / (2.0 * p)).tanh()).abs() < 1e-9 * (1.0 + t.w),
            "{t:?}"
        );
        assert!(hi - lo < t.w);
        assert!((t.level(0.5) - t.u0).abs() < 1e-12);
    }
}

/// `project` clamps every parameter into its range and replaces NaN.
#[test]
fn project_keeps_the_transition_valid() {
    let mut t = Transition::new(Direction::Rising, 0.0, 1.0, 0.0).unwrap();
    for q in [
        [5.0, 20.0, 9.0],
        [-5.0, -20.0, -9.0],
        [f64::NAN, f64::NAN, f64::NAN],
    ] {
        t.set_params(&q);
        t.project();
        t.check().unwrap();
    }
    assert_eq!((t.u0, t.w, t.character), (0.0, 1.0, 0.0));
    assert!(Transition::new(Direction::Rising, 2.0, 1.0, 0.0).is_err());
    assert!(Transition::new(Direction::Rising, 0.0, 0.0, 0.0).is_err());
    assert!(Transition::new(Direction::Rising, 0.0, 1.0, f64::NAN).is_err());
}

fn transition_model(r: &mut ChaCha8Rng) -> Model {
    Model {
        shape: Shape::Blend {
            s1: Primitive::Superellipsoid(random_se(r)),
            s2: Primitive::Superellipsoid(random_se(r)),
            alpha: random_transition(r).into(),
        },
        ..Model::single(Primitive::Superellipsoid(random_se(r)))
    }
}

/// The blend's Jacobian columns of a transition (`(s1 − s2) ∂α/∂q_b`) and its tangent s_u
/// against finite differences of the whole model, away from the singular rows.
#[test]
fn blend_jacobian_with_a_transition_matches_fd() {
    let mut r = rng(224);
    for _ in 0..40 {
        let m = transition_model(&mut r);
        m.check().unwrap();
        assert_eq!(m.params().len(), m.param_names().len());
        assert!(m.param_names().contains(&"blend.log_w".to_string()));
        for _ in 0..5 {
            let u = r.random_range(-1.4..1.4);
            let v = r.random_range(-3.0..3.0);
            check_model_at(&m, u, v, 1e-7, 1e-4);
        }
    }
}

/// The model file: a transition round-trips as `alpha: {"kind": "transition", …}`; a supertoroid
/// with a transition is refused with a message that says why.
#[test]
fn transition_model_files_round_trip_and_st_is_refused() {
    let mut r = rng(225);
    let m = transition_model(&mut r);
    let f = crate::io::model_file::ModelFile::new(m.clone(), Default::default());
    let text = f.to_json();
    assert!(text.contains("\"kind\": \"transition\""), "{text}");
    let again = crate::io::model_file::ModelFile::parse(&text, "t.json").unwrap();
    assert_eq!(again.model, m);
    let bad = text.replace("\"character\"", "\"shape\"");
    let e = crate::io::model_file::ModelFile::parse(&bad, "t.json").unwrap_err();
    assert!(e.to_string().contains("t.json"), "{e}");
    let torus = Model {
        shape: Shape::Blend {
            s1: Primitive::Supertoroid(Supertoroid::closed(1.0, 1.0)),
            s2: Primitive::Superellipsoid(random_se(&mut r)),
            alpha: BlendFunction::Transition(random_transition(&mut r)),
        },
        genus: Genus::Zero,
        ..m
    };
    let e = torus.check().unwrap_err().to_string();
    assert!(e.contains("se+se"), "{e}");
}

/// Spline model files load and save byte for byte as before the transition existed: the
/// committed fuzz seeds (written by the spline-only code) come back identical from `to_json`.
#[test]
fn spline_model_files_are_unchanged() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds/model_file");
    let mut n = 0;
    for name in ["bullet.json", "light_bulb.json", "pinched_sphere.json"] {
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        let f = crate::io::model_file::ModelFile::parse(&text, name).unwrap();
        let Shape::Blend { alpha, .. } = &f.model.shape else {
            panic!("{name} is a blend");
        };
        assert!(alpha.as_spline().is_some());
        assert_eq!(f.to_json().trim_end(), text.trim_end(), "{name}");
        n += 1;
    }
    assert_eq!(n, 3);
}

/// `--blend transition` is refused for `se+st` (its genus change needs the spline), accepted for
/// `se+se`; the default stays the spline.
#[test]
fn blend_option_is_validated() {
    use crate::blend::BlendKind;
    use crate::fit::{FitOptions, ModelKind};
    assert_eq!(FitOptions::DEFAULT.blend, BlendKind::Spline);
    let e = FitOptions::DEFAULT
        .with_model(ModelKind::SeSt)
        .with_blend(BlendKind::Transition)
        .unwrap_err();
    assert_eq!(e.name, "--blend");
    assert!(e.why.contains("se+se"), "{}", e.why);
    let o = FitOptions::DEFAULT
        .with_model(ModelKind::SeSe)
        .with_blend(BlendKind::Transition)
        .unwrap();
    assert_eq!(o.blend, BlendKind::Transition);
}

/// A `--blend transition` fit of a noisy full bullet scan: the model's α is a transition, the
/// report charges 3 blending parameters (5 + 5 + 3) and reads the transition, and the fit is
/// not a failed one (those end at 5 σ and more): within 3 noise σ. It is not required to reach
/// the noise floor: the transition fits the bullet less closely than the spline
/// (docs/decisions.md).
#[test]
fn a_transition_fit_reports_its_transition() {
    use crate::blend::BlendKind;
    use crate::fit::{FitOptions, ModelKind};
    let truth = crate::gallery::by_name("bullet").unwrap();
    let sigma = 0.005 * truth.size();
    let pts: Vec<_> = crate::synth::sample_surface(&truth, 2000, sigma, 3)
        .unwrap()
        .into_iter()
        .map(|s| s.point)
        .collect();
    let (cloud, _) = crate::PointCloud::from_points_dropping_nonfinite(pts);
    let o = FitOptions::DEFAULT
        .with_model(ModelKind::SeSe)
        .with_blend(BlendKind::Transition)
        .unwrap();
    let r = crate::fit(&cloud, &o).unwrap();
    let Shape::Blend { alpha, .. } = &r.model.shape else {
        panic!("a blend");
    };
    assert!(alpha.as_transition().is_some());
    assert_eq!(r.report.shape_parameters, 13);
    let t = r
        .report
        .transition
        .as_ref()
        .expect("the report reads the transition");
    assert!(t.width > 0.0 && t.location.abs() < truth.size());
    assert!(r.report.rms < 3.0 * sigma, "rms {} σ", r.report.rms / sigma);
}

/// The α plot of a transition marks the location and the 10–90 % width (three knot marks, no
/// control polygon); a spline keeps its knots and controls.
#[test]
fn the_alpha_plot_marks_the_transition() {
    let mut r = rng(226);
    let mut m = transition_model(&mut r);
    if let Shape::Blend { alpha, .. } = &mut m.shape {
        *alpha = Transition::new(Direction::Rising, 0.1, 0.1, 0.0)
            .unwrap()
            .into();
    }
    let svg = crate::report::alpha_plot_of(&m, &Default::default())
        .unwrap()
        .to_svg();
    assert_eq!(svg.matches("knot-line").count(), 3, "{svg}");
    assert!(!svg.contains("control-polygon"));
}
