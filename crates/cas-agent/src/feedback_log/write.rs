//! Appending records to a log file.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use super::error::LogError;
use super::record::FeedbackRecord;

/// Appends records to a log file, one flushed line each.
#[derive(Debug)]
pub struct FeedbackLogWriter {
    file: File,
    path: PathBuf,
    written: usize,
}

impl FeedbackLogWriter {
    /// Opens `path` for appending (created if missing; existing records are kept, so a session
    /// can continue a log).
    ///
    /// # Errors
    /// [`LogError::Io`] if the file cannot be opened.
    pub fn append(path: impl AsRef<Path>) -> Result<FeedbackLogWriter, LogError> {
        let path = path.as_ref().to_path_buf();
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|source| LogError::Io {
                path: path.display().to_string(),
                source,
            })?;
        Ok(FeedbackLogWriter {
            file,
            path,
            written: 0,
        })
    }

    /// The file written to.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The records written by this writer.
    pub fn written(&self) -> usize {
        self.written
    }

    /// Writes `record` as one line and flushes it.
    ///
    /// # Errors
    /// [`LogError::Io`] if the write fails.
    pub fn write(&mut self, record: &FeedbackRecord) -> Result<(), LogError> {
        let mut line = serde_json::to_string(record).expect("a record serialises");
        line.push('\n');
        let io = |source| LogError::Io {
            path: self.path.display().to_string(),
            source,
        };
        // One write of the whole line: with O_APPEND a line is never interleaved or torn
        // except by a crash in the middle of this call.
        self.file.write_all(line.as_bytes()).map_err(io)?;
        self.file.flush().map_err(io)?;
        self.written += 1;
        Ok(())
    }
}
