//! The point-cloud writer: [`write_cloud`] writes the format a path's extension names.
//!
//! | extension | what is written |
//! |---|---|
//! | `.ply` | binary little endian PLY, `double x y z` ([`write_cloud_ply`]) |
//! | `.pcd` | PCD v0.7, `DATA binary`, fields `x y z` of `SIZE 8` `TYPE F`, `WIDTH` n `HEIGHT` 1 |
//! | `.xyz` `.txt` | one `x y z` line per point, no header |
//! | `.csv` | one `x,y,z` line per point, no header |
//! | `.obj` | one `v x y z` line per point (no faces) |
//!
//! Text holds each coordinate as its shortest decimal that reads back to the same f64, and the
//! binary formats hold f64: [`super::read_cloud`] reads every written point back bit-identical.
//! STL holds triangles, not points, and is not written.

use std::io::Write;
use std::path::Path;

use super::error::IoError;
use super::mesh_out::cloud_ply_body;
use super::write::atomic_write;
use super::CloudFormat;
use crate::cloud::PointCloud;

/// The extensions [`write_cloud`] writes, for messages.
pub const CLOUD_OUT_EXTENSIONS: &str = "ply, pcd, xyz, csv, txt, obj";

impl CloudFormat {
    /// The format [`write_cloud`] writes for `path`'s extension (any case): every format the
    /// readers know except STL, which holds triangles. Otherwise [`IoError::UnknownFormat`]
    /// listing [`CLOUD_OUT_EXTENSIONS`].
    pub fn for_writing(path: &Path) -> Result<Self, IoError> {
        match Self::from_path(path) {
            Ok(CloudFormat::Stl | CloudFormat::Las) | Err(_) => Err(IoError::UnknownFormat {
                name: path.display().to_string(),
                ext: extension(path),
                known: CLOUD_OUT_EXTENSIONS,
            }),
            Ok(f) => Ok(f),
        }
    }
}

/// The extension of `path` in lower case (empty when it has none).
fn extension(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// Writes a cloud in the format `path`'s extension names ([`CloudFormat::for_writing`], table
/// in the module docs).
///
/// Refuses to replace an existing file unless `overwrite` ([`IoError::AlreadyExists`]) and
/// writes atomically (see [`crate::io`]). An empty cloud written as text is an empty file,
/// which the readers refuse ([`IoError::Empty`]).
pub fn write_cloud(path: &Path, cloud: &PointCloud, overwrite: bool) -> Result<(), IoError> {
    let format = CloudFormat::for_writing(path)?;
    let csv = extension(path) == "csv";
    atomic_write(path, overwrite, |w| {
        cloud_body(w, cloud, format, csv).unwrap_or(Ok(()))
    })
}

/// The bytes of `cloud` as `format` (`csv`: commas between an [`CloudFormat::Xyz`] line's
/// numbers), or `None` for a format that is not written (STL, LAS).
pub(crate) fn cloud_body(
    w: &mut dyn Write,
    cloud: &PointCloud,
    format: CloudFormat,
    csv: bool,
) -> Option<std::io::Result<()>> {
    Some(match format {
        CloudFormat::Ply => cloud_ply_body(w, cloud),
        CloudFormat::Pcd => pcd_body(w, cloud),
        CloudFormat::Obj => text_body(w, cloud, "v ", " "),
        CloudFormat::Xyz if csv => text_body(w, cloud, "", ","),
        CloudFormat::Xyz => text_body(w, cloud, "", " "),
        CloudFormat::Stl | CloudFormat::Las => return None,
    })
}

/// One `{prefix}x{sep}y{sep}z` line per point, shortest round-trip decimals.
fn text_body(
    w: &mut dyn Write,
    cloud: &PointCloud,
    prefix: &str,
    sep: &str,
) -> std::io::Result<()> {
    for p in cloud.points() {
        writeln!(w, "{prefix}{}{sep}{}{sep}{}", p.x, p.y, p.z)?;
    }
    Ok(())
}

/// A binary PCD of f64 x y z.
fn pcd_body(w: &mut dyn Write, cloud: &PointCloud) -> std::io::Result<()> {
    let n = cloud.len();
    write!(
        w,
        "# .PCD v0.7 - written by blendfit\nVERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\n\
         TYPE F F F\nCOUNT 1 1 1\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\n\
         DATA binary\n"
    )?;
    for p in cloud.points() {
        for c in p.iter() {
            w.write_all(&c.to_le_bytes())?;
        }
    }
    Ok(())
}
