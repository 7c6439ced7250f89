//! Writers: round trips through the readers, GLB structure, and output safety.

use super::{scratch, xyz};
use blendfit::cloud::PointCloud;
use blendfit::io::{read_cloud, write_bytes, write_cloud_ply, write_mesh, write_text, IoError};
use blendfit::mesh::TriMesh;
use nalgebra::Vector3;
use std::path::Path;

/// A tetrahedron with awkward coordinates (full f64 precision matters).
fn tetra(with_normals: bool) -> TriMesh {
    let vertices = vec![
        Vector3::new(0.1, 0.2, 0.3),
        Vector3::new(1.0 / 3.0, -2.5, 1e-7),
        Vector3::new(-1.25, 0.7, 2.0),
        Vector3::new(0.5, 0.5, -1.0e3),
    ];
    let normals = if with_normals {
        vertices
            .iter()
            .map(|v: &Vector3<f64>| v.normalize())
            .collect()
    } else {
        Vec::new()
    };
    TriMesh {
        vertices,
        normals,
        faces: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
    }
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn as_arrays(v: &[Vector3<f64>]) -> Vec<[f64; 3]> {
    v.iter().map(|p| [p.x, p.y, p.z]).collect()
}

#[test]
fn obj_and_ply_mesh_round_trip_exactly() {
    let dir = scratch("mesh_round_trip");
    for normals in [false, true] {
        let mesh = tetra(normals);
        for ext in ["obj", "ply"] {
            let path = dir.join(format!("m{normals}.{ext}"));
            write_mesh(&path, &mesh, false).unwrap();
            let back = read_cloud(&path).unwrap();
            assert_eq!(
                xyz(&back),
                as_arrays(&mesh.vertices),
                "{ext} normals={normals}"
            );
        }
    }
    let text = std::fs::read_to_string(dir.join("mtrue.obj")).unwrap();
    assert_eq!(text.lines().filter(|l| l.starts_with("vn ")).count(), 4);
    assert!(text.contains("f 1//1 3//3 2//2"));
}

#[test]
fn stl_round_trip_as_f32() {
    let dir = scratch("stl_round_trip");
    let mesh = tetra(false);
    let path = dir.join("m.stl");
    write_mesh(&path, &mesh, false).unwrap();
    assert_eq!(std::fs::metadata(&path).unwrap().len(), 84 + 50 * 4);
    let back = read_cloud(&path).unwrap();
    let expect: Vec<[f64; 3]> = [0usize, 2, 1, 3]
        .iter()
        .map(|&i| mesh.vertices[i].map(|c| c as f32 as f64))
        .map(|p| [p.x, p.y, p.z])
        .collect();
    assert_eq!(xyz(&back), expect);
}

#[test]
fn glb_is_well_formed() {
    let dir = scratch("glb");
    let mesh = tetra(false);
    let path = dir.join("m.glb");
    write_mesh(&path, &mesh, false).unwrap();
    let b = std::fs::read(&path).unwrap();
    let u32_at = |o: usize| u32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]) as usize;
    assert_eq!(&b[0..4], b"glTF");
    assert_eq!(u32_at(4), 2);
    assert_eq!(u32_at(8), b.len());
    let json_len = u32_at(12);
    assert_eq!(&b[16..20], b"JSON");
    assert_eq!(json_len % 4, 0);
    let doc: serde_json::Value = serde_json::from_slice(&b[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    let bin_len = u32_at(bin_at);
    assert_eq!(&b[bin_at + 4..bin_at + 8], b"BIN\0");
    assert_eq!(bin_len % 4, 0);
    assert_eq!(bin_at + 8 + bin_len, b.len());
    assert_eq!(doc["asset"]["version"], "2.0");
    assert_eq!(doc["buffers"][0]["byteLength"], bin_len);
    let prim = &doc["meshes"][0]["primitives"][0];
    assert_eq!(prim["attributes"]["POSITION"], 0);
    assert_eq!(prim["attributes"]["NORMAL"], 1);
    assert_eq!(prim["indices"], 2);
    let pos = &doc["accessors"][0];
    assert_eq!(pos["count"], 4);
    let max_z = pos["max"][2].as_f64().unwrap();
    let min_z = pos["min"][2].as_f64().unwrap();
    assert_eq!((min_z, max_z), (-1000.0, 2.0));
    assert_eq!(doc["accessors"][2]["count"], 12);
    // Views tile the buffer and each normal is unit length.
    let views = doc["bufferViews"].as_array().unwrap();
    let total: u64 = views
        .iter()
        .map(|v| v["byteLength"].as_u64().unwrap())
        .sum();
    assert_eq!(total as usize, bin_len);
    let bin = &b[bin_at + 8..];
    for k in 0..4 {
        let f = |j: usize| {
            let o = 48 + 12 * k + 4 * j;
            f32::from_le_bytes([bin[o], bin[o + 1], bin[o + 2], bin[o + 3]]) as f64
        };
        let n = (f(0) * f(0) + f(1) * f(1) + f(2) * f(2)).sqrt();
        assert!((n - 1.0).abs() < 1e-6, "normal {k} has length {n}");
    }
}

#[test]
fn invalid_meshes_are_refused_without_leaving_files() {
    let dir = scratch("invalid_mesh");
    let mut bad_index = tetra(false);
    bad_index.faces.push([0, 1, 9]);
    let mut bad_normals = tetra(true);
    bad_normals.normals.pop();
    let mut nan = tetra(false);
    nan.vertices[0].x = f64::NAN;
    let no_faces = TriMesh {
        vertices: vec![Vector3::zeros()],
        ..TriMesh::default()
    };
    for (mesh, ext) in [
        (&bad_index, "obj"),
        (&bad_normals, "ply"),
        (&nan, "stl"),
        (&no_faces, "glb"),
    ] {
        let e = write_mesh(&dir.join(format!("m.{ext}")), mesh, false).unwrap_err();
        assert!(matches!(e, IoError::InvalidMesh { .. }), "{e:?}");
    }
    assert!(files_in(&dir).is_empty(), "{:?}", files_in(&dir));
    let e = write_mesh(&dir.join("m.fbx"), &tetra(false), false).unwrap_err();
    assert!(matches!(e, IoError::UnknownFormat { .. }));
}

#[test]
fn cloud_ply_round_trip_is_exact() {
    let dir = scratch("cloud_ply");
    let pts = vec![
        Vector3::new(0.1, -0.2, 1e-300),
        Vector3::new(1.0 / 7.0, 2e10, -3.5),
    ];
    let (cloud, _) = PointCloud::from_points_dropping_nonfinite(pts.clone());
    let path = dir.join("c.ply");
    write_cloud_ply(&path, &cloud, false).unwrap();
    let back = read_cloud(&path).unwrap();
    assert_eq!(back.cloud, cloud);
    let header = std::fs::read(&path).unwrap();
    assert!(header.windows(20).any(|w| w == b"binary_little_endian"));
}

#[test]
fn existing_files_are_kept_unless_overwrite() {
    let dir = scratch("no_clobber");
    let path = dir.join("report.json");
    write_text(&path, "first", false).unwrap();
    let e = write_text(&path, "second", false).unwrap_err();
    assert!(matches!(e, IoError::AlreadyExists { .. }));
    assert!(e.to_string().contains("--force"), "{e}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "first");
    let e = write_mesh(&dir.join("report.json"), &tetra(false), false).unwrap_err();
    assert!(matches!(e, IoError::UnknownFormat { .. }));
    let mesh_path = dir.join("m.obj");
    write_mesh(&mesh_path, &tetra(false), false).unwrap();
    assert!(matches!(
        write_mesh(&mesh_path, &tetra(false), false),
        Err(IoError::AlreadyExists { .. })
    ));
    write_mesh(&mesh_path, &tetra(true), true).unwrap();
    write_text(&path, "second", true).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "second");
    write_bytes(&dir.join("img.png"), &[0x89, b'P', b'N', b'G'], false).unwrap();
    assert_eq!(
        std::fs::read(dir.join("img.png")).unwrap(),
        [0x89, b'P', b'N', b'G']
    );
    assert_eq!(files_in(&dir), ["img.png", "m.obj", "report.json"]);
}

#[test]
fn unwritable_destinations() {
    let dir = scratch("unwritable");
    let e = write_text(&dir.join("no/such/dir/x.txt"), "x", false).unwrap_err();
    assert!(matches!(e, IoError::Unwritable { .. }), "{e:?}");
    std::fs::create_dir(dir.join("sub.obj")).unwrap();
    let e = write_mesh(&dir.join("sub.obj"), &tetra(false), true).unwrap_err();
    assert!(matches!(e, IoError::IsDirectory { .. }), "{e:?}");
    assert_eq!(files_in(&dir), ["sub.obj"]);
}

#[test]
fn glb_loads_and_validates_with_the_gltf_crate() {
    let dir = scratch("glb_gltf_crate");
    let mesh = tetra(true);
    let path = dir.join("m.glb");
    write_mesh(&path, &mesh, false).unwrap();
    let g = gltf::Gltf::from_slice(&std::fs::read(&path).unwrap()).expect("valid glTF");
    let blob = g.blob.clone().expect("BIN chunk");
    let prim = g.meshes().next().unwrap().primitives().next().unwrap();
    assert_eq!(prim.mode(), gltf::mesh::Mode::Triangles);
    let reader = prim.reader(|_| Some(&blob[..]));
    let pos: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
    let expect: Vec<[f32; 3]> = mesh
        .vertices
        .iter()
        .map(|v| [v.x as f32, v.y as f32, v.z as f32])
        .collect();
    assert_eq!(pos, expect);
    let idx: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
    assert_eq!(idx, mesh.faces.concat());
    assert_eq!(reader.read_normals().unwrap().count(), 4);
}

/// `.stl` and `.glb` store f32: a mesh whose coordinates exceed its range, or which is too
/// small for its distance from the origin to survive its rounding, is refused (nothing written)
/// instead of being written as inf or collapsed to a point; `.obj` and `.ply` (f64) take both.
#[test]
fn f32_formats_refuse_meshes_they_cannot_hold() {
    let dir = scratch("f32_range");
    let scaled = |s: f64, shift: f64| {
        let mut m = tetra(true);
        for v in &mut m.vertices {
            *v = *v * s + Vector3::repeat(shift);
        }
        m
    };
    let cases = [
        ("huge", scaled(1e150, 0.0)),
        ("tiny", scaled(1e-150, 0.0)),
        ("far", scaled(1e-3, 1e6)),
    ];
    for (name, mesh) in &cases {
        for ext in ["stl", "glb"] {
            let path = dir.join(format!("{name}.{ext}"));
            match write_mesh(&path, mesh, false) {
                Err(IoError::InvalidMesh { why, .. }) => assert!(why.contains("f32"), "{why}"),
                other => panic!("{name}.{ext}: {other:?}"),
            }
            assert!(!path.exists(), "{name}.{ext} was written");
        }
        for ext in ["obj", "ply"] {
            write_mesh(&dir.join(format!("{name}.{ext}")), mesh, false).unwrap();
        }
    }
    // At the edge of the rule: 1e6 from the origin, a mesh of size 1e3 is far above it.
    write_mesh(&dir.join("ok.stl"), &scaled(1.0, 1e6), false).unwrap();
}
