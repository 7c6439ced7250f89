//! The automatic genus change (issue 4): rings become genus 1 with the right hole, genus-0
//! objects stay genus 0, the refold moves no node, and the reverse transition closes a hole.

use super::fit::{scan, surface_chamfer};
use blendfit::blend::Shape;
use blendfit::fit::{fit, FitOptions, ModelKind};
use blendfit::gallery::by_name;
use blendfit::model::Model;
use blendfit::pose::Pose;
use blendfit::primitive::{Primitive, Supertoroid};
use nalgebra::{UnitQuaternion, Vector3};

/// A ring: a supertoroid with outer half-widths (1, a2), hole sizes (h4, h5), tube squareness ε1.
fn ring(a2: f64, h4: f64, h5: f64, eps1: f64, seed: u64) -> Model {
    let tube = 1.0 / (h4 + 1.0);
    let mut m = Model::single(Primitive::Supertoroid(Supertoroid {
        a1: 1.0,
        a2,
        a3: tube,
        a4: h4,
        a5: h5,
        eps1,
        eps2: 1.0,
    }));
    let s = seed as f64;
    let axis = Vector3::new((s * 1.3).sin(), (s * 0.7).cos(), 0.4);
    m.pose = Pose::new(
        Vector3::new(2.0, -1.0, 0.5 * s),
        UnitQuaternion::from_scaled_axis(axis),
    );
    m
}

fn se_st() -> FitOptions {
    FitOptions::DEFAULT
        .with_model(ModelKind::SeSt)
        .with_knots(3)
        .unwrap()
        .with_grid(16, 12)
        .unwrap()
}

/// The fitted torus component's hole half-widths (sorted), in user units.
fn holes(m: &Model) -> [f64; 2] {
    let t = match &m.shape {
        Shape::Blend {
            s1: Primitive::Supertoroid(t),
            ..
        }
        | Shape::Single {
            s1: Primitive::Supertoroid(t),
        } => t,
        _ => panic!("no supertoroid"),
    };
    let (x, y) = t.hole_half_widths();
    [x.min(y), x.max(y)]
}

struct Case {
    name: String,
    truth: Model,
    view: Option<[f64; 3]>,
}

fn grid_cases() -> Vec<Case> {
    let mut out = Vec::new();
    let mut seed = 0;
    for &h in &[1.8, 3.0] {
        for &eps1 in &[1.0, 0.3] {
            for view_deg in [None, Some(30.0f64), Some(60.0)] {
                seed += 1;
                let truth = ring(1.0, h, h, eps1, seed);
                // View direction within 60° of the ring axis (the body z axis).
                let view = view_deg.map(|d: f64| {
                    let v = truth.pose.quaternion()
                        * Vector3::new(d.to_radians().sin(), 0.0, d.to_radians().cos());
                    [v.x, v.y, v.z]
                });
                out.push(Case {
                    name: format!("hole {h} eps1 {eps1} view {view_deg:?}"),
                    truth,
                    view,
                });
            }
        }
    }
    seed += 1;
    out.push(Case {
        name: "asymmetric hole 2.5/1.7".into(),
        truth: ring(0.8, 2.5, 1.7, 0.7, seed),
        view: None,
    });
    out
}

/// Runs the cases; returns the failures (each with why).
fn run_cases(cases: &[Case]) -> Vec<String> {
    let mut failures = Vec::new();
    for c in cases {
        let cloud = scan(&c.truth, 1500, c.view, 0.005, 11);
        let r = fit(&cloud, &se_st()).unwrap();
        let want = holes(&c.truth);
        let mut why = Vec::new();
        if r.report.genus != 1 {
            why.push(format!("genus {}", r.report.genus));
        } else {
            let got = holes(&r.model);
            for k in 0..2 {
                if (got[k] - want[k]).abs() > 0.1 * want[k] {
                    why.push(format!("hole {got:?} vs {want:?}"));
                    break;
                }
            }
            let mesh = r.grid.to_trimesh(&r.model);
            if mesh.euler_characteristic() != 0 {
                why.push(format!("χ = {}", mesh.euler_characteristic()));
            }
            for e in &r.report.genus_events {
                assert!(
                    e.refold_jump < 1e-9,
                    "{}: the refold itself moved a node by {}",
                    c.name,
                    e.refold_jump
                );
            }
        }
        let ch = surface_chamfer(&c.truth, &r.model) / c.truth.size();
        // One-view scans leave the far side unseen; the bound covers the hidden half's error.
        let bound = if c.view.is_some() { 0.05 } else { 0.02 };
        if ch > bound {
            why.push(format!("chamfer {ch:.4} > {bound}"));
        }
        eprintln!(
            "{}: genus {} rms {:.4}% chamfer {ch:.4} {:?}",
            c.name, r.report.genus, r.report.rms_pct, why
        );
        if !why.is_empty() {
            failures.push(format!("{}: {}", c.name, why.join(", ")));
        }
    }
    eprintln!("success {}/{}", cases.len() - failures.len(), cases.len());
    failures
}

#[test]
fn round_and_asymmetric_rings_become_genus_one_with_the_right_hole() {
    let mut cases: Vec<Case> = grid_cases()
        .into_iter()
        .filter(|c| c.view.is_none())
        .collect();
    cases.push(Case {
        name: "gallery torus".into(),
        truth: by_name("torus").unwrap(),
        view: None,
    });
    let failures = run_cases(&cases);
    assert!(failures.is_empty(), "failures:\n{}", failures.join("\n"));
}

/// The one-view half of issue 4's grid (view within 60° of the ring axis), at scan seed 11.
/// Measured 5 of 8 before the hole trial fitted its torus like an accepted one (pulls only toward
/// unexplained data, the paper's hole stage first), 7 of 8 after, and 8 of 8 with the second
/// unsupported-poles trial (`genus::POLE_TRIALS`); the worst case then has Chamfer 0.035 of the
/// size against the 0.05 bound. Over scan seeds 1–11 the grid passes 79 of 88 (not asserted);
/// of the 9 failures 7 stay genus 0 (6 of them 60° views, 4 of those hole 1.8 ε1 1) and 2 are
/// genus 1 with a wrong hidden half (Chamfer 0.053 and 0.154).
#[test]
fn single_view_rings_become_genus_one() {
    let cases: Vec<Case> = grid_cases()
        .into_iter()
        .filter(|c| c.view.is_some())
        .collect();
    let failures = run_cases(&cases);
    assert!(failures.is_empty(), "failures:\n{}", failures.join("\n"));
}

#[test]
fn genus_zero_objects_stay_genus_zero() {
    for name in ["sphere", "bullet", "light_bulb", "box"] {
        let cloud = scan(&by_name(name).unwrap(), 1500, None, 0.005, 3);
        let r = fit(&cloud, &se_st()).unwrap();
        assert_eq!(
            r.report.genus, 0,
            "{name} became a torus: {:?}",
            r.report.genus_events
        );
    }
}

#[test]
fn switching_off_genus_change_keeps_genus_zero() {
    let cloud = scan(&ring(1.0, 2.5, 2.5, 1.0, 1), 1500, None, 0.005, 3);
    let r = fit(&cloud, &se_st().with_genus_change(false)).unwrap();
    assert_eq!(r.report.genus, 0);
    assert!(r.report.genus_events.is_empty());
}

/// Without the unsupported-hole rule the ring opened its hole to a4 ≈ 400 and covered the sphere
/// as a degenerate genus-1 blend; now the hole is shut and the reverse rule fires.
#[test]
fn a_closing_hole_turns_the_torus_back_into_a_sphere() {
    // Fit a ring first (genus 1), then give the fitted model a sphere's data.
    let ring_fit = fit(
        &scan(&ring(1.0, 2.5, 2.5, 1.0, 2), 1500, None, 0.005, 3),
        &se_st(),
    )
    .unwrap();
    assert_eq!(ring_fit.report.genus, 1);
    let sphere = scan(&by_name("sphere").unwrap(), 1500, None, 0.005, 4);
    let r = blendfit::fit::refit(&ring_fit.model, &sphere, &se_st()).unwrap();
    assert_eq!(r.report.genus, 0, "events {:?}", r.report.genus_events);
    assert!(r.report.genus_events.iter().any(|e| e.genus == 0));
    let truth = by_name("sphere").unwrap();
    let ch = surface_chamfer(&truth, &r.model) / truth.size();
    assert!(
        ch <= 0.02,
        "genus 0 but a poor sphere: Chamfer {ch:.4} of the size"
    );
    // The hole may close under the data forces alone or be shut by the unsupported-hole rule
    // (both measured, depending on the trajectory); either way the trace records the switch.
    let events: Vec<&str> = r.trace.iter().filter_map(|t| t.event.as_deref()).collect();
    assert!(
        events.iter().any(|e| e.starts_with("genus 1 -> 0")),
        "no genus 1 -> 0 event in the trace: {events:?}"
    );
}

/// The unsupported-hole rule must not shut a hole that the data support: refitting a fitted ring
/// to a fresh scan of the same ring (full, or one view 30° or 60° off the axis) keeps genus 1,
/// with the hole.
#[test]
fn a_supported_hole_stays_open_on_refit() {
    let truth = ring(1.0, 2.5, 2.5, 1.0, 2);
    let ring_fit = fit(&scan(&truth, 1500, None, 0.005, 3), &se_st()).unwrap();
    assert_eq!(ring_fit.report.genus, 1);
    for view_deg in [None, Some(30.0f64), Some(60.0)] {
        let view = view_deg.map(|d| {
            let v = truth.pose.quaternion()
                * Vector3::new(d.to_radians().sin(), 0.0, d.to_radians().cos());
            [v.x, v.y, v.z]
        });
        let cloud = scan(&truth, 1500, view, 0.005, 5);
        let r = blendfit::fit::refit(&ring_fit.model, &cloud, &se_st()).unwrap();
        assert_eq!(
            r.report.genus, 1,
            "{view_deg:?}: {:?}",
            r.report.genus_events
        );
        let shut: Vec<_> = r
            .trace
            .iter()
            .filter_map(|t| t.event.as_deref())
            .filter(|e| e.starts_with("hole unsupported"))
            .collect();
        assert!(shut.is_empty(), "{view_deg:?}: {shut:?}");
        let (got, want) = (holes(&r.model), holes(&truth));
        for k in 0..2 {
            assert!(
                (got[k] - want[k]).abs() <= 0.1 * want[k],
                "{view_deg:?}: hole {got:?} vs {want:?}"
            );
        }
    }
}

/// Issue 4: one-view scans of genus-0 objects stay genus 0 (views 37° and 60° off the axis, scan
/// seeds 3, 4, 7). Before the open-shell rule (`blendfit::fit::genus::open_shell`) the bullet and
/// the box at scan seed 3, view 37°, ended as degenerate tori (a4 ≈ 270 and 380: bands of no
/// thickness accepted by the hole trial's data-only clause). Measured at the 37° view over scan
/// seeds 3–10 (32 fits): 4 ended genus 1 before (bullet 3, 6, 7; box 3), none with the rule;
/// over the whole 96-fit genus-0 grid (full scan, 37° and 84° views): 6 before, none after. At
/// the 60° view [0.85, 0.1, 0.5] over scan seeds 3–10 (32 fits) 30 ended genus 0 with the aspect
/// test alone: the box at seeds 6 and 8 became a flat degenerate torus (a3 ≈ 0.001 and 0.02, a5 ≈
/// 470 and 90); with the wire test (`genus::WIRE_RATIO`) 32 of 32. Both boxes are in the cases.
#[test]
fn one_view_genus_zero_objects_stay_genus_zero() {
    let near = [0.3, -0.5, 0.8]; // 37° off the axis
    let oblique = [0.85, 0.1, 0.5]; // 60° off the axis
    let cases = [
        ("bullet", near, 3),
        ("box", near, 3),
        ("sphere", oblique, 4),
        ("light_bulb", oblique, 7),
        ("box", oblique, 6),
        ("box", oblique, 8),
    ];
    let mut failures = Vec::new();
    for (name, view, seed) in cases {
        let cloud = scan(&by_name(name).unwrap(), 1500, Some(view), 0.005, seed);
        let r = fit(&cloud, &se_st()).unwrap();
        eprintln!("{name} view {view:?} seed {seed}: genus {}", r.report.genus);
        if r.report.genus != 0 {
            failures.push(format!(
                "{name} {view:?} seed {seed}: {:?}",
                r.report.genus_events
            ));
        }
    }
    assert!(failures.is_empty(), "became tori:\n{}", failures.join("\n"));
}
