//! `-` on the command line: clouds and model files from standard input, models, meshes,
//! clouds and pictures to standard output, and one stream on stdout at most.

use super::{bin, gallery_in, run};
use std::io::Write;
use std::process::{Output, Stdio};

/// Runs the binary with `args`, `input` on its standard input.
pub(super) fn run_with_stdin(args: &[&str], input: &[u8]) -> Output {
    let mut child = bin()
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary runs");
    let mut stdin = child.stdin.take().unwrap();
    let input = input.to_vec();
    // Written from a thread: a child that fails early stops reading, and must not block us.
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&input);
    });
    let out = child.wait_with_output().expect("binary ends");
    writer.join().unwrap();
    out
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `n` points of the gallery sphere as `x y z` lines (from `sample -o - --format xyz`).
pub(super) fn sphere_xyz(name: &str, n: usize) -> Vec<u8> {
    let g = gallery_in(name);
    let o = run(&[
        "sample",
        g.join("sphere.json").to_str().unwrap(),
        "-o",
        "-",
        "--format",
        "xyz",
        "--points",
        &n.to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("wrote <stdout>"), "{}", stderr(&o));
    o.stdout
}

/// An ASCII PLY of `xyz` lines with a `comment units` line when `units` is given.
pub(super) fn ply_of(xyz: &[u8], units: Option<&str>) -> Vec<u8> {
    let n = xyz.split(|&b| b == b'\n').filter(|l| !l.is_empty()).count();
    let units = units.map_or(String::new(), |u| format!("comment units {u}\n"));
    let mut out = format!(
        "ply\nformat ascii 1.0\n{units}element vertex {n}\nproperty double x\n\
         property double y\nproperty double z\nend_header\n"
    )
    .into_bytes();
    out.extend_from_slice(xyz);
    out
}

/// A quick fit: one superellipsoid, few iterations.
const QUICK: [&str; 4] = ["--model", "se", "--max-iterations", "40"];

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("one JSON object on stdout")
}

#[test]
fn fit_reads_a_sniffed_cloud_from_stdin() {
    let ply = ply_of(&sphere_xyz("stdin_sniff", 300), Some("metres"));
    let mut args = vec!["fit", "-", "--json"];
    args.extend(QUICK);
    let r = json(&run_with_stdin(&args, &ply));
    assert_eq!(r["points"], 300);
    assert_eq!(r["units"], "m");
    // The same bytes from a file give the same fit.
    let d = super::scratch("stdin_sniff_file");
    let p = d.join("s.ply");
    std::fs::write(&p, &ply).unwrap();
    let mut args = vec!["fit", p.to_str().unwrap(), "--json"];
    args.extend(QUICK);
    let f = json(&run(&args));
    assert_eq!(f["rms"], r["rms"]);
    assert_eq!(f["parameters"], r["parameters"]);
}

#[test]
fn text_on_stdin_needs_format_and_errors_name_stdin() {
    let xyz = sphere_xyz("stdin_format", 200);
    let mut args = vec!["fit", "-"];
    args.extend(QUICK);
    let o = run_with_stdin(&args, &xyz);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("<stdin>") && e.contains("--format"), "{e}");
    assert!(!e.contains("panicked"), "{e}");

    let mut args = vec!["fit", "-", "--format", "xyz", "--json"];
    args.extend(QUICK);
    let r = json(&run_with_stdin(&args, &xyz));
    assert_eq!(r["points"], 200);
    assert!(r["units"].is_null(), "{}", r["units"]);
    assert_eq!(r["parameters"][0]["name"], "center.x");
    assert_eq!(r["parameters"][0]["unit"], "length");

    let bad = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n";
    let o = run_with_stdin(&["fit", "-"], bad);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("<stdin>: "), "{}", stderr(&o));
}

#[test]
fn two_outputs_on_stdout_are_refused_before_fitting() {
    for extra in [
        &["--json", "--save", "-"][..],
        &["--mesh", "-", "--save", "-"],
        &["--json", "--trace", "-"],
    ] {
        let mut args = vec!["fit", "-"];
        args.extend(extra);
        // Nothing on stdin: the check comes first, before reading or fitting.
        let o = run_with_stdin(&args, b"");
        assert!(!o.status.success(), "{extra:?}");
        let e = stderr(&o);
        assert!(
            e.contains("both write to standard output"),
            "{extra:?}: {e}"
        );
        assert!(o.stdout.is_empty());
    }
    let o = run_with_stdin(&["fit", "-", "--report", "-"], b"");
    assert!(stderr(&o).contains("--report -"), "{}", stderr(&o));
}

#[test]
fn save_and_mesh_to_stdout_and_a_model_from_stdin() {
    use sha2::Digest;
    let ply = ply_of(&sphere_xyz("stdout_save", 300), Some("mm"));
    let mut args = vec!["fit", "-", "--save", "-"];
    args.extend(QUICK);
    let o = run_with_stdin(&args, &ply);
    assert!(o.status.success(), "{}", stderr(&o));
    // The summary goes to stderr: stdout is the model file alone.
    assert!(stderr(&o).contains("rms "), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout.clone()).unwrap();
    let f = blendfit::io::model_file::ModelFile::parse(&text, "stdout").unwrap();
    let rec = f.fit.expect("a fit record");
    assert_eq!(rec.input, "<stdin>");
    let sha: String = sha2::Sha256::digest(&ply)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(rec.input_sha256, sha);
    assert_eq!(rec.units.as_deref(), Some("mm"));

    // The model file piped into `mesh -`, the mesh to stdout in each format.
    let m = run_with_stdin(&["mesh", "-", "-o", "-"], text.as_bytes());
    assert!(m.status.success(), "{}", stderr(&m));
    assert!(m.stdout.starts_with(b"ply\nformat binary_little_endian"));
    let m = run_with_stdin(
        &["mesh", "-", "-o", "-", "--format", "obj"],
        text.as_bytes(),
    );
    assert!(m.stdout.starts_with(b"# ") && m.stdout.windows(3).any(|w| w == b"\nf "));
    let m = run_with_stdin(&["mesh", "-", "-o", "-"], b"{ not json");
    assert!(!m.status.success());
    assert!(stderr(&m).contains("<stdin>: line 1"), "{}", stderr(&m));

    let mut args = vec!["fit", "-", "--mesh", "-", "--mesh-format", "stl", "-q"];
    args.extend(QUICK);
    let o = run_with_stdin(&args, &ply);
    assert!(o.status.success(), "{}", stderr(&o));
    // Binary STL: 80-byte header, a count, 50 bytes a triangle.
    let n = u32::from_le_bytes(o.stdout[80..84].try_into().unwrap()) as usize;
    assert_eq!(o.stdout.len(), 84 + 50 * n);
    assert!(n > 1000, "{n} triangles at 65x65");
}

#[test]
fn sample_and_render_write_to_stdout() {
    let g = gallery_in("stdout_sample");
    let model = g.join("sphere.json");
    let model = model.to_str().unwrap();
    let o = run(&["sample", model, "-o", "-", "--points", "100"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let cloud = blendfit::io::parse_cloud(&o.stdout, blendfit::io::CloudFormat::Ply, "out");
    assert_eq!(cloud.unwrap().cloud.len(), 100);
    // PLY on stdout is what `fit -` sniffs: a pipe needs no --format.
    let mut args = vec!["fit", "-", "--json"];
    args.extend(QUICK);
    assert_eq!(json(&run_with_stdin(&args, &o.stdout))["points"], 100);

    let o = run(&[
        "sample", model, "-o", "-", "--points", "10", "--format", "csv",
    ]);
    assert_eq!(o.stdout.iter().filter(|&&b| b == b'\n').count(), 10);
    assert!(o.stdout.contains(&b','));

    let o = run(&["render", model, "-o", "-", "--size", "64x48"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.starts_with(b"\x89PNG\r\n\x1a\n"));
    assert!(!std::path::Path::new("-").exists(), "no file named '-'");

    // The points to draw from stdin, the picture to stdout.
    let ply = run(&["sample", model, "-o", "-", "--points", "50"]).stdout;
    let args = [
        "render", model, "--points", "-", "-o", "-", "--size", "64x48",
    ];
    let o = run_with_stdin(&args, &ply);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.starts_with(b"\x89PNG\r\n\x1a\n"));
    let o = run_with_stdin(&["render", "-", "--points", "-", "-o", "-"], &ply);
    assert!(
        stderr(&o).contains("standard input (`-`), once"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_stream_format_flag_for_a_file_is_refused() {
    let g = gallery_in("stream_format_flag");
    let model = g.join("sphere.json");
    let model = model.to_str().unwrap();
    let out = g.join("m.obj");
    let o = run(&[
        "mesh",
        model,
        "-o",
        out.to_str().unwrap(),
        "--format",
        "ply",
    ]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("--format names the format of `-o -` only"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
    let o = run(&[
        "sample",
        model,
        "-o",
        out.to_str().unwrap(),
        "--format",
        "xyz",
    ]);
    assert!(!o.status.success(), "{}", stderr(&o));
    // Checked before the input is read: the missing scan is not the error.
    let o = run(&["fit", "missing.ply", "--mesh-format", "obj"]);
    assert!(stderr(&o).contains("--mesh is not given"), "{}", stderr(&o));
    let o = run(&[
        "fit",
        "missing.ply",
        "--mesh",
        out.to_str().unwrap(),
        "--mesh-format",
        "obj",
    ]);
    assert!(
        stderr(&o).contains("--mesh-format names the format"),
        "{}",
        stderr(&o)
    );
}
