//! File plumbing: strict CSV reading with `file:line` errors, and the crate's errors around
//! the workspace's atomic write ([`cas_domain::write_atomic`]).

use std::fs;
use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;

use cas_domain::write_atomic;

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
