//! PLY reader: every encoding and scalar type, skipped elements, and every bad input.

use super::{err, ok, xyz};
use blendfit::io::{parse_cloud, CloudFormat, IoError, Location};

const PLY: CloudFormat = CloudFormat::Ply;

fn header(format: &str, body: &str) -> Vec<u8> {
    format!("ply\nformat {format} 1.0\n{body}end_header\n").into_bytes()
}

#[test]
fn ascii_with_extra_properties_reordered_axes_and_faces() {
    let mut b = header(
        "ascii",
        "comment made by hand\nobj_info x\nelement vertex 3\nproperty float z\n\
         property uchar red\nproperty float x\nproperty double y\n\
         element face 2\nproperty list uchar int vertex_indices\n",
    );
    b.extend_from_slice(b"3 255 1 2\n6 0 4 5\n\n9 1 7 8\n3 0 1 2\n4 0 1 2 1\n");
    let l = ok(&b, PLY);
    assert_eq!(xyz(&l), vec![[1., 2., 3.], [4., 5., 6.], [7., 8., 9.]]);
    assert_eq!(l.dropped_nonfinite, 0);
    assert_eq!(l.format, CloudFormat::Ply);
}

#[test]
fn ascii_crlf_and_nonfinite_points_dropped_and_counted() {
    let b = b"ply\r\nformat ascii 1.0\r\nelement vertex 3\r\nproperty float x\r\n\
              property float y\r\nproperty float z\r\nend_header\r\n1 2 3\r\nnan 0 0\r\n0 inf 1\r\n";
    let l = ok(b, PLY);
    assert_eq!(xyz(&l), vec![[1., 2., 3.]]);
    assert_eq!(l.dropped_nonfinite, 2);
}

#[test]
fn binary_little_endian_float_with_normals_and_face_list() {
    let mut b = header(
        "binary_little_endian",
        "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n\
         property float nx\nproperty float ny\nproperty float nz\n\
         element face 1\nproperty list uchar uint vertex_indices\n",
    );
    for v in [
        [1.0f32, 2.0, 3.0, 0.0, 0.0, 1.0],
        [4.0, 5.0, 6.5, 1.0, 0.0, 0.0],
    ] {
        v.iter().for_each(|c| b.extend_from_slice(&c.to_le_bytes()));
    }
    b.push(3);
    [0u32, 1, 1]
        .iter()
        .for_each(|i| b.extend_from_slice(&i.to_le_bytes()));
    let l = ok(&b, PLY);
    assert_eq!(xyz(&l), vec![[1., 2., 3.], [4., 5., 6.5]]);
}

#[test]
fn binary_big_endian_double_with_face_element_first() {
    let mut b = header(
        "binary_big_endian",
        "element face 2\nproperty list ushort int vertex_indices\nproperty uchar flags\n\
         element vertex 2\nproperty double z\nproperty short s\nproperty double x\n\
         property double y\nelement edge 1\nproperty int a\nproperty int b\n",
    );
    for n in [3u16, 4] {
        b.extend_from_slice(&n.to_be_bytes());
        (0..n as i32).for_each(|i| b.extend_from_slice(&i.to_be_bytes()));
        b.push(7);
    }
    for (x, y, z) in [(1.0f64, 2.0f64, 3.0f64), (-4.0, 5.0, 6.25)] {
        b.extend_from_slice(&z.to_be_bytes());
        b.extend_from_slice(&(-3i16).to_be_bytes());
        b.extend_from_slice(&x.to_be_bytes());
        b.extend_from_slice(&y.to_be_bytes());
    }
    b.extend_from_slice(&[0, 0, 0, 1, 0, 0, 0, 2]);
    let l = ok(&b, PLY);
    assert_eq!(xyz(&l), vec![[1., 2., 3.], [-4., 5., 6.25]]);
}

#[test]
fn every_scalar_type_and_alias_for_the_axes() {
    let types = [
        ("char", vec![0xFFu8]),
        ("int8", vec![0xFE]),
        ("uchar", vec![200]),
        ("uint8", vec![201]),
        ("short", (-300i16).to_le_bytes().to_vec()),
        ("int16", (-301i16).to_le_bytes().to_vec()),
        ("ushort", 60000u16.to_le_bytes().to_vec()),
        ("uint16", 60001u16.to_le_bytes().to_vec()),
        ("int", (-70000i32).to_le_bytes().to_vec()),
        ("int32", (-70001i32).to_le_bytes().to_vec()),
        ("uint", 4_000_000_000u32.to_le_bytes().to_vec()),
        ("uint32", 4_000_000_001u32.to_le_bytes().to_vec()),
        ("float", 1.5f32.to_le_bytes().to_vec()),
        ("float32", 2.5f32.to_le_bytes().to_vec()),
        ("double", 3.25f64.to_le_bytes().to_vec()),
        ("float64", 4.25f64.to_le_bytes().to_vec()),
    ];
    let expect = [
        -1.,
        -2.,
        200.,
        201.,
        -300.,
        -301.,
        60000.,
        60001.,
        -70000.,
        -70001.,
        4e9,
        4000000001.,
        1.5,
        2.5,
        3.25,
        4.25,
    ];
    for (k, (ty, bytes)) in types.iter().enumerate() {
        let props = format!(
            "element vertex 1\nproperty {ty} x\nproperty {ty} y\nproperty {ty} z\nproperty {ty} w\n"
        );
        let mut b = header("binary_little_endian", &props);
        (0..4).for_each(|_| b.extend_from_slice(bytes));
        assert_eq!(xyz(&ok(&b, PLY)), vec![[expect[k]; 3]], "{ty}");
        let mut a = header("ascii", &props);
        a.extend_from_slice(format!("{0} {0} {0} {0}\n", expect[k]).as_bytes());
        assert_eq!(xyz(&ok(&a, PLY)), vec![[expect[k]; 3]], "ascii {ty}");
    }
}

#[test]
fn zero_vertices_is_an_empty_cloud() {
    let b = header(
        "binary_little_endian",
        "element vertex 0\nproperty float x\nproperty float y\nproperty float z\n",
    );
    assert!(ok(&b, PLY).cloud.is_empty());
}

/// A header may list many extra properties (here 20 000, each read once: a header of 250 000
/// took 52 s when every new name was compared with all before it); a repeated name is still
/// refused at its line, however far from the first.
#[test]
fn many_properties_read_and_a_repeated_one_is_refused() {
    let extra: String = (0..20_000)
        .map(|i| format!("property float p{i}\n"))
        .collect();
    let props =
        format!("element vertex 1\nproperty float x\nproperty float y\nproperty float z\n{extra}");
    let mut b = header("ascii", &props);
    b.extend(std::iter::repeat_n(b"1 ".as_slice(), 20_003).flatten());
    b.push(b'\n');
    assert_eq!(xyz(&ok(&b, PLY)), vec![[1.0, 1.0, 1.0]]);
    let twice = header("ascii", &format!("{props}property float p7\n"));
    match parse_cloud(&twice, PLY, "points.ply").unwrap_err() {
        IoError::BadHeader {
            at: Location::Line(l),
            why,
            ..
        } => {
            assert_eq!(l, 2 + 1 + 3 + 20_000 + 1, "{why}");
            assert!(why.contains("two properties 'p7'"), "{why}");
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn unknown_property_type_names_line_and_type() {
    let b = header(
        "ascii",
        "comment a\ncomment b\ncomment c\nelement vertex 1\nproperty float128 x\n",
    );
    let e = parse_cloud(&b, PLY, "points.ply").unwrap_err();
    assert!(
        matches!(
            e,
            IoError::BadHeader {
                at: Location::Line(7),
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "points.ply: line 7: property type 'float128' is not a PLY type"
    );
}

#[test]
fn forty_byte_file_claiming_four_billion_vertices_fails_fast() {
    let b = b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n\
              property float x\nproperty float y\nproperty float z\nend_header\n0123456789012345678901234567890123456789";
    let t = std::time::Instant::now();
    let e = err(b, PLY);
    assert!(t.elapsed().as_millis() < 500);
    assert!(
        matches!(
            e,
            IoError::Truncated {
                at: Location::Byte(_),
                ..
            }
        ),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("4000000000") && msg.contains("40 bytes"),
        "{msg}"
    );
}

#[test]
fn absurd_counts_in_ascii_and_in_list_and_empty_elements_fail_fast() {
    let t = std::time::Instant::now();
    let a = header(
        "ascii",
        "element vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\n",
    );
    let mut a = a;
    a.extend_from_slice(b"1 2 3\n");
    assert!(matches!(
        err(&a, PLY),
        IoError::Truncated {
            at: Location::Line(9),
            ..
        }
    ));
    let mut l = header("binary_little_endian", "element vertex 4000000000\nproperty list uint uint idx\nproperty float x\nproperty float y\nproperty float z\n");
    l.extend_from_slice(&u32::MAX.to_le_bytes());
    assert!(matches!(err(&l, PLY), IoError::Truncated { .. }));
    // An element without properties takes no bytes, whatever its count.
    let mut e = header("binary_little_endian", "element nothing 18446744073709551615\nelement vertex 1\nproperty uchar x\nproperty uchar y\nproperty uchar z\n");
    e.extend_from_slice(&[1, 2, 3]);
    assert_eq!(xyz(&ok(&e, PLY)), vec![[1., 2., 3.]]);
    assert!(t.elapsed().as_millis() < 500);
}

#[test]
fn count_overflowing_u64_is_bad_header() {
    let b = header("ascii", "element vertex 99999999999999999999999\n");
    assert!(matches!(
        err(&b, PLY),
        IoError::BadHeader {
            at: Location::Line(3),
            ..
        }
    ));
}

#[test]
fn truncated_binary_names_the_byte_offset() {
    let mut b = header(
        "binary_little_endian",
        "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n",
    );
    let data_start = b.len() as u64;
    b.extend_from_slice(&[0u8; 20]);
    match err(&b, PLY) {
        IoError::Truncated { at, .. } => assert_eq!(at, Location::Byte(data_start)),
        e => panic!("{e:?}"),
    }
}

#[test]
fn wrong_list_size_in_binary_is_truncated() {
    let mut b = header("binary_little_endian", "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n");
    b.extend_from_slice(&[0u8; 12]);
    b.push(200);
    b.extend_from_slice(&[0u8; 12]);
    assert!(matches!(
        err(&b, PLY),
        IoError::Truncated {
            at: Location::Byte(_),
            ..
        }
    ));
}

#[test]
fn negative_list_count_is_bad_value() {
    let mut b = header("binary_little_endian", "element face 1\nproperty list char int vertex_indices\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\n");
    b.push(0xFF);
    assert!(matches!(
        err(&b, PLY),
        IoError::BadValue {
            at: Location::Byte(_),
            ..
        }
    ));
}

#[test]
fn wrong_list_size_in_ascii_is_count_mismatch() {
    let mut b = header("ascii", "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n");
    b.extend_from_slice(b"0 0 0\n3 0 1\n");
    assert!(matches!(
        err(&b, PLY),
        IoError::CountMismatch {
            at: Location::Line(11),
            ..
        }
    ));
    let mut c = header(
        "ascii",
        "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n",
    );
    c.extend_from_slice(b"0 0 0 9\n");
    assert!(matches!(
        err(&c, PLY),
        IoError::CountMismatch {
            expected: 3,
            found: 4,
            ..
        }
    ));
}

#[test]
fn ascii_bad_number_and_non_utf8_are_bad_value() {
    let mut b = header(
        "ascii",
        "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n",
    );
    b.extend_from_slice(b"0 zero 0\n");
    assert!(matches!(
        err(&b, PLY),
        IoError::BadValue {
            at: Location::LineColumn { line: 8, column: 2 },
            ..
        }
    ));
    let mut c = header(
        "ascii",
        "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n",
    );
    c.extend_from_slice(b"0 \xff\xfe 0\n");
    assert!(matches!(err(&c, PLY), IoError::BadValue { .. }));
}

#[test]
fn header_errors() {
    let cases: [(&[u8], usize); 9] = [
        (b"plx\nformat ascii 1.0\nend_header\n", 1),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float y\nproperty float z\nend_header\n", 6),
        (b"ply\nformat ascii 1.0\nproperty float x\nend_header\n", 3),
        (b"ply\nformat utf16 1.0\nend_header\n", 2),
        (b"ply\nelement vertex 0\nend_header\n", 3),
        (b"ply\nformat ascii 1.0\nbanana\nend_header\n", 3),
        (b"ply\nformat ascii 1.0\nelement v\xff 1\nend_header\n", 3),
        (b"ply\nformat ascii 1.0\nelement face 1\nproperty list float int idx\nend_header\n", 4),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\nend_header\n", 5),
    ];
    for (bytes, line) in cases {
        match err(bytes, PLY) {
            IoError::BadHeader { at, .. } => assert_eq!(at, Location::Line(line)),
            e => panic!("{e:?} for {}", String::from_utf8_lossy(bytes)),
        }
    }
}

#[test]
fn missing_end_header_is_truncated_and_version_2_unsupported() {
    let b = b"ply\nformat ascii 1.0\nelement vertex 1\n";
    assert!(matches!(
        err(b, PLY),
        IoError::Truncated {
            at: Location::Line(4),
            ..
        }
    ));
    let v = b"ply\nformat ascii 2.0\nend_header\n";
    assert!(matches!(err(v, PLY), IoError::Unsupported { .. }));
}

#[test]
fn bytes_after_the_last_element_are_count_mismatch() {
    let mut b = header(
        "binary_little_endian",
        "element vertex 1\nproperty uchar x\nproperty uchar y\nproperty uchar z\n",
    );
    b.extend_from_slice(&[1, 2, 3, 4]);
    assert!(matches!(
        err(&b, PLY),
        IoError::CountMismatch {
            expected: 0,
            found: 1,
            ..
        }
    ));
    let mut c = header(
        "ascii",
        "element vertex 1\nproperty uchar x\nproperty uchar y\nproperty uchar z\n",
    );
    c.extend_from_slice(b"1 2 3\n4 5 6\n");
    assert!(matches!(err(&c, PLY), IoError::CountMismatch { .. }));
    // Trailing whitespace is tolerated.
    let mut d = header(
        "binary_little_endian",
        "element vertex 1\nproperty uchar x\nproperty uchar y\nproperty uchar z\n",
    );
    d.extend_from_slice(&[1, 2, 3, b'\n']);
    assert_eq!(ok(&d, PLY).cloud.len(), 1);
}

#[test]
fn a_file_without_vertex_element_is_an_empty_cloud() {
    let b = header(
        "ascii",
        "element face 0\nproperty list uchar int vertex_indices\n",
    );
    assert!(ok(&b, PLY).cloud.is_empty());
}

/// Found by review before fuzzing: `col + 1 + n` overflowed for a list length near 2^64.
#[test]
fn ascii_list_length_near_u64_max_is_count_mismatch_not_overflow() {
    let mut b = header("ascii", "element face 1\nproperty list uint int idx\n");
    b.extend_from_slice(b"18446744073709551615 1 2\n");
    assert!(matches!(
        err(&b, PLY),
        IoError::CountMismatch {
            expected: u64::MAX,
            ..
        }
    ));
}

#[test]
fn latin1_comments_are_accepted() {
    let mut b = b"ply\nformat ascii 1.0\ncomment scanned in M\xfcnchen\n".to_vec();
    b.extend_from_slice(
        b"element vertex 1\nproperty float x\nproperty float y\nproperty float z\n",
    );
    b.extend_from_slice(b"end_header\n1 2 3\n");
    assert_eq!(ok(&b, PLY).cloud.len(), 1);
}

#[test]
fn vertex_element_with_a_list_property_in_binary_and_ascii() {
    let props = "element vertex 2\nproperty float x\nproperty list uchar ushort tags\n\
                 property float y\nproperty float z\n";
    let mut b = header("binary_big_endian", props);
    for (v, tags) in [
        ([1.0f32, 2.0, 3.0], vec![5u16, 6]),
        ([4.0, 5.0, 6.0], vec![]),
    ] {
        b.extend_from_slice(&v[0].to_be_bytes());
        b.push(tags.len() as u8);
        tags.iter()
            .for_each(|t| b.extend_from_slice(&t.to_be_bytes()));
        b.extend_from_slice(&v[1].to_be_bytes());
        b.extend_from_slice(&v[2].to_be_bytes());
    }
    assert_eq!(xyz(&ok(&b, PLY)), vec![[1., 2., 3.], [4., 5., 6.]]);
    let mut a = header("ascii", props);
    a.extend_from_slice(b"1 2 5 6 2 3\n4 0 5 6\n");
    assert_eq!(xyz(&ok(&a, PLY)), vec![[1., 2., 3.], [4., 5., 6.]]);
}
