//! The validator's report: problems at byte offsets, located by `SourceFile`.

use cas_domain::{FileError, SourceFile};

use crate::outline::Node;

/// Collects the problems of one file, each at a byte offset.
pub(super) struct Report<'a> {
    pub(super) src: &'a SourceFile,
    pub(super) errors: Vec<FileError>,
}

impl<'a> Report<'a> {
    /// A report on `src`, empty.
    pub(super) fn new(src: &'a SourceFile) -> Report<'a> {
        Report {
            src,
            errors: Vec::new(),
        }
    }

    /// A problem written at byte `offset` of the file (`file:line:col`, as `SourceFile` counts).
    pub(super) fn at(&mut self, offset: usize, message: String) {
        self.errors.push(self.src.error_at_offset(offset, message));
    }
}

/// The offset of a node, or of `fallback` when the outline has none.
pub(super) fn start(node: Option<&Node>, fallback: usize) -> usize {
    node.map_or(fallback, |n| n.start)
}

/// `name` listed with its known alternatives, for "unknown …" messages.
pub(super) fn known<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    names
        .into_iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
}
