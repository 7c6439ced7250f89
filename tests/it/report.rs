//! The HTML report: content, self-containment, overwrite protection, and a headless-browser
//! check that the page renders and every image decodes.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use blendfit::render::plot::{alpha_plot, histogram_plot, PlotOptions};
use blendfit::render::{render, Image, RenderOptions, Scene};
use blendfit::report::{write_report, Figure, FigureKind, ParamRow, Report, ReportError};

use super::render::uv_sphere;

/// A fresh empty directory under the test tmp dir.
fn fresh_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("report")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn sample_report() -> Report {
    let mesh = uv_sphere(1.0, 32, 16);
    let opts = RenderOptions::DEFAULT.with_size(320, 240).unwrap();
    let png = render(&Scene::with_mesh(&mesh), &opts).to_png();
    let h = std::f64::consts::FRAC_PI_2;
    let curve: Vec<_> = (0..=50)
        .map(|k| {
            let u = -h + std::f64::consts::PI * k as f64 / 50.0;
            (u, 0.5 + 0.5 * u.sin())
        })
        .collect();
    let knots = [-h, -h, -h, 0.0, h, h, h];
    let controls = [(-h, 0.0), (-h / 2.0, 0.2), (h / 2.0, 0.8), (h, 1.0)];
    let alpha = alpha_plot(&curve, &knots, &controls, &PlotOptions::DEFAULT);
    let residuals: Vec<f64> = (0..500)
        .map(|i| ((i as f64) * 0.731).sin() * 0.01)
        .collect();
    let hist = histogram_plot(&residuals, 25, "distance (m)", &PlotOptions::DEFAULT);
    Report {
        title: "Fit of <sphere> & friends".into(),
        summary: vec![
            ("RMS distance".into(), "0.0021 m".into()),
            ("iterations".into(), "57".into()),
        ],
        parameters: vec![
            ParamRow {
                name: "a1".into(),
                value: 1.000123456,
                std_error: Some(0.0012),
                unit: "m".into(),
            },
            ParamRow {
                name: "eps1".into(),
                value: 0.5,
                std_error: None,
                unit: String::new(),
            },
        ],
        tables: vec![],
        figures: vec![
            Figure {
                caption: "Model render".into(),
                kind: FigureKind::Png(png),
            },
            Figure {
                caption: "Blending function α(u)".into(),
                kind: FigureKind::Svg(alpha.to_svg()),
            },
            Figure {
                caption: "Residual histogram".into(),
                kind: FigureKind::Png(hist.to_png()),
            },
        ],
        notes: vec!["Synthetic test data.".into()],
    }
}

#[test]
fn report_is_self_contained_with_every_figure_in_order() {
    let dir = fresh_dir("content");
    let r = sample_report();
    let path = write_report(&dir, &r, false).unwrap();
    assert_eq!(path, dir.join("index.html"));
    let html = std::fs::read_to_string(&path).unwrap();
    assert!(!html.contains("http://") && !html.contains("https://"));
    assert!(!html.contains("<sphere>"), "title must be escaped");
    assert!(html.contains("Fit of &lt;sphere&gt; &amp; friends"));
    assert_eq!(html.matches("<img src=\"data:image/png;base64,").count(), 2);
    assert_eq!(
        html.matches("<img src=\"data:image/svg+xml;base64,")
            .count(),
        1
    );
    let pos: Vec<usize> = r
        .figures
        .iter()
        .map(|f| {
            html.find(&format!("{}</figcaption>", f.caption))
                .expect("caption")
        })
        .collect();
    assert!(pos.windows(2).all(|w| w[0] < w[1]), "figures in order");
    for text in [
        "RMS distance",
        "0.0021 m",
        "a1",
        "1.00012",
        "± 0.00120000",
        "eps1",
        "—",
    ] {
        assert!(html.contains(text), "missing {text}");
    }
    assert!(html.contains("data-images-ok=\"pending\"") && html.contains("imagesOk"));
    // no temp file left behind
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("index.html")]);
}

#[test]
fn report_refuses_to_overwrite_unless_asked() {
    let dir = fresh_dir("overwrite");
    let mut r = sample_report();
    write_report(&dir, &r, false).unwrap();
    match write_report(&dir, &r, false) {
        Err(ReportError::Exists { path }) => assert_eq!(path, dir.join("index.html")),
        other => panic!("expected Exists, got {other:?}"),
    }
    r.title = "second".into();
    write_report(&dir, &r, true).unwrap();
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.contains("<h1>second</h1>"));
    // a directory that does not exist yet is created
    let nested = dir.join("a/b");
    assert!(write_report(&nested, &r, false).unwrap().exists());
}

/// Runs `cmd` to completion or kills it after `limit`; returns (success, stdout).
fn run_with_timeout(cmd: &mut Command, limit: Duration) -> (bool, String) {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn chromium");
    let mut out = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut out, &mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break Some(st);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let stdout = reader.join().unwrap_or_default();
    (status.is_some_and(|s| s.success()), stdout)
}

fn chromium(profile: &Path, extra: &[String], url: &str) -> Command {
    let mut c = Command::new("/usr/bin/chromium");
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
    ]);
    c.arg(format!("--user-data-dir={}", profile.display()));
    c.args(extra).arg(url);
    c
}

/// Headless Chromium: the screenshot of the report is not blank and every image decoded
/// (`data-images-ok="true"`). Without Chromium this fails under `CI=true` and is skipped (loudly)
/// elsewhere; CI installs it with `.ci/chromium.sh`.
#[test]
fn report_renders_in_headless_chromium() {
    if !Path::new("/usr/bin/chromium").exists() {
        if std::env::var("CI").as_deref() == Ok("true") {
            panic!("/usr/bin/chromium missing under CI=true: run .ci/chromium.sh");
        }
        eprintln!("\n!!! SKIPPED report_renders_in_headless_chromium: /usr/bin/chromium not found");
        eprintln!("!!! install it: apt-get update && apt-get install -y chromium\n");
        return;
    }
    let dir = fresh_dir("browser");
    let page = write_report(&dir.join("site"), &sample_report(), false).unwrap();
    let url = format!("file://{}", page.canonicalize().unwrap().display());
    let shot = dir.join("shot.png");
    let limit = Duration::from_secs(90);
    let args = vec![
        format!("--screenshot={}", shot.display()),
        "--window-size=1200,900".to_string(),
        // without this, a virtual-time screenshot can catch the SVG half-rastered
        "--run-all-compositor-stages-before-draw".to_string(),
        "--virtual-time-budget=5000".to_string(),
    ];
    let (ok, _) = run_with_timeout(&mut chromium(&dir.join("profile1"), &args, &url), limit);
    assert!(ok && shot.exists(), "chromium screenshot failed");
    let img = Image::from_png(&std::fs::read(&shot).unwrap()).unwrap();
    assert_eq!((img.width(), img.height()), (1200, 900));
    let colours: BTreeSet<[u8; 3]> = img
        .data()
        .chunks_exact(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    let ink = img.count_not([255, 255, 255]);
    assert!(
        colours.len() > 50,
        "only {} colours: blank page?",
        colours.len()
    );
    assert!(ink > 1200 * 900 / 50, "only {ink} non-white pixels");

    let args = vec![
        "--dump-dom".to_string(),
        "--virtual-time-budget=5000".to_string(),
    ];
    let (ok, dom) = run_with_timeout(&mut chromium(&dir.join("profile2"), &args, &url), limit);
    assert!(ok, "chromium --dump-dom failed");
    assert!(
        dom.contains("data-images-ok=\"true\""),
        "images not all decoded: {}",
        &dom[..dom.len().min(300)]
    );
}
