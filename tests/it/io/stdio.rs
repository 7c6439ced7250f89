//! Streams (`-`): a cloud read from standard input, its format named or sniffed, its size
//! bounded; clouds and meshes written to standard output; units stated by headers.

use super::{ok, xyz};
use blendfit::io::{
    parse_cloud, read_cloud_stdin, read_stdin, write_cloud_stdout, write_mesh_stdout, CloudFormat,
    IoError, MeshFormat,
};
use std::io::Cursor;

const PLY: &[u8] = b"ply\nformat ascii 1.0\ncomment units metres\nelement vertex 2\n\
    property float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 2 3\n";
const PCD: &[u8] = b"# .PCD v0.7 - a test\n# units millimetres\nVERSION 0.7\nFIELDS x y z\n\
    SIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n0 0 0\n1 2 3\n";

#[test]
fn sniffing_tells_ply_pcd_and_las_and_nothing_else() {
    assert_eq!(CloudFormat::sniff(PLY), Some(CloudFormat::Ply));
    assert_eq!(CloudFormat::sniff(b"ply\r\nformat"), Some(CloudFormat::Ply));
    assert_eq!(CloudFormat::sniff(PCD), Some(CloudFormat::Pcd));
    assert_eq!(
        CloudFormat::sniff(b"VERSION .7\nFIELDS x y z\n"),
        Some(CloudFormat::Pcd)
    );
    assert_eq!(
        CloudFormat::sniff(b"# a comment\nVERSION 0.7\n"),
        Some(CloudFormat::Pcd)
    );
    assert_eq!(CloudFormat::sniff(b"LASF\x00\x00"), Some(CloudFormat::Las));
    for other in [
        &b"0 0 0\n1 2 3\n"[..],
        b"v 0 0 0\n",
        b"solid x\n",
        b"plyx\n",
        b"",
    ] {
        assert_eq!(
            CloudFormat::sniff(other),
            None,
            "{:?}",
            String::from_utf8_lossy(other)
        );
    }
}

#[test]
fn stdin_is_read_as_sniffed_or_named_and_errors_name_it() {
    let (l, sha) = read_cloud_stdin(Cursor::new(PLY), None).unwrap();
    assert_eq!(xyz(&l), vec![[0.0; 3], [1.0, 2.0, 3.0]]);
    // The digest `sha256sum` prints for the bytes read.
    let want: String = <sha2::Sha256 as sha2::Digest>::digest(PLY)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(sha, want);
    assert_eq!(sha, blendfit::io::model_file::bytes_sha256(PLY));
    let (l, _) = read_cloud_stdin(Cursor::new(&b"1 2 3\n"[..]), Some(CloudFormat::Xyz)).unwrap();
    assert_eq!(xyz(&l), vec![[1.0, 2.0, 3.0]]);

    let e = read_cloud_stdin(Cursor::new(&b"1 2 3\n"[..]), None).unwrap_err();
    assert!(matches!(e, IoError::FormatNotShown { .. }), "{e:?}");
    let m = e.to_string();
    assert!(m.starts_with("<stdin>: ") && m.contains("--format"), "{m}");

    let e = read_cloud_stdin(Cursor::new(&b""[..]), None).unwrap_err();
    assert!(matches!(e, IoError::Empty { .. }), "{e:?}");
    assert!(e.to_string().starts_with("<stdin>: "));

    let bad = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nend_header\n1\n";
    let e = read_cloud_stdin(Cursor::new(&bad[..]), None).unwrap_err();
    assert!(e.to_string().starts_with("<stdin>: "), "{e}");
}

#[test]
fn stdin_is_bounded_like_a_file() {
    let e = read_stdin(Cursor::new(vec![b'0'; 101]), 100, "<stdin>", "point cloud").unwrap_err();
    match e {
        IoError::TooLarge { size, limit, .. } => assert_eq!((size, limit), (101, 100)),
        e => panic!("{e:?}"),
    }
    assert_eq!(
        read_stdin(Cursor::new(vec![b'0'; 100]), 100, "<stdin>", "point cloud")
            .unwrap()
            .len(),
        100
    );
}

#[test]
fn headers_state_units_normalised() {
    assert_eq!(ok(PLY, CloudFormat::Ply).units.as_deref(), Some("m"));
    assert_eq!(ok(PCD, CloudFormat::Pcd).units.as_deref(), Some("mm"));
    let plain = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
        property float z\nend_header\n0 0 0\n";
    assert_eq!(ok(plain, CloudFormat::Ply).units, None);
    assert_eq!(ok(b"0 0 0\n", CloudFormat::Xyz).units, None);
}

#[test]
fn the_real_scans_state_metres() {
    let p = std::path::Path::new("/work/shared/data/real/ycb_056_tennis_ball_full_2k.ply");
    if !p.exists() {
        eprintln!("skipped: {} not here", p.display());
        return;
    }
    assert_eq!(
        blendfit::io::read_cloud(p).unwrap().units.as_deref(),
        Some("m")
    );
}

#[test]
fn clouds_on_stdout_read_back_as_written() {
    let (cloud, _) = blendfit::cloud::PointCloud::from_points_dropping_nonfinite(vec![
        nalgebra::Vector3::new(0.1, -2.5, 3e-7),
        nalgebra::Vector3::new(1.0, 2.0, 3.0),
    ]);
    for (format, csv) in [
        (CloudFormat::Ply, false),
        (CloudFormat::Pcd, false),
        (CloudFormat::Xyz, false),
        (CloudFormat::Xyz, true),
        (CloudFormat::Obj, false),
    ] {
        let mut out = Vec::new();
        write_cloud_stdout(&mut out, &cloud, format, csv).unwrap();
        let back = parse_cloud(&out, format, "out").unwrap();
        assert_eq!(back.cloud, cloud, "{format:?} csv {csv}");
        assert_eq!(csv, out.contains(&b','), "{format:?}");
    }
    let mut out = Vec::new();
    let e = write_cloud_stdout(&mut out, &cloud, CloudFormat::Stl, false).unwrap_err();
    assert!(e.to_string().starts_with("<stdout>: "), "{e}");
    assert!(out.is_empty());
}

#[test]
fn meshes_on_stdout_match_the_file_writers() {
    let model = blendfit::gallery::by_name("sphere").unwrap();
    let mesh = blendfit::mesh::NodeGrid::new(9, 9, model.genus)
        .unwrap()
        .to_trimesh(&model);
    let d = super::scratch("mesh_stdout");
    for (format, ext) in [
        (MeshFormat::Obj, "obj"),
        (MeshFormat::Ply, "ply"),
        (MeshFormat::Stl, "stl"),
        (MeshFormat::Glb, "glb"),
    ] {
        let mut out = Vec::new();
        write_mesh_stdout(&mut out, &mesh, format).unwrap();
        let p = d.join(format!("m.{ext}"));
        blendfit::io::write_mesh(&p, &mesh, false).unwrap();
        assert_eq!(out, std::fs::read(&p).unwrap(), "{ext}");
    }
    let mut broken = mesh.clone();
    broken.vertices[0].x = f64::NAN;
    let e = write_mesh_stdout(&mut Vec::new(), &broken, MeshFormat::Ply).unwrap_err();
    assert!(e.to_string().starts_with("<stdout>: "), "{e}");
}
