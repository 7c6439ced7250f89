//! The one error type of the file-format layer.

use std::fmt;
use std::path::PathBuf;

/// Where in a file a problem was found.
///
/// Text formats report 1-based line (and, where it helps, 1-based column) numbers; binary
/// formats report the 0-based byte offset from the start of the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Location {
    /// A 1-based line number.
    Line(usize),
    /// A 1-based line number and a 1-based column (the index of the value on the line).
    LineColumn {
        /// 1-based line number.
        line: usize,
        /// 1-based column: which whitespace/comma separated value on the line.
        column: usize,
    },
    /// A 0-based byte offset from the start of the file.
    Byte(u64),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::LineColumn { line, column } => write!(f, "line {line}, column {column}"),
            Location::Byte(b) => write!(f, "byte {b}"),
        }
    }
}

/// Everything that can go wrong reading or writing a file.
///
/// Every variant names the file (`name` is the path as given, or the name passed to
/// [`crate::io::parse_cloud`]); parse errors also say where ([`Location`]) and what is wrong.
/// Readers never panic on bad input: every malformed input ends in one of these.
///
/// ```
/// use blendfit::io::{parse_cloud, CloudFormat, IoError, Location};
/// let ply = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n";
/// let e = parse_cloud(ply, CloudFormat::Ply, "points.ply").unwrap_err();
/// assert!(matches!(e, IoError::BadHeader { at: Location::Line(4), .. }));
/// assert_eq!(e.to_string(), "points.ply: line 4: property type 'float128' is not a PLY type");
///
/// let huge = b"ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n\
///              property float x\nproperty float y\nproperty float z\nend_header\n";
/// let e = parse_cloud(huge, CloudFormat::Ply, "huge.ply").unwrap_err();
/// assert!(matches!(e, IoError::Truncated { .. }));
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum IoError {
    /// The path does not exist.
    #[error("{}: no such file", path.display())]
    NotFound {
        /// The path that was asked for.
        path: PathBuf,
    },
    /// The path is a directory where a file was expected.
    #[error("{}: is a directory, not a file", path.display())]
    IsDirectory {
        /// The directory.
        path: PathBuf,
    },
    /// The operating system refused to read the file (permissions, I/O error, …).
    #[error("{}: cannot read: {source}", path.display())]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The operating system refused to write the file (permissions, disk full, …).
    #[error("{}: cannot write: {source}", path.display())]
    Unwritable {
        /// The file being written.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The output exists and overwriting was not asked for.
    #[error("{}: already exists (use --force to overwrite it)", path.display())]
    AlreadyExists {
        /// The existing file.
        path: PathBuf,
    },
    /// The file extension names no format this crate reads or writes.
    #[error("{name}: unknown file extension '{ext}' (known: {known})")]
    UnknownFormat {
        /// The file.
        name: String,
        /// The extension found (empty when there is none).
        ext: String,
        /// The extensions that are understood, comma separated.
        known: &'static str,
    },
    /// A stream's format was not named and cannot be told from its first bytes
    /// ([`crate::io::CloudFormat::sniff`]).
    #[error(
        "{name}: cannot tell the point-cloud format from the first bytes (PLY starts with \
         'ply', PCD with '# .PCD' or 'VERSION', LAS/LAZ with 'LASF'); name it with --format \
         (known: {known})"
    )]
    FormatNotShown {
        /// The stream (`<stdin>`).
        name: String,
        /// The formats that can be named.
        known: &'static str,
    },
    /// The file has no bytes at all.
    #[error("{name}: the file is empty")]
    Empty {
        /// The file.
        name: String,
    },
    /// The header (PLY, PCD) or the file's opening is malformed.
    #[error("{name}: {at}: {why}")]
    BadHeader {
        /// The file.
        name: String,
        /// Where.
        at: Location,
        /// What is wrong.
        why: String,
    },
    /// The file ends before the data its header (or its syntax) promises.
    #[error("{name}: {at}: file ends early: expected {expected}, found {found}")]
    Truncated {
        /// The file.
        name: String,
        /// Where the missing data should have been.
        at: Location,
        /// What was expected, e.g. "4000000000 vertices (48000000000 bytes)".
        expected: String,
        /// What was there instead, e.g. "28 bytes".
        found: String,
    },
    /// A value could not be read as what it should be.
    #[error("{name}: {at}: bad value '{token}': {why}")]
    BadValue {
        /// The file.
        name: String,
        /// Where.
        at: Location,
        /// The offending text (lossily decoded, at most 40 characters).
        token: String,
        /// What was expected.
        why: String,
    },
    /// A valid file that uses a feature this crate does not read.
    #[error("{name}: {what} is not supported")]
    Unsupported {
        /// The file.
        name: String,
        /// The feature.
        what: String,
    },
    /// Two counts that must agree do not (header vs. data, values on a line, …).
    #[error("{name}: {at}: {what}: expected {expected}, found {found}")]
    CountMismatch {
        /// The file.
        name: String,
        /// Where.
        at: Location,
        /// What is counted.
        what: String,
        /// The count the header or the format requires.
        expected: u64,
        /// The count found.
        found: u64,
    },
    /// The file is larger than the reader accepts (see [`crate::io::limits`]).
    #[error("{}: {size} bytes, more than the {limit} bytes a {what} may have", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its size in bytes.
        size: u64,
        /// The most this reader reads, in bytes.
        limit: u64,
        /// What kind of file it was read as ("point cloud", "model file", "trace").
        what: &'static str,
    },
    /// An output's folder does not exist, or is not a folder.
    #[error("{}: cannot write there: {folder} {why}", path.display())]
    NoFolder {
        /// The output file.
        path: PathBuf,
        /// The folder that should hold it.
        folder: String,
        /// "does not exist" or "is not a folder".
        why: &'static str,
    },
    /// An output would replace one of the command's inputs (refused even with `--force`).
    #[error("{}: {output} would overwrite the input {}", path.display(), input.display())]
    OutputIsInput {
        /// The output as given.
        path: PathBuf,
        /// What the caller calls this output (e.g. "--mesh").
        output: String,
        /// The input it resolves to.
        input: PathBuf,
    },
    /// Two outputs resolve to one file: the second would replace the first.
    #[error("{}: both {first} and {second} would write this file", path.display())]
    OutputsCollide {
        /// The second output as given.
        path: PathBuf,
        /// What the caller calls the first output.
        first: String,
        /// What the caller calls the second output.
        second: String,
    },
    /// A mesh handed to a writer breaks the [`crate::mesh::TriMesh`] invariants.
    #[error("{}: cannot write this mesh: {why}", path.display())]
    InvalidMesh {
        /// The output file.
        path: PathBuf,
        /// What is wrong with the mesh.
        why: String,
    },
}

/// Shortens a token for an error message: lossy UTF-8, at most 40 characters.
pub(crate) fn token_text(bytes: &[u8]) -> String {
    let s = String::from_utf8_lossy(bytes);
    let mut out: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        out.push('…');
    }
    out
}
