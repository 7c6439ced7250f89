//! File formats: point-cloud readers, mesh and cloud writers, safe output files.
//!
//! # Reading
//! [`read_cloud`] picks the format from the file extension (case-insensitive):
//!
//! | extension | format | notes |
//! |---|---|---|
//! | `.ply` | PLY ascii / binary little / big endian | `vertex` x y z, other elements skipped |
//! | `.pcd` | PCD ascii / binary / binary_compressed | fields x y z, others skipped |
//! | `.xyz` `.csv` `.txt` | delimited text | first three numeric columns |
//! | `.obj` | Wavefront OBJ | `v` lines only |
//! | `.stl` | STL ascii / binary | distinct triangle vertices |
//! | `.las` `.laz` | ASPRS LAS 1.0–1.4, LAZ | x y z (scaled), other fields skipped (`las` crate) |
//!
//! A cloud from a stream (`fit -`) is read with [`read_cloud_stdin`]: its format is named, or
//! sniffed from its first bytes ([`CloudFormat::sniff`]). [`LoadedCloud::units`] holds the
//! length unit the input states ([`normalise_units`]).
//!
//! Every reader follows one contract: on any malformed input it returns a typed [`IoError`]
//! naming the file and the line (text) or byte offset (binary) — it never panics, never
//! hangs, and never allocates from a header's count more than the file's remaining bytes
//! could hold. Points with a NaN or infinite coordinate are dropped and counted in
//! [`LoadedCloud::dropped_nonfinite`]. A file without points gives an empty cloud: deciding
//! how many points are enough is the fitter's business. All parsers are hand-written; each
//! module says why the crate that could have been used was not.
//!
//! # Writing
//! [`write_mesh`] (`.obj`, `.ply`, `.stl`, `.glb`), [`write_cloud`] (`.ply`, `.pcd`, `.xyz`,
//! `.csv`, `.txt`, `.obj`), [`write_cloud_ply`], [`write_text`] and [`write_bytes`] never
//! replace an existing file unless `overwrite` is true, and write through a temporary file in
//! the same directory that is renamed into place, so an interrupted run leaves either the old
//! file or the complete new one.
//!
//! ```
//! use blendfit::io::{parse_cloud, CloudFormat};
//! let text = b"x,y,z\n0,0,0\n1,2,3\nnan,0,0\n";
//! let loaded = parse_cloud(text, CloudFormat::Xyz, "points.csv").unwrap();
//! assert_eq!(loaded.cloud.len(), 2);
//! assert_eq!(loaded.dropped_nonfinite, 1);
//! ```

mod cloud_out;
mod error;
mod gltf;
mod las;
pub mod limits;
mod lzf;
mod mesh_out;
pub mod model_file;
mod obj;
mod paths;
mod pcd;
mod ply;
mod scalar;
mod stdio;
mod stl;
mod text;
mod trace;
mod units;
mod write;
mod xyz;

use std::borrow::Cow;
use std::path::Path;

use crate::cloud::PointCloud;

pub use cloud_out::{write_cloud, CLOUD_OUT_EXTENSIONS};
pub use error::{IoError, Location};
pub use mesh_out::{write_cloud_ply, write_mesh, write_object_mesh, MeshFormat, MESH_EXTENSIONS};
pub use paths::{check_distinct, check_output, check_output_folder, same_file};
pub use stdio::{
    is_stdio, read_cloud_stdin, read_stdin, write_cloud_stdout, write_mesh_stdout,
    write_object_mesh_stdout, STDIN_NAME, STDOUT_NAME,
};
pub use trace::{parse_trace, read_trace};
pub use units::{normalise_units, MAX_UNIT_CHARS};
pub use write::{write_bytes, write_text};

/// A point-cloud file format the readers understand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum CloudFormat {
    /// Stanford PLY (`.ply`).
    Ply,
    /// Point Cloud Library PCD (`.pcd`).
    Pcd,
    /// Delimited text, one point per line (`.xyz`, `.csv`, `.txt`).
    Xyz,
    /// Wavefront OBJ (`.obj`), vertices only.
    Obj,
    /// STL (`.stl`), ASCII or binary.
    Stl,
    /// ASPRS LAS (`.las`) or its compressed form LAZ (`.laz`).
    Las,
}

/// The extensions [`CloudFormat::from_path`] understands, for messages.
pub const CLOUD_EXTENSIONS: &str = "ply, pcd, xyz, csv, txt, obj, stl, las, laz";

impl CloudFormat {
    /// The format for an extension (without the dot, any case), if known.
    pub fn from_extension(ext: &str) -> Option<Self> {
        Some(match ext.to_ascii_lowercase().as_str() {
            "ply" => CloudFormat::Ply,
            "pcd" => CloudFormat::Pcd,
            "xyz" | "csv" | "txt" => CloudFormat::Xyz,
            "obj" => CloudFormat::Obj,
            "stl" => CloudFormat::Stl,
            "las" | "laz" => CloudFormat::Las,
            _ => return None,
        })
    }

    /// The format a stream's first bytes show, if they show one: PLY starts with the line
    /// `ply`, PCD with `# .PCD` or `VERSION` (after any comment lines), LAS/LAZ with `LASF`.
    /// Text formats (XYZ, OBJ, ASCII STL) and binary STL have no such mark: `None`.
    pub fn sniff(bytes: &[u8]) -> Option<Self> {
        let b = text::strip_bom(bytes);
        if las::is_las(b) {
            return Some(CloudFormat::Las);
        }
        let first = b.split(|&c| c == b'\n').next().unwrap_or(b);
        let first = first.strip_suffix(b"\r").unwrap_or(first);
        if first == b"ply" {
            return Some(CloudFormat::Ply);
        }
        let mut lines = b
            .split(|&c| c == b'\n')
            .map(|l| l.trim_ascii_start())
            .filter(|l| !l.is_empty());
        let pcd = lines.find(|l| !l.starts_with(b"#") || l.starts_with(b"# .PCD"))?;
        (pcd.starts_with(b"# .PCD") || pcd.starts_with(b"VERSION")).then_some(CloudFormat::Pcd)
    }

    /// The format named by a path's extension, or [`IoError::UnknownFormat`].
    pub fn from_path(path: &Path) -> Result<Self, IoError> {
        let ext = path.extension().map(|e| e.to_string_lossy().into_owned());
        let ext = ext.unwrap_or_default();
        Self::from_extension(&ext).ok_or_else(|| IoError::UnknownFormat {
            name: path.display().to_string(),
            ext,
            known: CLOUD_EXTENSIONS,
        })
    }
}

/// A cloud read from a file, with what the reader had to leave out.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedCloud {
    /// The finite points, in file order, in the file's units and frame.
    pub cloud: PointCloud,
    /// How many points had a NaN or infinite coordinate and were dropped.
    pub dropped_nonfinite: usize,
    /// The format the file was read as.
    pub format: CloudFormat,
    /// The length unit the file states for its coordinates, normalised
    /// ([`normalise_units`]): a PLY `comment units NAME` or PCD `# units NAME` header line,
    /// a LAS projected CRS in metres. `None` when the file states none.
    pub units: Option<String>,
}

/// Reads a point cloud, choosing the format by the file's extension.
///
/// Errors: [`IoError::NotFound`], [`IoError::IsDirectory`], [`IoError::Unreadable`],
/// [`IoError::UnknownFormat`], then whatever [`parse_cloud`] reports. `name` in parse errors
/// is the path as given.
pub fn read_cloud(path: &Path) -> Result<LoadedCloud, IoError> {
    let bytes = read_regular_file(path, limits::MAX_CLOUD_BYTES, "point cloud")?;
    let format = CloudFormat::from_path(path)?;
    parse_cloud_cow(Cow::Owned(bytes), format, &path.display().to_string())
}

/// Reads a point cloud as `format` when given, else as its extension names
/// ([`read_cloud`]).
pub fn read_cloud_as(path: &Path, format: Option<CloudFormat>) -> Result<LoadedCloud, IoError> {
    let Some(format) = format else {
        return read_cloud(path);
    };
    let bytes = read_regular_file(path, limits::MAX_CLOUD_BYTES, "point cloud")?;
    parse_cloud_cow(Cow::Owned(bytes), format, &path.display().to_string())
}

/// Parses a point cloud held in memory (used by [`read_cloud`], the fuzzers and tests).
///
/// `name` is only used in error messages. An input of zero bytes is [`IoError::Empty`].
pub fn parse_cloud(bytes: &[u8], format: CloudFormat, name: &str) -> Result<LoadedCloud, IoError> {
    parse_cloud_cow(Cow::Borrowed(bytes), format, name)
}

/// [`parse_cloud`] of bytes borrowed or owned: the LAS reader takes owned bytes, so a file's
/// bytes read here are handed over, not copied.
pub(crate) fn parse_cloud_cow(
    data: Cow<'_, [u8]>,
    format: CloudFormat,
    name: &str,
) -> Result<LoadedCloud, IoError> {
    let bytes: &[u8] = &data;
    if bytes.is_empty() {
        return Err(IoError::Empty {
            name: name.to_string(),
        });
    }
    let (points, units) = match format {
        CloudFormat::Ply => (
            ply::parse(bytes, name)?,
            units::header_units(bytes, b"comment", b"end_header"),
        ),
        CloudFormat::Pcd => (
            pcd::parse(bytes, name)?,
            units::header_units(bytes, b"#", b"DATA"),
        ),
        CloudFormat::Xyz => (xyz::parse(bytes, name)?, None),
        CloudFormat::Obj => (obj::parse(bytes, name)?, None),
        CloudFormat::Stl => (stl::parse(bytes, name)?, None),
        CloudFormat::Las => las::parse(data.into_owned(), name)?,
    };
    let (cloud, dropped_nonfinite) = PointCloud::from_points_dropping_nonfinite(points);
    Ok(LoadedCloud {
        cloud,
        dropped_nonfinite,
        format,
        units,
    })
}

/// Reads a whole regular file of at most `limit` bytes; `what` names the kind of file in the
/// [`IoError::TooLarge`] message.
///
/// What is not a regular file (a FIFO, a device, a socket) is refused before it is opened, so
/// a reader never blocks on a pipe nor reads `/dev/zero` until memory runs out. A file that
/// grows past `limit` while it is read is refused too: at most `limit + 1` bytes are read.
///
/// Errors: [`IoError::NotFound`], [`IoError::IsDirectory`], [`IoError::Unsupported`],
/// [`IoError::TooLarge`], [`IoError::Unreadable`].
pub fn read_regular_file(path: &Path, limit: u64, what: &'static str) -> Result<Vec<u8>, IoError> {
    use std::io::Read;
    let unreadable = |source| IoError::Unreadable {
        path: path.to_path_buf(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => IoError::NotFound {
            path: path.to_path_buf(),
        },
        _ => unreadable(e),
    })?;
    if meta.is_dir() {
        return Err(IoError::IsDirectory {
            path: path.to_path_buf(),
        });
    }
    if !meta.is_file() {
        return Err(IoError::Unsupported {
            name: path.display().to_string(),
            what: "reading a device, FIFO or socket (not a regular file)".to_string(),
        });
    }
    let too_large = |size| IoError::TooLarge {
        path: path.to_path_buf(),
        size,
        limit,
        what,
    };
    if meta.len() > limit {
        return Err(too_large(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(unreadable)?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(unreadable)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}
