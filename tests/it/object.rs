//! Objects of several parts (issue 20): `fit --parts`, the version 2 model file, meshes with a
//! part id per face, and fits of sampled objects with known truth.

use blendfit::cloud::PointCloud;
use blendfit::fit::FitOptions;
use blendfit::io::model_file::{MeshResolution, ModelFile};
use blendfit::object::fit::{fit_object, PartCount};
use blendfit::object::synth::{object_by_name, sample_union_surface};
use blendfit::object::Object;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_blendfit"))
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("object")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> std::process::Output {
    bin().args(args).output().expect("binary runs")
}

fn cloud(points: Vec<nalgebra::Vector3<f64>>) -> PointCloud {
    PointCloud::from_points_dropping_nonfinite(points).0
}

/// The fitted part nearest to each true part's centre must lie within `tol` of it, and each
/// fitted part must be matched by one true part.
fn assert_parts_at(truth: &Object, found: &Object, tol: f64, what: &str) {
    assert_eq!(found.parts.len(), truth.parts.len(), "{what}: part count");
    let mut used = vec![false; found.parts.len()];
    for t in &truth.parts {
        let c = nalgebra::Vector3::from(t.pose.center);
        let (k, d) = found
            .parts
            .iter()
            .enumerate()
            .map(|(k, f)| (k, (nalgebra::Vector3::from(f.pose.center) - c).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            d < tol,
            "{what}: no part within {tol} of {c:?} (nearest {d})"
        );
        assert!(!used[k], "{what}: part {k} matched twice");
        used[k] = true;
    }
}

#[test]
fn a_cup_is_a_body_and_a_handle() {
    let cup = object_by_name("cup").unwrap();
    let pts = sample_union_surface(&cup, 2000, 0.006, 1).unwrap();
    let r = fit_object(&cloud(pts.clone()), &FitOptions::DEFAULT, PartCount::Auto).unwrap();
    let o = &r.report;
    // Within the handle's tube radius (0.12 across, so a part at the handle, not the body),
    // with room for noise of 0.006.
    assert_parts_at(&cup, &r.object(), 0.15, "cup");
    // The body claims most data; the handle's share of the area is about a tenth (200 of
    // the 2 000 points), within a factor of two.
    assert!(
        o.part_points[1] > 100 && o.part_points[1] < 400,
        "{:?}",
        o.part_points
    );
    // Two parts explain the data better than one, by the criterion that chose them.
    assert_eq!(o.tried[0].parts, 1);
    let kept = &o.tried[o.kept];
    assert_eq!(kept.parts, 2);
    assert!(kept.two_sided_bic < o.tried[0].two_sided_bic);
    assert!(o.rms < o.tried[0].rms);
    // The body is about the true one (its size within 10 %).
    let size = r.parts[0].model.size();
    assert!(
        (size - cup.parts[0].size()).abs() < 0.1 * cup.parts[0].size(),
        "{size}"
    );
}

#[test]
fn a_snowman_is_three_balls() {
    let snowman = object_by_name("snowman").unwrap();
    let pts = sample_union_surface(&snowman, 2000, 0.004, 2).unwrap();
    let r = fit_object(&cloud(pts), &FitOptions::DEFAULT, PartCount::Auto).unwrap();
    // Within a third of the smallest ball's radius (0.3): each part sits on its own ball.
    assert_parts_at(&snowman, &r.object(), 0.1, "snowman");
    assert_eq!(r.report.genus, 0);
    // Each ball's size within 10 % of its radius.
    let found = r.object();
    for t in &snowman.parts {
        let c = nalgebra::Vector3::from(t.pose.center);
        let f = found
            .parts
            .iter()
            .min_by(|a, b| {
                let d = |m: &blendfit::Model| (nalgebra::Vector3::from(m.pose.center) - c).norm();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        assert!(
            (f.size() - t.size()).abs() < 0.1 * t.size(),
            "{} vs {}",
            f.size(),
            t.size()
        );
    }
}

#[test]
fn a_sphere_stays_one_part() {
    let m = blendfit::gallery::by_name("sphere").unwrap();
    let pts = sample_union_surface(&Object::new(vec![m]), 2000, 0.005, 3).unwrap();
    let r = fit_object(&cloud(pts), &FitOptions::DEFAULT, PartCount::Auto).unwrap();
    assert_eq!(r.report.parts, 1);
    assert_eq!(r.report.tried.len(), 1, "no piece to split off");
}

/// A scratch folder with the cup's model file (version 2) and a scan of it.
fn cup_scan(name: &str) -> (PathBuf, String) {
    let d = scratch(name);
    let cup = object_by_name("cup").unwrap();
    let model = d.join("cup.json");
    std::fs::write(
        &model,
        ModelFile::of_parts(cup.parts, MeshResolution { nu: 33, nv: 33 }).to_json(),
    )
    .unwrap();
    let pts = d.join("cup.ply").to_str().unwrap().to_string();
    let s = run(&[
        "sample",
        model.to_str().unwrap(),
        "--points",
        "1500",
        "--noise",
        "0.006",
        "-o",
        &pts,
    ]);
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    (d, pts)
}

#[test]
fn fit_parts_writes_parts_everywhere() {
    let (d, pts) = cup_scan("outputs");
    let mesh = d.join("fit.ply");
    let save = d.join("fit.json");
    let (report, trace) = (d.join("report"), d.join("t.jsonl"));
    let out = run(&[
        "fit",
        &pts,
        "--parts",
        "2",
        "--json",
        "--mesh",
        mesh.to_str().unwrap(),
        "--save",
        save.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["object"]["parts"], 2);
    let parts = v["parts"].as_array().unwrap();
    assert_eq!(parts.len(), 2);
    // The top level is the first part's report with the object's figures; the parts' data
    // add up to the object's.
    assert_eq!(v["rms"], v["object"]["rms"]);
    assert_eq!(v["seconds"], v["object"]["seconds"]);
    assert_eq!(v["summary"], parts[0]["summary"]);
    let kinds = format!(
        "{},{}",
        parts[0]["model"].as_str().unwrap(),
        parts[1]["model"].as_str().unwrap()
    );
    assert_eq!(v["model"], kinds.as_str());
    let claimed: u64 = v["object"]["part_points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_u64().unwrap())
        .sum();
    assert_eq!(claimed, v["object"]["points"].as_u64().unwrap());
    assert_eq!(v["object"]["tried"].as_array().unwrap().len(), 2);
    // The PLY's faces carry their part.
    let bytes = std::fs::read(&mesh).unwrap();
    let head = String::from_utf8_lossy(&bytes[..400]);
    assert!(head.contains("property uint part"), "{head}");
    // The model file is version 2 with both parts, and `mesh` writes both.
    let f: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&save).unwrap()).unwrap();
    assert_eq!(f["version"], 2);
    assert_eq!(f["parts"].as_array().unwrap().len(), 2);
    assert!(f["fit"]["model"].as_str().unwrap().contains(','));
    let again = d.join("again.obj");
    let m = run(&[
        "mesh",
        save.to_str().unwrap(),
        "-o",
        again.to_str().unwrap(),
    ]);
    assert!(m.status.success(), "{}", String::from_utf8_lossy(&m.stderr));
    assert!(String::from_utf8_lossy(&m.stderr).contains("2 parts"));
    let obj = std::fs::read_to_string(&again).unwrap();
    assert!(obj.contains("g part_0") && obj.contains("g part_1"));
    check_report_and_trace(&d, &pts);
}

/// The report, trace and `render --trace` of the cup's two-part fit in `d` (`fit.json`,
/// `report/`, `t.jsonl`), of the scan `pts`.
fn check_report_and_trace(d: &Path, pts: &str) {
    let (report, trace, save) = (d.join("report"), d.join("t.jsonl"), d.join("fit.json"));
    // The object's page links each part's own page.
    let index = std::fs::read_to_string(report.join("index.html")).unwrap();
    for k in 0..2 {
        assert!(
            index.contains(&format!("part_{k}/index.html")),
            "part {k} not linked"
        );
        let page = std::fs::read_to_string(report.join(format!("part_{k}/index.html"))).unwrap();
        assert!(
            page.contains(&format!("part {k}")),
            "part {k}'s page is not titled so"
        );
    }
    assert!(index.contains("Part counts tried") && index.contains("parts[1]."));
    // Every trace record names its part, and both parts have records.
    let text = std::fs::read_to_string(&trace).unwrap();
    let parts: Vec<u64> = text
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["part"]
                .as_u64()
                .unwrap()
        })
        .collect();
    assert!(parts.contains(&0) && parts.contains(&1) && parts.iter().all(|&k| k < 2));
    // `render --trace` draws one part's sequence, so an object needs `--part`.
    let png = d.join("seq.png");
    let args = |part: Option<&str>| {
        let mut v = vec![
            "render".to_string(),
            save.to_str().unwrap().into(),
            "--trace".into(),
            trace.to_str().unwrap().into(),
            "-o".into(),
            png.to_str().unwrap().into(),
        ];
        v.extend(part.map(|k| format!("--part={k}")));
        v
    };
    let no_part = bin().args(args(None)).output().unwrap();
    assert!(!no_part.status.success());
    let e = String::from_utf8_lossy(&no_part.stderr);
    assert!(e.contains("--part") && e.contains("2 parts"), "{e}");
    let one = bin().args(args(Some("1"))).output().unwrap();
    assert!(
        one.status.success(),
        "{}",
        String::from_utf8_lossy(&one.stderr)
    );
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
    // A second fit into the same folder is refused before fitting, without --force.
    let again = run(&[
        "fit",
        pts,
        "--parts",
        "2",
        "--report",
        report.to_str().unwrap(),
    ]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("index.html"));
}

/// An object file of the gallery's bullet and a light bulb beside it (both blended).
fn two_blends(d: &Path) -> PathBuf {
    let bullet = blendfit::gallery::by_name("bullet").unwrap();
    let mut bulb = blendfit::gallery::by_name("light_bulb").unwrap();
    bulb.pose.center = [4.0, 0.0, 0.0];
    let path = d.join("blends.json");
    let f = ModelFile::of_parts(vec![bullet, bulb], MeshResolution { nu: 33, nv: 33 });
    std::fs::write(&path, f.to_json()).unwrap();
    path
}

#[test]
fn render_and_plot_draw_every_part_or_the_one_asked_for() {
    let (d, pts) = cup_scan("pictures");
    let cup = d.join("cup.json");
    let draw = |part: Option<&str>, out: &Path| {
        let mut a = vec![
            "render",
            cup.to_str().unwrap(),
            "--points",
            &pts,
            "-o",
            out.to_str().unwrap(),
        ];
        a.extend(part.map(|k| ["--part", k]).into_iter().flatten());
        run(&a)
    };
    let (all, handle) = (d.join("all.png"), d.join("handle.png"));
    for (part, out) in [(None, &all), (Some("1"), &handle)] {
        let r = draw(part, out);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    // The handle alone covers fewer pixels than body and handle together.
    let covered = |p: &Path| {
        let img = blendfit::render::Image::from_png(&std::fs::read(p).unwrap()).unwrap();
        let bg = img.pixel(0, 0);
        (0..img.height())
            .flat_map(|y| (0..img.width()).map(move |x| (x, y)))
            .filter(|&(x, y)| img.pixel(x, y) != bg)
            .count()
    };
    assert!(covered(&handle) < covered(&all));
    let bad = draw(Some("2"), &d.join("none.png"));
    assert!(!bad.status.success());
    let e = String::from_utf8_lossy(&bad.stderr);
    assert!(
        e.contains("--part 2") && e.contains("2 parts") && e.contains("cup.json"),
        "{e}"
    );
    assert!(!d.join("none.png").exists());
    // `plot` stacks the α(u) of every blended part, or plots the one asked for.
    let blends = two_blends(&d);
    let plot = |part: Option<&str>, out: &str| {
        let mut a = vec!["plot", blends.to_str().unwrap(), "-o", out];
        a.extend(part.map(|k| ["--part", k]).into_iter().flatten());
        run(&a)
    };
    let (both, one) = (d.join("both.svg"), d.join("one.svg"));
    assert!(plot(None, both.to_str().unwrap()).status.success());
    assert!(plot(Some("1"), one.to_str().unwrap()).status.success());
    let curves = |p: &Path| {
        std::fs::read_to_string(p)
            .unwrap()
            .matches("class=\"alpha-curve\"")
            .count()
    };
    assert_eq!((curves(&both), curves(&one)), (2, 1));
    let png = d.join("both.png");
    assert!(plot(None, png.to_str().unwrap()).status.success());
    let img = blendfit::render::Image::from_png(&std::fs::read(&png).unwrap()).unwrap();
    let single = blendfit::render::plot::PlotOptions::DEFAULT;
    assert!(
        img.height() > 2 * single.height,
        "two plots one above the other"
    );
    // The cup's parts are single primitives: nothing to plot, and the error says so.
    let none = run(&[
        "plot",
        cup.to_str().unwrap(),
        "-o",
        d.join("c.svg").to_str().unwrap(),
    ]);
    assert!(!none.status.success());
    assert!(String::from_utf8_lossy(&none.stderr).contains("every part"));
}

#[test]
fn parts_1_is_the_one_model_fit_and_bad_counts_are_refused() {
    let (_d, pts) = cup_scan("one");
    let strip = |out: std::process::Output| {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v.as_object_mut().unwrap().remove("seconds");
        v
    };
    let plain = strip(run(&["fit", &pts, "--model", "se", "--json"]));
    let one = strip(run(&[
        "fit", &pts, "--model", "se", "--json", "--parts", "1",
    ]));
    assert_eq!(plain, one);
    for bad in ["0", "5", "two", "-1"] {
        let out = run(&["fit", &pts, &format!("--parts={bad}")]);
        assert!(!out.status.success());
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains("--parts") && e.contains("auto"), "{bad}: {e}");
    }
}

#[test]
fn batch_fits_objects_as_fit_parts_does() {
    let (d, pts) = cup_scan("batch");
    let out = d.join("out");
    let b = run(&[
        "batch",
        &pts,
        "-o",
        out.to_str().unwrap(),
        "--parts",
        "2",
        "--model",
        "se",
        "--mesh-format",
        "ply",
        "--quiet",
    ]);
    assert!(b.status.success(), "{}", String::from_utf8_lossy(&b.stderr));
    let row: serde_json::Value = serde_json::from_str(
        std::fs::read_to_string(out.join("summary.jsonl"))
            .unwrap()
            .lines()
            .next()
            .unwrap(),
    )
    .unwrap();
    assert_eq!(row["model"], "se,se", "{row}");
    assert!(row["error"].is_null());
    // The same object as `fit --parts 2` writes: its model file, whose record is the row's.
    let f: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("cup.json")).unwrap()).unwrap();
    assert_eq!(f["version"], 2);
    assert_eq!(f["parts"].as_array().unwrap().len(), 2);
    assert_eq!(f["fit"]["rms"], row["rms"]);
    let fit = run(&["fit", &pts, "--parts", "2", "--model", "se", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&fit.stdout).unwrap();
    assert_eq!(v["rms"], row["rms"], "batch fits as fit does");
    let ply = std::fs::read(out.join("cup.ply")).unwrap();
    assert!(String::from_utf8_lossy(&ply[..400]).contains("property uint part"));
}

/// `--max-seconds` bounds the whole object fit: the one-part fit, the pieces' fits and the
/// joint refits share the limit (each fit gets the time left). A cup of 2 000 points whose
/// `--parts auto` fit takes some 10 s here, limited to 1 s: the bound, 8× the limit, leaves
/// room for the reports and the claims, which the limit does not cut, and a loaded machine.
#[test]
fn the_time_limit_bounds_an_object_fit() {
    let cup = object_by_name("cup").unwrap();
    let pts = sample_union_surface(&cup, 2000, 0.006, 4).unwrap();
    let opts = FitOptions::DEFAULT.with_max_seconds(1.0).unwrap();
    let t0 = std::time::Instant::now();
    let r = fit_object(&cloud(pts), &opts, PartCount::Auto).unwrap();
    let took = t0.elapsed().as_secs_f64();
    assert!(took < 8.0, "{took} s");
    assert_eq!(
        r.parts[0].report.stop_reason,
        blendfit::fit::StopReason::TimeLimit
    );
    assert!(r.report.rms.is_finite() && r.object().check().is_ok());
}
