//! Binary glTF 2.0 (`.glb`) writer, by hand with `serde_json` for the JSON chunk.
//!
//! Layout (glTF 2.0 spec §4.4 "GLB File Format Specification"): a 12-byte header
//! (`glTF`, version 2, total length), a JSON chunk padded with spaces to a multiple of 4
//! bytes, then a BIN chunk (already a multiple of 4: f32 and u32 only). One buffer holds
//! three buffer views: POSITION (f32 VEC3, `ARRAY_BUFFER`, with the `min`/`max` the spec
//! requires, computed from the stored f32 values), NORMAL (f32 VEC3, unit length) and the
//! triangle indices (u32 SCALAR, `ELEMENT_ARRAY_BUFFER`). One scene, one node, one mesh,
//! one primitive of mode 4 (triangles); an object's mesh has one primitive per part instead,
//! each with its own indices accessor into the one index view and `"extras": {"part": K}`.
//!
//! A mesh without normals gets area-weighted vertex normals from its faces; a vertex whose
//! normal is zero (isolated, or a zero normal given) gets +z, since the spec requires unit
//! normals.

use nalgebra::Vector3;
use serde_json::json;

use crate::mesh::TriMesh;

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;

/// Unit normals per vertex: the mesh's own (renormalized) or area-weighted face normals.
fn unit_normals(mesh: &TriMesh) -> Vec<Vector3<f64>> {
    let raw = if mesh.normals.len() == mesh.vertices.len() && !mesh.normals.is_empty() {
        mesh.normals.clone()
    } else {
        let mut acc = vec![Vector3::zeros(); mesh.vertices.len()];
        for f in &mesh.faces {
            let [a, b, c] = f.map(|i| mesh.vertices[i as usize]);
            let n = (b - a).cross(&(c - a));
            for &i in f {
                acc[i as usize] += n;
            }
        }
        acc
    };
    raw.into_iter()
        .map(|n| n.try_normalize(1e-300).unwrap_or_else(Vector3::z))
        .collect()
}

fn push_vec3(bin: &mut Vec<u8>, v: &Vector3<f64>) -> [f32; 3] {
    let f = [v.x as f32, v.y as f32, v.z as f32];
    for c in f {
        bin.extend_from_slice(&c.to_le_bytes());
    }
    f
}

/// The BIN chunk and the POSITION bounds.
fn binary_chunk(mesh: &TriMesh) -> (Vec<u8>, [f32; 3], [f32; 3]) {
    let n = mesh.vertices.len();
    let mut bin = Vec::with_capacity(24 * n + 12 * mesh.faces.len());
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for v in &mesh.vertices {
        let f = push_vec3(&mut bin, v);
        for k in 0..3 {
            lo[k] = lo[k].min(f[k]);
            hi[k] = hi[k].max(f[k]);
        }
    }
    for nrm in unit_normals(mesh) {
        push_vec3(&mut bin, &nrm);
    }
    for f in &mesh.faces {
        for i in f {
            bin.extend_from_slice(&i.to_le_bytes());
        }
    }
    (bin, lo, hi)
}

/// The runs of equal part ids (part, first face, face count); one run of part 0 for no ids.
fn part_runs(faces: usize, parts: Option<&[u32]>) -> Vec<(u32, usize, usize)> {
    let Some(p) = parts else {
        return vec![(0, 0, faces)];
    };
    let mut runs: Vec<(u32, usize, usize)> = Vec::new();
    for (k, &id) in p.iter().enumerate() {
        match runs.last_mut() {
            Some(r) if r.0 == id => r.2 += 1,
            _ => runs.push((id, k, 1)),
        }
    }
    runs
}

fn json_chunk(
    mesh: &TriMesh,
    parts: Option<&[u32]>,
    bin_len: usize,
    lo: [f32; 3],
    hi: [f32; 3],
) -> Vec<u8> {
    let n = mesh.vertices.len();
    let vec_bytes = 12 * n;
    let runs = part_runs(mesh.faces.len(), parts);
    let primitives: Vec<serde_json::Value> = runs
        .iter()
        .enumerate()
        .map(|(k, &(part, _, _))| {
            let mut p = json!({
                "attributes": { "POSITION": 0, "NORMAL": 1 },
                "indices": 2 + k,
                "mode": 4
            });
            if parts.is_some() {
                p["extras"] = json!({ "part": part });
            }
            p
        })
        .collect();
    let mut accessors = vec![
        json!({ "bufferView": 0, "componentType": FLOAT, "count": n, "type": "VEC3",
                "min": lo, "max": hi }),
        json!({ "bufferView": 1, "componentType": FLOAT, "count": n, "type": "VEC3" }),
    ];
    accessors.extend(runs.iter().map(|&(_, first, count)| {
        json!({ "bufferView": 2, "byteOffset": 12 * first, "componentType": UNSIGNED_INT,
                "count": 3 * count, "type": "SCALAR" })
    }));
    let doc = json!({
        "asset": { "version": "2.0", "generator": "blendfit" },
        "scene": 0,
        "scenes": [ { "nodes": [0] } ],
        "nodes": [ { "mesh": 0 } ],
        "meshes": [ { "primitives": primitives } ],
        "buffers": [ { "byteLength": bin_len } ],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": vec_bytes, "target": ARRAY_BUFFER },
            { "buffer": 0, "byteOffset": vec_bytes, "byteLength": vec_bytes,
              "target": ARRAY_BUFFER },
            { "buffer": 0, "byteOffset": 2 * vec_bytes, "byteLength": 12 * mesh.faces.len(),
              "target": ELEMENT_ARRAY_BUFFER }
        ],
        "accessors": accessors
    });
    let mut bytes = doc.to_string().into_bytes();
    while !bytes.len().is_multiple_of(4) {
        bytes.push(b' ');
    }
    bytes
}

/// The whole `.glb` file for a validated mesh; `Err(why)` when glTF cannot hold it.
pub(crate) fn glb(mesh: &TriMesh, parts: Option<&[u32]>) -> Result<Vec<u8>, String> {
    if mesh.faces.is_empty() || mesh.vertices.is_empty() {
        return Err("glTF output needs at least one triangle".to_string());
    }
    let (bin, lo, hi) = binary_chunk(mesh);
    let json = json_chunk(mesh, parts, bin.len(), lo, hi);
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let total = u32::try_from(total).map_err(|_| "mesh too large for GLB (4 GiB)".to_string())?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    Ok(out)
}
