//! Units from the input (PLY comment, LAS CRS) and `--units`, in the report, the text summary
//! and the model file; LAS/LAZ scans through `fit` and `batch`.

use super::stdio::{ply_of, run_with_stdin, sphere_xyz};
use super::{run, scratch};
use std::io::Cursor;

const QUICK: [&str; 4] = ["--model", "se", "--max-iterations", "40"];

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn units_override_and_the_text_summary() {
    let ply = ply_of(&sphere_xyz("units_text", 300), Some("metres"));
    let mut args = vec!["fit", "-"];
    args.extend(QUICK);
    let o = run_with_stdin(&args, &ply);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.lines()
            .any(|l| l.starts_with("  rms ") && l.contains(" m = ")),
        "{text}"
    );
    let row = text.lines().find(|l| l.contains("center.x")).unwrap();
    assert!(row.ends_with("  m"), "{row}");
    assert!(
        text.lines()
            .any(|l| l.contains("eps1") && l.ends_with("  1")),
        "{text}"
    );

    args.extend(["--units", "Millimeters", "--json"]);
    let o = run_with_stdin(&args, &ply);
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["units"], "mm", "--units wins over the header");
    assert_eq!(r["parameters"][0]["unit"], "mm");

    let o = run(&["fit", "x.ply", "--units", "m; rm"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("not a unit name"), "{}", stderr(&o));
}

#[test]
fn without_units_the_summary_keeps_input_units_and_length() {
    let ply = ply_of(&sphere_xyz("units_none", 300), None);
    let mut args = vec!["fit", "-"];
    args.extend(QUICK);
    let text = String::from_utf8(run_with_stdin(&args, &ply).stdout).unwrap();
    assert!(text.contains("(input units) = "), "{text}");
    let row = text.lines().find(|l| l.contains("center.x")).unwrap();
    assert!(row.ends_with("  length"), "{row}");
}

/// A LAS 1.2 file (point format 0) of the points of `xyz` lines, with a projected WKT in
/// metres when `metres` (LAS 1.4 then, which WKT needs).
fn las_of(xyz: &[u8], metres: bool, compressed: bool) -> Vec<u8> {
    let mut builder = las::Builder::from(if metres { (1, 4) } else { (1, 2) });
    builder.point_format = las::point::Format::new(0).unwrap();
    builder.point_format.is_compressed = compressed;
    builder.transforms = las::Vector {
        x: las::Transform {
            scale: 1e-6,
            offset: 0.0,
        },
        y: las::Transform {
            scale: 1e-6,
            offset: 0.0,
        },
        z: las::Transform {
            scale: 1e-6,
            offset: 0.0,
        },
    };
    let mut header = builder.into_header().unwrap();
    if metres {
        let wkt = r#"PROJCS["WGS 84 / UTM zone 10N",GEOGCS["WGS 84",UNIT["degree",0.0174532925199433]],UNIT["metre",1]]"#;
        header.set_wkt_crs(wkt.as_bytes().to_vec()).unwrap();
    }
    let mut w = las::Writer::new(Cursor::new(Vec::new()), header).unwrap();
    for line in String::from_utf8_lossy(xyz).lines() {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect();
        w.write_point(las::Point {
            x: v[0],
            y: v[1],
            z: v[2],
            ..Default::default()
        })
        .unwrap();
    }
    w.into_inner().unwrap().into_inner()
}

#[test]
fn fit_reads_las_and_laz_files_and_stdin() {
    let xyz = sphere_xyz("las_fit", 300);
    let d = scratch("las_fit_files");
    let las = d.join("scan.las");
    std::fs::write(&las, las_of(&xyz, true, false)).unwrap();
    let laz = d.join("scan.laz");
    std::fs::write(&laz, las_of(&xyz, false, true)).unwrap();
    let mut args = vec!["fit", las.to_str().unwrap(), "--json"];
    args.extend(QUICK);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (r["points"].as_u64(), r["units"].as_str()),
        (Some(300), Some("m"))
    );

    args[1] = laz.to_str().unwrap();
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let z: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(z["units"].is_null(), "no CRS: unknown");
    // The same points (to 1e-6) give the same fit to well within the points' rounding.
    let (a, b) = (r["rms"].as_f64().unwrap(), z["rms"].as_f64().unwrap());
    assert!((a - b).abs() < 1e-5, "{a} vs {b}");

    args[1] = "-";
    let o = run_with_stdin(&args, &std::fs::read(&laz).unwrap());
    assert!(o.status.success(), "LAZ is sniffed: {}", stderr(&o));

    let broken = d.join("broken.las");
    std::fs::write(&broken, &std::fs::read(&las).unwrap()[..600]).unwrap();
    let o = run(&["fit", broken.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("broken.las: ") && e.contains("points"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
}

#[test]
fn batch_finds_las_scans_and_records_units() {
    let xyz = sphere_xyz("las_batch", 300);
    let d = scratch("las_batch_files");
    let scans = d.join("scans");
    std::fs::create_dir_all(&scans).unwrap();
    std::fs::write(scans.join("a.las"), las_of(&xyz, true, false)).unwrap();
    std::fs::write(scans.join("b.laz"), las_of(&xyz, false, true)).unwrap();
    std::fs::write(scans.join("c.ply"), ply_of(&xyz, None)).unwrap();
    let out = d.join("out");
    let mut args = vec![
        "batch",
        scans.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ];
    args.extend(QUICK);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: Vec<serde_json::Value> = std::fs::read_to_string(out.join("summary.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let units: Vec<(&str, Option<&str>)> = rows
        .iter()
        .map(|r| (r["name"].as_str().unwrap(), r["units"].as_str()))
        .collect();
    assert_eq!(units, vec![("a", Some("m")), ("b", None), ("c", None)]);
    assert!(rows.iter().all(|r| r["error"].is_null()), "{rows:?}");
    let saved = std::fs::read_to_string(out.join("a.json")).unwrap();
    assert!(saved.contains("\"units\": \"m\""), "{saved}");

    // --units names every scan's unit.
    let out2 = d.join("out2");
    args[3] = out2.to_str().unwrap();
    args.extend(["--units", "cm"]);
    assert!(run(&args).status.success());
    let csv = std::fs::read_to_string(out2.join("summary.csv")).unwrap();
    assert!(csv.lines().next().unwrap().contains("units"), "{csv}");
    assert_eq!(csv.matches(",cm,").count(), 3, "{csv}");
}

/// The warnings name the input's unit where they give a length (before: "input units" in a
/// report whose lengths say `m`): a sphere among as many uniform outliers warns by its noise
/// floor, in metres.
#[test]
fn warnings_give_lengths_in_the_input_unit() {
    use rand::{Rng, SeedableRng};
    let mut xyz = sphere_xyz("units_warn", 400);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    for _ in 0..400 {
        let p: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1.5..1.5));
        xyz.extend(format!("{} {} {}\n", p[0], p[1], p[2]).bytes());
    }
    let d = scratch("units_warn_files");
    let ply = d.join("noisy.ply");
    std::fs::write(&ply, ply_of(&xyz, Some("metres"))).unwrap();
    let o = run(&["fit", ply.to_str().unwrap(), "--model", "se", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let warnings: Vec<&str> = r["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("noise floors") && w.contains(" m)")),
        "{warnings:?}"
    );
    assert!(
        warnings.iter().all(|w| !w.contains("input units")),
        "{warnings:?}"
    );
}
