//! Safe output: no silent overwrite, and no half-written file after an interruption.
//!
//! Every writer goes through [`atomic_write`]: the bytes go to a hidden temporary file in
//! the destination's directory (`.NAME.blendfit-PID-N.tmp`), which is flushed, synced and
//! then moved into place. Without `overwrite` the move is a hard link, which fails if the
//! destination appeared meanwhile (no race between the check and the move); on file systems
//! without hard links it falls back to check-then-rename. The temporary file is removed on
//! every error path (and on a panic inside the writer, by a drop guard).

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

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

/// Removes the temporary file unless disarmed.
struct TempGuard {
    path: Option<PathBuf>,
}

impl Drop for TempGuard {
    fn drop(&mut self) {
        if let Some(p) = self.path.take() {
            let _ = std::fs::remove_file(p);
        }
    }
}

static COUNTER: AtomicUsize = AtomicUsize::new(0);

fn unwritable(path: &Path, source: std::io::Error) -> IoError {
    IoError::Unwritable {
        path: path.to_path_buf(),
        source,
    }
}

/// Creates a fresh temporary file next to `path`.
fn create_temp(path: &Path) -> Result<(PathBuf, File), IoError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let base = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".to_string());
    let mut last_err = None;
    for _ in 0..16 {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(".{base}.blendfit-{}-{n}.tmp", std::process::id()));
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last_err = Some(e),
            Err(e) => return Err(unwritable(path, e)),
        }
    }
    Err(unwritable(
        path,
        last_err.unwrap_or_else(|| std::io::Error::other("no temp name")),
    ))
}

/// Checks the destination before any byte is written.
fn check_destination(path: &Path, overwrite: bool) -> Result<(), IoError> {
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
    let (tmp, file) = create_temp(path)?;
    let mut guard = TempGuard {
        path: Some(tmp.clone()),
    };
    let mut w = BufWriter::new(file);
    body(&mut w).map_err(|e| unwritable(path, e))?;
    let file = w
        .into_inner()
        .map_err(|e| unwritable(path, e.into_error()))?;
    file.sync_all().map_err(|e| unwritable(path, e))?;
    drop(file);
    if overwrite {
        std::fs::rename(&tmp, path).map_err(|e| unwritable(path, e))?;
        guard.path = None;
        return Ok(());
    }
    match std::fs::hard_link(&tmp, path) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Err(IoError::AlreadyExists {
            path: path.to_path_buf(),
        }),
        Err(_) => {
            check_destination(path, false)?;
            std::fs::rename(&tmp, path).map_err(|e| unwritable(path, e))?;
            guard.path = None;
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
