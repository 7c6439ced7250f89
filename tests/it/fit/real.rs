//! Real scans in ../shared/data/real: every 2k file fits with RMS below a bound per object class.
//! Under CI=true a missing folder is a failure, not a skip.

use blendfit::fit::{fit, FitOptions, FitResult, ModelKind};
use blendfit::io::read_cloud;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

/// The `se+se` fit of the real scan at `path`, made once per run of the tests: both tests
/// below fit the YCB scans so, and a fit is deterministic, so sharing it changes no assertion
/// (it saves 18 fits, about 25 s of the suite).
fn sese_fit(path: &Path) -> Arc<FitResult> {
    type Cells = Mutex<HashMap<PathBuf, Arc<OnceLock<Arc<FitResult>>>>>;
    static FITS: OnceLock<Cells> = OnceLock::new();
    let cell = FITS
        .get_or_init(Default::default)
        .lock()
        .unwrap()
        .entry(path.to_path_buf())
        .or_default()
        .clone();
    cell.get_or_init(|| {
        let c = read_cloud(path).unwrap();
        Arc::new(fit(&c.cloud, &FitOptions::DEFAULT.with_model(ModelKind::SeSe)).unwrap())
    })
    .clone()
}

/// The real-data folder, or `None` (skip) when it is missing outside CI; under CI=true a missing
/// folder fails the test.
fn real_dir() -> Option<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/real");
    if !dir.is_dir() {
        assert!(
            std::env::var("CI").is_err(),
            "CI=true but {} is missing",
            dir.display()
        );
        eprintln!("SKIPPED: {} not found", dir.display());
        return None;
    }
    Some(dir)
}

#[test]
fn real_scans_fit_within_class_bounds() {
    let Some(dir) = real_dir() else {
        return;
    };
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
        let r = sese_fit(&f);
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

/// The YCB objects come with their full true surface (`*_full_50k.ply`), so a fit of either of
/// their 2k scans (full, or one simulated view) can be scored against the whole object: the
/// hidden side of a one-view fit counts. Chamfer distance of 20 000 area-uniform samples of the
/// fitted surface to the 50 000 true points, % of the truth's bounding-box diagonal. Bounds: a
/// single convex part (ball, can, bottle) is one blend: 5 %; bent or multi-part objects (banana,
/// mug with handle, screwdriver, hammer, chain, airplane) are only roughly one: 10 %. Measured
/// before the visibility rules of `fit::view`: 0.4–91 %, above 25 % for 11 of the 18 scans
/// (models that ballooned where no data were), full scans included. Checked for `se+se` and for
/// the default, `auto`.
#[test]
fn ycb_fits_are_close_to_the_full_true_surface() {
    let Some(dir) = real_dir() else {
        return;
    };
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy();
            n.starts_with("ycb_") && n.ends_with("_2k.ply")
        })
        .collect();
    files.sort();
    assert!(files.len() >= 2);
    let mut failures = Vec::new();
    for f in files {
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let object = name
            .split("_full")
            .next()
            .unwrap()
            .split("_partial")
            .next()
            .unwrap();
        let truth = read_cloud(&dir.join(format!("{object}_full_50k.ply")))
            .unwrap()
            .cloud
            .points()
            .to_vec();
        let diag = blendfit::fit::bbox_diagonal(&truth);
        let c = read_cloud(&f).unwrap();
        let single = ["tennis_ball", "soup_can", "mustard"]
            .iter()
            .any(|k| name.contains(k));
        let bound = if single { 5.0 } else { 10.0 };
        // se+se, and the default (`auto`).
        let fits = [
            (ModelKind::SeSe, sese_fit(&f)),
            (
                ModelKind::Auto,
                Arc::new(fit(&c.cloud, &FitOptions::DEFAULT).unwrap()),
            ),
        ];
        for (kind, r) in fits {
            let fitted: Vec<_> = blendfit::synth::sample_surface(&r.model, 20_000, 0.0, 1)
                .unwrap()
                .into_iter()
                .map(|s| s.point)
                .collect();
            let pct = 100.0 * super::chamfer(&fitted, &truth) / diag;
            let model = format!("{kind:?} → {}", r.report.model);
            eprintln!("{name} ({model}): Chamfer to the full truth {pct:.2} % of the diagonal (bound {bound} %)");
            if pct.is_nan() || pct >= bound {
                failures.push(format!("{name} ({model}): {pct:.2} % ≥ {bound} %"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
