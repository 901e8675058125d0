//! The workspace's one atomic file write: a temporary file beside the target, synced and
//! renamed over it. It lives here, at the bottom of every crate that writes files (the
//! report, the runner, the operator), so that none of them needs another's crate for it.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A temporary path in `path`'s directory, unique to this process and call:
/// `.NAME.PID-K.tmp`, or `.NAME.PID-K.tmp.EXT` with `keep_extension` (image encoders choose
/// the format by extension). Run directories treat hidden `.tmp` files as the runner's own.
pub fn temp_path(path: &Path, keep_extension: bool) -> PathBuf {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let k = NEXT.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let ext = match path.extension() {
        Some(e) if keep_extension => format!(".{}", e.to_string_lossy()),
        _ => String::new(),
    };
    path.with_file_name(format!(".{name}.{}-{k}.tmp{ext}", std::process::id()))
}

/// Writes `path` atomically: `write` fills a temporary file beside it (buffered), which is
/// synced and renamed over `path`, so a reader (or a run interrupted at any moment) sees
/// either the old file or the whole new one. On any failure the temporary file is removed
/// and the error names the path that failed.
///
/// The one atomic write of the workspace: every crate that replaces a file uses this (or
/// [`write_atomic`]).
///
/// # Errors
/// The path and the I/O error of the step that failed.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), (PathBuf, std::io::Error)> {
    let tmp = temp_path(path, false);
    let result = (|| {
        let mut out = std::io::BufWriter::new(fs::File::create(&tmp)?);
        write(&mut out)?;
        out.into_inner().map_err(|e| e.into_error())?.sync_all()
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err((tmp, e));
    }
    fs::rename(&tmp, path).map_err(|e| {
        let _ = fs::remove_file(&tmp);
        (path.to_path_buf(), e)
    })
}

/// [`write_atomic_with`] of `bytes`.
///
/// # Errors
/// As [`write_atomic_with`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), (PathBuf, std::io::Error)> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    /// A failed atomic write left its `.NAME.PID.tmp` behind (issue 16): whichever step fails,
    /// the temporary file goes, the target is untouched, and the error names the path.
    #[test]
    fn a_failed_atomic_write_leaves_no_temporary_file() {
        let t = tempfile::tempdir().unwrap();
        let target = t.path().join("manifest.json");
        fs::write(&target, "old").unwrap();
        // The writer fails half way.
        let (path, e) = write_atomic_with(&target, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        })
        .unwrap_err();
        assert_eq!(e.to_string(), "disk full");
        assert!(
            path.to_string_lossy().contains(".tmp"),
            "{}",
            path.display()
        );
        assert_eq!(names(t.path()), ["manifest.json"]);
        assert_eq!(fs::read_to_string(&target).unwrap(), "old");
        // The rename fails: the target is a non-empty directory.
        let dir = t.path().join("busy");
        fs::create_dir(&dir).unwrap();
        fs::write(dir.join("x"), "1").unwrap();
        let (path, _) = write_atomic(&dir, b"new").unwrap_err();
        assert_eq!(path, dir);
        assert_eq!(names(t.path()), ["busy", "manifest.json"]);
        // And a write that succeeds replaces the file whole.
        write_atomic(&target, b"new").unwrap();
        assert_eq!(fs::read_to_string(&target).unwrap(), "new");
        assert_eq!(names(t.path()), ["busy", "manifest.json"]);
    }
}
