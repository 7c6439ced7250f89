//! `--model auto` (the default): every family is fitted and the lowest BIC is kept.

use super::scan;
use blendfit::fit::{fit, FitOptions, FitResult};
use blendfit::gallery::by_name;
use blendfit::model::Model;
use blendfit::primitive::{Primitive, Superellipsoid};

/// The report lists the three families, each with a finite BIC, and the chosen one has the
/// least; the limits of the fit hold for the three together.
fn assert_lowest_bic_kept(r: &FitResult) {
    let c = &r.report.candidates;
    assert_eq!(c.len(), 3, "{c:?}");
    assert!(c.iter().all(|c| c.bic.is_finite() && c.rms.is_finite()));
    let best = c.iter().min_by(|a, b| a.bic.total_cmp(&b.bic)).unwrap();
    assert_eq!(best.model, r.report.model, "{c:?}");
    assert_eq!(best.genus, r.report.genus, "{c:?}");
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
    assert_lowest_bic_kept(&r);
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
    assert_lowest_bic_kept(&r);
    assert_eq!((r.report.model.as_str(), r.report.genus), ("se+st", 1));
}
