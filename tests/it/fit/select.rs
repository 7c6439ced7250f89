//! `--model auto` (the default): every family is fitted and the lowest BIC is kept (of the
//! two-sided distance on a scan seen all round, of the RMS on one view).

use super::scan;
use blendfit::fit::{fit, FitOptions, FitResult, TransitionTrial, SESE_TRANSITION};
use blendfit::gallery::by_name;
use blendfit::model::Model;
use blendfit::primitive::{Primitive, Superellipsoid};

/// The report lists the three families and `se` with bending, each with finite figures, and the chosen one has the
/// least of the criterion the report names (`selected_by`): `two_sided_bic` for a scan seen all
/// round, `bic` for one view; `all_round` says which the scan is, when the test knows.
fn assert_lowest_criterion_kept(r: &FitResult, all_round_expected: Option<bool>) {
    assert_lowest_of(r, &["se", "se+se", "se+st", "se+bend"], all_round_expected);
}

/// [`assert_lowest_criterion_kept`] with the candidates `names`, in order.
fn assert_lowest_of(r: &FitResult, names: &[&str], all_round_expected: Option<bool>) {
    let c = &r.report.candidates;
    let got: Vec<&str> = c.iter().map(|c| c.model.as_str()).collect();
    assert_eq!(got, names, "{c:?}");
    // The bent `se` is charged for the bend's 3 parameters (b1, b2, b3) on top of `se`'s.
    let bent = names.iter().position(|&n| n == "se+bend").unwrap();
    assert_eq!(c[bent].parameters, c[0].parameters + 3, "{c:?}");
    assert!(c.iter().all(|c| {
        [
            c.bic,
            c.rms,
            c.two_sided,
            c.two_sided_bic,
            c.surface_to_data,
        ]
        .iter()
        .all(|x| x.is_finite())
    }));
    let by = r.report.selected_by.as_deref();
    assert!(matches!(by, Some("bic" | "two_sided_bic")), "{by:?}");
    let all_round = by == Some("two_sided_bic");
    if let Some(want) = all_round_expected {
        assert_eq!(by == Some("two_sided_bic"), want, "selected by {by:?}");
    }
    let score = |c: &blendfit::fit::report::CandidateReport| {
        if all_round {
            c.two_sided_bic
        } else {
            c.bic
        }
    };
    let best = c
        .iter()
        .min_by(|a, b| score(a).total_cmp(&score(b)))
        .unwrap();
    assert_eq!(best.model, r.report.model, "{c:?}");
    assert_eq!(best.genus, r.report.genus, "{c:?}");
}

/// `--blend both`: `auto` fits `se+se` with the transition too, as the candidate
/// `se+se/transition` after the spline's, charged for its 3 blending parameters instead of the
/// spline's 2L − 1 = 17, and the lowest criterion is kept among all five; a kept transition
/// fit reports its transition, a kept spline fit none.
#[test]
fn auto_with_both_blends_tries_the_transition_as_a_fifth_candidate() {
    let opts = FitOptions::DEFAULT
        .with_transition_trial(TransitionTrial::Always)
        .unwrap();
    let r = fit(
        &scan(&by_name("bullet").unwrap(), 2000, None, 0.005, 1),
        &opts,
    )
    .unwrap();
    let names = ["se", "se+se", SESE_TRANSITION, "se+st", "se+bend"];
    assert_lowest_of(&r, &names, Some(true));
    let c = &r.report.candidates;
    assert_eq!(c[2].parameters + 14, c[1].parameters, "{c:?}");
    assert_eq!(
        r.report.transition.is_some(),
        r.report.model == SESE_TRANSITION,
        "{}",
        r.report.model
    );
    assert!(FitOptions::DEFAULT
        .with_model(blendfit::fit::ModelKind::SeSe)
        .with_transition_trial(TransitionTrial::Always)
        .is_err());
}

/// `--blend auto` ([`TransitionTrial::AllRound`]): the transition candidate follows the
/// spline's on a scan seen all round, and is not fitted on one view.
#[test]
fn auto_blend_tries_the_transition_on_full_scans_only() {
    let opts = FitOptions::DEFAULT
        .with_transition_trial(TransitionTrial::AllRound)
        .unwrap();
    let bulb = by_name("light_bulb").unwrap();
    let full = fit(&scan(&bulb, 2000, None, 0.005, 2), &opts).unwrap();
    let names = ["se", "se+se", SESE_TRANSITION, "se+st", "se+bend"];
    assert_lowest_of(&full, &names, Some(true));
    let one = fit(&scan(&bulb, 2000, Some([0.3, 1.0, 0.4]), 0.005, 2), &opts).unwrap();
    assert_lowest_of(&one, &["se", "se+se", "se+st", "se+bend"], Some(false));
}

/// A scan of one superellipsoid: the blends fit it no better than itself, so the criterion's
/// charge for their 22–24 extra parameters (ln m each) keeps the single primitive.
#[test]
fn auto_keeps_a_single_superellipsoid_for_its_scan() {
    let truth = Model::single(Primitive::Superellipsoid(Superellipsoid {
        a1: 1.0,
        a2: 0.6,
        a3: 1.6,
        eps1: 0.5,
        eps2: 0.8,
    }));
    let r = fit(&scan(&truth, 2000, None, 0.005, 4), &FitOptions::DEFAULT).unwrap();
    assert_lowest_criterion_kept(&r, Some(true));
    assert_eq!(r.report.model, "se");
}

/// A full scan of a ring: a genus-0 blend can cover the hole only with surface where no data
/// are, and fits the tube worse; the supertoroid blend opens the hole and is kept, genus 1.
#[test]
fn auto_gives_a_ring_genus_one() {
    let r = fit(
        &scan(&by_name("torus").unwrap(), 2000, None, 0.005, 2),
        &FitOptions::DEFAULT,
    )
    .unwrap();
    assert_lowest_criterion_kept(&r, Some(true));
    assert_eq!((r.report.model.as_str(), r.report.genus), ("se+st", 1));
}

/// One-view scans of the gallery rings (torus, asymmetric torus; 5 views, scan seed 3) with the
/// default: at least 8 of 10 end genus 1 (measured: 8; 7 before `auto`'s se+st candidate got
/// the plain-spring schedule, see `fit::fit_kind`). The two misses: the round torus seen 17°
/// above its equator, whose se+st fit stays genus 0, and seen from straight above, where a
/// genus-0 blend that dips into the hole fits as well with fewer parameters.
#[test]
fn auto_gives_most_one_view_rings_genus_one() {
    let views = [
        [0.0, 0.0, 1.0],
        [0.3, 0.2, 1.0],
        [1.0, 0.0, 0.6],
        [1.0, 0.5, 0.3],
        [0.5, 1.0, 0.8],
    ];
    let mut rings = Vec::new();
    for name in ["torus", "asymmetric_torus"] {
        for v in views {
            let cloud = scan(&by_name(name).unwrap(), 2000, Some(v), 0.005, 3);
            let r = fit(&cloud, &FitOptions::DEFAULT).unwrap();
            eprintln!(
                "{name} view {v:?}: {} genus {}, selected by {:?}",
                r.report.model, r.report.genus, r.report.selected_by
            );
            // Seen from above, a ring shows both its outer and inner walls: either criterion.
            assert_lowest_criterion_kept(&r, None);
            rings.push(r.report.genus == 1);
        }
    }
    let n = rings.iter().filter(|&&g| g).count();
    assert!(n >= 8, "{n} of 10 one-view rings genus 1");
}

/// One-view scans of genus-0 gallery shapes (views 37° and 60° off their axis) stay genus 0
/// with the default: a supertoroid candidate that opens a hole there would have to fit better
/// than the superellipsoid blends by more than its parameters cost (measured: 20 of 20 over 5
/// views and seeds; here 8 of them).
#[test]
fn auto_keeps_one_view_genus_zero_objects_genus_zero() {
    let near = [0.3, -0.5, 0.8];
    let oblique = [0.85, 0.1, 0.5];
    let mut tori = Vec::new();
    for name in ["bullet", "box", "sphere", "light_bulb"] {
        for (view, seed) in [(near, 3), (oblique, 8)] {
            let cloud = scan(&by_name(name).unwrap(), 1500, Some(view), 0.005, seed);
            let r = fit(&cloud, &FitOptions::DEFAULT).unwrap();
            // One view of a convex shape: chosen by BIC (the model's hidden side has no data).
            assert_lowest_criterion_kept(&r, Some(false));
            if r.report.genus != 0 {
                tori.push(format!("{name} {view:?} seed {seed}: {}", r.report.model));
            }
        }
    }
    assert!(tori.is_empty(), "became tori:\n{}", tori.join("\n"));
}
