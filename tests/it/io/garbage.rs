//! Text the readers used to misread without a word (issue 21, section 6): a UTF-8 byte-order
//! mark opening a file, and OBJ keywords holding control bytes.

use super::{err, ok, xyz};
use blendfit::io::model_file::ModelFile;
use blendfit::io::{CloudFormat, IoError, Location};

const BOM: &[u8] = b"\xEF\xBB\xBF";

fn with_bom(b: &[u8]) -> Vec<u8> {
    [BOM, b].concat()
}

const ASCII_PLY: &[u8] = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n\
    property float y\nproperty float z\nend_header\n1 2 3\n4 5 6\n";
const ASCII_PCD: &[u8] = b"VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\n\
    HEIGHT 1\nDATA ascii\n1 2 3\n4 5 6\n";
const ASCII_STL: &[u8] = b"solid t\nfacet normal 0 0 1\nouter loop\nvertex 1 2 3\n\
    vertex 4 5 6\nvertex 7 8 9\nendloop\nendfacet\nendsolid t\n";

/// A binary little-endian PLY header for `n` float vertices, and those vertices' bytes.
fn binary_ply(n: usize, points: &[[f32; 3]]) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {n}\nproperty float x\n\
         property float y\nproperty float z\nend_header\n"
    )
    .into_bytes();
    for p in points {
        for c in p {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    b
}

#[test]
fn a_leading_byte_order_mark_is_skipped_by_every_text_reader() {
    let two = vec![[1., 2., 3.], [4., 5., 6.]];
    // The first point used to be taken for a header line ("\u{feff}1" is not a number).
    for text in [
        &b"1 2 3\n4 5 6\n"[..],
        b"1,2,3\n4,5,6\n",
        b"x;y;z\n1;2;3\n4;5;6\n",
    ] {
        assert_eq!(xyz(&ok(&with_bom(text), CloudFormat::Xyz)), two, "{text:?}");
    }
    // Its 'v' line used to be an unknown keyword, skipped.
    assert_eq!(
        xyz(&ok(&with_bom(b"v 1 2 3\nv 4 5 6\n"), CloudFormat::Obj)),
        two
    );
    // These used to be refused: "not a PLY file", "unknown header keyword", a broken binary STL.
    assert_eq!(xyz(&ok(&with_bom(ASCII_PLY), CloudFormat::Ply)), two);
    assert_eq!(xyz(&ok(&with_bom(ASCII_PCD), CloudFormat::Pcd)), two);
    assert_eq!(
        xyz(&ok(&with_bom(ASCII_STL), CloudFormat::Stl)),
        vec![[1., 2., 3.], [4., 5., 6.], [7., 8., 9.]]
    );
    // Line numbers in errors are the file's own.
    assert!(matches!(
        err(&with_bom(b"1 2 3\n4 x 6\n"), CloudFormat::Xyz),
        IoError::BadValue {
            at: Location::LineColumn { line: 2, column: 2 },
            ..
        }
    ));
    // Binary data after a marked header is read from the right offset, and byte offsets in
    // errors still count from the start of the file (3 bytes further on than without it).
    let bin = binary_ply(2, &[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
    assert_eq!(xyz(&ok(&with_bom(&bin), CloudFormat::Ply)), two);
    let short = binary_ply(3, &[[1.0, 2.0, 3.0]]);
    let at = |e: IoError| match e {
        IoError::Truncated {
            at: Location::Byte(b),
            ..
        } => b,
        e => panic!("{e}"),
    };
    let plain = at(err(&short, CloudFormat::Ply));
    assert_eq!(at(err(&with_bom(&short), CloudFormat::Ply)), plain + 3);
}

#[test]
fn a_model_file_may_open_with_a_byte_order_mark() {
    let text = ModelFile::new(
        blendfit::gallery::gallery()[0].1.clone(),
        Default::default(),
    )
    .to_json();
    let plain = ModelFile::parse(&text, "m.json").unwrap();
    // serde_json used to refuse it: "expected value at line 1 column 1".
    let marked =
        ModelFile::parse(&format!("\u{feff}{text}"), "m.json").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(marked, plain);
    // Only at the start: a mark elsewhere is still a syntax error.
    assert!(ModelFile::parse(&format!("{text}\u{feff}"), "m.json").is_err());
}

#[test]
fn obj_keywords_with_control_bytes_are_errors_at_their_line() {
    // `v\0 1 2 3` used to be an unknown keyword, skipped: one point fewer without a word.
    for (text, line) in [
        (&b"v\0 1 2 3\n"[..], 1),
        (b"v 1 2 3\nv\x01 4 5 6\n", 2),
        (b"v 1 2 3\n\n\0\0\0\0\0\0\0\0\n", 3),
        (b"v 1 2 3\nvn\x7f 0 0 1\n", 2),
        (b"v 1 2 3\nv1 4 5 6\n", 2),
        (b"v 1 2 3\nv, 4, 5, 6\n", 2),
    ] {
        match err(text, CloudFormat::Obj) {
            IoError::BadValue {
                at: Location::LineColumn { line: l, column: 1 },
                ref token,
                ..
            } => {
                assert_eq!(l, line, "{text:?}");
                assert!(
                    !token.contains('\0'),
                    "the byte is shown escaped: {token:?}"
                );
            }
            e => panic!("{text:?}: {e}"),
        }
    }
    let e = err(b"v\0 1 2 3\n", CloudFormat::Obj).to_string();
    assert_eq!(
        e,
        "test: line 1, column 1: bad value 'v\\x00': control byte 0x00 in the keyword (not OBJ \
         text)"
    );
    // Keywords of letters are still ignored, whatever they are.
    let b = b"v 1 2 3\nvt 0.5 0.5\nvn 0 0 1\nvp 0.1\nvx 1\nvertex 7\nf 1 1 1\nusemtl a\n";
    assert_eq!(xyz(&ok(b, CloudFormat::Obj)), vec![[1., 2., 3.]]);
}

#[test]
fn every_written_cloud_format_reads_back_bit_identical() {
    use blendfit::cloud::PointCloud;
    use blendfit::io::{read_cloud, write_cloud};
    use nalgebra::Vector3;
    let dir = super::scratch("cloud_formats");
    let pts = vec![
        Vector3::new(0.1 + 0.2, -0.0, 1e-300),
        Vector3::new(1.0 / 7.0, 2e10, -f64::MAX),
        Vector3::new(5e-324, -3.5, 1.0),
        Vector3::new(1.0, 2.0, 3.0),
    ];
    let (cloud, _) = PointCloud::from_points_dropping_nonfinite(pts.clone());
    let bits = |c: &PointCloud| -> Vec<[u64; 3]> {
        c.points()
            .iter()
            .map(|p| [p.x, p.y, p.z].map(f64::to_bits))
            .collect()
    };
    for (file, format, opening) in [
        (
            "c.ply",
            CloudFormat::Ply,
            &b"ply\nformat binary_little_endian"[..],
        ),
        ("c.pcd", CloudFormat::Pcd, b"# .PCD v0.7"),
        ("c.xyz", CloudFormat::Xyz, b"0.30000000000000004 -0 0.0000"),
        ("c.TXT", CloudFormat::Xyz, b"0.30000000000000004 -0 0.0000"),
        ("c.csv", CloudFormat::Xyz, b"0.30000000000000004,-0,0.0000"),
        (
            "c.obj",
            CloudFormat::Obj,
            b"v 0.30000000000000004 -0 0.0000",
        ),
    ] {
        let path = dir.join(file);
        write_cloud(&path, &cloud, false).unwrap_or_else(|e| panic!("{e}"));
        let written = std::fs::read(&path).unwrap();
        assert!(written.starts_with(opening), "{file}");
        let back = read_cloud(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back.format, format, "{file}");
        assert_eq!(bits(&back.cloud), bits(&cloud), "{file}");
        // Without overwrite an existing file is kept.
        assert!(matches!(
            write_cloud(&path, &cloud, false),
            Err(IoError::AlreadyExists { .. })
        ));
    }
    // STL holds triangles, not points; unknown extensions are refused, listing the known ones.
    for file in ["c.stl", "c.fbx", "c"] {
        let path = dir.join(file);
        match write_cloud(&path, &cloud, false) {
            Err(IoError::UnknownFormat { known, .. }) => {
                assert_eq!(known, "ply, pcd, xyz, csv, txt, obj")
            }
            r => panic!("{file}: {r:?}"),
        }
        assert!(!path.exists());
    }
}

/// The gallery's unit sphere as a model file, moved to `center` and scaled to `radius`.
fn sphere_file(center: [f64; 3], radius: f64) -> ModelFile {
    use blendfit::primitive::{Primitive, Superellipsoid};
    let mut m =
        blendfit::model::Model::single(Primitive::Superellipsoid(Superellipsoid::sphere(radius)));
    m.pose.center = center;
    let f = ModelFile::new(m, Default::default());
    // Every value is valid on its own: the file reads.
    ModelFile::parse(&f.to_json(), "m.json").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_model_whose_mesh_is_not_finite_or_rounds_away_is_a_typed_error() {
    use blendfit::io::model_file::ModelFileError;
    use blendfit::mesh::MeshDefect;
    let mesh = |f: &ModelFile| f.checked_mesh(&f.grid().unwrap(), "m.json");
    // Centred at 1e308 (the f64 step there is 2.2e292) every vertex is the same point: it
    // used to be written as 242 copies of it.
    let far = sphere_file([1e308; 3], 1.0);
    match mesh(&far) {
        Err(ModelFileError::Degenerate {
            ref path,
            source:
                MeshDefect::Collapsed {
                    diagonal,
                    largest,
                    step,
                },
        }) => {
            assert_eq!(path, "m.json");
            assert_eq!((diagonal, largest), (0.0, 1e308));
            assert_eq!(step, 1e308 * f64::EPSILON);
        }
        r => panic!("{:?}", r.map(|m| m.vertices.len())),
    }
    let e = mesh(&far).unwrap_err().to_string();
    assert!(
        e.starts_with(
            "m.json: the model's mesh cannot stand for its surface in f64: it is 0 across"
        ) && e.contains("rounding has collapsed its shape"),
        "{e}"
    );
    // At 1e16 (step 2.2) the extent along x rounds away and 2.83 is left: 1.3 steps.
    assert!(matches!(
        mesh(&sphere_file([1e16, 0.0, 0.0], 1.0)),
        Err(ModelFileError::Degenerate {
            source: MeshDefect::Collapsed { .. },
            ..
        })
    ));
    // At 1e15 (step 0.22) the sphere spans 15.6 steps: written, each vertex within 0.11.
    let near = mesh(&sphere_file([1e15, 0.0, 0.0], 1.0)).unwrap();
    let exact = mesh(&sphere_file([0.0; 3], 1.0)).unwrap();
    for (a, b) in near.vertices.iter().zip(&exact.vertices) {
        assert!((a - nalgebra::Vector3::new(1e15, 0.0, 0.0) - b).amax() <= 0.125);
    }
    // Tiny is fine while it spans subnormal steps: radius 1e-300 at the origin.
    if let Err(e) = mesh(&sphere_file([0.0; 3], 1e-300)) {
        panic!("{e}")
    }
    // Its far side, 1.75e308 + 1e307, is beyond f64::MAX: a vertex at infinity.
    match mesh(&sphere_file([1.75e308, 0.0, 0.0], 1e307)) {
        Err(ModelFileError::Degenerate {
            source: MeshDefect::NotFinite { vertex, .. },
            ..
        }) => assert_eq!(vertex[0], f64::INFINITY),
        r => panic!("{:?}", r.map(|m| m.vertices.len())),
    }
}
