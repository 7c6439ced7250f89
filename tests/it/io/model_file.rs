//! The model-file parser on hostile but schema-valid JSON: every absurd count or value is a typed
//! error naming the field (memory bounded by the file's own size, no panic), and every accepted
//! file writes back to text that parses to an equal value. Fuzz finds of the `model_file` target
//! are kept here too.

use blendfit::blend::BlendError;
use blendfit::gallery::by_name;
use blendfit::io::model_file::{MeshResolution, ModelFile, ModelFileError};
use blendfit::mesh::GridError;
use blendfit::model::ModelError;
use serde_json::{json, Value};
use std::f64::consts::FRAC_PI_2;

/// The gallery model `name` as a JSON value, ready to be edited.
fn file(name: &str) -> Value {
    let m = by_name(name).unwrap();
    serde_json::from_str(&ModelFile::new(m, MeshResolution::default()).to_json()).unwrap()
}

fn parse(v: &Value) -> Result<ModelFile, ModelFileError> {
    ModelFile::parse(&v.to_string(), "m.json")
}

/// `edit` applied to gallery model `name`, parsed: must fail.
fn err(name: &str, edit: impl FnOnce(&mut Value)) -> ModelFileError {
    let mut v = file(name);
    edit(&mut v);
    match parse(&v) {
        Ok(_) => panic!("accepted: {v}"),
        Err(e) => e,
    }
}

/// `edit` applied to gallery model `name`, parsed: must succeed and round-trip.
fn ok(name: &str, edit: impl FnOnce(&mut Value)) -> ModelFile {
    let mut v = file(name);
    edit(&mut v);
    let f = parse(&v).unwrap_or_else(|e| panic!("{e}"));
    assert_round_trip(&f);
    f
}

fn assert_round_trip(f: &ModelFile) {
    let text = f.to_json();
    let again = ModelFile::parse(&text, "again.json").unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(&again, f, "to_json then parse gives the same model");
}

/// The message of a `Syntax` error (serde's), panicking on any other variant.
fn syntax(e: ModelFileError) -> String {
    match e {
        ModelFileError::Syntax { message, .. } => message,
        e => panic!("expected a syntax error, got {e}"),
    }
}

/// The blending function's error of an `Invalid` error, panicking on any other.
fn blend(e: ModelFileError) -> BlendError {
    match e {
        ModelFileError::Invalid {
            source: ModelError::Blend(b),
            ..
        } => b,
        e => panic!("expected a blend error, got {e}"),
    }
}

#[test]
fn fuzz_seeds_parse_and_round_trip() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds/model_file");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let f = ModelFile::read(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_round_trip(&f);
        n += 1;
    }
    assert!(n >= 10, "{n} seeds");
}

#[test]
fn absurd_mesh_resolutions_are_mesh_errors() {
    let max = usize::MAX;
    for (nu, nv) in [(max, 17), (17, max), (4097, 17), (3, 17), (17, 0), (0, 0)] {
        let e = err("sphere", |v| v["mesh"] = json!({ "nu": nu, "nv": nv }));
        assert!(
            matches!(&e, ModelFileError::Mesh { source, .. } if *source == GridError { nu, nv }),
            "{nu}x{nv}: {e}"
        );
    }
    // The largest accepted grid is only a number in the file: nothing is allocated for it.
    let f = ok("sphere", |v| v["mesh"] = json!({ "nu": 4096, "nv": 4096 }));
    assert_eq!(f.grid().unwrap().n_nodes(), 4094 * 4095 + 2);
    // Past u64, or negative: not a usize at all.
    for n in ["18446744073709551616", "-1", "1e3", "17.5"] {
        let text = file("sphere")
            .to_string()
            .replace("\"nu\":17", &format!("\"nu\":{n}"));
        let m = syntax(ModelFile::parse(&text, "m.json").unwrap_err());
        assert!(m.contains("expected usize"), "{n}: {m}");
    }
}

#[test]
fn absurd_displacement_grids_are_rejected_before_any_allocation() {
    let d17 = vec![json!([0.0, 0.0, 0.25]); 17];
    let cases = [
        (
            json!({ "nu": usize::MAX, "nv": 6, "d": d17 }),
            "displacements: resolution 18446744073709551615x6: need NU in 4..=4096 and NV in 4..=4096",
        ),
        (
            json!({ "nu": 5, "nv": 0, "d": d17 }),
            "displacements: resolution 5x0: need NU in 4..=4096 and NV in 4..=4096",
        ),
        (
            json!({ "nu": 4096, "nv": 4096, "d": d17 }),
            "displacements.d: 17 vectors, but a 4096x4096 grid has 16764932 nodes (genus 0) or 16769025 (genus 1)",
        ),
        (
            json!({ "nu": 5, "nv": 6, "d": [] }),
            "displacements.d: 0 vectors, but a 5x6 grid has 17 nodes (genus 0) or 20 (genus 1)",
        ),
        (
            json!({ "nu": 5, "nv": 6, "d": [[]] }),
            "invalid length 0, expected an array of length 3",
        ),
    ];
    for (d, want) in cases {
        let m = syntax(err("sphere", |v| v["model"]["displacements"] = d.clone()));
        assert_eq!(m, want, "{d}");
    }
    // 1e308 is finite: accepted, and written back exactly.
    let mut big = d17.clone();
    big[16] = json!([1e308, -1e308, 5e-324]);
    let f = ok("sphere", |v| {
        v["model"]["displacements"] = json!({ "nu": 5, "nv": 6, "d": big })
    });
    let d = f.model.displacements.unwrap();
    assert_eq!(d.values()[16].x, 1e308);
    // Past f64: serde refuses the number.
    let text = file("sphere").to_string().replace(
        "\"genus\":0",
        "\"genus\":0,\"displacements\":{\"nu\":5,\"nv\":6,\"d\":[[1e309,0,0]]}",
    );
    let m = syntax(ModelFile::parse(&text, "m.json").unwrap_err());
    assert!(m.contains("number out of range"), "{m}");
}

#[test]
fn absurd_blend_functions_are_typed_errors() {
    let alpha = |v: &mut Value| v["model"]["shape"]["alpha"].take();
    let set = |controls: Value, knots: Value| {
        move |v: &mut Value| {
            v["model"]["shape"]["alpha"] = json!({ "controls": controls, "knots": knots })
        }
    };
    // Knot counts: none, one, one past the maximum, and a hundred thousand.
    for l in [0usize, 1, 1001, 100_000] {
        let knots: Vec<f64> = (0..l)
            .map(|j| -FRAC_PI_2 + j as f64 * std::f64::consts::PI / (l.max(2) - 1) as f64)
            .collect();
        let e = blend(err("bullet", set(json!(vec![0.5; l + 1]), json!(knots))));
        assert_eq!(e, BlendError::KnotCount(l), "L = {l}");
    }
    // No control values, for the bullet's 9 knots and for the smallest spline.
    let e = blend(err("bullet", |v| {
        let a = alpha(v);
        set(json!([]), a["knots"].clone())(v)
    }));
    assert_eq!(
        e,
        BlendError::ControlCount {
            got: 0,
            knots: 9,
            expected: 10
        }
    );
    let e = blend(err(
        "bullet",
        set(json!([]), json!([-FRAC_PI_2, FRAC_PI_2])),
    ));
    assert_eq!(
        e,
        BlendError::ControlCount {
            got: 0,
            knots: 2,
            expected: 3
        }
    );
    // The smallest valid spline parses and round-trips.
    ok(
        "bullet",
        set(json!([0.0, 0.5, 1.0]), json!([-FRAC_PI_2, FRAC_PI_2])),
    );
    // Huge finite values in controls and knots.
    let e = blend(err("bullet", |v| {
        v["model"]["shape"]["alpha"]["controls"][4] = json!(1e308)
    }));
    assert_eq!(
        e,
        BlendError::Control {
            index: 4,
            value: 1e308
        }
    );
    let e = blend(err("bullet", |v| {
        v["model"]["shape"]["alpha"]["knots"][4] = json!(1e308)
    }));
    assert_eq!(
        e,
        BlendError::Knot {
            index: 4,
            value: 1e308,
            why: "a movable knot may not coincide with an end knot"
        }
    );
    let e = blend(err("bullet", |v| {
        v["model"]["shape"]["alpha"]["knots"][3] = json!(-1e308)
    }));
    assert_eq!(
        e,
        BlendError::Knot {
            index: 3,
            value: -1e308,
            why: "knots must be in non-decreasing order"
        }
    );
    let e = blend(err("bullet", |v| {
        v["model"]["shape"]["alpha"]["knots"][8] = json!(1e308)
    }));
    assert_eq!(
        e,
        BlendError::Ends {
            first: -FRAC_PI_2,
            last: 1e308
        }
    );
    // A genus-1 blend with one control value too few still checks counts before the ends.
    let e = blend(err("torus", |v| {
        v["model"]["shape"]["alpha"]["controls"] = json!([1.0, 1.0, 1.0])
    }));
    assert_eq!(
        e,
        BlendError::ControlCount {
            got: 3,
            knots: 3,
            expected: 4
        }
    );
}

#[test]
fn huge_finite_pose_and_shape_values() {
    // A far-away centre and a huge primitive are valid models, written back exactly.
    let f = ok("sphere", |v| {
        v["model"]["pose"]["center"] = json!([1e308, -1e308, 0.0]);
        v["model"]["shape"]["s1"]["a1"] = json!(1e308);
    });
    assert_eq!(f.model.pose.center[0], 1e308);
    // |q|² overflows to infinity: not a unit quaternion (and no panic on the way).
    let e = err("sphere", |v| {
        v["model"]["pose"]["rotation"] = json!([1e308, 0.0, 0.0, 0.0])
    });
    match e {
        ModelFileError::Invalid {
            source: ModelError::Param { field, value, .. },
            ..
        } => assert_eq!((field.as_str(), value), ("pose.rotation", f64::INFINITY)),
        e => panic!("{e}"),
    }
    let e = err("sphere", |v| v["model"]["genus"] = json!(256));
    assert!(syntax(e).contains("expected u8"));
}

/// Fuzz finds (`model_file` target, first run, 5 inputs): a number with more digits than its
/// shortest exact form — a centre written `0.00…0400…0012297829382473034404`, a knot
/// `-1.0000001383272778` — was read one ulp off by serde_json's default best-effort float
/// parsing, so the model written back by `to_json` (shortest exact form) read as a different
/// model. Fixed by serde_json's correctly rounded `float_roundtrip` parsing: each file now
/// round-trips, and each value reads as Rust's own (correctly rounded) `str::parse` does.
#[test]
fn fuzz_find_long_decimals_read_correctly_rounded_and_round_trip() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/it/io/fuzz_finds");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path
            .file_name()
            .unwrap()
            .to_str()
            .unwrap()
            .starts_with("model_file-")
        {
            let f = ModelFile::read(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_round_trip(&f);
            n += 1;
        }
    }
    assert_eq!(n, 5);
    let long = "0.0000000000000000000000004000000000000000000000000000000000000000000000000000000000000000000000000000000000012297829382473034404";
    let f = ok("sphere", |v| {
        v["model"]["pose"]["center"][0] = serde_json::from_str(long).unwrap()
    });
    assert_eq!(f.model.pose.center[0], long.parse::<f64>().unwrap());
    let text = file("bullet")
        .to_string()
        .replace("-0.7853981633974483", "-1.0000001383272778");
    let f = ModelFile::parse(&text, "m.json").unwrap();
    assert_round_trip(&f);
    let knots = match &f.model.shape {
        blendfit::blend::Shape::Blend { alpha, .. } => {
            alpha.as_spline().expect("a spline").knots().to_vec()
        }
        _ => unreachable!(),
    };
    assert_eq!(knots[2], "-1.0000001383272778".parse::<f64>().unwrap());
}
