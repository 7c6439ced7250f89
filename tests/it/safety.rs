//! Users' files are never lost and readers never hang: planted links, outputs that are inputs,
//! outputs checked before the work, and readers that refuse what is not a regular file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use blendfit::cloud::PointCloud;
use blendfit::io::{write_bytes, write_cloud_ply, write_mesh, write_text, IoError};
use blendfit::mesh::NodeGrid;
use blendfit::report::{write_report, Report};

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("safety")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_blendfit"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs the binary with no standard input and kills it after `limit`: `None` if it was still
/// running then (a hang), else its output.
fn run_within(args: &[&str], limit: Duration) -> Option<Output> {
    let mut child = bin()
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary runs");
    let start = Instant::now();
    while start.elapsed() < limit {
        if child.try_wait().expect("wait").is_some() {
            return Some(child.wait_with_output().expect("output"));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// A victim file outside the output folder, its content, and a check that it is untouched.
struct Victim {
    path: PathBuf,
    text: &'static str,
}

impl Victim {
    fn new(dir: &Path) -> Self {
        let v = Victim {
            path: dir.join("victim.txt"),
            text: "the user's precious file\n",
        };
        std::fs::write(&v.path, v.text).unwrap();
        v
    }

    fn assert_untouched(&self, after: &str) {
        assert_eq!(
            std::fs::read_to_string(&self.path).unwrap(),
            self.text,
            "{after} wrote through a planted link"
        );
    }
}

/// Plants links to `victim` at every temporary name the writers have used: the report's
/// `.index.html.tmp-PID` for each pid in `pids`, and `.NAME.blendfit-PID-N.tmp` for this
/// process and `N < 64`.
fn plant(dir: &Path, name: &str, victim: &Path, pids: std::ops::Range<u32>) -> usize {
    let mut planted = 0;
    let me = std::process::id();
    let mut link = |p: PathBuf| {
        std::os::unix::fs::symlink(victim, p).unwrap();
        planted += 1;
    };
    for pid in pids {
        link(dir.join(format!(".index.html.tmp-{pid}")));
    }
    for n in 0..64 {
        link(dir.join(format!(".{name}.blendfit-{me}-{n}.tmp")));
    }
    planted
}

fn sphere_mesh() -> blendfit::mesh::TriMesh {
    let model = blendfit::gallery::by_name("sphere").unwrap();
    NodeGrid::new(9, 9, model.genus).unwrap().to_trimesh(&model)
}

#[test]
fn no_writer_follows_a_link_planted_at_its_temporary_name_or_destination() {
    let root = scratch("planted");
    let victim = Victim::new(&root);
    let me = std::process::id();
    type Writer = Box<dyn Fn(&Path, bool) -> Result<(), IoError>>;
    let writers: Vec<(&str, Writer)> = vec![
        ("m.obj", Box::new(|p, o| write_mesh(p, &sphere_mesh(), o))),
        ("m.ply", Box::new(|p, o| write_mesh(p, &sphere_mesh(), o))),
        ("m.stl", Box::new(|p, o| write_mesh(p, &sphere_mesh(), o))),
        ("m.glb", Box::new(|p, o| write_mesh(p, &sphere_mesh(), o))),
        (
            "c.ply",
            Box::new(|p, o| {
                let pts = sphere_mesh().vertices;
                write_cloud_ply(p, &PointCloud::from_points_dropping_nonfinite(pts).0, o)
            }),
        ),
        ("t.json", Box::new(|p, o| write_text(p, "{}\n", o))),
        ("b.png", Box::new(|p, o| write_bytes(p, b"\x89PNG", o))),
    ];
    for (name, write) in &writers {
        let dir = root.join(format!("w-{name}"));
        std::fs::create_dir_all(&dir).unwrap();
        let planted = plant(&dir, name, &victim.path, me..me + 1);
        let out = dir.join(name);
        write(&out, false).unwrap();
        victim.assert_untouched(name);
        // With overwrite, a link planted at the destination itself is replaced, not followed.
        std::fs::remove_file(&out).unwrap();
        std::os::unix::fs::symlink(&victim.path, &out).unwrap();
        assert!(matches!(
            write(&out, false),
            Err(IoError::AlreadyExists { .. })
        ));
        write(&out, true).unwrap();
        victim.assert_untouched(name);
        let meta = std::fs::symlink_metadata(&out).unwrap();
        assert!(meta.is_file(), "{name}: the destination link was replaced");
        let entries = std::fs::read_dir(&dir).unwrap().count();
        assert_eq!(entries, planted + 1, "{name}: a temporary file was left");
    }
    let dir = root.join("report");
    std::fs::create_dir_all(&dir).unwrap();
    plant(&dir, "index.html", &victim.path, me..me + 1);
    let report = Report {
        title: "planted".into(),
        ..Report::default()
    };
    write_report(&dir, &report, false).unwrap();
    victim.assert_untouched("write_report");
    assert!(std::fs::read_to_string(dir.join("index.html"))
        .unwrap()
        .contains("planted"));
}

/// The next pids the system will hand out, from the kernel's last one (Linux).
fn next_pids(count: u32) -> std::ops::Range<u32> {
    let last: u32 = std::fs::read_to_string("/proc/sys/kernel/ns_last_pid")
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(std::process::id());
    last + 1..last + 1 + count
}

#[test]
fn fit_report_does_not_write_through_links_planted_for_the_next_pids() {
    let d = scratch("report_pids");
    let victim = Victim::new(&d);
    let input = d.join("in.ply");
    let model = blendfit::gallery::by_name("sphere").unwrap();
    let pts: Vec<_> = blendfit::synth::sample_surface(&model, 300, 0.0, 1)
        .unwrap()
        .iter()
        .map(|s| s.point)
        .collect();
    write_cloud_ply(
        &input,
        &PointCloud::from_points_dropping_nonfinite(pts).0,
        false,
    )
    .unwrap();
    let rep = d.join("rep");
    std::fs::create_dir_all(&rep).unwrap();
    // Tests run in parallel and spawn processes: cover the next 3000 pids.
    plant(&rep, "index.html", &victim.path, next_pids(3000));
    let o = run(&[
        "fit",
        input.to_str().unwrap(),
        "--model",
        "se",
        "--max-iterations",
        "20",
        "--report",
        rep.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    victim.assert_untouched("fit --report");
    assert!(std::fs::symlink_metadata(rep.join("index.html"))
        .unwrap()
        .is_file());
}

/// A small scan on disk and the bytes it holds.
fn scan_in(d: &Path) -> (PathBuf, Vec<u8>) {
    let p = d.join("in.ply");
    let g = d.join("g");
    assert!(run(&["gallery", "-o", g.to_str().unwrap()])
        .status
        .success());
    let o = run(&[
        "sample",
        g.join("sphere.json").to_str().unwrap(),
        "-o",
        p.to_str().unwrap(),
        "--points",
        "300",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&p).unwrap();
    (p, bytes)
}

#[test]
fn no_output_replaces_an_input_even_with_force() {
    let d = scratch("input_is_output");
    let (input, bytes) = scan_in(&d);
    std::os::unix::fs::symlink(&input, d.join("link.ply")).unwrap();
    std::fs::hard_link(&input, d.join("hard.ply")).unwrap();
    std::fs::create_dir_all(d.join("sub")).unwrap();
    let inp = input.to_str().unwrap();
    let ds = d.to_str().unwrap();
    for (flag, out) in [
        ("--mesh", inp.to_string()),
        ("--save", inp.to_string()),
        ("--trace", inp.to_string()),
        ("--mesh", format!("{ds}/sub/../in.ply")),
        ("--mesh", format!("{ds}/link.ply")),
        ("--mesh", format!("{ds}/hard.ply")),
    ] {
        let o = run(&[
            "fit", inp, "--model", "se", flag, &out, "--force", "--quiet",
        ]);
        assert!(!o.status.success(), "{flag} {out} was accepted");
        assert!(
            stderr(&o).contains("would overwrite the input"),
            "{flag} {out}: {}",
            stderr(&o)
        );
        assert_eq!(std::fs::read(&input).unwrap(), bytes, "{flag} {out}");
    }
    // The other commands' inputs too: render's points, the model of mesh and plot.
    let model = format!("{ds}/g/sphere.json");
    let model_bytes = std::fs::read(&model).unwrap();
    for args in [
        vec!["render", &model, "--points", inp, "-o", inp, "--force"],
        vec!["plot", &model, "-o", &model, "--force"],
        vec!["sample", &model, "-o", &model, "--force"],
    ] {
        let o = run(&args);
        assert!(!o.status.success(), "{args:?} was accepted");
        assert!(stderr(&o).contains("would overwrite the input"), "{args:?}");
    }
    assert_eq!(std::fs::read(&input).unwrap(), bytes);
    assert_eq!(std::fs::read(&model).unwrap(), model_bytes);
}

#[test]
fn outputs_are_checked_as_files_before_the_input_is_read() {
    let d = scratch("checked_first");
    // Not a point cloud: a command that reads it before checking its outputs fails on it.
    let input = d.join("in.ply");
    std::fs::write(&input, b"not a ply file").unwrap();
    std::os::unix::fs::symlink(d.join("nothing-here"), d.join("dangling.obj")).unwrap();
    std::fs::write(d.join("file"), b"x").unwrap();
    let ds = d.to_str().unwrap();
    let (dangling, out, out2, rep) = (
        format!("{ds}/dangling.obj"),
        format!("{ds}/out.obj"),
        format!("{ds}/./out.obj"),
        format!("{ds}/file/rep"),
    );
    let cases = [
        (vec!["--mesh", "nodir/out.obj"], "nodir does not exist"),
        (vec!["--mesh", &dangling], "already exists"),
        (
            vec!["--mesh", &out, "--save", &out2, "--force"],
            "both --mesh and --save would write this file",
        ),
        (vec!["--report", &rep], "is not a folder"),
        // Nobody, root included, can create files in /proc.
        (vec!["--report", "/proc/blendfit-report"], "cannot write"),
    ];
    for (args, what) in cases {
        let mut all = vec!["fit", input.to_str().unwrap(), "--quiet"];
        all.extend(&args);
        let o = run(&all);
        assert!(!o.status.success(), "{args:?} was accepted");
        let e = stderr(&o);
        assert!(e.contains(what), "{args:?}: expected '{what}', got: {e}");
        assert!(
            !e.contains("not a ply"),
            "{args:?}: the input was read first: {e}"
        );
    }
    assert!(!d.join("out.obj").exists(), "no output was written");
}

#[test]
fn readers_refuse_fifos_and_devices_at_once() {
    let d = scratch("fifo");
    let g = d.join("g");
    assert!(run(&["gallery", "-o", g.to_str().unwrap()])
        .status
        .success());
    let model = g.join("sphere.json");
    let fifo = d.join("f.json");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let out = d.join("out.obj");
    let png = d.join("out.png");
    let (f, o, p, m) = (
        fifo.to_str().unwrap(),
        out.to_str().unwrap(),
        png.to_str().unwrap(),
        model.to_str().unwrap(),
    );
    for args in [
        vec!["mesh", f, "-o", o],
        vec!["mesh", "/dev/zero", "-o", o],
        vec!["render", m, "--trace", f, "-o", p],
        vec!["render", m, "--trace", "/dev/zero", "-o", p],
        vec!["sample", f, "-o", o],
        vec!["plot", "/dev/zero", "-o", p],
    ] {
        let r =
            run_within(&args, Duration::from_secs(10)).unwrap_or_else(|| panic!("{args:?} hung"));
        assert!(!r.status.success(), "{args:?} was accepted");
        assert!(
            stderr(&r).contains("not a regular file"),
            "{args:?}: {}",
            stderr(&r)
        );
    }
}

#[test]
fn a_file_over_the_readers_limit_is_refused_with_its_size() {
    let d = scratch("limit");
    let p = d.join("big.json");
    std::fs::write(&p, vec![b' '; 100]).unwrap();
    let e = blendfit::io::read_regular_file(&p, 99, "model file").unwrap_err();
    assert!(
        matches!(
            e,
            IoError::TooLarge {
                size: 100,
                limit: 99,
                ..
            }
        ),
        "{e}"
    );
    assert!(e
        .to_string()
        .contains("100 bytes, more than the 99 bytes a model file may have"));
    assert_eq!(
        blendfit::io::read_regular_file(&p, 100, "x").unwrap().len(),
        100
    );
}

#[test]
fn a_bad_trace_line_is_named_by_its_number() {
    let good = r#"{"iteration":0,"stage":"initial","rms":1.0,"genus":0,"c_ends":null,"holes":null,"params":[1.0]}"#;
    let text = format!("{good}\n\n{good}\n{{\"iteration\": \"x\"}}\n");
    let e = blendfit::io::parse_trace(text.as_bytes(), "t.jsonl").unwrap_err();
    assert!(
        matches!(
            e,
            IoError::BadValue {
                at: blendfit::io::Location::Line(4),
                ..
            }
        ),
        "{e}"
    );
    let ok = blendfit::io::parse_trace(format!("{good}\n\n{good}\n").as_bytes(), "t").unwrap();
    assert_eq!(ok.len(), 2);
    let e = blendfit::io::parse_trace(b"\xff\xfe\n", "t.jsonl").unwrap_err();
    assert!(e.to_string().contains("line 1"), "{e}");
}
