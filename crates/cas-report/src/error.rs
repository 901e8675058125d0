//! The crate's error type.

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};

/// Everything that can go wrong while reading a run directory or writing its derived files.
///
/// Messages are lowercase and name the file (and, for a bad row, the 1-based line: the header is
/// line 1).
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file or directory could not be read, created, written or renamed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path involved.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// A file's header row is not the documented one.
    #[error("{}:1: header is `{found}`, expected `{expected}`", path.display())]
    Header {
        /// The CSV file.
        path: PathBuf,
        /// The documented header, comma-separated.
        expected: String,
        /// The header found, comma-separated (empty for an empty file).
        found: String,
    },
    /// A row is malformed (wrong number of fields, a value of the wrong type) or invalid
    /// (an out-of-range value, a duplicate, a gap, an inconsistency with another file).
    #[error("{}: {message}", Location { path, line: *line })]
    Row {
        /// The file.
        path: PathBuf,
        /// The 1-based line of the row, when the problem is in one row.
        line: Option<u64>,
        /// What is wrong.
        message: String,
    },
    /// Trials that have `done.json` but lack some of the per-trial CSV files.
    #[error("completed trials are missing files: {}", list_paths(missing))]
    MissingFiles {
        /// Every missing file (all of them, not only the first).
        missing: Vec<PathBuf>,
    },
    /// The run directory holds no completed trial.
    #[error("{}: no completed trial (no trials/trial-K/ with {})", dir.display(), crate::DONE_FILE)]
    NoTrials {
        /// The run directory.
        dir: PathBuf,
    },
    /// A computed value is not finite (an overflow in a mean or standard error).
    #[error("{what} is not finite")]
    NotFinite {
        /// Which value.
        what: String,
    },
    /// A plot could not be drawn.
    #[error("{}: cannot draw the plot: {message}", path.display())]
    Plot {
        /// The plot file.
        path: PathBuf,
        /// The drawing backend's message.
        message: String,
    },
}

impl ReportError {
    pub(crate) fn io(path: &Path, source: io::Error) -> ReportError {
        ReportError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    pub(crate) fn row(path: &Path, line: Option<u64>, message: impl Into<String>) -> ReportError {
        ReportError::Row {
            path: path.to_path_buf(),
            line,
            message: message.into(),
        }
    }
}

struct Location<'a> {
    path: &'a Path,
    line: Option<u64>,
}

impl fmt::Display for Location<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}", self.path.display()),
            None => write!(f, "{}", self.path.display()),
        }
    }
}

fn list_paths(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}
