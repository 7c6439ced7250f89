//! Garbage the commands used to accept with exit 0 (issue 21, section 6): each is now an
//! error naming what is wrong, or does what was asked.

use super::{gallery_in, run};
use std::path::Path;

/// The stderr of a run that must fail, after checking that it failed and wrote no `out`.
fn refused(args: &[&str], out: &Path) -> String {
    let o = run(args);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "{args:?} succeeded: {stderr}");
    assert!(!out.exists(), "{args:?} wrote {}", out.display());
    stderr
}

#[test]
fn render_size_out_of_range_is_refused_not_wrapped() {
    let d = gallery_in("garbage_size");
    let model = d.join("sphere.json");
    let out = d.join("r.png");
    let (m, o) = (model.to_str().unwrap(), out.to_str().unwrap());
    // 4294967936 = 2^32 + 640: it used to wrap to a 640x480 picture.
    for size in [
        "4294967936x480",
        "640x4294967776",
        "8193x480",
        "15x480",
        "99999999999999999999999x4",
    ] {
        let e = refused(&["render", m, "-o", o, "--size", size], &out);
        assert!(
            e.contains("--size") && e.contains("16 ..= 8192"),
            "{size}: {e}"
        );
    }
    let e = refused(&["render", m, "-o", o, "--size", "640.5x480"], &out);
    assert!(e.contains("--size") && e.contains("whole number"), "{e}");
    // Both limits themselves are accepted.
    let o16 = run(&["render", m, "-o", o, "--size", "16x8192"]);
    assert!(
        o16.status.success(),
        "{}",
        String::from_utf8_lossy(&o16.stderr)
    );
    let img = blendfit::render::Image::from_png(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!((img.width(), img.height()), (16, 8192));
}

#[test]
fn sample_writes_the_format_its_extension_names() {
    use blendfit::io::{read_cloud, CloudFormat};
    let d = gallery_in("garbage_sample_formats");
    let model = d.join("bullet.json");
    let m = model.to_str().unwrap();
    // `-o s.xyz` and `-o t.obj` used to write binary PLY bytes under those names.
    for (file, format, opening) in [
        ("s.xyz", CloudFormat::Xyz, None),
        ("s.csv", CloudFormat::Xyz, None),
        ("s.txt", CloudFormat::Xyz, None),
        ("t.obj", CloudFormat::Obj, Some(&b"v "[..])),
        ("s.pcd", CloudFormat::Pcd, Some(b"# .PCD")),
        ("s.ply", CloudFormat::Ply, Some(b"ply\n")),
    ] {
        let out = d.join(file);
        let o = run(&["sample", m, "-o", out.to_str().unwrap(), "--points", "300"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let bytes = std::fs::read(&out).unwrap();
        match opening {
            Some(start) => assert!(bytes.starts_with(start), "{file}"),
            None => assert!(
                bytes
                    .iter()
                    .all(|b| b.is_ascii_graphic() || b" \n".contains(b)),
                "{file} is not text"
            ),
        }
        let back = read_cloud(&out).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((back.format, back.cloud.len()), (format, 300), "{file}");
    }
    // The same seed gives the same points in every format.
    let ply = read_cloud(&d.join("s.ply")).unwrap().cloud;
    for file in ["s.xyz", "s.csv", "t.obj", "s.pcd"] {
        assert_eq!(read_cloud(&d.join(file)).unwrap().cloud, ply, "{file}");
    }
    // An unknown extension is refused before anything is done: the missing model is not
    // even looked at.
    for file in ["s.stl", "s.las", "s"] {
        let out = d.join(file);
        let e = refused(
            &["sample", "no-such-model.json", "-o", out.to_str().unwrap()],
            &out,
        );
        assert!(
            e.contains("unknown file extension") && e.contains("ply, pcd, xyz, csv, txt, obj"),
            "{e}"
        );
    }
}

#[test]
fn sample_points_must_be_at_least_one() {
    let d = gallery_in("garbage_sample_points");
    let model = d.join("sphere.json");
    let out = d.join("s.ply");
    let (m, o) = (model.to_str().unwrap(), out.to_str().unwrap());
    // `--points 0` used to write an empty cloud with exit 0.
    for n in ["0", "100000001"] {
        let e = refused(&["sample", m, "-o", o, "--points", n], &out);
        assert!(e.contains("--points") && e.contains("1..=100000000"), "{e}");
    }
    let ok = run(&["sample", m, "-o", o, "--points", "1"]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert_eq!(blendfit::io::read_cloud(&out).unwrap().cloud.len(), 1);
}

#[test]
fn sample_noise_beyond_the_model_size_is_refused() {
    let d = gallery_in("garbage_sample_noise");
    let model = d.join("sphere.json");
    let out = d.join("s.ply");
    let (m, o) = (model.to_str().unwrap(), out.to_str().unwrap());
    // `--noise 1e308` used to write 1576 of 2000 points with exit 0 (the rest were infinite).
    for view in [None, Some("1,0,0")] {
        let mut args = vec!["sample", m, "-o", o, "--noise", "1e308"];
        args.extend(view.map(|v| ["--view", v]).into_iter().flatten());
        let e = refused(&args, &out);
        assert!(
            e.contains("sphere.json")
                && e.contains("noise sigma 1e308 exceeds the model's size, about 3.46"),
            "{e}"
        );
    }
    for bad in ["nan", "inf", "-0.1"] {
        let e = refused(&["sample", m, "-o", o, &format!("--noise={bad}")], &out);
        assert!(e.contains("must be finite and >= 0"), "{bad}: {e}");
    }
    // Noise up to the size is drawn, every point of it.
    let ok = run(&["sample", m, "-o", o, "--noise", "3.4"]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert_eq!(blendfit::io::read_cloud(&out).unwrap().cloud.len(), 2000);
}

#[test]
fn a_model_whose_mesh_rounds_away_is_refused_by_mesh_sample_and_render() {
    let d = gallery_in("garbage_far_model");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("sphere.json")).unwrap()).unwrap();
    v["model"]["pose"]["center"] = serde_json::json!([1e308, 1e308, 1e308]);
    let model = d.join("far.json");
    std::fs::write(&model, v.to_string()).unwrap();
    let m = model.to_str().unwrap();
    // `mesh` used to write a mesh of copies of one point with exit 0.
    for (cmd, file) in [
        ("mesh", "far.obj"),
        ("sample", "far.ply"),
        ("render", "far.png"),
    ] {
        let out = d.join(file);
        let e = refused(&[cmd, m, "-o", out.to_str().unwrap()], &out);
        assert!(
            e.contains("far.json: the model's mesh cannot stand for its surface in f64")
                && e.contains("rounding has collapsed its shape"),
            "{cmd}: {e}"
        );
    }
}
