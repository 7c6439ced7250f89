//! `blendfit batch`: one fit per scan, a summary, failures recorded, resume.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_blendfit"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("batch")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Scans of three gallery shapes in `d/scans` (one in a sub-folder with the same stem as
/// another), and a file that is not a scan.
fn scans_in(d: &Path) -> Vec<PathBuf> {
    let g = d.join("g");
    ok(run(&["gallery", "-o", g.to_str().unwrap()]));
    let scans = d.join("scans");
    std::fs::create_dir_all(scans.join("more")).unwrap();
    let mut out = Vec::new();
    for (shape, file) in [
        ("sphere", "scans/a.ply"),
        ("box", "scans/b.xyz"),
        ("bullet", "scans/more/a.ply"),
    ] {
        let p = d.join(file);
        ok(run(&[
            "sample",
            g.join(format!("{shape}.json")).to_str().unwrap(),
            "-o",
            p.to_str().unwrap(),
            "--points",
            "400",
            "--noise",
            "0.005",
        ]));
        out.push(p);
    }
    std::fs::write(scans.join("broken.ply"), b"ply\nnot a header\n").unwrap();
    out
}

#[derive(serde::Deserialize)]
struct Row {
    file: String,
    name: String,
    model: String,
    rms: Option<f64>,
    error: Option<String>,
}

fn rows(dir: &Path) -> Vec<Row> {
    std::fs::read_to_string(dir.join("summary.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn batch_fits_each_scan_as_fit_does_records_failures_and_resumes() {
    let d = scratch("resume");
    let scans = scans_in(&d);
    let out = d.join("out");
    let folder = d.join("scans");
    let sub_glob = format!("{}/more/*.ply", folder.display());
    let args = [
        "batch",
        folder.to_str().unwrap(),
        &sub_glob,
        "-o",
        out.to_str().unwrap(),
        "--jobs",
        "2",
        "--model",
        "se",
    ];
    ok(run(&args));
    let got = rows(&out);
    assert_eq!(got.len(), 4, "three scans and the broken file");
    let broken = got.iter().find(|r| r.file.ends_with("broken.ply")).unwrap();
    assert!(broken.error.as_deref().unwrap().contains("broken.ply"));
    assert!(broken.rms.is_none());
    let names: Vec<&str> = got.iter().map(|r| r.name.as_str()).collect();
    assert!(names.contains(&"a") && names.contains(&"a-2"), "{names:?}");
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5, "a header and a row per scan");
    assert!(csv.starts_with("file,name,model,genus,rms,"));

    // Each model file is the one `fit` saves for that scan with the same options.
    for scan in &scans {
        let row = got
            .iter()
            .find(|r| Path::new(&r.file) == scan.as_path())
            .unwrap();
        assert_eq!(row.model, "se");
        let own = d.join(format!("{}-fit.json", row.name));
        ok(run(&[
            "fit",
            scan.to_str().unwrap(),
            "--model",
            "se",
            "--save",
            own.to_str().unwrap(),
            "--quiet",
        ]));
        assert_eq!(
            std::fs::read_to_string(&own).unwrap(),
            std::fs::read_to_string(out.join(format!("{}.json", row.name))).unwrap(),
            "{}",
            scan.display()
        );
    }

    // A second run fits only the scan that failed; --force fits them all again.
    let stamp = |n: &str| std::fs::metadata(out.join(n)).unwrap().modified().unwrap();
    let before = stamp("a.json");
    let o = ok(run(&args));
    let said = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(
        said.contains("0 fitted now, 3 done before, 1 failed"),
        "{said}"
    );
    assert_eq!(stamp("a.json"), before, "a done scan is not fitted again");
    assert_eq!(rows(&out).len(), 4, "one row per scan after a rerun");
    let mut forced = args.to_vec();
    forced.push("--force");
    let o = ok(run(&forced));
    let said = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(
        said.contains("3 fitted now, 0 done before, 1 failed"),
        "{said}"
    );
}

#[test]
fn batch_keeps_files_it_did_not_write_and_refuses_to_write_over_its_scans() {
    let d = scratch("keeps");
    let scans = scans_in(&d);
    let out = d.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("a.json"), "mine").unwrap();
    let o = run(&[
        "batch",
        scans[0].to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--model",
        "se",
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("already exists"));
    assert_eq!(std::fs::read_to_string(out.join("a.json")).unwrap(), "mine");
    // Outputs written into the scans' own folder would replace a scan named like a mesh.
    let folder = d.join("scans");
    let same = folder.join("a.obj");
    std::fs::copy(&scans[0], folder.join("c.ply")).unwrap();
    std::fs::write(&same, "v 0 0 0\n").unwrap();
    let o = run(&[
        "batch",
        folder.join("c.ply").to_str().unwrap(),
        same.to_str().unwrap(),
        "-o",
        folder.to_str().unwrap(),
        "--model",
        "se",
        "--force",
    ]);
    assert!(!o.status.success());
    let said = String::from_utf8_lossy(&o.stderr);
    assert!(said.contains("would overwrite the input"), "{said}");
    assert_eq!(std::fs::read_to_string(&same).unwrap(), "v 0 0 0\n");
}
