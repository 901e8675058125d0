//! Why a log could not be written, read or used.

/// Why a log could not be written, read or used.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A line is not a valid record, or names something the domain does not have.
    #[error("{path}:{line}: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// The line, 1-based.
        line: usize,
        /// What is wrong, naming the field.
        message: String,
    },
}
