//! The error type of this crate.

use std::path::PathBuf;

use cas_domain::{DomainError, FileError};

/// Why a campus could not be loaded or a task could not be set.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CampusError {
    /// `domain.ron` is malformed or means nothing; every problem found, one per line, each as
    /// `file:line:col: message`, in file order.
    #[error("{}", render(.0))]
    Invalid(Vec<FileError>),
    /// A task names a room that is not on the map.
    #[error("unknown room `{room}` (rooms on the map: {known})")]
    UnknownRoom {
        /// The name used.
        room: String,
        /// The map's rooms, comma separated.
        known: String,
    },
    /// The task is malformed as an SSP (typically: the goal cannot be reached from the start).
    #[error("task `{start}` → `{goal}`: {source}")]
    Task {
        /// The start room.
        start: String,
        /// The goal room.
        goal: String,
        /// What the domain validator found.
        source: DomainError,
    },
    /// A file of a domain directory could not be read.
    #[error("cannot read {}: {source}", .path.display())]
    Io {
        /// The path that failed.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
}

impl CampusError {
    /// The located problems, if this is [`CampusError::Invalid`]; otherwise empty.
    pub fn problems(&self) -> &[FileError] {
        match self {
            CampusError::Invalid(errors) => errors,
            _ => &[],
        }
    }
}

fn render(errors: &[FileError]) -> String {
    errors
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("\n")
}
