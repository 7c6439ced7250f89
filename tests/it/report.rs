//! The HTML report: content, self-containment, overwrite protection, and a headless-browser
//! check that the page renders and every image decodes.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use blendfit::fit::report::GenusEvent;
use blendfit::fit::{FitOptions, FitResult, ModelKind};
use blendfit::model::Genus;
use blendfit::render::plot::{alpha_plot, histogram_plot, PlotOptions};
use blendfit::render::{render, Image, RenderOptions, Scene};
use blendfit::report::{
    fit_report, genus_frames, stage_ends, write_report, Figure, FigureKind, ParamRow, Report,
    ReportError,
};
use nalgebra::Vector3;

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
                undetermined: false,
            },
            ParamRow {
                name: "eps1".into(),
                value: 0.5,
                std_error: None,
                unit: String::new(),
                undetermined: false,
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

/// Skips (loudly) without /usr/bin/chromium, or fails under `CI=true`; true if available.
fn have_chromium(test: &str) -> bool {
    if Path::new("/usr/bin/chromium").exists() {
        return true;
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!("/usr/bin/chromium missing under CI=true: run .ci/chromium.sh");
    }
    eprintln!("\n!!! SKIPPED {test}: /usr/bin/chromium not found");
    eprintln!("!!! install it: apt-get update && apt-get install -y chromium\n");
    false
}

/// Headless Chromium: the screenshot of the report is not blank and every image decoded
/// (`data-images-ok="true"`). Without Chromium this fails under `CI=true` and is skipped (loudly)
/// elsewhere; CI installs it with `.ci/chromium.sh`.
#[test]
fn report_renders_in_headless_chromium() {
    if !have_chromium("report_renders_in_headless_chromium") {
        return;
    }
    let dir = fresh_dir("browser");
    let page = write_report(&dir.join("site"), &sample_report(), false).unwrap();
    assert_renders_in_chromium(&dir, &page);
}

/// The same browser check on the report of a real (small) fit with a genus change.
#[test]
fn fit_report_renders_in_headless_chromium() {
    if !have_chromium("fit_report_renders_in_headless_chromium") {
        return;
    }
    let dir = fresh_dir("browser-fit");
    let (r, pts) = torus_fit_with_fake_genus_change();
    let report = fit_report(&r, &pts, "torus with a genus change");
    let page = write_report(&dir.join("site"), &report, false).unwrap();
    assert_renders_in_chromium(&dir, &page);
}

fn assert_renders_in_chromium(dir: &Path, page: &Path) {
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

/// Noise-free samples of a gallery model.
fn gallery_points(name: &str, n: usize) -> Vec<Vector3<f64>> {
    let truth = blendfit::gallery::by_name(name).unwrap();
    blendfit::synth::sample_surface(&truth, n, 0.0, 5)
        .unwrap()
        .iter()
        .map(|s| s.point)
        .collect()
}

fn small_fit(name: &str, n: usize, opts: &FitOptions) -> (FitResult, Vec<Vector3<f64>>) {
    let pts = gallery_points(name, n);
    let cloud = blendfit::cloud::PointCloud::from_points_dropping_nonfinite(pts.clone()).0;
    (blendfit::fit::fit(&cloud, opts).unwrap(), pts)
}

fn captions(r: &Report) -> Vec<&str> {
    r.figures.iter().map(|f| f.caption.as_str()).collect()
}

#[test]
fn fit_report_shows_one_frame_per_stage_then_the_final_views() {
    let opts = FitOptions::DEFAULT
        .with_model(ModelKind::SeSe)
        .with_knots(5)
        .unwrap()
        .with_grid(11, 11)
        .unwrap();
    let (r, pts) = small_fit("bullet", 400, &opts);
    let report = fit_report(&r, &pts, "bullet");
    let caps = captions(&report);
    let stages: Vec<&str> = r.report.stages.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(stages, ["rough", "blend", "shape", "final"]);
    assert!(caps[0].starts_with("the initial model"), "{}", caps[0]);
    assert_eq!(r.trace[0].stage, "initial");
    assert_eq!(r.trace[0].iteration, 0);
    let ends: Vec<usize> = (0..caps.len())
        .filter(|&i| caps[i].contains("end of stage '"))
        .collect();
    assert_eq!(ends.len(), stages.len(), "one frame per stage: {caps:?}");
    assert_eq!(
        stage_ends(&r.trace).len(),
        stages.len() + 1,
        "the initial record is its own run"
    );
    for (k, name) in stages.iter().enumerate() {
        assert!(caps[ends[k]].contains(&format!("end of stage '{name}'")));
    }
    let views = caps
        .iter()
        .position(|c| c.starts_with("final fit from three views"))
        .expect("final views");
    assert!(views > *ends.last().unwrap());
    // the stage frames are the model with α(u) beneath; the final views are three across
    let FigureKind::Png(frame) = &report.figures[ends[0]].kind else {
        panic!("frame is a PNG")
    };
    let frame = Image::from_png(frame).unwrap();
    assert_eq!(frame.width(), 360);
    assert!(frame.height() > 300 + 200, "α(u) under the model");
    let FigureKind::Png(v) = &report.figures[views].kind else {
        panic!("views are a PNG")
    };
    assert_eq!(Image::from_png(v).unwrap().width(), 3 * 360 + 8);
    for text in ["α(u) of the final model", "RMS distance", "histogram"] {
        assert!(caps.iter().any(|c| c.contains(text)), "missing {text}");
    }
    assert!(report
        .parameters
        .iter()
        .any(|p| p.unit == "input length unit"));
    assert_eq!(report.tables[0].title, "Stages");
    assert_eq!(report.tables[0].rows.len(), 4);
}

/// A real se+st torus fit with the genus change off, whose trace is then edited to switch to
/// genus 1 two-thirds into the final stage and open the hole two iterations later — the path
/// the automatic genus change takes when it triggers.
fn torus_fit_with_fake_genus_change() -> (FitResult, Vec<Vector3<f64>>) {
    let opts = FitOptions::DEFAULT
        .with_model(ModelKind::SeSt)
        .with_knots(3)
        .unwrap()
        .with_grid(16, 12)
        .unwrap()
        .with_genus_change(false);
    let (mut r, pts) = small_fit("torus", 400, &opts);
    let names = r.model.param_names();
    let a4 = names.iter().position(|n| n == "s1.a4").unwrap();
    let a5 = names.iter().position(|n| n == "s1.a5").unwrap();
    let n = r.trace.len();
    let k = n - (n - stage_ends(&r.trace)[2]) / 3;
    assert!(k + 2 < n, "final stage too short to fake a switch in it");
    for (j, t) in r.trace.iter_mut().enumerate().skip(k) {
        t.genus = 1;
        if j >= k + 2 {
            t.params[a4] = 1.3;
            t.params[a5] = 1.3;
            t.holes = Some([1.3, 1.3]);
        }
    }
    r.trace[k].event = Some("genus 0 -> 1: c0 = 1, cL = 1 (faked)".into());
    let last = r.trace.last().unwrap().params.clone();
    r.model.set_params(&last);
    r.model.genus = Genus::One;
    r.report.genus = 1;
    r.report.genus_events.push(GenusEvent {
        iteration: r.trace[k].iteration,
        stage: r.trace[k].stage.clone(),
        genus: 1,
        trigger: "faked for the test".into(),
        refold_jump: 0.0,
    });
    (r, pts)
}

#[test]
fn fit_report_shows_the_pinch_and_the_opened_hole_of_a_genus_change() {
    let (r, pts) = torus_fit_with_fake_genus_change();
    let frames = genus_frames(&r.trace);
    assert_eq!(frames.len(), 1);
    let (switch, opened) = frames[0];
    assert_eq!(opened, switch + 2);
    let report = fit_report(&r, &pts, "torus");
    let caps = captions(&report);
    let it = r.trace[switch].iteration;
    let pinch = caps
        .iter()
        .position(|c| c.contains(&format!("genus change 0 → 1 at iteration {it}")))
        .expect("pinch frame");
    let hole = caps
        .iter()
        .position(|c| c.contains(&format!("the hole opens (iteration {}", it + 2)))
        .expect("hole frame");
    assert!(pinch < hole);
    let views = caps
        .iter()
        .position(|c| c.starts_with("final fit"))
        .unwrap();
    assert!(hole < views);
    assert!(report.tables.iter().any(|t| t.title == "Genus changes"));
    let FigureKind::Svg(conv) = &report
        .figures
        .iter()
        .find(|f| f.caption.starts_with("RMS distance"))
        .unwrap()
        .kind
    else {
        panic!("convergence is SVG")
    };
    assert!(conv.contains(">genus 1</text>"), "genus change marked");
    assert!(report
        .summary
        .iter()
        .any(|(k, v)| k == "genus" && v.contains("changed to 1")));
}

/// The fit's warnings head the HTML report's summary (before: the report had none to show).
#[test]
fn fit_report_summary_starts_with_the_warnings() {
    let opts = FitOptions::DEFAULT.with_model(ModelKind::Se);
    let (mut r, pts) = small_fit("sphere", 300, &opts);
    assert!(r.report.warnings.is_empty(), "{:?}", r.report.warnings);
    let plain = fit_report(&r, &pts, "sphere");
    assert!(plain.summary.iter().all(|(k, _)| k != "warning"));
    r.report.warnings = vec!["first".into(), "second".into()];
    let warned = fit_report(&r, &pts, "sphere");
    assert_eq!(
        warned.summary[0],
        ("warning".to_string(), "first".to_string())
    );
    assert_eq!(
        warned.summary[1],
        ("warning".to_string(), "second".to_string())
    );
    assert_eq!(warned.summary[2..], plain.summary[..]);
}

/// An undetermined parameter reads "undetermined" in the HTML table, not `± …`.
#[test]
fn html_parameter_table_says_undetermined_instead_of_the_error() {
    let mut rep = sample_report();
    rep.parameters[0].undetermined = true;
    let html = blendfit::report::render_html(&rep);
    assert!(html.contains(">undetermined<"), "{html}");
    assert!(!html.contains("± 0.0012"));
    rep.parameters[0].undetermined = false;
    assert!(blendfit::report::render_html(&rep).contains("± 0.0012"));
}

/// The fit report's summary has the model in words (parts, axis and rotation), its stage
/// table names each row's candidate, and no text cites what a user lacks.
#[test]
fn fit_report_reads_the_model_and_cites_nothing_the_user_lacks() {
    let opts = FitOptions::DEFAULT.with_model(ModelKind::Se);
    let (r, pts) = small_fit("box", 300, &opts);
    let rep = fit_report(&r, &pts, "box");
    let rows: Vec<&str> = rep.summary.iter().map(|(k, _)| k.as_str()).collect();
    assert!(
        rows.contains(&"part") && rows.contains(&"axis, rotation"),
        "{rows:?}"
    );
    let part = rep.summary.iter().find(|(k, _)| k == "part").unwrap();
    assert!(part.1.starts_with("s1: box-like"), "{part:?}");
    assert_eq!(rep.tables[0].header[0], "candidate");
    assert!(rep.tables[0].rows.iter().all(|row| row.cells[0] == "se"));
    let html = blendfit::report::render_html(&rep);
    for bad in ["spec §", "../shared"] {
        assert!(!html.contains(bad), "the report cites {bad:?}");
    }
    assert!(html.contains("intrinsic Z-Y-X"));
}
