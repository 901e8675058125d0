//! The validator's report: problems at byte offsets, turned into lines and columns.

use cas_domain::{FileError, SourceFile};

use crate::outline::Node;

/// Byte offsets to (line, column), columns counted in characters as ron counts them.
pub(super) struct Lines<'a> {
    pub(super) text: &'a str,
    starts: Vec<usize>,
}

impl<'a> Lines<'a> {
    pub(super) fn new(text: &'a str) -> Lines<'a> {
        let starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(k, _)| k + 1))
            .collect();
        Lines { text, starts }
    }

    pub(super) fn pos(&self, at: usize) -> (usize, usize) {
        let line = self.starts.partition_point(|&s| s <= at);
        let start = self.starts[line - 1];
        let at = at.min(self.text.len());
        (line, self.text[start..at].chars().count() + 1)
    }
}

/// Collects the problems of one file, each at a byte offset.
pub(super) struct Report<'a> {
    pub(super) src: &'a SourceFile,
    pub(super) lines: Lines<'a>,
    pub(super) errors: Vec<FileError>,
}

impl Report<'_> {
    pub(super) fn at(&mut self, offset: usize, message: String) {
        let pos = self.lines.pos(offset);
        self.errors.push(self.src.error_at_pos(Some(pos), message));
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
