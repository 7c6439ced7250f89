//! File-format layer: readers on hand-made bytes, every bad input's error variant, writers'
//! round trips and output safety, the real data set, and fuzz finds kept as regressions.

mod formats;
mod garbage;
mod las;
mod model_file;
mod ply;
mod props;
mod real;
mod stdio;
mod write;

use blendfit::io::{parse_cloud, CloudFormat, IoError, LoadedCloud};

/// Parses `bytes` as `format`, panicking with the error's message on failure.
pub(crate) fn ok(bytes: &[u8], format: CloudFormat) -> LoadedCloud {
    match parse_cloud(bytes, format, "test") {
        Ok(l) => l,
        Err(e) => panic!("unexpected error: {e}"),
    }
}

/// Parses `bytes` as `format`, panicking if it succeeds.
pub(crate) fn err(bytes: &[u8], format: CloudFormat) -> IoError {
    match parse_cloud(bytes, format, "test") {
        Ok(l) => panic!("expected an error, got {} points", l.cloud.len()),
        Err(e) => e,
    }
}

/// The points as plain arrays, for comparisons.
pub(crate) fn xyz(l: &LoadedCloud) -> Vec<[f64; 3]> {
    l.cloud.points().iter().map(|p| [p.x, p.y, p.z]).collect()
}

/// A fresh, empty scratch directory for one test.
pub(crate) fn scratch(test: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("io")
        .join(test);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn empty_input_is_empty_error_for_every_format() {
    for f in [
        CloudFormat::Ply,
        CloudFormat::Pcd,
        CloudFormat::Xyz,
        CloudFormat::Obj,
        CloudFormat::Stl,
        CloudFormat::Las,
    ] {
        assert!(matches!(err(b"", f), IoError::Empty { .. }), "{f:?}");
    }
}

#[test]
fn fuzz_seeds_parse() {
    let seeds = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds");
    for (dir, format) in [
        ("ply", CloudFormat::Ply),
        ("pcd", CloudFormat::Pcd),
        ("xyz", CloudFormat::Xyz),
        ("obj", CloudFormat::Obj),
        ("stl", CloudFormat::Stl),
    ] {
        for entry in std::fs::read_dir(seeds.join(dir)).unwrap() {
            let path = entry.unwrap().path();
            let bytes = std::fs::read(&path).unwrap();
            let res = parse_cloud(&bytes, format, &path.display().to_string());
            // The hand-made seeds (`ascii.ply`, …) are valid files; the entries named by their
            // SHA-1 were grown by the fuzzer and need not be: Ok or a typed error.
            if path.extension().is_some() {
                let l = res.unwrap_or_else(|e| panic!("{e}"));
                assert!(!l.cloud.is_empty(), "{}", path.display());
            }
        }
    }
}
