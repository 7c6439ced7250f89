//! PCD, XYZ/CSV, OBJ and STL readers, and the path-level errors of `read_cloud`.

use super::{err, ok, scratch, xyz};
use blendfit::io::{read_cloud, CloudFormat, IoError, Location};

const PCD: CloudFormat = CloudFormat::Pcd;

fn pcd_header(
    fields: &str,
    size: &str,
    ty: &str,
    count: &str,
    points: usize,
    data: &str,
) -> Vec<u8> {
    format!(
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS {fields}\nSIZE {size}\n\
         TYPE {ty}\nCOUNT {count}\nWIDTH {points}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n\
         POINTS {points}\nDATA {data}\n"
    )
    .into_bytes()
}

/// Encodes `raw` as LZF using literal runs only (a valid, if useless, compression).
fn lzf_literal(raw: &[u8]) -> Vec<u8> {
    raw.chunks(32)
        .flat_map(|c| std::iter::once(c.len() as u8 - 1).chain(c.iter().copied()))
        .collect()
}

#[test]
fn pcd_ascii_with_fields_around_xyz_and_nan() {
    let mut b = pcd_header(
        "rgb x normal y z",
        "4 4 4 8 4",
        "U F F F F",
        "1 1 3 1 1",
        3,
        "ascii",
    );
    b.extend_from_slice(b"7 1 0 0 1 2 3\n8 4 0 0 1 5 6 # comment\n\n9 nan 0 0 1 nan nan\n");
    let l = ok(&b, PCD);
    assert_eq!(xyz(&l), vec![[1., 2., 3.], [4., 5., 6.]]);
    assert_eq!(l.dropped_nonfinite, 1);
}

#[test]
fn pcd_binary_mixed_types() {
    let mut b = pcd_header(
        "intensity x y z label",
        "2 4 8 2 4",
        "U F F I U",
        "1 1 1 1 1",
        2,
        "binary",
    );
    for (x, y, z) in [(1.5f32, 2.0f64, -3i16), (4.0, 5.0, 6)] {
        b.extend_from_slice(&9u16.to_le_bytes());
        b.extend_from_slice(&x.to_le_bytes());
        b.extend_from_slice(&y.to_le_bytes());
        b.extend_from_slice(&z.to_le_bytes());
        b.extend_from_slice(&1u32.to_le_bytes());
    }
    assert_eq!(xyz(&ok(&b, PCD)), vec![[1.5, 2., -3.], [4., 5., 6.]]);
}

fn compressed_xyz_rgb() -> (Vec<u8>, Vec<u8>) {
    // Field-major layout: all x, then all y, all z, all rgb.
    let mut raw = Vec::new();
    for v in [[1.0f32, 4.0], [2.0, 5.0], [3.0, 6.0]] {
        v.iter()
            .for_each(|c| raw.extend_from_slice(&c.to_le_bytes()));
    }
    raw.extend_from_slice(&[0u8; 8]);
    let b = pcd_header(
        "x y z rgb",
        "4 4 4 4",
        "F F F U",
        "1 1 1 1",
        2,
        "binary_compressed",
    );
    (b, raw)
}

#[test]
fn pcd_binary_compressed_literal_and_back_reference() {
    let (mut b, raw) = compressed_xyz_rgb();
    let mut packed = lzf_literal(&raw[..24]);
    packed.extend_from_slice(&[0, 0, (5 << 5), 0]); // one zero byte, then 7 more copied back
    b.extend_from_slice(&(packed.len() as u32).to_le_bytes());
    b.extend_from_slice(&(raw.len() as u32).to_le_bytes());
    b.extend_from_slice(&packed);
    assert_eq!(xyz(&ok(&b, PCD)), vec![[1., 2., 3.], [4., 5., 6.]]);
}

#[test]
fn pcd_compressed_errors() {
    let (head, raw) = compressed_xyz_rgb();
    let packed = lzf_literal(&raw);
    let build = |p: &[u8], plen: u32, ulen: u32| {
        let mut b = head.clone();
        b.extend_from_slice(&plen.to_le_bytes());
        b.extend_from_slice(&ulen.to_le_bytes());
        b.extend_from_slice(p);
        b
    };
    let n = packed.len() as u32;
    let wrong_size = build(&packed, n, 31);
    assert!(matches!(
        err(&wrong_size, PCD),
        IoError::CountMismatch {
            expected: 32,
            found: 31,
            ..
        }
    ));
    let short = build(&packed[..10], n, 32);
    assert!(matches!(err(&short, PCD), IoError::Truncated { .. }));
    let bad_ref = build(&[0, 1, 0x3f, 0xff], 4, 32);
    assert!(matches!(
        err(&bad_ref, PCD),
        IoError::BadValue {
            at: Location::Byte(_),
            ..
        }
    ));
    let mut no_sizes = head.clone();
    no_sizes.extend_from_slice(&[1, 2, 3]);
    assert!(matches!(err(&no_sizes, PCD), IoError::Truncated { .. }));
}

#[test]
fn pcd_bad_inputs() {
    let mut t = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 3, "binary");
    t.extend_from_slice(&[0u8; 24]);
    assert!(matches!(
        err(&t, PCD),
        IoError::Truncated {
            at: Location::Byte(_),
            ..
        }
    ));
    let mut absurd = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 4_000_000_000, "binary");
    absurd.extend_from_slice(&[0u8; 40]);
    assert!(matches!(err(&absurd, PCD), IoError::Truncated { .. }));
    let mut a = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 3, "ascii");
    a.extend_from_slice(b"1 2 3\n");
    assert!(matches!(
        err(&a, PCD),
        IoError::Truncated {
            at: Location::Line(13),
            ..
        }
    ));
    let mut wrong = pcd_header("x y z", "4 4 4", "F F F", "1 1 1", 1, "ascii");
    wrong.extend_from_slice(b"1 2\n");
    assert!(matches!(
        err(&wrong, PCD),
        IoError::CountMismatch {
            expected: 3,
            found: 2,
            ..
        }
    ));
    let f16 = pcd_header("x y z", "2 2 2", "F F F", "1 1 1", 0, "ascii");
    assert!(matches!(err(&f16, PCD), IoError::Unsupported { .. }));
    let no_z = pcd_header("x y", "4 4", "F F", "1 1", 0, "ascii");
    assert!(matches!(err(&no_z, PCD), IoError::BadHeader { .. }));
    let sizes = pcd_header("x y z", "4 4", "F F F", "1 1 1", 0, "ascii");
    assert!(matches!(err(&sizes, PCD), IoError::CountMismatch { .. }));
    let points = b"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n";
    assert!(matches!(
        err(points, PCD),
        IoError::CountMismatch {
            expected: 4,
            found: 3,
            ..
        }
    ));
    let keyword = b"FIELDS x y z\nBANANA 1\nDATA ascii\n";
    assert!(matches!(
        err(keyword, PCD),
        IoError::BadHeader {
            at: Location::Line(2),
            ..
        }
    ));
    let no_data = b"FIELDS x y z\nSIZE 4 4 4\n";
    assert!(matches!(err(no_data, PCD), IoError::Truncated { .. }));
    let binary = b"\x00\xff\xfe garbage";
    assert!(matches!(
        err(binary, PCD),
        IoError::BadHeader {
            at: Location::Line(1),
            ..
        }
    ));
}

#[test]
fn xyz_whitespace_comments_and_extra_columns() {
    let b = b"# scanner output\n\n1 2 3 0.5\n4\t5  6 # trailing comment\r\n7 8 9\n";
    assert_eq!(
        xyz(&ok(b, CloudFormat::Xyz)),
        vec![[1., 2., 3.], [4., 5., 6.], [7., 8., 9.]]
    );
}

#[test]
fn csv_with_header_id_column_and_semicolons() {
    let b = b"name,x,y,z,label\nsensor 2024\np1,1,2,3,a\np2;4;5;6;b\np3, 7e0 ,8,9,\n";
    assert_eq!(
        xyz(&ok(b, CloudFormat::Xyz)),
        vec![[1., 2., 3.], [4., 5., 6.], [7., 8., 9.]]
    );
    let quoted = b"\"x\",\"y\",\"z\"\n\"1.5\",\"2\",\"3\"\n";
    assert_eq!(xyz(&ok(quoted, CloudFormat::Xyz)), vec![[1.5, 2., 3.]]);
    let only_header = b"x,y,z\n";
    assert!(ok(only_header, CloudFormat::Xyz).cloud.is_empty());
}

/// Decimal commas (`0,39 -0,56 -0,73`, or `;`-separated) would be read as separators and the
/// cloud silently misread: refused at the line and value; commas that separate values (with or
/// without spaces) still read as CSV.
#[test]
fn xyz_decimal_commas_are_refused() {
    for (b, line, column, token) in [
        (&b"0,39 -0,56 -0,73\n"[..], 1, 1, "0,39"),
        (&b"x y z\n1 2 3\n-1 2,5 3\n"[..], 3, 2, "2,5"),
        (&b"1,5;2,5;3,5\n"[..], 1, 1, "1,5"),
    ] {
        match err(b, CloudFormat::Xyz) {
            IoError::BadValue {
                at: Location::LineColumn { line: l, column: c },
                token: t,
                why,
                ..
            } => {
                assert_eq!((l, c, t.as_str()), (line, column, token), "{why}");
                assert!(why.contains("decimal comma"), "{why}");
            }
            e => panic!("{e}"),
        }
    }
    for b in [&b"1,2,3\n"[..], b"1, 2, 3\n", b"1 ,2 ,3\n"] {
        assert_eq!(xyz(&ok(b, CloudFormat::Xyz)), vec![[1., 2., 3.]]);
    }
    assert_eq!(
        xyz(&ok(b"1.5 2.5,3.5\n", CloudFormat::Xyz)),
        vec![[1.5, 2.5, 3.5]]
    );
}

#[test]
fn xyz_bad_value_short_line_and_non_utf8() {
    let bad = b"x y z\n1 2 3\n4 five 6\n";
    assert!(matches!(
        err(bad, CloudFormat::Xyz),
        IoError::BadValue {
            at: Location::LineColumn { line: 3, column: 2 },
            ..
        }
    ));
    let short = b"1 2 3\n4 5\n";
    assert!(matches!(
        err(short, CloudFormat::Xyz),
        IoError::CountMismatch {
            at: Location::Line(2),
            ..
        }
    ));
    let latin1 = b"1 2 3\n4 5 6 caf\xe9\n";
    assert!(matches!(
        err(latin1, CloudFormat::Xyz),
        IoError::BadValue {
            at: Location::Line(2),
            ..
        }
    ));
}

#[test]
fn obj_v_lines_only() {
    let b =
        b"# cube\nmtllib a.mtl\no thing\nv 1 2 3\nv 4 5 6 1.0\nv 7 8 9 0.1 0.2 0.3\nvt 0.5 0.5\n\
              vn 0 0 1\nf 1/1/1 2/1/1 3/1/1\nvp 0.1\nv nan 0 0\n";
    let l = ok(b, CloudFormat::Obj);
    assert_eq!(xyz(&l), vec![[1., 2., 3.], [4., 5., 6.], [7., 8., 9.]]);
    assert_eq!(l.dropped_nonfinite, 1);
}

#[test]
fn obj_errors() {
    assert!(matches!(
        err(b"v 1 2\n", CloudFormat::Obj),
        IoError::CountMismatch {
            expected: 3,
            found: 2,
            ..
        }
    ));
    assert!(matches!(
        err(b"v 1 2 3\nv 1 x 3\n", CloudFormat::Obj),
        IoError::BadValue {
            at: Location::LineColumn { line: 2, column: 3 },
            ..
        }
    ));
    assert!(matches!(
        err(b"g \xff\n", CloudFormat::Obj),
        IoError::BadValue { .. }
    ));
}

const ASCII_STL: &[u8] = b"solid two\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      \
    vertex 1 0 0\n      vertex 0 1 0\n    endloop\n  endfacet\n  FACET NORMAL 0 0 1\n    OUTER LOOP\n      \
    vertex 1 0 0\n      vertex 1 1 0\n      vertex -0 1 0\n    endloop\n  endfacet\nendsolid two\n";

#[test]
fn stl_ascii_vertices_deduplicated() {
    let l = ok(ASCII_STL, CloudFormat::Stl);
    assert_eq!(
        xyz(&l),
        vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [1., 1., 0.]]
    );
}

fn binary_stl(header: &[u8], tris: &[[f32; 9]]) -> Vec<u8> {
    let mut b = header.to_vec();
    b.resize(80, b' ');
    b.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in tris {
        [0f32, 0., 1.]
            .iter()
            .chain(t)
            .for_each(|c| b.extend_from_slice(&c.to_le_bytes()));
        b.extend_from_slice(&[0, 0]);
    }
    b
}

#[test]
fn stl_binary_even_when_header_says_solid() {
    let tris = [
        [0., 0., 0., 1., 0., 0., 0., 1., 0.],
        [1., 0., 0., 1., 1., 0., 0., 1., 0.],
    ];
    for head in [&b"binary"[..], b"solid this is binary"] {
        let l = ok(&binary_stl(head, &tris), CloudFormat::Stl);
        assert_eq!(
            xyz(&l),
            vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [1., 1., 0.]]
        );
    }
}

#[test]
fn stl_errors() {
    let tris = [[0f32; 9]; 2];
    let full = binary_stl(b"bin", &tris);
    assert!(matches!(
        err(&full[..full.len() - 1], CloudFormat::Stl),
        IoError::Truncated { .. }
    ));
    let mut extra = full.clone();
    extra.extend_from_slice(&[0u8; 60]);
    assert!(matches!(
        err(&extra, CloudFormat::Stl),
        IoError::CountMismatch { .. }
    ));
    let mut absurd = full[..84].to_vec();
    absurd[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(
        err(&absurd, CloudFormat::Stl),
        IoError::Truncated { .. }
    ));
    assert!(matches!(
        err(b"tiny", CloudFormat::Stl),
        IoError::Truncated { .. }
    ));
    let cut = &ASCII_STL[..ASCII_STL.len() - b"endsolid two\n".len()];
    assert!(matches!(
        err(cut, CloudFormat::Stl),
        IoError::Truncated { .. }
    ));
    let four = b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0 0 0\nvertex 0 0 0\nvertex 0 0 0\nendloop\nendfacet\nendsolid\n";
    assert!(matches!(
        err(four, CloudFormat::Stl),
        IoError::CountMismatch {
            at: Location::Line(8),
            ..
        }
    ));
    let junk = b"solid a\nfacet normal 0 0 1\nbanana\n";
    assert!(matches!(
        err(junk, CloudFormat::Stl),
        IoError::BadValue {
            at: Location::LineColumn { line: 3, column: 1 },
            ..
        }
    ));
}

#[test]
fn read_cloud_path_errors_and_extension_choice() {
    let dir = scratch("read_cloud_paths");
    assert!(matches!(
        read_cloud(&dir.join("missing.ply")),
        Err(IoError::NotFound { .. })
    ));
    assert!(matches!(read_cloud(&dir), Err(IoError::IsDirectory { .. })));
    let odd = dir.join("points.e57");
    std::fs::write(&odd, b"1 2 3\n").unwrap();
    let e = read_cloud(&odd).unwrap_err();
    assert!(
        matches!(e, IoError::UnknownFormat { ref ext, .. } if ext == "e57"),
        "{e:?}"
    );
    let upper = dir.join("POINTS.XYZ");
    std::fs::write(&upper, b"1 2 3\n").unwrap();
    let l = read_cloud(&upper).unwrap();
    assert_eq!((l.cloud.len(), l.format), (1, CloudFormat::Xyz));
    let empty = dir.join("empty.ply");
    std::fs::write(&empty, b"").unwrap();
    assert!(matches!(read_cloud(&empty), Err(IoError::Empty { .. })));
    let e = read_cloud(&dir.join("none")).unwrap_err();
    assert!(e.to_string().contains("no such file"));
    // A path through a regular file fails with ENOTDIR: the OS error is kept.
    let e = read_cloud(&upper.join("inner.xyz")).unwrap_err();
    assert!(matches!(e, IoError::Unreadable { .. }), "{e:?}");
    assert!(std::error::Error::source(&e).is_some());
}

#[cfg(unix)]
#[test]
fn read_cloud_refuses_non_regular_files() {
    let e = read_cloud(std::path::Path::new("/dev/zero.xyz"));
    assert!(matches!(e, Err(IoError::NotFound { .. })));
    assert!(matches!(
        read_cloud(std::path::Path::new("/dev/null")),
        Err(IoError::Unsupported { .. })
    ));
}
