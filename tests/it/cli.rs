//! The command line as a user runs it: subcommands, the `--json` contract, errors and safety.

mod garbage;
mod stdio;
mod units;

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_blendfit"))
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("cli")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> std::process::Output {
    bin().args(args).output().expect("binary runs")
}

/// A fresh scratch folder holding the gallery's model files and meshes.
fn gallery_in(name: &str) -> PathBuf {
    let d = scratch(name);
    assert!(run(&["gallery", "-o", d.to_str().unwrap()])
        .status
        .success());
    d
}

/// A scratch folder with the gallery and a noise-free scan `p.ply` of `points` points of its
/// `shape`; returns the folder and the scan's path.
fn gallery_scan(name: &str, shape: &str, points: &str) -> (PathBuf, String) {
    let d = gallery_in(name);
    let pts = d.join("p.ply").to_str().unwrap().to_string();
    let model = d.join(format!("{shape}.json"));
    let s = run(&[
        "sample",
        model.to_str().unwrap(),
        "-o",
        &pts,
        "--points",
        points,
    ]);
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    (d, pts)
}

#[test]
fn gallery_mesh_sample_fit_json_round_trip() {
    let d = gallery_in("round_trip");
    let ds = d.to_str().unwrap();
    let model = format!("{ds}/bullet.json");
    for ext in ["obj", "ply", "stl", "glb"] {
        let out = run(&[
            "mesh",
            &model,
            "-o",
            &format!("{ds}/m.{ext}"),
            "--resolution",
            "9x12",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let pts = format!("{ds}/pts.ply");
    assert!(run(&[
        "sample", &model, "-o", &pts, "--points", "1500", "--noise", "0.01", "--seed", "3"
    ])
    .status
    .success());
    let save = format!("{ds}/fit.json");
    let out = run(&[
        "fit",
        &pts,
        "--json",
        "--save",
        &save,
        "--mesh",
        &format!("{ds}/fit.obj"),
        "--trace",
        &format!("{ds}/t.jsonl"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        text.trim().lines().count(),
        1,
        "exactly one JSON object on stdout"
    );
    let v: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
    for key in [
        "model",
        "genus",
        "points",
        "dropped",
        "rms",
        "rms_pct",
        "mse_pct",
        "iterations",
        "seconds",
        "parameters",
    ] {
        assert!(v.get(key).is_some(), "--json has `{key}`");
    }
    assert!(v["rms"].as_f64().unwrap() < 0.015, "rms {}", v["rms"]);
    // Without --model the fit is `auto`: every family's figures are reported (and the bent
    // `se`'s), and the criterion chosen by (a full-surface scan: the two-sided one).
    assert_eq!(v["candidates"].as_array().map(Vec::len), Some(4), "{v}");
    assert_eq!(v["selected_by"], "two_sided_bic", "{v}");
    for c in v["candidates"].as_array().unwrap() {
        for key in ["bic", "two_sided", "two_sided_bic", "surface_to_data"] {
            assert!(c[key].is_number(), "candidate has `{key}`: {c}");
        }
    }
    assert!(v["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .any(|p| p["name"] == "s2.a1" && p["std_error"].is_number()));
    // The saved model is what `mesh` reads, at the resolution `--mesh` wrote: the same file.
    assert!(run(&["mesh", &save, "-o", &format!("{ds}/again.obj")])
        .status
        .success());
    let fit_mesh = std::fs::read_to_string(format!("{ds}/fit.obj")).unwrap();
    assert_eq!(
        fit_mesh,
        std::fs::read_to_string(format!("{ds}/again.obj")).unwrap()
    );
    // The default output mesh is 65x65 nodes: (65 - 2) * 64 + 2 vertices on a sphere fold.
    let vertices = fit_mesh.lines().filter(|l| l.starts_with("v ")).count();
    assert_eq!(vertices, 63 * 64 + 2);
}

#[test]
fn fit_mesh_resolution_sets_the_written_mesh() {
    let d = gallery_in("mesh_resolution");
    let ds = d.to_str().unwrap();
    let pts = format!("{ds}/pts.ply");
    let sample = ["sample", &format!("{ds}/sphere.json"), "-o", &pts];
    assert!(
        run(&[&sample[..], &["--points", "400", "--seed", "1"]].concat())
            .status
            .success()
    );
    let mesh = format!("{ds}/fit.obj");
    let fit = ["fit", &pts, "--model", "se", "--quiet", "--mesh", &mesh];
    let out = run(&[&fit[..], &["--mesh-resolution", "9x12"]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&mesh).unwrap();
    assert_eq!(
        text.lines().filter(|l| l.starts_with("v ")).count(),
        7 * 11 + 2
    );
    for bad in ["2x2", "9", "axb"] {
        let out = run(&[&fit[..], &["--force", "--mesh-resolution", bad]].concat());
        assert!(!out.status.success(), "--mesh-resolution {bad} must fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--mesh-resolution"), "{bad}: {err}");
    }
    assert_eq!(
        std::fs::read_to_string(&mesh).unwrap(),
        text,
        "kept on error"
    );
}

#[test]
fn outputs_are_not_overwritten_without_force() {
    let d = gallery_in("force");
    let ds = d.to_str().unwrap();
    let target = format!("{ds}/sphere.obj");
    let before = std::fs::read(&target).unwrap();
    let out = run(&["mesh", &format!("{ds}/box.json"), "-o", &target]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert_eq!(
        std::fs::read(&target).unwrap(),
        before,
        "the user's file is untouched"
    );
    assert!(
        run(&["mesh", &format!("{ds}/box.json"), "-o", &target, "--force"])
            .status
            .success()
    );
}

/// `fit` refuses, before it reads or fits anything, outputs it could not write at the end:
/// two outputs at one path (one would replace the other, even with `--force`), a `--mesh` of
/// unknown format, an existing `--report` page without `--force`. Nothing is written. (The
/// input here does not exist: the outputs are checked first.)
#[test]
fn fit_refuses_outputs_it_cannot_write_before_fitting() {
    let d = scratch("outputs_first");
    let ds = d.to_str().unwrap();
    let input = format!("{ds}/missing.ply");
    let same = format!("{ds}/same.ply");
    let report = format!("{ds}/report");
    std::fs::create_dir_all(&report).unwrap();
    std::fs::write(format!("{report}/index.html"), "mine").unwrap();
    for (args, needle) in [
        (
            vec!["--save", &same, "--mesh", &same, "--force"],
            "both --mesh and --save",
        ),
        (vec!["--mesh", &format!("{ds}/x.foo")], "--mesh"),
        (vec!["--report", &report], "--force"),
    ] {
        let out = run(&[&["fit", input.as_str()][..], &args].concat());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(
            err.contains(needle) && !err.contains("missing.ply"),
            "{args:?}: {err}"
        );
    }
    assert_eq!(
        std::fs::read_to_string(format!("{report}/index.html")).unwrap(),
        "mine"
    );
    let mut left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    left.sort();
    assert_eq!(left, ["report"]);
}

#[test]
fn bad_inputs_name_the_file_and_exit_non_zero() {
    let d = scratch("bad");
    let ds = d.to_str().unwrap();
    let bad = format!("{ds}/bad.json");
    std::fs::write(
        &bad,
        "{ \"format\": \"blendfit-model\", \"version\": 1, \"nope\": 1 }",
    )
    .unwrap();
    let missing = format!("{ds}/missing.ply");
    let trunc = format!("{ds}/t.ply");
    std::fs::write(&trunc, "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n\x01\x02").unwrap();
    for (args, needle) in [
        (vec!["mesh", bad.as_str(), "-o", "x.obj"], "bad.json"),
        (vec!["fit", missing.as_str()], "missing.ply"),
        (vec!["fit", trunc.as_str()], "t.ply"),
        (vec!["fit", trunc.as_str(), "--model", "blob"], "--model"),
    ] {
        let out = run(&args);
        assert!(!out.status.success(), "{args:?} must fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(needle),
            "{args:?}: stderr `{err}` names {needle}"
        );
        assert!(!err.contains("panicked"), "no panic");
    }
    // A missing model file: the reason once (the error chain repeated it before), in the
    // words of a missing point cloud.
    let out = run(&["mesh", &format!("{ds}/missing.json"), "-o", "x.obj"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("missing.json"),
        "{err}"
    );
    assert_eq!(err.matches("no such file").count(), 1, "{err}");
}

#[test]
fn demo_runs_without_input_and_writes_a_report() {
    let d = scratch("demo");
    let out = run(&["demo", "-o", d.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "scan.ply",
        "fit.obj",
        "fit.json",
        "trace.jsonl",
        "report.json",
        "report/index.html",
    ] {
        assert!(d.join(f).exists(), "{f}");
    }
    let html = std::fs::read_to_string(d.join("report/index.html")).unwrap();
    assert!(html.contains("data:image/png;base64") && !html.contains("http://"));
}

#[test]
fn plot_and_render_commands() {
    let d = gallery_in("pictures");
    let ds = d.to_str().unwrap();
    let out = run(&[
        "plot",
        &format!("{ds}/bullet.json"),
        "-o",
        &format!("{ds}/a.svg"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(d.join("a.svg")).unwrap();
    assert!(svg.contains("alpha-curve"));
    assert!(
        !run(&[
            "plot",
            &format!("{ds}/sphere.json"),
            "-o",
            &format!("{ds}/b.svg")
        ])
        .status
        .success(),
        "no α for one primitive"
    );
    let out = run(&[
        "render",
        &format!("{ds}/torus.json"),
        "-o",
        &format!("{ds}/t.png"),
        "--views",
        "3",
        "--size",
        "200x150",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = blendfit::render::Image::from_png(&std::fs::read(d.join("t.png")).unwrap()).unwrap();
    assert!(img.width() >= 600 && img.height() >= 150);
}

#[test]
fn experiments_quick_writes_an_index_and_one_report_per_fit() {
    let d = scratch("experiments");
    let out = run(&[
        "experiments",
        "-o",
        d.to_str().unwrap(),
        "--quick",
        "--real",
        d.join("no-such-folder").to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    for label in ["light bulb", "sphere/cylinder", "torus", "paper:"] {
        assert!(stdout.contains(label), "Figure 6 table lacks {label}");
    }
    let index = std::fs::read_to_string(d.join("index.html")).unwrap();
    for stem in ["light_bulb", "bullet", "torus"] {
        let link = format!("href=\"{stem}/index.html\"");
        assert!(index.contains(&link), "index lacks {link}");
        let html = std::fs::read_to_string(d.join(stem).join("index.html")).unwrap();
        assert!(html.contains("end of stage &#39;final&#39;"), "{stem}");
        assert!(html.contains("final fit from three views"), "{stem}");
        assert!(!html.contains("http://") && !html.contains("https://"));
        assert!(d.join(format!("{stem}.json")).exists());
    }
    // three thumbnails on the index page
    assert_eq!(
        index.matches("<img src=\"data:image/png;base64,").count(),
        3
    );
    // the saved scan and trace draw the sequence: 200-px frames, α(u) beneath
    let ds = d.to_str().unwrap();
    let seq = d.join("seq.png");
    let out = run(&[
        "render",
        &format!("{ds}/torus.json"),
        "--points",
        &format!("{ds}/torus.ply"),
        "--trace",
        &format!("{ds}/torus.trace.jsonl"),
        "--size",
        "200x160",
        "-o",
        seq.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let img = blendfit::render::Image::from_png(&std::fs::read(&seq).unwrap()).unwrap();
    // initial, rough, blend, shape, final (plus two frames per genus change)
    assert_eq!((img.width() + 4) % 204, 0, "whole 200-px frames 4 px apart");
    assert!((img.width() + 4) / 204 >= 5);
    assert!(img.height() > 160, "α(u) beneath");
    // a trace of another model family is refused, naming the file
    let out = run(&[
        "render",
        &format!("{ds}/bullet.json"),
        "--trace",
        &format!("{ds}/torus.trace.jsonl"),
        "-o",
        d.join("bad.png").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("torus.trace.jsonl"));
}

#[test]
fn fit_report_flag_writes_the_sequence() {
    let d = gallery_in("fit_report");
    let ds = d.to_str().unwrap();
    let pts = format!("{ds}/pts.ply");
    assert!(run(&[
        "sample",
        &format!("{ds}/torus.json"),
        "-o",
        &pts,
        "--points",
        "400",
        "--noise",
        "0.005"
    ])
    .status
    .success());
    let out = run(&[
        "fit",
        &pts,
        "--model",
        "se+st",
        "--knots",
        "3",
        "--grid",
        "16x12",
        "--quiet",
        "--report",
        &format!("{ds}/rep"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(d.join("rep/index.html")).unwrap();
    for stage in ["rough", "blend", "shape", "final"] {
        assert!(
            html.contains(&format!("end of stage &#39;{stage}&#39;")),
            "no frame for stage {stage}"
        );
    }
    for text in ["Stages", "input length unit", "histogram", "α(u)"] {
        assert!(html.contains(text), "missing {text}");
    }
}

#[test]
fn time_and_iteration_limits_end_a_fit_and_are_reported() {
    let d = gallery_in("limits");
    let ds = d.to_str().unwrap();
    let pts = format!("{ds}/pts.ply");
    assert!(run(&[
        "sample",
        &format!("{ds}/bullet.json"),
        "-o",
        &pts,
        "--points",
        "1500",
        "--noise",
        "0.01",
        "--seed",
        "4"
    ])
    .status
    .success());
    let fit_json = |limit: &[&str], save: &str| {
        let mut args = vec!["fit", pts.as_str(), "--json", "--save", save];
        args.extend_from_slice(limit);
        let out = run(&args);
        assert!(
            out.status.success(),
            "{limit:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value =
            serde_json::from_str(String::from_utf8(out.stdout).unwrap().trim()).unwrap();
        v
    };

    let save = format!("{ds}/timed.json");
    let v = fit_json(&["--max-seconds", "0.001"], &save);
    assert_eq!(v["stop_reason"], "time_limit", "{v}");
    // The model saved at the limit is a valid model file that `mesh` reads.
    let f = blendfit::io::model_file::ModelFile::read(Path::new(&save))
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(f.model.check().is_ok());
    assert!(f.model.params().iter().all(|x| x.is_finite()));
    assert!(run(&["mesh", &save, "-o", &format!("{ds}/timed.obj")])
        .status
        .success());

    let save = format!("{ds}/three.json");
    let v = fit_json(&["--max-iterations", "3"], &save);
    assert_eq!(v["stop_reason"], "iteration_limit", "{v}");
    assert!(v["iterations"].as_u64().unwrap() <= 3, "{v}");
    blendfit::io::model_file::ModelFile::read(Path::new(&save)).unwrap_or_else(|e| panic!("{e}"));
}

/// The switches of the beyond-the-paper rules (`--no-visibility`, `--no-restarts`,
/// `--no-nested-start`) are accepted and the fit still reports (their effect is measured by the
/// library's tests: `fit::view`, `fit::restart`, the recovery and real-scan tests); an unknown
/// switch is refused.
#[test]
fn visibility_and_restart_switches_are_accepted() {
    let d = gallery_in("switches");
    let ds = d.to_str().unwrap();
    let pts = format!("{ds}/box.ply");
    assert!(run(&[
        "sample",
        &format!("{ds}/box.json"),
        "-o",
        &pts,
        "--points",
        "800",
        "--view",
        "1,0.5,0.8",
        "--noise",
        "0.01"
    ])
    .status
    .success());
    for extra in [
        &[][..],
        &["--no-visibility", "--no-restarts", "--no-nested-start"][..],
    ] {
        let mut args = vec!["fit", pts.as_str(), "--model", "se+se", "--json"];
        args.extend_from_slice(extra);
        let out = run(&args);
        assert!(
            out.status.success(),
            "{extra:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value =
            serde_json::from_str(String::from_utf8(out.stdout).unwrap().trim()).unwrap();
        assert!(v["rms"].as_f64().is_some_and(f64::is_finite), "{extra:?}");
    }
    let out = run(&["fit", &pts, "--no-such-switch"]);
    assert!(!out.status.success());
}

/// Completion scripts and the manual page come from the real flags (clap_complete,
/// clap_mangen), so they name every subcommand, `batch` included; `fit -q` is `--quiet`.
#[test]
fn completions_man_page_and_short_quiet() {
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let out = run(&["completions", shell]);
        assert!(out.status.success(), "{shell}");
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            text.contains("batch") && text.contains("mesh-resolution"),
            "{shell}"
        );
    }
    assert!(!run(&["completions", "tcsh"]).status.success());
    let man = run(&["man"]);
    let text = String::from_utf8_lossy(&man.stdout);
    assert!(
        man.status.success() && text.contains(".TH blendfit 1"),
        "{text}"
    );
    assert!(text.contains("batch"));
    let (_, pts) = gallery_scan("short_quiet", "sphere", "300");
    let out = run(&["fit", &pts, "--model", "se", "-q"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty(), "-q prints no summary");
}

/// `--model` is a value enum: help lists the families, `se+bend` (the name `auto` reports for
/// a bent superellipsoid) is accepted, fits exactly as `se --deform bend` and is reported so.
#[test]
fn model_values_are_listed_and_se_bend_is_se_with_bending() {
    let help = run(&["fit", "--help"]);
    let text = String::from_utf8_lossy(&help.stdout);
    for v in ["se+se", "se+st", "se+bend", "auto", "dynamics", "cauchy"] {
        assert!(text.contains(v), "help lists {v}");
    }
    let (d, pts) = gallery_scan("se_bend", "bent", "400");
    let ds = d.to_str().unwrap();
    let (a, b) = (format!("{ds}/a.json"), format!("{ds}/b.json"));
    let one = run(&["fit", &pts, "--model", "se+bend", "--save", &a, "-q"]);
    assert!(
        one.status.success(),
        "{}",
        String::from_utf8_lossy(&one.stderr)
    );
    let two = run(&[
        "fit", &pts, "--model", "se", "--deform", "bend", "--save", &b, "-q",
    ]);
    assert!(two.status.success());
    let (a, b) = (
        std::fs::read_to_string(a).unwrap(),
        std::fs::read_to_string(b).unwrap(),
    );
    assert_eq!(a, b);
    assert!(a.contains("bend"), "the saved model is bent");
    // The report names the model as asked (before: `se`, while `auto` named it `se+bend`).
    let saved: serde_json::Value = serde_json::from_str(&a).unwrap();
    assert_eq!(saved["fit"]["model"], "se+bend");
}

/// `--save` records what the model was fitted to (the path as given and the SHA-256 that
/// `sha256sum` prints) and how well (the report's RMS), and `mesh` still reads the file.
#[test]
fn saved_model_records_its_input_and_fit_quality() {
    let (d, pts) = gallery_scan("provenance", "sphere", "300");
    let ds = d.to_str().unwrap();
    let save = format!("{ds}/fit.json");
    let out = run(&["fit", &pts, "--model", "se", "--save", &save, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&save).unwrap()).unwrap();
    let fit = &saved["fit"];
    assert_eq!(fit["input"], pts.as_str());
    let sum = Command::new("sha256sum").arg(&pts).output().unwrap();
    let sum = String::from_utf8(sum.stdout).unwrap();
    assert_eq!(fit["input_sha256"], sum.split_whitespace().next().unwrap());
    assert_eq!(fit["rms"], report["rms"]);
    assert_eq!(fit["points"], report["points"]);
    assert_eq!(fit["model"], "se");
    let m = run(&["mesh", &save, "-o", &format!("{ds}/m.obj")]);
    assert!(m.status.success(), "{}", String::from_utf8_lossy(&m.stderr));
}

/// The report's warnings go to stderr as `warning: INPUT: …` lines, also with `--json` (whose
/// stdout stays one JSON object, holding them as `warnings`), and not with `--quiet`; a clean
/// scan has none (before: no warnings anywhere).
#[test]
fn fit_warnings_go_to_stderr_and_into_the_json() {
    let d = scratch("warnings");
    let write_xyz = |name: &str, pts: &[nalgebra::Vector3<f64>]| {
        let p = d.join(name);
        let text: String = pts
            .iter()
            .map(|p| format!("{} {} {}\n", p.x, p.y, p.z))
            .collect();
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let (clean, noisy) = crate::it::fit::sphere_among_outliers(1);
    let noisy = write_xyz("noisy.xyz", noisy.points());
    let clean = write_xyz("clean.xyz", clean.points());
    let out = run(&["fit", &noisy, "--model", "se", "--json"]);
    assert!(out.status.success());
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert!(
        stderr.starts_with(&format!(
            "warning: {noisy}: the model does not follow the data to their noise"
        )),
        "{stderr}"
    );
    let v: serde_json::Value =
        serde_json::from_str(String::from_utf8(out.stdout).unwrap().trim()).unwrap();
    assert!(!v["warnings"].as_array().unwrap().is_empty(), "{v}");
    let quiet = run(&["fit", &noisy, "--model", "se", "--quiet"]);
    assert!(quiet.status.success() && quiet.stderr.is_empty());
    let out = run(&["fit", &clean, "--model", "se", "--json"]);
    assert!(out.status.success() && out.stderr.is_empty());
    let v: serde_json::Value =
        serde_json::from_str(String::from_utf8(out.stdout).unwrap().trim()).unwrap();
    assert_eq!(v["warnings"], serde_json::json!([]));
}

/// `--blend transition` fits se+se with 3 blending parameters and reports the transition
/// (location and width along the axis); the saved model file holds `"kind": "transition"` and
/// `mesh` reads it; with se+st it is refused naming the flag, before any fitting.
#[test]
fn blend_transition_is_fitted_reported_saved_and_refused_for_se_st() {
    let (d, pts) = gallery_scan("blend_transition", "light_bulb", "800");
    let saved = d.join("t.json");
    let out = run(&[
        "fit",
        &pts,
        "--model",
        "se+se",
        "--blend",
        "transition",
        "--save",
        saved.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(String::from_utf8(out.stdout).unwrap().trim()).unwrap();
    assert_eq!(v["shape_parameters"], 13);
    let t = &v["transition"];
    assert!(t["width"].as_f64().is_some_and(|w| w > 0.0), "{t}");
    assert!(t["location"].as_f64().is_some_and(f64::is_finite), "{t}");
    let text = std::fs::read_to_string(&saved).unwrap();
    assert!(text.contains("\"kind\": \"transition\""), "{text}");
    let mesh = d.join("t.obj");
    let m = run(&[
        "mesh",
        saved.to_str().unwrap(),
        "-o",
        mesh.to_str().unwrap(),
    ]);
    assert!(m.status.success(), "{}", String::from_utf8_lossy(&m.stderr));
    let out = run(&["fit", &pts, "--model", "se+st", "--blend", "transition"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--blend") && err.contains("se+se"), "{err}");
    // `both` is auto's: with one model family it is refused, naming the flag and auto.
    for model in ["se", "se+se", "se+st"] {
        let out = run(&["fit", &pts, "--model", model, "--blend", "both"]);
        assert!(!out.status.success(), "{model}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--blend") && err.contains("auto"), "{err}");
    }
}
