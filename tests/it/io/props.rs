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

/// A small greedy LZF compressor (3-byte hash matches, literal runs of up to 32 bytes,
/// references up to 264 bytes long and 8192 back), so the tests exercise real back
/// references, overlapping ones included, not just literal runs.
fn lzf_compress(input: &[u8]) -> Vec<u8> {
    fn flush(out: &mut Vec<u8>, lit: &mut Vec<u8>) {
        for c in lit.chunks(32) {
            out.push(c.len() as u8 - 1);
            out.extend_from_slice(c);
        }
        lit.clear();
    }
    let (mut out, mut lit) = (Vec::new(), Vec::new());
    let mut table = std::collections::HashMap::new();
    let mut i = 0;
    while i < input.len() {
        if i + 2 < input.len() {
            let key = [input[i], input[i + 1], input[i + 2]];
            if let Some(j) = table.insert(key, i).filter(|&j| i - j <= 8192) {
                let max = (input.len() - i).min(264);
                let len = (0..max)
                    .take_while(|&k| input[j + k] == input[i + k])
                    .count();
                let (l, off) = (len - 2, i - j - 1);
                flush(&mut out, &mut lit);
                if l < 7 {
                    out.push(((l << 5) | (off >> 8)) as u8);
                } else {
                    out.extend_from_slice(&[((7 << 5) | (off >> 8)) as u8, (l - 7) as u8]);
                }
                out.push((off & 0xff) as u8);
                i += len;
                continue;
            }
        }
        lit.push(input[i]);
        i += 1;
    }
    flush(&mut out, &mut lit);
    out
}

/// A binary_compressed PCD of `pts` with fields `x y z label` (f32, f32, f64, u8).
fn compressed_pcd(pts: &[[f32; 3]]) -> (Vec<u8>, usize) {
    let n = pts.len();
    let mut raw = Vec::new();
    pts.iter()
        .for_each(|p| raw.extend_from_slice(&p[0].to_le_bytes()));
    pts.iter()
        .for_each(|p| raw.extend_from_slice(&p[1].to_le_bytes()));
    pts.iter()
        .for_each(|p| raw.extend_from_slice(&(p[2] as f64).to_le_bytes()));
    raw.extend(std::iter::repeat_n(7u8, n));
    let packed = lzf_compress(&raw);
    let mut b = format!(
        "VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 8 1\nTYPE F F F U\nCOUNT 1 1 1 1\n\
         WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA binary_compressed\n"
    )
    .into_bytes();
    b.extend_from_slice(&(packed.len() as u32).to_le_bytes());
    b.extend_from_slice(&(raw.len() as u32).to_le_bytes());
    b.extend_from_slice(&packed);
    (b, raw.len())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn pcd_binary_compressed_round_trip(
        base in prop::collection::vec(prop::array::uniform3(-4i8..4), 1..60),
        repeat in 1usize..40,
    ) {
        // Few distinct values, repeated: plenty of long and overlapping back references.
        let pts: Vec<[f32; 3]> = base
            .iter()
            .cycle()
            .take(base.len() * repeat)
            .map(|p| p.map(|c| c as f32 * 0.25))
            .collect();
        let (bytes, raw_len) = compressed_pcd(&pts);
        let l = ok(&bytes, CloudFormat::Pcd);
        let expect: Vec<[f64; 3]> = pts.iter().map(|p| p.map(|c| c as f64)).collect();
        prop_assert_eq!(xyz(&l), expect);
        prop_assert!(bytes.len() < raw_len + 200 || repeat == 1);
    }
}
