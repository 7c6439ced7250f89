//! Output paths checked before any work is done: that each can be written, and that none
//! lands on an input or on another output.
//!
//! Two paths name the same file when the file system says so, not when their strings match:
//! `in.ply`, `./sub/../in.ply`, a hard link to it and a symbolic link to it are one file.
//! [`same_file`] compares
//! - the entries: the canonical folder joined with the file name (so `out.obj` and
//!   `./out.obj` collide even before either exists), and
//! - the files they resolve to, by device and inode (Unix) or canonical path (elsewhere).
//!
//! Neither opens a file (opening a FIFO would block), which is why the `same-file` crate,
//! which opens both paths, is not used.

use std::path::{Path, PathBuf};

use super::error::IoError;
use super::write::{check_destination, folder_of};

/// Where a path's file is, as far as the file system tells without opening anything.
#[derive(Debug, PartialEq, Eq)]
struct Place {
    /// The canonical folder joined with the file name, if the folder exists.
    entry: Option<PathBuf>,
    /// The file the path resolves to (following links), if it exists.
    file: Option<FileId>,
}

#[cfg(unix)]
type FileId = (u64, u64);
#[cfg(not(unix))]
type FileId = PathBuf;

#[cfg(unix)]
fn file_id(path: &Path) -> Option<FileId> {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(path).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn file_id(path: &Path) -> Option<FileId> {
    std::fs::canonicalize(path).ok()
}

fn place(path: &Path) -> Place {
    let entry = match path.file_name() {
        Some(name) => std::fs::canonicalize(folder_of(path))
            .ok()
            .map(|d| d.join(name)),
        None => std::fs::canonicalize(path).ok(),
    };
    Place {
        entry,
        file: file_id(path),
    }
}

/// Whether `a` and `b` name the same file or the same directory entry (see the module docs).
///
/// Paths whose folder does not exist compare by their entries only where both resolve, so two
/// outputs in a missing folder are told apart by [`check_output`], which refuses both.
pub fn same_file(a: &Path, b: &Path) -> bool {
    let (a, b) = (place(a), place(b));
    (a.entry.is_some() && a.entry == b.entry) || (a.file.is_some() && a.file == b.file)
}

/// Checks that `outputs` are all different files and none of them is one of `inputs`.
///
/// Each item is `(label, path)`; the labels (e.g. `"--mesh"`, `"input"`) name them in the
/// error. Writing over an input is refused whatever `--force` says: the input would be lost
/// if the fit then failed, and a fit that replaces its own data cannot be repeated.
///
/// Errors: [`IoError::OutputIsInput`], [`IoError::OutputsCollide`].
pub fn check_distinct(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> Result<(), IoError> {
    for (k, (label, out)) in outputs.iter().enumerate() {
        if let Some((_, input)) = inputs.iter().find(|(_, i)| same_file(out, i)) {
            return Err(IoError::OutputIsInput {
                path: out.to_path_buf(),
                output: label.to_string(),
                input: input.to_path_buf(),
            });
        }
        if let Some((first, _)) = outputs[..k].iter().find(|(_, o)| same_file(out, o)) {
            return Err(IoError::OutputsCollide {
                path: out.to_path_buf(),
                first: first.to_string(),
                second: label.to_string(),
            });
        }
    }
    Ok(())
}

/// Checks, before any work, that the writers could write `path`: its folder exists, is a
/// folder and takes a new file; the path is not a folder; and it does not exist (as a file or
/// a link, even a dangling one) unless `overwrite`.
///
/// The folder is tried by creating and removing an exclusive temporary file in it, the same
/// operation the writers start with (permission bits alone do not tell: a read-only mount, or
/// root, who ignores them).
///
/// Errors: [`IoError::NoFolder`], [`IoError::IsDirectory`], [`IoError::AlreadyExists`],
/// [`IoError::Unwritable`].
pub fn check_output(path: &Path, overwrite: bool) -> Result<(), IoError> {
    check_destination(path, overwrite)?;
    let folder = folder_of(path);
    let no_folder = |why| IoError::NoFolder {
        path: path.to_path_buf(),
        folder: folder.display().to_string(),
        why,
    };
    match std::fs::metadata(&folder) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => return Err(no_folder("is not a folder")),
        Err(_) => return Err(no_folder("does not exist")),
    }
    try_folder(path, &folder)
}

/// Checks, before any work, that `dir` can be made (if missing) and written into: it is a
/// folder, or its nearest existing ancestor is a writable folder.
///
/// Errors: [`IoError::NoFolder`], [`IoError::Unwritable`].
pub fn check_output_folder(dir: &Path) -> Result<(), IoError> {
    let mut folder = dir.to_path_buf();
    loop {
        match std::fs::metadata(&folder) {
            Ok(m) if m.is_dir() => return try_folder(dir, &folder),
            Ok(_) => {
                return Err(IoError::NoFolder {
                    path: dir.to_path_buf(),
                    folder: folder.display().to_string(),
                    why: "is not a folder",
                })
            }
            Err(_) => match folder.parent() {
                Some(p) if !p.as_os_str().is_empty() => folder = p.to_path_buf(),
                Some(_) if folder != Path::new(".") => folder = PathBuf::from("."),
                _ => {
                    return Err(IoError::NoFolder {
                        path: dir.to_path_buf(),
                        folder: folder.display().to_string(),
                        why: "does not exist",
                    })
                }
            },
        }
    }
}

/// Creates and removes an exclusive temporary file in `folder` (for `path`'s sake).
fn try_folder(path: &Path, folder: &Path) -> Result<(), IoError> {
    tempfile::Builder::new()
        .prefix(".blendfit-probe.")
        .tempfile_in(folder)
        .map(drop)
        .map_err(|source| IoError::Unwritable {
            path: path.to_path_buf(),
            source,
        })
}
