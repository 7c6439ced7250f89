//! `-` for a single stream: a cloud read from standard input, a mesh, cloud or file written
//! to standard output.
//!
//! Standard input is read like a file ([`super::read_regular_file`]): at most
//! [`MAX_CLOUD_BYTES`](super::limits::MAX_CLOUD_BYTES) bytes, more is refused
//! ([`IoError::TooLarge`]). Errors name the stream [`STDIN_NAME`] or [`STDOUT_NAME`].

use std::borrow::Cow;
use std::io::{Read, Write};
use std::path::Path;

use super::error::IoError;
use super::mesh_out::{check_mesh, mesh_body, MeshFormat};
use super::model_file::bytes_sha256;
use super::{cloud_out, limits, parse_cloud_cow, CloudFormat, LoadedCloud, CLOUD_EXTENSIONS};
use crate::cloud::PointCloud;
use crate::mesh::TriMesh;

/// The name standard input goes by in messages.
pub const STDIN_NAME: &str = "<stdin>";
/// The name standard output goes by in messages.
pub const STDOUT_NAME: &str = "<stdout>";

/// Whether a path given on the command line is `-`, the standard stream.
pub fn is_stdio(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// All of `r`, at most `limit` bytes; more is [`IoError::TooLarge`] (named `name`, read as a
/// `what`: "point cloud", "model file").
pub fn read_stdin(
    mut r: impl Read,
    limit: u64,
    name: &str,
    what: &'static str,
) -> Result<Vec<u8>, IoError> {
    let mut bytes = Vec::new();
    (&mut r)
        .take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|source| IoError::Unreadable {
            path: name.into(),
            source,
        })?;
    if bytes.len() as u64 > limit {
        return Err(IoError::TooLarge {
            path: name.into(),
            size: bytes.len() as u64,
            limit,
            what,
        });
    }
    Ok(bytes)
}

/// A cloud from the bytes of standard input ([`read_stdin`]), as `format` or, without it, as
/// [`CloudFormat::sniff`] tells ([`IoError::FormatNotShown`] when it cannot). Returns the
/// cloud and the SHA-256 of the bytes read ([`bytes_sha256`]).
pub fn read_cloud_stdin(
    r: impl Read,
    format: Option<CloudFormat>,
) -> Result<(LoadedCloud, String), IoError> {
    let bytes = read_stdin(r, limits::MAX_CLOUD_BYTES, STDIN_NAME, "point cloud")?;
    if bytes.is_empty() {
        return Err(IoError::Empty {
            name: STDIN_NAME.to_string(),
        });
    }
    let format = format
        .or_else(|| CloudFormat::sniff(&bytes))
        .ok_or(IoError::FormatNotShown {
            name: STDIN_NAME.to_string(),
            known: CLOUD_EXTENSIONS,
        })?;
    let sha256 = bytes_sha256(&bytes);
    let loaded = parse_cloud_cow(Cow::Owned(bytes), format, STDIN_NAME)?;
    Ok((loaded, sha256))
}

fn unwritable(source: std::io::Error) -> IoError {
    IoError::Unwritable {
        path: STDOUT_NAME.into(),
        source,
    }
}

/// Writes a mesh as `format` to `w` (standard output), checked as [`super::write_mesh`]
/// checks it; errors name [`STDOUT_NAME`].
pub fn write_mesh_stdout(
    w: &mut dyn Write,
    mesh: &TriMesh,
    format: MeshFormat,
) -> Result<(), IoError> {
    write_object_mesh_stdout(w, mesh, None, format)
}

/// [`write_mesh_stdout`] for an object's mesh, with the part index of each face when given
/// (as [`super::write_object_mesh`] writes it).
pub fn write_object_mesh_stdout(
    w: &mut dyn Write,
    mesh: &TriMesh,
    parts: Option<&[u32]>,
    format: MeshFormat,
) -> Result<(), IoError> {
    let name = Path::new(STDOUT_NAME);
    let glb = check_mesh(name, mesh, format, parts)?;
    let mut b = std::io::BufWriter::new(w);
    match glb {
        Some(bytes) => b.write_all(&bytes),
        None => mesh_body(&mut b, mesh, format, parts),
    }
    .and_then(|()| b.flush())
    .map_err(unwritable)
}

/// Writes a cloud as `format` to `w` (standard output), as [`super::write_cloud`] writes
/// that format (STL is refused: [`IoError::UnknownFormat`]); `csv` chooses commas for
/// [`CloudFormat::Xyz`].
pub fn write_cloud_stdout(
    w: &mut dyn Write,
    cloud: &PointCloud,
    format: CloudFormat,
    csv: bool,
) -> Result<(), IoError> {
    let mut b = std::io::BufWriter::new(w);
    cloud_out::cloud_body(&mut b, cloud, format, csv)
        .ok_or_else(|| IoError::UnknownFormat {
            name: STDOUT_NAME.to_string(),
            ext: format!("{format:?}").to_ascii_lowercase(),
            known: super::CLOUD_OUT_EXTENSIONS,
        })?
        .and_then(|()| b.flush())
        .map_err(unwritable)
}
