//! Bad values, outliers, determinism, limits.

use super::scan;
use blendfit::cloud::PointCloud;
use blendfit::fit::{fit, FitError, FitOptions, ModelKind, StopReason};
use blendfit::gallery::by_name;
use nalgebra::Vector3;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};

fn cloud(points: Vec<Vector3<f64>>) -> PointCloud {
    PointCloud::from_points_dropping_nonfinite(points).0
}

#[test]
fn too_few_and_identical_points_are_typed_errors() {
    for n in 1..=5 {
        let c = cloud((0..n).map(|i| Vector3::new(i as f64, 0.0, 1.0)).collect());
        assert!(
            matches!(fit(&c, &FitOptions::DEFAULT), Err(FitError::TooFewPoints { got }) if got == n)
        );
    }
    let same = cloud(vec![Vector3::new(1.0, 2.0, 3.0); 100]);
    assert!(matches!(
        fit(&same, &FitOptions::DEFAULT),
        Err(FitError::Degenerate)
    ));
}

/// Data that do not determine a model are typed errors that say what is wrong (before: each
/// was fitted and reported "converged", e.g. two points for sizes 0.04, 0.22 and 3.1).
#[test]
fn too_few_distinct_points_and_flat_clouds_are_typed_errors() {
    let o = FitOptions::DEFAULT.with_model(ModelKind::Se);
    let two: Vec<_> = (0..2000)
        .map(|i| Vector3::new(1.0, 2.0, 3.0) + Vector3::new(0.3, -1.0, 2.0) * (i % 2) as f64)
        .collect();
    let e = fit(&cloud(two), &o).unwrap_err();
    assert!(
        matches!(e, FitError::TooFewDistinct { distinct: 2, .. }),
        "{e:?}"
    );
    assert!(e.to_string().starts_with("2 distinct points"), "{e}");

    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    // A plane through the origin, tilted (not an axis plane), and a line.
    let (u, v) = (Vector3::new(1.0, 0.5, -0.3), Vector3::new(-0.2, 1.0, 0.7));
    let planar: Vec<_> = (0..300)
        .map(|_| u * r.random_range(-1.0..1.0) + v * r.random_range(-1.0..1.0))
        .collect();
    let line: Vec<_> = (0..300)
        .map(|i| Vector3::new(i as f64, 2.0 * i as f64, 0.5 * i as f64 + 7.0))
        .collect();
    for (name, pts, dims) in [("planar", planar, 2), ("collinear", line, 1)] {
        let e = fit(&cloud(pts), &o).unwrap_err();
        let FitError::Flat {
            dimensions,
            spread,
            extent,
            tolerance,
        } = e
        else {
            panic!("{name}: {e:?}");
        };
        assert_eq!(dimensions, dims, "{name}");
        assert!(
            spread <= tolerance && tolerance < 1e-9 * extent,
            "{name}: {e}"
        );
        let msg = e.to_string();
        assert!(
            msg.contains(&format!("span {dims} dimension(s)")) && msg.contains("extent"),
            "{name}: {msg}"
        );
    }
}

/// A unit sphere 1e15 from the origin (coordinates rounded to 0.125 there) is fitted after its
/// data are centred (before: refused as "no extent (all identical) or overflow f64"). The
/// rounding is noise of RMS 0.125/√12 ≈ 0.036 per coordinate, so the radius is within 0.1.
#[test]
fn a_unit_sphere_far_from_the_origin_is_fitted() {
    let offset = Vector3::new(1e15, -1e15, 1e15);
    let sphere = scan(&by_name("sphere").unwrap(), 2000, None, 0.0, 3);
    let far: Vec<_> = sphere.points().iter().map(|p| p + offset).collect();
    let r = fit(&cloud(far), &FitOptions::DEFAULT.with_model(ModelKind::Se)).unwrap();
    let q = r.model.params();
    let names = r.model.param_names();
    for (n, x) in names.iter().zip(&q) {
        if n.ends_with(".a1") || n.ends_with(".a2") || n.ends_with(".a3") {
            assert!((x - 1.0).abs() < 0.1, "{n} = {x}");
        }
    }
    assert!(
        (r.model.pose.c() - offset).amax() < 0.1,
        "{:?}",
        r.model.pose.c()
    );
    let centre: Vec<f64> = r.report.parameters[..3].iter().map(|p| p.value).collect();
    assert_eq!(centre, r.model.pose.center.to_vec());
    assert!(r.report.rms < 0.1, "rms {}", r.report.rms);
}

/// Extents the fit cannot square in f64 are refused with what goes wrong (before: "no extent
/// (all identical) or overflow f64", for a sphere that has an extent and overflows nothing).
#[test]
fn spheres_too_small_or_too_large_for_f64_squares_get_a_true_message() {
    let sphere = scan(&by_name("sphere").unwrap(), 500, None, 0.0, 1);
    for (scale, word) in [(1e-300, "underflow"), (1e200, "overflow")] {
        let pts: Vec<_> = sphere.points().iter().map(|p| p * scale).collect();
        let e = fit(&cloud(pts), &FitOptions::DEFAULT).unwrap_err();
        let FitError::ExtentOutOfRange { extent } = e else {
            panic!("{scale}: {e:?}");
        };
        // The longest side of the bounding box of a unit sphere's samples: just under 2.
        assert!(extent > 1.9 * scale && extent <= 2.0 * scale, "{extent}");
        assert!(e.to_string().contains(word), "{e}");
    }
}

#[test]
fn huge_tiny_and_doubled_clouds_give_finite_constrained_fits() {
    let sphere = scan(&by_name("sphere").unwrap(), 500, None, 0.0, 1);
    let huge: Vec<_> = sphere
        .points()
        .iter()
        .map(|p| p * 1e9 + Vector3::repeat(3e9))
        .collect();
    let tiny: Vec<_> = sphere.points().iter().map(|p| p * 1e-9).collect();
    let doubled: Vec<_> = sphere.points().iter().flat_map(|p| [*p, *p]).collect();
    for (name, pts) in [
        ("huge", huge),
        ("tiny", tiny),
        ("every point twice", doubled),
    ] {
        let res = fit(&cloud(pts), &FitOptions::DEFAULT.with_model(ModelKind::Se)).unwrap();
        let q = res.model.params();
        assert!(q.iter().all(|x| x.is_finite()), "{name}: finite parameters");
        assert!(
            res.model.check().is_ok(),
            "{name}: constraints hold: {:?}",
            res.model.check()
        );
        assert!(res.report.rms.is_finite());
    }
}

#[test]
fn fit_is_deterministic_for_a_seed() {
    let c = scan(&by_name("bullet").unwrap(), 800, None, 0.005, 5);
    let o = FitOptions::DEFAULT.with_seed(3);
    let a = fit(&c, &o).unwrap();
    let b = fit(&c, &o).unwrap();
    assert_eq!(
        a.model.params(),
        b.model.params(),
        "bit-identical parameters"
    );
    assert_eq!(a.report.rms.to_bits(), b.report.rms.to_bits());
}

#[test]
fn iteration_limit_is_reported() {
    let c = scan(&by_name("bullet").unwrap(), 500, None, 0.005, 5);
    let r = fit(&c, &FitOptions::DEFAULT.with_max_iterations(7).unwrap()).unwrap();
    assert_eq!(r.report.stop_reason, StopReason::IterationLimit);
    assert!(r.report.iterations <= 7);
}

#[test]
fn outliers_do_not_ruin_the_fit() {
    let truth = by_name("cylinder").unwrap();
    let clean = scan(&truth, 1600, None, 0.005, 8);
    let base = fit(&clean, &FitOptions::DEFAULT.with_model(ModelKind::Se)).unwrap();
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    let mut pts = clean.points().to_vec();
    let n_out = pts.len() / 4; // 20 % of the final cloud
    for _ in 0..n_out {
        pts.push(Vector3::new(
            r.random_range(-2.0..2.0),
            r.random_range(-2.0..2.0),
            r.random_range(-2.5..2.5),
        ));
    }
    let res = fit(&cloud(pts), &FitOptions::DEFAULT.with_model(ModelKind::Se)).unwrap();
    // RMS on the inliers only: distance of the clean points to the fitted surface.
    let inl = blendfit::fit::surface_rms(&res.model, clean.points());
    eprintln!(
        "outliers: inlier rms {inl:.5}, clean fit rms {:.5}, {} sparse points set aside",
        base.report.rms, res.report.sparse
    );
    // The reference must itself be right (measured at b67a8a0: the clean fit sat at 11 σ with
    // the flat ends unfitted, and the ratio below passed against it).
    let sigma = 0.005 * truth.size();
    assert!(
        base.report.rms < 1.2 * sigma,
        "clean fit rms {} vs σ {sigma}",
        base.report.rms
    );
    // Measured 1.0× since stray points are set aside (`clutter::sparse_points`); before, with
    // the Cauchy weights alone, 11×. Allow 1.5×.
    assert!(
        inl < 1.5 * base.report.rms,
        "inlier rms {inl} vs clean fit {}",
        base.report.rms
    );
    assert!(
        res.report.outliers > n_out / 2 && res.report.sparse > n_out / 2,
        "outliers reported: {}",
        res.report.outliers
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]
    #[test]
    fn arbitrary_finite_clouds_never_panic(pts in prop::collection::vec((-1e3f64..1e3, -1e3f64..1e3, -1e3f64..1e3), 0..60)) {
        let c = cloud(pts.into_iter().map(|(x, y, z)| Vector3::new(x, y, z)).collect());
        match fit(&c, &FitOptions::DEFAULT.with_model(ModelKind::Se).with_max_iterations(40).unwrap()) {
            Ok(r) => {
                prop_assert!(r.model.params().iter().all(|x| x.is_finite()));
                prop_assert!(r.model.check().is_ok());
            }
            Err(FitError::TooFewPoints { .. } | FitError::Degenerate | FitError::TooFewDistinct { .. } | FitError::Flat { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }
}

/// A depth camera's view of an object standing on a table: the table plane's points around
/// the object's foot (what the camera sees of it: not under the object, not in its shadow)
/// make up a quarter of the cloud. The robust weights must keep the fit on the object.
///
/// A table under a single-view scan (25 % of the cloud). Before the support-plane step
/// (measured at 9bb0661): inlier RMS 22× the clean fit's, 0 of 500 plane points counted as
/// outliers — the superellipsoid grew a huge flank through the table.
#[test]
fn stray_table_plane_does_not_ruin_the_fit() {
    let truth = by_name("cylinder").unwrap(); // radius 0.6, half-height 1.2, axis z, centred
    let view = [1.0, 0.4, 0.7];
    let clean = scan(&truth, 1500, Some(view), 0.005, 11);
    let opts = FitOptions::DEFAULT.with_model(ModelKind::Se);
    let base = fit(&clean, &opts).unwrap();

    let (radius, half) = (0.6, 1.2);
    let sigma = 0.005 * truth.size();
    let d = Vector3::from(view).normalize();
    // Seen from `view`: the ray from the table point towards the camera misses the cylinder.
    let seen = |x: f64, y: f64| {
        let t_top = 2.0 * half / d.z; // the ray leaves the object's height range here
        let (px, py, dx, dy) = (x, y, d.x * t_top, d.y * t_top);
        let s = (-(px * dx + py * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        let (cx, cy) = (px + s * dx, py + s * dy);
        cx * cx + cy * cy > radius * radius
    };
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    let n_plane = clean.len() / 3; // 25 % of the final cloud
    let mut plane = Vec::with_capacity(n_plane);
    while plane.len() < n_plane {
        let (x, y) = (r.random_range(-1.8..1.8), r.random_range(-1.8..1.8));
        if seen(x, y) {
            let z = -half + sigma * (r.random_range(-1.0..1.0) + r.random_range(-1.0..1.0));
            plane.push(Vector3::new(x, y, z));
        }
    }
    let mut pts = clean.points().to_vec();
    pts.extend_from_slice(&plane);
    let res = fit(&cloud(pts), &opts).unwrap();
    let inl = blendfit::fit::surface_rms(&res.model, clean.points());
    eprintln!(
        "table plane: clean fit rms {:.5}, inlier rms {inl:.5} ({:.2}x), outliers {} of {n_plane} plane points ({} points in all)",
        base.report.rms,
        inl / base.report.rms,
        res.report.outliers,
        clean.len() + n_plane
    );
    // The reference must itself be right, or the ratio below means nothing (measured at
    // b67a8a0: the clean single-view fit sat at 6 σ, and the ratio passed against it). One view
    // of a sharp-edged cylinder: allow 1.5 σ.
    assert!(
        base.report.rms < 1.5 * sigma,
        "clean fit rms {} vs σ {sigma}",
        base.report.rms
    );
    // The object's bottom rim lies within the plane tolerance and is set aside with the table,
    // so the fit sees a little less of the object than the clean fit: allow 2.5× (measured
    // 1.8×; without the support-plane step it was 22×).
    assert!(
        inl < 2.5 * base.report.rms,
        "inlier rms {inl} vs clean fit {}",
        base.report.rms
    );
    assert!(
        res.report.outliers > n_plane / 2,
        "outliers reported: {} of {n_plane} plane points",
        res.report.outliers
    );
}

/// A sphere (radius 1, noise σ = 0.005, 2000 points) among as many points uniform in its
/// bounding cube ±1.5: too dense to be set aside as isolated, too many for the Cauchy weights.
/// Measured: `se` "converged" with sizes 1.7–1.9 at 10 noise floors, `se+se` at 6.3 (the floor
/// itself reads 6× σ among the outliers), where the clean sphere's fit leaves 0.93.
pub(crate) fn sphere_among_outliers(seed: u64) -> (PointCloud, PointCloud) {
    let clean = scan(&by_name("sphere").unwrap(), 2000, None, 0.005, seed);
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed + 1);
    let mut pts = clean.points().to_vec();
    for _ in 0..2000 {
        pts.push(Vector3::new(
            r.random_range(-1.5..1.5),
            r.random_range(-1.5..1.5),
            r.random_range(-1.5..1.5),
        ));
    }
    (clean, cloud(pts))
}

/// A fit that does not explain its data says so in `warnings` (before: no warnings, "converged",
/// rms 6 % of the diagonal); a clean sphere's fit has none.
#[test]
fn a_sphere_among_as_many_outliers_warns_and_a_clean_one_does_not() {
    // `se` only: `se+se` and `auto` warn too (measured 6.3 and 3.8 floors), at 10× the time.
    let (clean, noisy) = sphere_among_outliers(1);
    let r = fit(&noisy, &FitOptions::DEFAULT.with_model(ModelKind::Se)).unwrap();
    assert!(
        r.report.warnings.iter().any(|w| w.contains("noise floors")),
        "{:?}",
        r.report.warnings
    );
    let r = fit(&clean, &FitOptions::DEFAULT.with_model(ModelKind::Se)).unwrap();
    assert!(r.report.warnings.is_empty(), "{:?}", r.report.warnings);
    let floor = r.report.noise_floor.expect("a noise floor");
    // The floor of noise σ = 0.005 (see `restart`'s test: within 0.6–1.25 σ).
    assert!(floor > 0.003 && floor < 0.00625, "{floor}");
}

/// More than a quarter of the data set aside or weighted out is said (before: nothing). A sphere
/// with 1400 strays scattered through ±4 (41 % of the cloud), set aside as isolated points.
#[test]
fn a_scan_that_is_mostly_outliers_says_so() {
    let clean = scan(&by_name("sphere").unwrap(), 2000, None, 0.005, 4);
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let mut pts = clean.points().to_vec();
    while pts.len() < 3400 {
        let p: Vector3<f64> = Vector3::new(
            r.random_range(-4.0..4.0),
            r.random_range(-4.0..4.0),
            r.random_range(-4.0..4.0),
        );
        if (p.norm() - 1.0).abs() > 0.5 {
            pts.push(p);
        }
    }
    let res = fit(&cloud(pts), &FitOptions::DEFAULT.with_model(ModelKind::Se)).unwrap();
    let rep = &res.report;
    let share = (rep.outliers - rep.support_plane) as f64 / (rep.points + rep.sparse) as f64;
    assert!(share > 0.25, "{share}: {rep:?}");
    assert!(
        rep.warnings.iter().any(|w| w.contains("are outliers")),
        "{:?}",
        rep.warnings
    );
}

/// `n` points on a unit sphere (a Fibonacci lattice) with Gaussian-like noise σ ≈ 0.005 (the sum
/// of two uniforms), made by simple math: millions of points in a fraction of a second.
fn big_sphere(n: usize, seed: u64) -> PointCloud {
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let pts = (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let rho = (1.0 - z * z).sqrt();
            let phi = i as f64 * 2.399_963_229_728_653;
            let noise = 0.005 * (r.random_range(-1.0..1.0) + r.random_range(-1.0..1.0));
            Vector3::new(rho * phi.cos(), rho * phi.sin(), z) * (1.0 + noise)
        })
        .collect();
    cloud(pts)
}

/// `--max-seconds` bounds the whole fit, its preparation (support plane, isolated points, k-d
/// tree, noise floor) and its report too, and says where it cut. A million points with a limit
/// of 0.5 s: measured 0.7 s (before: 13 s, 0 iterations, the limit checked only between
/// iterations). The bound, 10× the limit, leaves room for a loaded machine.
#[test]
fn the_time_limit_bounds_preparation_and_report_of_a_million_points() {
    let c = big_sphere(1_000_000, 1);
    let o = FitOptions::DEFAULT
        .with_model(ModelKind::Se)
        .with_max_seconds(0.5)
        .unwrap();
    let t0 = std::time::Instant::now();
    let r = fit(&c, &o).unwrap();
    let took = t0.elapsed().as_secs_f64();
    assert!(took < 5.0, "{took} s");
    let rep = &r.report;
    assert_eq!(rep.stop_reason, StopReason::TimeLimit);
    assert!(rep.stopped_in.is_some(), "{rep:?}");
    assert!(
        rep.warnings
            .iter()
            .any(|w| w.starts_with("the time limit (0.5 s")),
        "{:?}",
        rep.warnings
    );
    assert!(rep.rms.is_finite() && r.model.check().is_ok());
    assert_eq!(rep.points + rep.sparse + rep.support_plane, c.len());
}

/// The case at full size: 5 million points, `se`, 30 s (before: 102 s, 0 iterations).
/// Heavy (a few GB, a minute of both cores): `cargo test --release -- --ignored five_million`.
#[test]
#[ignore]
fn the_time_limit_bounds_a_fit_of_five_million_points() {
    let c = big_sphere(5_000_000, 2);
    let o = FitOptions::DEFAULT
        .with_model(ModelKind::Se)
        .with_max_seconds(30.0)
        .unwrap();
    let t0 = std::time::Instant::now();
    let r = fit(&c, &o).unwrap();
    let took = t0.elapsed().as_secs_f64();
    eprintln!(
        "5M: {took:.1} s, stopped in {:?}, {} iterations",
        r.report.stopped_in, r.report.iterations
    );
    assert!(took < 45.0, "{took} s");
    assert_eq!(r.report.stop_reason, StopReason::TimeLimit);
}

/// Under a time limit, data of more than `fit::MATCH_BLOCK` points are matched in blocks with the
/// limit asked between them; a limit that never strikes gives the fit without one, bit for bit.
/// The fit reports its steps to a `Progress` callback, which changes nothing either.
#[test]
fn blocks_under_a_time_limit_and_progress_reports_change_no_fit() {
    let c = big_sphere(blendfit::fit::MATCH_BLOCK + 1000, 3);
    let o = FitOptions::DEFAULT.with_model(ModelKind::Se);
    let plain = fit(&c, &o).unwrap();
    let said = std::sync::Arc::new(std::sync::Mutex::new(Vec::<String>::new()));
    let log = said.clone();
    let watched =
        o.clone()
            .with_max_seconds(1e6)
            .unwrap()
            .with_progress(blendfit::fit::Progress::new(move |m| {
                log.lock().unwrap().push(m.to_string())
            }));
    let limited = fit(&c, &watched).unwrap();
    assert_eq!(plain.model.params(), limited.model.params());
    assert_eq!(plain.report.rms.to_bits(), limited.report.rms.to_bits());
    assert_eq!(limited.report.stop_reason, StopReason::Converged);
    let said = said.lock().unwrap();
    for step in [
        "looking for a support plane",
        "looking for isolated points",
        "preparing the data",
        "stage rough (",
        &format!("stage final ({} points), iteration 1", c.len()),
        "report (",
    ] {
        assert!(said.iter().any(|m| m.starts_with(step)), "{step}: {said:?}");
    }
}
