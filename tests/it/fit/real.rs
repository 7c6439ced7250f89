//! Real scans in ../shared/data/real: every 2k file fits with RMS below a bound per object class.
//! Under CI=true a missing folder is a failure, not a skip.

use blendfit::fit::{fit, FitOptions, ModelKind};
use blendfit::io::read_cloud;
use std::path::Path;

#[test]
fn real_scans_fit_within_class_bounds() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/real");
    if !dir.is_dir() {
        assert!(
            std::env::var("CI").is_err(),
            "CI=true but {} is missing",
            dir.display()
        );
        eprintln!("SKIPPED: {} not found", dir.display());
        return;
    }
    // RMS bounds in % of the bounding-box diagonal. Single convex parts (ball, can, carton,
    // bottle, bowl) are modelled well by one blend; mugs with handles, hammer, chain and airplane
    // are multi-part and only roughly approximated by one model.
    // Partial views (one side seen) are bounded looser: the hidden side is unconstrained.
    // Multi-part objects (mugs with handles, hammer, airplane, chain, screwdriver) are only
    // roughly one blend: 6 % (worst measured: the YCB mug, 3.6 %).
    let bound = |name: &str| {
        let single = [
            "tennis_ball",
            "soup_can",
            "pringles",
            "milk_carton",
            "mustard",
            "bowl",
            "banana",
        ]
        .iter()
        .any(|k| name.contains(k));
        let partial =
            name.contains("partial") || name.contains("kinect") || name.contains("stereo");
        match (single, partial) {
            (true, false) => 3.0,
            (true, true) => 4.0,
            (false, _) => 6.0,
        }
    };
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with("_2k.ply"))
        .collect();
    files.sort();
    assert!(!files.is_empty());
    for f in files {
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let c = read_cloud(&f).unwrap();
        let r = fit(&c.cloud, &FitOptions::DEFAULT.with_model(ModelKind::SeSe)).unwrap();
        eprintln!(
            "{name}: rms {:.3} % of diagonal, {} it, {:.2} s",
            r.report.rms_pct, r.report.iterations, r.report.seconds
        );
        assert!(
            r.report.rms_pct < bound(&name),
            "{name}: rms {:.3} % ≥ {} %",
            r.report.rms_pct,
            bound(&name)
        );
    }
}
