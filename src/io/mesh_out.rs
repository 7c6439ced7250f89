//! Mesh writers (OBJ, binary PLY, binary STL, GLB) and the cloud writer (binary PLY).
//!
//! * `.obj`: `v x y z` with full f64 precision (shortest round-trip decimal), `vn` when the
//!   mesh has normals, then `f a b c` (or `f a//a b//b c//c`), 1-based.
//! * `.ply`: binary little endian, `double x y z` (+ `double nx ny nz` with normals) and a
//!   `face` element with `property list uchar uint vertex_indices`.
//! * `.stl`: binary, f32, facet normals from the right-hand rule (zero for a degenerate
//!   triangle); vertex normals are not stored (STL has none).
//! * `.glb`: binary glTF 2.0, see [`super::gltf`].
//!
//! An object's mesh ([`write_object_mesh`], each part a closed mesh of its own) carries the part
//! index of each face: a `uint part` property of PLY's `face` element, a group `g part_K` before
//! each part's faces in OBJ, one glTF primitive per part (with `"extras": {"part": K}`); STL
//! has no place for it.

use std::io::Write;
use std::path::Path;

use nalgebra::Vector3;

use super::error::IoError;
use super::gltf;
use super::write::atomic_write;
use crate::cloud::PointCloud;
use crate::mesh::TriMesh;

/// A mesh file format the writers produce.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum MeshFormat {
    /// Wavefront OBJ (text).
    Obj,
    /// PLY, binary little endian.
    Ply,
    /// STL, binary.
    Stl,
    /// glTF 2.0 binary container.
    Glb,
}

/// The extensions [`MeshFormat::from_path`] understands, for messages.
pub const MESH_EXTENSIONS: &str = "obj, ply, stl, glb";

impl MeshFormat {
    /// The format named by a path's extension (any case), or [`IoError::UnknownFormat`].
    pub fn from_path(path: &Path) -> Result<Self, IoError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        Ok(match ext.as_str() {
            "obj" => MeshFormat::Obj,
            "ply" => MeshFormat::Ply,
            "stl" => MeshFormat::Stl,
            "glb" => MeshFormat::Glb,
            _ => {
                return Err(IoError::UnknownFormat {
                    name: path.display().to_string(),
                    ext,
                    known: MESH_EXTENSIONS,
                })
            }
        })
    }
}

/// Writes a mesh, choosing the format by the extension (`.obj`, `.ply`, `.stl`, `.glb`).
///
/// Refuses to replace an existing file unless `overwrite` ([`IoError::AlreadyExists`]);
/// writes atomically (see [`crate::io`]). The mesh must have finite vertices, face indices
/// in range, and either no normals or one per vertex ([`IoError::InvalidMesh`]); `.glb`
/// also needs at least one triangle.
pub fn write_mesh(path: &Path, mesh: &TriMesh, overwrite: bool) -> Result<(), IoError> {
    write_mesh_with(path, mesh, None, overwrite)
}

/// Writes an object's mesh as [`write_mesh`] does, with the part index of each face
/// (`part_of_face`, one per face, a part's faces contiguous) where the format has a place for
/// it (see the module docs).
pub fn write_object_mesh(
    path: &Path,
    mesh: &TriMesh,
    part_of_face: &[u32],
    overwrite: bool,
) -> Result<(), IoError> {
    write_mesh_with(path, mesh, Some(part_of_face), overwrite)
}

fn write_mesh_with(
    path: &Path,
    mesh: &TriMesh,
    parts: Option<&[u32]>,
    overwrite: bool,
) -> Result<(), IoError> {
    let format = MeshFormat::from_path(path)?;
    match check_mesh(path, mesh, format, parts)? {
        Some(bytes) => atomic_write(path, overwrite, |w| w.write_all(&bytes)),
        None => atomic_write(path, overwrite, |w| mesh_body(w, mesh, format, parts)),
    }
}

/// Checks `mesh` (and the part of each face, when given) for `format` (errors name `path`);
/// for `.glb`, returns the whole file.
pub(crate) fn check_mesh(
    path: &Path,
    mesh: &TriMesh,
    format: MeshFormat,
    parts: Option<&[u32]>,
) -> Result<Option<Vec<u8>>, IoError> {
    validate(path, mesh)?;
    if let Some(p) = parts.filter(|p| p.len() != mesh.faces.len()) {
        return Err(IoError::InvalidMesh {
            path: path.to_path_buf(),
            why: format!("{} part ids for {} faces", p.len(), mesh.faces.len()),
        });
    }
    if matches!(format, MeshFormat::Stl | MeshFormat::Glb) {
        fits_f32(path, mesh)?;
    }
    if format != MeshFormat::Glb {
        return Ok(None);
    }
    gltf::glb(mesh, parts)
        .map(Some)
        .map_err(|why| IoError::InvalidMesh {
            path: path.to_path_buf(),
            why,
        })
}

/// The bytes of a checked mesh ([`check_mesh`]) as OBJ, PLY or STL; `.glb` is built whole by
/// [`check_mesh`] and writes nothing here.
pub(crate) fn mesh_body(
    w: &mut dyn Write,
    mesh: &TriMesh,
    format: MeshFormat,
    parts: Option<&[u32]>,
) -> std::io::Result<()> {
    match format {
        MeshFormat::Obj => obj_body(w, mesh, parts),
        MeshFormat::Ply => ply_body(w, mesh, parts),
        MeshFormat::Stl => stl_body(w, mesh),
        MeshFormat::Glb => Ok(()),
    }
}

/// Writes a cloud as binary little-endian PLY with `double x y z`.
///
/// Refuses to replace an existing file unless `overwrite`; writes atomically.
pub fn write_cloud_ply(path: &Path, cloud: &PointCloud, overwrite: bool) -> Result<(), IoError> {
    atomic_write(path, overwrite, |w| cloud_ply_body(w, cloud))
}

/// The bytes [`write_cloud_ply`] writes.
pub(crate) fn cloud_ply_body(w: &mut dyn Write, cloud: &PointCloud) -> std::io::Result<()> {
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\ncomment written by blendfit\n\
         element vertex {}\nproperty double x\nproperty double y\nproperty double z\n\
         end_header\n",
        cloud.len()
    )?;
    for p in cloud.points() {
        write_f64s(w, p)?;
    }
    Ok(())
}

fn validate(path: &Path, mesh: &TriMesh) -> Result<(), IoError> {
    let bad = |why: String| {
        Err(IoError::InvalidMesh {
            path: path.to_path_buf(),
            why,
        })
    };
    let n = mesh.vertices.len();
    if !mesh.normals.is_empty() && mesh.normals.len() != n {
        return bad(format!("{} normals for {n} vertices", mesh.normals.len()));
    }
    if u32::try_from(n).is_err() {
        return bad(format!("{n} vertices do not fit 32-bit indices"));
    }
    if let Some(i) = mesh
        .vertices
        .iter()
        .position(|v| !v.iter().all(|c| c.is_finite()))
    {
        return bad(format!("vertex {i} is not finite"));
    }
    if let Some(i) = mesh
        .normals
        .iter()
        .position(|v| !v.iter().all(|c| c.is_finite()))
    {
        return bad(format!("normal {i} is not finite"));
    }
    if let Some((i, f)) = mesh
        .faces
        .iter()
        .enumerate()
        .find(|(_, f)| f.iter().any(|&k| k as usize >= n))
    {
        return bad(format!("face {i} {f:?} indexes past the {n} vertices"));
    }
    Ok(())
}

/// Distinct f32 steps a mesh written in f32 (`.stl`, `.glb`) must span across its bounding-box
/// diagonal: fewer, and its shape is lost to rounding.
pub const F32_STEPS: f64 = 1000.0;

/// Whether `mesh` can be stored in f32 coordinates: every |coordinate| ≤ `f32::MAX` (else it
/// would be written as inf), and its bounding-box diagonal at least [`F32_STEPS`] f32 rounding
/// steps at its largest coordinate, `max(|c|·ε_f32, smallest subnormal)` (else it would collapse:
/// a mesh of size 1e−150 rounds to zeros, one of size 1e−3 at 1e6 from the origin to a few
/// values). `.obj` and `.ply` store f64 and have no such limit.
fn fits_f32(path: &Path, mesh: &TriMesh) -> Result<(), IoError> {
    if mesh.vertices.is_empty() {
        return Ok(());
    }
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for v in &mesh.vertices {
        lo = lo.inf(v);
        hi = hi.sup(v);
    }
    let largest = lo.abs().max().max(hi.abs().max());
    let why = if largest > f32::MAX as f64 {
        format!(
            "coordinates up to {largest:e} exceed the f32 range of this format (±{:e}); \
             write .obj or .ply (f64)",
            f32::MAX
        )
    } else {
        let step = (largest * f32::EPSILON as f64).max(f32::from_bits(1) as f64);
        let diagonal = (hi - lo).norm();
        if diagonal >= F32_STEPS * step {
            return Ok(());
        }
        format!(
            "a mesh of size {diagonal:e} at coordinates up to {largest:e} is lost to f32 \
             rounding (step {step:e}) in this format; write .obj or .ply (f64)"
        )
    };
    Err(IoError::InvalidMesh {
        path: path.to_path_buf(),
        why,
    })
}

fn write_f64s(w: &mut dyn Write, v: &Vector3<f64>) -> std::io::Result<()> {
    for c in v.iter() {
        w.write_all(&c.to_le_bytes())?;
    }
    Ok(())
}

fn obj_body(w: &mut dyn Write, mesh: &TriMesh, parts: Option<&[u32]>) -> std::io::Result<()> {
    writeln!(w, "# written by blendfit")?;
    for v in &mesh.vertices {
        writeln!(w, "v {} {} {}", v.x, v.y, v.z)?;
    }
    for n in &mesh.normals {
        writeln!(w, "vn {} {} {}", n.x, n.y, n.z)?;
    }
    let with_normals = !mesh.normals.is_empty();
    for (k, f) in mesh.faces.iter().enumerate() {
        if let Some(p) = parts.filter(|p| k == 0 || p[k] != p[k - 1]) {
            writeln!(w, "g part_{}", p[k])?;
        }
        let [a, b, c] = f.map(|i| i as u64 + 1);
        if with_normals {
            writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
        } else {
            writeln!(w, "f {a} {b} {c}")?;
        }
    }
    Ok(())
}

fn ply_body(w: &mut dyn Write, mesh: &TriMesh, parts: Option<&[u32]>) -> std::io::Result<()> {
    let with_normals = !mesh.normals.is_empty();
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\ncomment written by blendfit\n\
         element vertex {}\nproperty double x\nproperty double y\nproperty double z\n",
        mesh.vertices.len()
    )?;
    if with_normals {
        write!(
            w,
            "property double nx\nproperty double ny\nproperty double nz\n"
        )?;
    }
    write!(
        w,
        "element face {}\nproperty list uchar uint vertex_indices\n",
        mesh.faces.len()
    )?;
    if parts.is_some() {
        writeln!(w, "property uint part")?;
    }
    writeln!(w, "end_header")?;
    for (i, v) in mesh.vertices.iter().enumerate() {
        write_f64s(w, v)?;
        if with_normals {
            write_f64s(w, &mesh.normals[i])?;
        }
    }
    for (k, f) in mesh.faces.iter().enumerate() {
        w.write_all(&[3])?;
        for i in f {
            w.write_all(&i.to_le_bytes())?;
        }
        if let Some(p) = parts {
            w.write_all(&p[k].to_le_bytes())?;
        }
    }
    Ok(())
}

fn stl_body(w: &mut dyn Write, mesh: &TriMesh) -> std::io::Result<()> {
    let mut header = [b' '; 80];
    let text = b"binary STL written by blendfit";
    header[..text.len()].copy_from_slice(text);
    w.write_all(&header)?;
    let count = u32::try_from(mesh.faces.len())
        .map_err(|_| std::io::Error::other("more than 2^32 triangles for STL"))?;
    w.write_all(&count.to_le_bytes())?;
    for f in &mesh.faces {
        let [a, b, c] = f.map(|i| mesh.vertices[i as usize]);
        let n = (b - a).cross(&(c - a));
        let n = n.try_normalize(0.0).unwrap_or_else(Vector3::zeros);
        for v in [n, a, b, c] {
            for comp in v.iter() {
                w.write_all(&(*comp as f32).to_le_bytes())?;
            }
        }
        w.write_all(&[0, 0])?;
    }
    Ok(())
}
