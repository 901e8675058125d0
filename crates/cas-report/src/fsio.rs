//! File plumbing: strict CSV reading with `file:line` errors, and atomic writes.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::ReportError;

/// Reads `path` strictly: the header must be exactly `header`, every row must have as many fields
/// (`flexible(false)`) and deserialise into `T`. Returns each row with its 1-based line number.
pub(crate) fn read_csv<T: DeserializeOwned>(
    path: &Path,
    header: &[&str],
) -> Result<Vec<(u64, T)>, ReportError> {
    read_csv_optional_tail(path, header, 0)
}

/// [`read_csv`], also accepting a header without up to `optional` of `header`'s last columns
/// (columns added to a file format later; `T` gives them serde defaults).
pub(crate) fn read_csv_optional_tail<T: DeserializeOwned>(
    path: &Path,
    header: &[&str],
    optional: usize,
) -> Result<Vec<(u64, T)>, ReportError> {
    let file = fs::File::open(path).map_err(|e| ReportError::io(path, e))?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(false)
        .from_reader(std::io::BufReader::new(file));
    let found = reader
        .headers()
        .map_err(|e| csv_error(path, &e, None))?
        .clone();
    let accepted = (header.len().saturating_sub(optional)..=header.len())
        .any(|n| found.iter().eq(header[..n].iter().copied()));
    if !accepted {
        return Err(ReportError::Header {
            path: path.to_path_buf(),
            expected: header.join(","),
            found: found.iter().collect::<Vec<_>>().join(","),
        });
    }
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| csv_error(path, &e, Some(header)))?;
        let line = record.position().map_or(0, csv::Position::line);
        let row = record
            .deserialize::<T>(Some(&found))
            .map_err(|e| csv_error(path, &e, Some(header)))?;
        rows.push((line, row));
    }
    Ok(rows)
}

/// Turns a csv error into a [`ReportError::Row`] naming the file, line and (when known) column.
fn csv_error(path: &Path, error: &csv::Error, header: Option<&[&str]>) -> ReportError {
    match error.kind() {
        csv::ErrorKind::Io(e) => {
            ReportError::io(path, std::io::Error::new(e.kind(), e.to_string()))
        }
        csv::ErrorKind::UnequalLengths {
            pos,
            expected_len,
            len,
        } => ReportError::row(
            path,
            pos.as_ref().map(csv::Position::line),
            format!("row has {len} fields, expected {expected_len}"),
        ),
        csv::ErrorKind::Deserialize { pos, err } => {
            let column = err
                .field()
                .and_then(|i| header.and_then(|h| h.get(i as usize)))
                .map_or(String::new(), |c| format!("column `{c}`: "));
            ReportError::row(
                path,
                pos.as_ref().map(csv::Position::line),
                format!("{column}{}", err.kind()),
            )
        }
        csv::ErrorKind::Utf8 { pos, err } => ReportError::row(
            path,
            pos.as_ref().map(csv::Position::line),
            format!("invalid UTF-8: {err}"),
        ),
        _ => ReportError::row(
            path,
            error.position().map(csv::Position::line),
            error.to_string(),
        ),
    }
}

/// Serialises `rows` under `header` into CSV bytes (floats in shortest round-trip form, `None` as
/// an empty field).
pub(crate) fn csv_bytes<T: Serialize>(header: &[&str], rows: &[T]) -> Result<Vec<u8>, String> {
    let mut writer = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    writer.write_record(header).map_err(|e| e.to_string())?;
    for row in rows {
        writer.serialize(row).map_err(|e| e.to_string())?;
    }
    writer.into_inner().map_err(|e| e.to_string())
}

/// A temporary path in `path`'s directory, unique to this process and call:
/// `.NAME.PID-K.tmp`, or `.NAME.PID-K.tmp.EXT` with `keep_extension` (image encoders choose
/// the format by extension). Run directories treat hidden `.tmp` files as the runner's own.
pub(crate) fn temp_path(path: &Path, keep_extension: bool) -> PathBuf {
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

/// [`write_atomic`] with the crate's error.
pub(crate) fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    write_atomic(path, bytes).map_err(|(p, e)| ReportError::io(&p, e))
}

/// Renames `tmp` over `path`, removing `tmp` if that fails.
pub(crate) fn rename(tmp: &Path, path: &Path) -> Result<(), ReportError> {
    fs::rename(tmp, path).map_err(|e| {
        let _ = fs::remove_file(tmp);
        ReportError::io(path, e)
    })
}

/// Creates `dir` and its parents.
pub(crate) fn create_dir(dir: &Path) -> Result<(), ReportError> {
    fs::create_dir_all(dir).map_err(|e| ReportError::io(dir, e))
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
