//! The real data set in `../shared/data/real`: every PLY reads, with the manifest's counts.
//!
//! Under `CI=true` a missing folder fails the test; elsewhere it is skipped with a warning.

use blendfit::io::{read_cloud, CloudFormat};
use std::collections::HashMap;
use std::path::Path;

/// Per file: the point count and, when listed, the bounding box (rounded to 1e-5 there).
type Entry = (u64, Option<([f64; 3], [f64; 3])>);

fn corner(v: &serde_json::Value) -> Option<[f64; 3]> {
    let a = v.as_array()?;
    Some([
        a.first()?.as_f64()?,
        a.get(1)?.as_f64()?,
        a.get(2)?.as_f64()?,
    ])
}

fn manifest_counts(dir: &Path) -> HashMap<String, Entry> {
    let Ok(text) = std::fs::read_to_string(dir.join("manifest.json")) else {
        return HashMap::new();
    };
    let doc: serde_json::Value = serde_json::from_str(&text).expect("manifest.json is JSON");
    doc.as_array()
        .into_iter()
        .flatten()
        .filter_map(|e| {
            let bbox = corner(&e["bbox_min"]).zip(corner(&e["bbox_max"]));
            Some((
                e["file"].as_str()?.to_string(),
                (e["points"].as_u64()?, bbox),
            ))
        })
        .collect()
}

#[test]
fn every_real_ply_reads_with_the_manifest_count() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/real");
    if !dir.is_dir() {
        let ci = std::env::var("CI").is_ok_and(|v| v == "true");
        assert!(
            !ci,
            "CI=true but the real data folder {} is missing",
            dir.display()
        );
        eprintln!(
            "WARNING: {} is missing: real-data test SKIPPED",
            dir.display()
        );
        return;
    }
    let counts = manifest_counts(&dir);
    let mut read = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path
            .extension()
            .is_none_or(|e| !e.eq_ignore_ascii_case("ply"))
        {
            continue;
        }
        let l = read_cloud(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(l.format, CloudFormat::Ply);
        assert!(!l.cloud.is_empty(), "{}", path.display());
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        if let Some(&(n, bbox)) = counts.get(&file) {
            assert_eq!(
                (l.cloud.len() + l.dropped_nonfinite) as u64,
                n,
                "{file}: point count differs from manifest.json"
            );
            if let Some((lo, hi)) = bbox {
                let (min, max) = l.cloud.bounds().unwrap();
                for k in 0..3 {
                    assert!((min[k] - lo[k]).abs() <= 1e-5, "{file}: bbox_min[{k}]");
                    assert!((max[k] - hi[k]).abs() <= 1e-5, "{file}: bbox_max[{k}]");
                }
            }
        }
        read += 1;
    }
    assert!(read > 0, "no .ply file in {}", dir.display());
    eprintln!(
        "read {read} real PLY files, {} with manifest counts",
        counts.len()
    );
}
