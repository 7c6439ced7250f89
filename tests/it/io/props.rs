//! Property tests: readers never panic on mutated inputs, and text/binary round trips are exact.
//! (The fuzzers in `fuzz/` go much further; these keep a cheap guard in every CI run.)

use super::{ok, scratch, xyz};
use blendfit::cloud::PointCloud;
use blendfit::io::{parse_cloud, read_cloud, write_cloud_ply, CloudFormat};
use nalgebra::Vector3;
use proptest::prelude::*;

const FORMATS: [(&str, CloudFormat); 5] = [
    ("ply", CloudFormat::Ply),
    ("pcd", CloudFormat::Pcd),
    ("xyz", CloudFormat::Xyz),
    ("obj", CloudFormat::Obj),
    ("stl", CloudFormat::Stl),
];

/// Every seed of the fuzz corpus, with its format.
fn seeds() -> Vec<(Vec<u8>, CloudFormat)> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/seeds");
    let mut out = Vec::new();
    for (dir, format) in FORMATS {
        for e in std::fs::read_dir(root.join(dir)).unwrap() {
            out.push((std::fs::read(e.unwrap().path()).unwrap(), format));
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn mutated_seeds_never_panic(
        pick in 0usize..64,
        edits in prop::collection::vec((0usize..4096, any::<u8>()), 0..8),
        cut in 0usize..4096,
    ) {
        let all = seeds();
        let (mut bytes, format) = all[pick % all.len()].clone();
        for (at, b) in edits {
            if !bytes.is_empty() {
                let n = bytes.len();
                bytes[at % n] = b;
            }
        }
        bytes.truncate(cut.max(1));
        let _ = parse_cloud(&bytes, format, "mutant").map_err(|e| e.to_string());
    }

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..600), f in 0usize..5) {
        let _ = parse_cloud(&bytes, FORMATS[f].1, "random").map_err(|e| e.to_string());
    }

    #[test]
    fn xyz_text_round_trip_is_exact(pts in prop::collection::vec(prop::array::uniform3(-1e12f64..1e12), 0..40)) {
        let text: String = pts.iter().map(|p| format!("{} {},{};0\n", p[0], p[1], p[2])).collect();
        let l = ok(format!("x y z w\n{text}").as_bytes(), CloudFormat::Xyz);
        prop_assert_eq!(xyz(&l), pts);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn cloud_ply_file_round_trip_is_exact(pts in prop::collection::vec(prop::array::uniform3(any::<f64>()), 0..50)) {
        let dir = scratch("prop_cloud_ply");
        let points: Vec<Vector3<f64>> = pts.iter().map(|p| Vector3::from(*p)).collect();
        let (cloud, _) = PointCloud::from_points_dropping_nonfinite(points);
        let path = dir.join("c.ply");
        write_cloud_ply(&path, &cloud, true).unwrap();
        prop_assert_eq!(read_cloud(&path).unwrap().cloud, cloud);
    }
}
