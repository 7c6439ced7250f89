//! LAS/LAZ input: files written with the `las` crate's writer, read back through blendfit's
//! reader; truncated and garbage files end in clear errors.

use super::{err, ok, scratch, xyz};
use blendfit::io::{read_cloud, CloudFormat, IoError};
use std::io::Cursor;

/// The points the tests write: on a 1/1000 grid, so the LAS scale 0.001 holds them exactly.
fn points() -> Vec<[f64; 3]> {
    (0..300)
        .map(|i| {
            let t = i as f64;
            [
                (t * 7.0 % 1000.0) / 1000.0 - 0.5,
                (t * 13.0 % 1000.0) / 1000.0,
                -(t * 3.0) / 1000.0 + 12.345,
            ]
        })
        .collect()
}

/// A LAS 1.4 file of [`points`] in point format 6 (LAS 1.4 records; with `compressed`,
/// LAZ), with a WKT CRS when given.
fn las_bytes(compressed: bool, wkt: Option<&str>) -> Vec<u8> {
    let mut builder = las::Builder::from((1, 4));
    builder.point_format = las::point::Format::new(6).unwrap();
    builder.point_format.is_compressed = compressed;
    let mut header = builder.into_header().unwrap();
    if let Some(w) = wkt {
        header.set_wkt_crs(w.as_bytes().to_vec()).unwrap();
    }
    let mut w = las::Writer::new(Cursor::new(Vec::new()), header).unwrap();
    for [x, y, z] in points() {
        w.write_point(las::Point {
            x,
            y,
            z,
            gps_time: Some(0.0),
            ..Default::default()
        })
        .unwrap();
    }
    w.into_inner().unwrap().into_inner()
}

/// Each read coordinate is the written one to the LAS scale (0.001), within rounding.
fn assert_points(read: &[[f64; 3]]) {
    let want = points();
    assert_eq!(read.len(), want.len());
    for (r, w) in read.iter().zip(&want) {
        for k in 0..3 {
            assert!((r[k] - w[k]).abs() < 1e-9, "{r:?} vs {w:?}");
        }
    }
}

const UTM: &str = r#"PROJCS["WGS 84 / UTM zone 10N",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],UNIT["metre",1]]"#;

#[test]
fn las_written_by_the_las_crate_reads_back() {
    let l = ok(&las_bytes(false, None), CloudFormat::Las);
    assert_points(&xyz(&l));
    assert_eq!(l.format, CloudFormat::Las);
    assert_eq!(l.units, None, "no CRS: unit unknown");
}

#[test]
fn laz_reads_back_the_same_points() {
    let bytes = las_bytes(true, None);
    assert!(bytes.len() < las_bytes(false, None).len(), "compressed");
    assert_points(&xyz(&ok(&bytes, CloudFormat::Las)));
}

#[test]
fn a_projected_crs_in_metres_gives_metres() {
    let l = ok(&las_bytes(false, Some(UTM)), CloudFormat::Las);
    assert_eq!(l.units.as_deref(), Some("m"));
    let geographic = r#"GEOGCS["WGS 84",UNIT["degree",0.0174532925199433]]"#;
    let l = ok(&las_bytes(false, Some(geographic)), CloudFormat::Las);
    assert_eq!(l.units, None, "degrees are no length unit");
}

#[test]
fn las_and_laz_files_are_read_by_extension_and_sniffed() {
    let d = scratch("las_files");
    for (ext, compressed) in [("las", false), ("LAZ", true)] {
        let p = d.join(format!("scan.{ext}"));
        let bytes = las_bytes(compressed, None);
        std::fs::write(&p, &bytes).unwrap();
        assert_points(&xyz(&read_cloud(&p).unwrap()));
        assert_eq!(CloudFormat::sniff(&bytes), Some(CloudFormat::Las));
    }
}

#[test]
fn truncated_las_and_laz_give_errors_at_every_length() {
    for compressed in [false, true] {
        let bytes = las_bytes(compressed, Some(UTM));
        // Every cut of the header, then cuts through the points.
        let cuts = (0..400).chain((400..bytes.len()).step_by(97));
        for n in cuts {
            let e = err(&bytes[..n], CloudFormat::Las);
            let m = e.to_string();
            assert!(m.starts_with("test: "), "{n}: {m}");
            assert!(
                matches!(
                    e,
                    IoError::Empty { .. } | IoError::BadHeader { .. } | IoError::Truncated { .. }
                ),
                "{n}: {e:?}"
            );
        }
    }
}

#[test]
fn garbage_after_the_signature_is_a_bad_header() {
    let mut bytes = b"LASF".to_vec();
    bytes.extend((0..2000u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8));
    let e = err(&bytes, CloudFormat::Las);
    assert!(matches!(e, IoError::BadHeader { .. }), "{e:?}");
    let e = err(b"PLY not las at all", CloudFormat::Las);
    assert!(e.to_string().contains("must start with 'LASF'"), "{e}");
}

#[test]
fn a_header_claiming_more_points_than_the_file_holds_is_truncated() {
    let mut bytes = las_bytes(false, None);
    // LAS 1.4: the 64-bit point count at byte 247.
    bytes[247..255].copy_from_slice(&4_000_000_000u64.to_le_bytes());
    // The legacy 32-bit count at byte 107 must agree or be 0.
    bytes[107..111].copy_from_slice(&0u32.to_le_bytes());
    let e = err(&bytes, CloudFormat::Las);
    assert!(
        matches!(e, IoError::Truncated { .. } | IoError::BadHeader { .. }),
        "{e:?}"
    );
}

#[test]
fn fuzz_finds_end_in_errors_without_huge_allocations() {
    // LAZ chunk tables claiming billions of chunks (the `laz` crate allocated 27–69 GB for
    // them and aborted), and headers claiming more records of up to 30 kB than the file holds
    // (decoded in 4 GB blocks, seconds each): each is now an error read from the header.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/it/io/fuzz_finds");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if !p.file_name().unwrap().to_string_lossy().starts_with("las-") {
            continue;
        }
        n += 1;
        let start = std::time::Instant::now();
        let e = read_cloud(&p).unwrap_err();
        assert!(
            matches!(e, IoError::BadHeader { .. } | IoError::Truncated { .. }),
            "{}: {e:?}",
            p.display()
        );
        assert!(start.elapsed().as_secs_f64() < 0.5, "{}: {e}", p.display());
    }
    assert_eq!(n, 9, "the LAS fuzz finds are all here");
}
