//! The spurious-surface figures of the report (`unsupported_area_pct`, `folded_area_pct`,
//! `max_excursion`, issue 19): zero on true shapes and on correct fits, in the JSON.

use super::scan;
use blendfit::fit::support::{self, reach};
use blendfit::fit::{fit, FitOptions, ModelKind};
use blendfit::gallery::gallery;
use blendfit::mesh::NodeGrid;
use blendfit::query::nearest::PointIndex;

/// Every gallery shape (blends, tapered, bent, the torus) measured against a dense sample of
/// itself: no fold, and no more unsupported area than random sampling's own holes (0.2 % of
/// the area lies beyond 3 median spacings of a random sampling, `support::SPACINGS`).
#[test]
fn the_gallery_shapes_have_no_folds_and_are_supported_by_their_own_scans() {
    for (name, m) in gallery() {
        let fine = NodeGrid::new(129, 129, m.genus).unwrap().to_trimesh(&m);
        let data = fine.area_samples(20_000, 7);
        let index = PointIndex::new(&data);
        let spacing = {
            let mut d: Vec<f64> = data
                .iter()
                .map(|p| index.k_nearest(p, 2)[1].1.sqrt())
                .collect();
            d.sort_by(f64::total_cmp);
            d[d.len() / 2]
        };
        let mesh = NodeGrid::new(33, 33, m.genus).unwrap().to_trimesh(&m);
        let s = support::measure(&mesh, &index, None, reach(None, spacing));
        assert_eq!(s.folded_area_pct, 0.0, "{name}: {s:?}");
        assert!(s.unsupported_area_pct < 1.0, "{name}: {s:?}");
    }
}

/// A correct fit of a full sphere scan: nothing unsupported or folded, the largest excursion a
/// few data spacings (0.5 % noise, 2 000 points: spacing ≈ 0.04 of the radius), no warning.
#[test]
fn a_correct_fit_has_no_spurious_surface() {
    let m = blendfit::gallery::by_name("sphere").unwrap();
    let cloud = scan(&m, 2000, None, 0.005, 3);
    let r = fit(&cloud, &FitOptions::DEFAULT.with_model(ModelKind::Se)).unwrap();
    let rep = &r.report;
    assert!(rep.unsupported_area_pct < 1.0, "{rep:?}");
    assert_eq!(rep.folded_area_pct, 0.0);
    assert!(
        rep.max_excursion > 0.0 && rep.max_excursion < 0.2 * m.size(),
        "{rep:?}"
    );
    assert!(rep.warnings.is_empty(), "{:?}", rep.warnings);
}
