//! Safe output: no silent overwrite, no half-written file, no write through a planted link.
//!
//! Every writer goes through [`atomic_write`]: the bytes go to a temporary file in the
//! destination's folder, created exclusively (`O_EXCL`, so a symbolic link or file planted at
//! its name is never followed or reused) under a random name `.NAME.XXXXXX.blendfit.tmp`
//! (the `tempfile` crate), flushed, synced and moved into place:
//! - without `overwrite`, by a move that fails if the destination exists (`renameat2`
//!   `RENAME_NOREPLACE`, or a hard link), so a file or link that appears meanwhile is kept;
//! - with `overwrite`, by `rename`, which replaces the destination's directory entry: a
//!   symbolic link planted there is replaced, never followed.
//!
//! The temporary file is removed on every error path and on a panic inside the writer.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::error::IoError;

/// Writes `text` to `path` (UTF-8), refusing to replace an existing file unless `overwrite`.
///
/// Errors: [`IoError::AlreadyExists`], [`IoError::IsDirectory`], [`IoError::Unwritable`].
pub fn write_text(path: &Path, text: &str, overwrite: bool) -> Result<(), IoError> {
    write_bytes(path, text.as_bytes(), overwrite)
}

/// Writes `bytes` to `path`, refusing to replace an existing file unless `overwrite`.
///
/// Errors: [`IoError::AlreadyExists`], [`IoError::IsDirectory`], [`IoError::Unwritable`].
pub fn write_bytes(path: &Path, bytes: &[u8], overwrite: bool) -> Result<(), IoError> {
    atomic_write(path, overwrite, |w| w.write_all(bytes))
}

fn unwritable(path: &Path, source: std::io::Error) -> IoError {
    IoError::Unwritable {
        path: path.to_path_buf(),
        source,
    }
}

/// The folder a path's file lives in (`.` for a bare file name).
pub(crate) fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Checks the destination's own entry (not what a link there points to) before any byte is
/// written: a folder is refused, an existing file or link is refused unless `overwrite`.
pub(crate) fn check_destination(path: &Path, overwrite: bool) -> Result<(), IoError> {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => Err(IoError::IsDirectory {
            path: path.to_path_buf(),
        }),
        Ok(_) if !overwrite => Err(IoError::AlreadyExists {
            path: path.to_path_buf(),
        }),
        _ => Ok(()),
    }
}

/// Writes through a temporary file and moves it into place (see the module docs).
pub(crate) fn atomic_write(
    path: &Path,
    overwrite: bool,
    body: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), IoError> {
    check_destination(path, overwrite)?;
    let base = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".to_string());
    let prefix = format!(".{base}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".blendfit.tmp");
    // The mode a plain `File::create` gives (0666 less the umask), not tempfile's private 0600:
    // an output is the user's file, not a secret.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    let mut tmp = builder
        .tempfile_in(folder_of(path))
        .map_err(|e| unwritable(path, e))?;
    {
        let mut w = BufWriter::new(tmp.as_file_mut());
        body(&mut w).map_err(|e| unwritable(path, e))?;
        w.flush().map_err(|e| unwritable(path, e))?;
    }
    tmp.as_file().sync_all().map_err(|e| unwritable(path, e))?;
    if overwrite {
        tmp.persist(path).map_err(|e| unwritable(path, e.error))?;
        return Ok(());
    }
    match tmp.persist_noclobber(path) {
        Ok(_) => Ok(()),
        Err(e) if e.error.kind() == std::io::ErrorKind::AlreadyExists => {
            Err(IoError::AlreadyExists {
                path: path.to_path_buf(),
            })
        }
        // A file system with neither RENAME_NOREPLACE nor hard links: check, then rename.
        Err(e) => {
            check_destination(path, false)?;
            e.file
                .persist(path)
                .map_err(|e| unwritable(path, e.error))?;
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("blendfit-io-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn entries(dir: &Path) -> usize {
        std::fs::read_dir(dir).unwrap().count()
    }

    #[test]
    fn a_failing_writer_leaves_neither_temp_nor_target() {
        let dir = scratch("failing");
        let path = dir.join("out.ply");
        let e = atomic_write(&path, false, |w| {
            w.write_all(b"half of a file")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(matches!(e, IoError::Unwritable { .. }));
        assert_eq!(entries(&dir), 0);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_panicking_writer_leaves_no_temp_and_keeps_the_old_file() {
        let dir = scratch("panicking");
        let path = dir.join("out.txt");
        std::fs::write(&path, b"old").unwrap();
        let r = std::panic::catch_unwind(|| {
            let _ = atomic_write(&path, true, |w| {
                w.write_all(b"new")?;
                panic!("interrupted")
            });
        });
        assert!(r.is_err());
        assert_eq!(entries(&dir), 1);
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
