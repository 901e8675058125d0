//! RON input files: parsing with spans, and errors that name the file, line and column.
//!
//! A file is scanned once, on the first error that needs a position (or when it is parsed,
//! for the duplicate-key check): the start of every line, the comments and the literals.
//! Positions are then found by binary search and forward search from there, so locating many
//! problems of a large file stays linear in its size.

mod duplicates;
mod entries;
mod index;
mod problems;

use std::fmt;
use std::sync::OnceLock;

use serde::de::DeserializeOwned;

pub use entries::Entries;
use index::Index;
pub use problems::{FileError, MAX_REPORTED, Problems, in_file_order};

/// A text input and the name it is reported under (usually its path).
pub struct SourceFile {
    name: String,
    text: String,
    /// Built on first use: a file without problems that is never parsed is never scanned.
    index: OnceLock<Index>,
}

impl Clone for SourceFile {
    fn clone(&self) -> SourceFile {
        SourceFile::new(self.name.clone(), self.text.clone())
    }
}

impl PartialEq for SourceFile {
    fn eq(&self, other: &SourceFile) -> bool {
        self.name == other.name && self.text == other.text
    }
}

impl Eq for SourceFile {}

impl fmt::Debug for SourceFile {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SourceFile")
            .field("name", &self.name)
            .field("text", &self.text)
            .finish_non_exhaustive()
    }
}
impl SourceFile {
    /// Wraps `text` read from `name`.
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> SourceFile {
        SourceFile {
            name: name.into(),
            text: text.into(),
            index: OnceLock::new(),
        }
    }

    /// The file's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The file's text.
    pub fn text(&self) -> &str {
        &self.text
    }

    fn index(&self) -> &Index {
        self.index.get_or_init(|| Index::build(&self.text))
    }

    /// Parses the whole file as RON into `T`; the first problem of [`SourceFile::parse_all`].
    ///
    /// # Errors
    /// As [`SourceFile::parse_all`].
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, FileError> {
        self.parse_all().map_err(|mut e| e.swap_remove(0))
    }

    /// Parses the whole file as RON into `T`, refusing a map that gives a key twice (RON would
    /// keep one of the values and drop the other silently).
    ///
    /// # Errors
    /// A [`FileError`] at the position ron reports (syntax errors, unknown fields with
    /// `deny_unknown_fields`, wrong types, missing fields), alone; or every key given twice in
    /// one map, at its second occurrence, naming the first (in file order, capped).
    pub fn parse_all<T: DeserializeOwned>(&self) -> Result<T, Vec<FileError>> {
        let value = ron::from_str(&self.text).map_err(|e| {
            vec![FileError {
                file: self.name.clone(),
                line: e.span.start.line,
                column: e.span.start.col,
                message: e.code.to_string(),
            }]
        })?;
        let duplicates = self.duplicate_keys();
        if duplicates.is_empty() {
            Ok(value)
        } else {
            Err(in_file_order(duplicates))
        }
    }

    /// An error about a value that parsed but means nothing (an unknown name, a sum that is not
    /// 1), located at the `occurrence`-th (0-based) appearance of `needle` in the text, or
    /// without a position if it does not appear.
    ///
    /// Semantic checks run on the deserialised value, which carries no spans; searching for the
    /// offending token (usually a quoted name) recovers the line a person needs.
    pub fn error_at(
        &self,
        needle: &str,
        occurrence: usize,
        message: impl Into<String>,
    ) -> FileError {
        self.error_at_pos(self.locate(needle, occurrence), message)
    }

    /// An error at `pos` (`None`: without a position).
    pub fn error_at_pos(
        &self,
        pos: Option<(usize, usize)>,
        message: impl Into<String>,
    ) -> FileError {
        let (line, column) = pos.unwrap_or((0, 0));
        FileError {
            file: self.name.clone(),
            line,
            column,
            message: message.into(),
        }
    }

    /// An error at byte offset `at` of the text (past the end: at the end; inside a character:
    /// at that character), for a loader that knows where a problem is written (from an outline
    /// of the file, as `cas-generic`'s) instead of a token to search for.
    pub fn error_at_offset(&self, at: usize, message: impl Into<String>) -> FileError {
        let mut at = at.min(self.text.len());
        while !self.text.is_char_boundary(at) {
            at -= 1;
        }
        self.error_at_pos(Some(self.position(at)), message)
    }

    /// An error about the file's value as a whole, located at its first character of code
    /// (after leading blanks and comments; line 1, column 1 for a file without code).
    pub fn error_at_start(&self, message: impl Into<String>) -> FileError {
        let index = self.index();
        let mut at = 0;
        while at < self.text.len() {
            if let Some(c) = index.comment_at(at) {
                at = c.end;
                continue;
            }
            match self.text[at..].chars().next() {
                Some(c) if c.is_whitespace() => at += c.len_utf8(),
                _ => break,
            }
        }
        self.error_at_pos(Some(self.position(at.min(self.text.len()))), message)
    }

    /// An error about the file as a whole (no position).
    pub fn error(&self, message: impl Into<String>) -> FileError {
        self.error_at_pos(None, message)
    }

    /// The 1-based (line, column) of byte offset `at` (columns count characters, as ron does).
    fn position(&self, at: usize) -> (usize, usize) {
        let starts = &self.index().line_starts;
        let line = starts.partition_point(|&s| s <= at);
        let start = starts[line - 1];
        (line, self.text[start..at].chars().count() + 1)
    }

    /// The byte offset of the 1-based (line, column) `pos`; a column past the end of its line
    /// is the line's end, a line past the end of the file the file's end.
    fn offset(&self, (line, column): (usize, usize)) -> usize {
        let starts = &self.index().line_starts;
        if line == 0 {
            return 0;
        }
        let Some(&start) = starts.get(line - 1) else {
            return self.text.len();
        };
        let end = starts.get(line).map_or(self.text.len(), |&s| s - 1);
        self.text[start..end]
            .char_indices()
            .nth(column.saturating_sub(1))
            .map_or(end, |(k, _)| start + k)
    }

    /// The verbatim appearances of `needle` outside comments, from byte `from` on.
    fn verbatim_from<'s>(
        &'s self,
        needle: &'s str,
        from: usize,
    ) -> impl Iterator<Item = usize> + 's {
        let index = self.index();
        self.text[from..]
            .match_indices(needle)
            .map(move |(at, _)| from + at)
            .filter(move |&at| index.is_code(at..at + needle.len()))
    }

    /// The byte offsets of the string literals whose decoded value is the quoted `needle`'s
    /// contents (none if `needle` is not quoted).
    fn decoded_matches<'s>(&'s self, needle: &'s str) -> impl Iterator<Item = usize> + 's {
        let name = needle.strip_prefix('"').and_then(|n| n.strip_suffix('"'));
        let index = self.index();
        let decoded = name.map(|_| index.decoded(&self.text));
        decoded
            .into_iter()
            .flat_map(|d| d.iter().enumerate())
            .filter(move |(_, v)| v.as_deref() == name)
            .map(move |(k, _)| index.strings[k].start)
    }

    /// The 1-based (line, column) of the `occurrence`-th appearance of `needle`, skipping
    /// `//` and `/* */` comments (but not `//` inside a string).
    ///
    /// A quoted needle (`"name"`, as the loaders search for names) that does not appear verbatim
    /// is also matched against the decoded value of every string literal, so a name written
    /// with escapes or spread over lines is still found.
    ///
    /// The first appearance is a forward search; later ones come from the list of all
    /// appearances, found once per needle, so asking for every occurrence in turn is linear.
    pub fn locate(&self, needle: &str, occurrence: usize) -> Option<(usize, usize)> {
        if needle.is_empty() {
            return None;
        }
        let verbatim = if occurrence == 0 {
            self.verbatim_from(needle, 0).next()
        } else {
            self.index()
                .occurrences(needle, || self.verbatim_from(needle, 0).collect())
                .get(occurrence)
                .copied()
        };
        let at = verbatim.or_else(|| self.decoded_matches(needle).nth(occurrence))?;
        Some(self.position(at))
    }

    /// The (line, column) of the first appearance of `needle` at or after `from` (comments
    /// skipped, decoded string literals matched as in [`SourceFile::locate`]), or `None`.
    ///
    /// A forward search from `from`: locating each problem after the previous one's position
    /// reads the file once.
    pub fn locate_after(&self, from: (usize, usize), needle: &str) -> Option<(usize, usize)> {
        if needle.is_empty() {
            return None;
        }
        let start = self.offset(from);
        let at = self
            .verbatim_from(needle, start)
            .next()
            .or_else(|| self.decoded_matches(needle).find(|&at| at >= start))?;
        Some(self.position(at))
    }

    /// An error located at the first appearance of `needle` at or after `from`; at `from`
    /// itself if `needle` does not appear after it; at the first appearance anywhere if `from`
    /// is `None`.
    ///
    /// The loaders search from the entry a problem belongs to (a rule's `when`, a map's key),
    /// so the line reported is the entry's, not the token's first appearance in the file.
    pub fn error_after(
        &self,
        from: Option<(usize, usize)>,
        needle: &str,
        message: impl Into<String>,
    ) -> FileError {
        let Some(from) = from else {
            return self.error_at(needle, 0, message);
        };
        let pos = self.locate_after(from, needle).unwrap_or(from);
        self.error_at_pos(Some(pos), message)
    }

    /// Errors for each of `names` (in the order they are written), located at successive
    /// appearances of the quoted name searched from `from` (see [`SourceFile::error_after`]),
    /// each with the message `message(name)`.
    pub fn names_in_order<'n>(
        &self,
        from: Option<(usize, usize)>,
        names: impl IntoIterator<Item = &'n str>,
        mut message: impl FnMut(&str) -> String,
    ) -> Vec<FileError> {
        let mut cursor = from;
        names
            .into_iter()
            .map(|name| {
                let e = self.error_after(cursor, &quoted(name), message(name));
                if let Some(pos) = e.position() {
                    cursor = Some(just_after(pos));
                }
                e
            })
            .collect()
    }
}

/// `name` in double quotes, as it appears in RON: the token a loader searches for to locate a
/// problem with a name.
pub fn quoted(name: &str) -> String {
    format!("\"{name}\"")
}

/// Just after `pos`: where to resume a search so the token found at `pos` is not found again.
pub fn just_after(pos: (usize, usize)) -> (usize, usize) {
    (pos.0, pos.1 + 1)
}

/// For an optional field written without `Some(…)` (RON requires it for an `Option` unless the
/// file enables `implicit_some`): `#[serde(default, deserialize_with =
/// "cas_domain::present")] kind: Option<String>` reads `kind: "campus"` as `Some("campus")`
/// and an absent field as `None`.
///
/// # Errors
/// The value's own deserialisation error.
pub fn present<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
where
    D: serde::Deserializer<'de>,
    T: serde::Deserialize<'de>,
{
    T::deserialize(d).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_present_field_needs_no_some() {
        #[derive(Debug, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Kind {
            #[serde(default, deserialize_with = "present")]
            kind: Option<String>,
        }
        let parse = |text: &str| SourceFile::new("k.ron", text).parse_all::<Kind>();
        assert_eq!(
            parse("(kind: \"campus\")").unwrap().kind.as_deref(),
            Some("campus")
        );
        assert_eq!(parse("()").unwrap().kind, None);
        let e = parse("(kind: 3)").unwrap_err();
        assert!(e[0].to_string().starts_with("k.ron:1:"), "{}", e[0]);
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Spec {
        name: String,
        episodes: u32,
    }

    #[test]
    fn syntax_and_schema_errors_carry_line_and_column() {
        let f = SourceFile::new("spec.ron", "(\n    name: \"x\",\n    epsiodes: 3,\n)");
        let err = f.parse::<Spec>().unwrap_err();
        assert_eq!((err.line, err.column), (3, 5));
        assert!(
            err.to_string()
                .starts_with("spec.ron:3:5: Unexpected field named `epsiodes`"),
            "{err}"
        );
        let f = SourceFile::new("spec.ron", "(\n    name: \"x\"\n    episodes: 3,\n)");
        assert!(
            f.parse::<Spec>()
                .unwrap_err()
                .to_string()
                .starts_with("spec.ron:3:")
        );
        let f = SourceFile::new("spec.ron", "(name: \"x\", episodes: -3)");
        assert!(
            f.parse::<Spec>()
                .unwrap_err()
                .to_string()
                .starts_with("spec.ron:1:")
        );
    }

    #[test]
    fn semantic_errors_are_located_by_token() {
        let f = SourceFile::new(
            "k.ron",
            "// \"blue\" here is a comment\n[\"red\",\n  \"blue\", \"blue\"]",
        );
        assert_eq!(
            f.error_at("\"blue\"", 1, "no").to_string(),
            "k.ron:3:11: no"
        );
        assert_eq!(
            f.error_at("\"green\"", 0, "absent").to_string(),
            "k.ron:?: absent"
        );
        assert_eq!(f.error("whole").to_string(), "k.ron:?: whole");
    }

    /// Found by `cargo fuzz run cas` and `feedback` (docs/reliability.md): a level name holding
    /// `//` or a line break was searched line by line with `//` cut as a comment, so its error
    /// had no line (`cas.ron:?:`).
    #[test]
    fn names_with_comment_markers_escapes_or_line_breaks_are_located() {
        let f = SourceFile::new("c.ron", "( // \"a//b\" in a comment\n  x: \"a//b\",\n)");
        assert_eq!(f.locate("\"a//b\"", 0), Some((2, 6)));
        let f = SourceFile::new("c.ron", "(\n  x: \"ver\n ified\",\n)");
        assert_eq!(f.locate("\"ver\n ified\"", 0), Some((2, 6)));
        let f = SourceFile::new(
            "c.ron",
            "/* \"q\" /* nested */ \"q\" */ (\n  x: \"\\u{71}\")",
        );
        assert_eq!(f.locate("\"q\"", 0), Some((2, 6)));
        assert_eq!(f.locate("\"q\"", 1), None);
        let f = SourceFile::new("c.ron", "(x: r#\"a//\"#, y: \"\\t\")");
        assert_eq!(f.locate("\"\t\"", 0), Some((1, 18)));
        assert_eq!(f.error_at("\"zz\"", 0, "m").to_string(), "c.ron:?: m");
    }

    #[test]
    fn errors_at_a_byte_offset_count_lines_and_characters() {
        let f = SourceFile::new("o.ron", "(\n  é: 1,\n  x: 2)\n");
        assert_eq!(f.error_at_offset(0, "m").to_string(), "o.ron:1:1: m");
        // `x` is at byte 13: line 3, after two blanks.
        assert_eq!(f.error_at_offset(13, "m").to_string(), "o.ron:3:3: m");
        // Inside `é` (bytes 4 and 5): at `é`, the third character of line 2.
        assert_eq!(f.error_at_offset(5, "m").to_string(), "o.ron:2:3: m");
        // Past the end: at the end, the empty line after the last line break.
        assert_eq!(f.error_at_offset(99, "m").to_string(), "o.ron:4:1: m");
    }

    #[test]
    fn errors_about_the_whole_value_point_at_its_start() {
        let f = SourceFile::new("d.ron", "// a comment\n/* another */\n  (x: 1)");
        assert_eq!(f.error_at_start("m").to_string(), "d.ron:3:3: m");
        assert_eq!(
            SourceFile::new("e.ron", "").error_at_start("m").to_string(),
            "e.ron:1:1: m"
        );
    }

    #[test]
    fn errors_after_an_anchor_are_located_from_it_and_names_in_turn() {
        let f = SourceFile::new(
            "r.ron",
            "[\n (when: \"x\"),\n (when: \"x\", also: \"x\"),\n]",
        );
        let second = f.locate("when", 1);
        assert_eq!(second, Some((3, 3)));
        assert_eq!(
            f.error_after(second, "\"x\"", "m").to_string(),
            "r.ron:3:9: m"
        );
        // Not after the anchor: at the anchor; no anchor: the first appearance.
        assert_eq!(
            f.error_after(second, "when", "m").to_string(),
            "r.ron:3:3: m"
        );
        assert_eq!(
            f.error_after(Some((3, 20)), "nope", "m").to_string(),
            "r.ron:3:20: m"
        );
        assert_eq!(
            f.error_after(None, "\"x\"", "m").to_string(),
            "r.ron:2:9: m"
        );
        let named = f.names_in_order(second, ["x", "x", "y"], |n| format!("unknown {n}"));
        let shown: Vec<String> = named.iter().map(ToString::to_string).collect();
        assert_eq!(
            shown,
            [
                "r.ron:3:9: unknown x",
                "r.ron:3:20: unknown x",
                "r.ron:3:21: unknown y"
            ]
        );
        assert_eq!(named[1].position(), Some((3, 20)));
        // A name not found is reported where the search stood.
        assert_eq!(named[2].position(), Some((3, 21)));
        assert_eq!(f.error("whole").position(), None);
        assert_eq!(just_after((3, 20)), (3, 21));
        assert_eq!(quoted("a b"), "\"a b\"");
    }

    #[test]
    fn occurrences_are_found_forward_from_a_position() {
        let f = SourceFile::new("k.ron", "a b\n// b\n b a b\n");
        assert_eq!(f.locate("b", 0), Some((1, 3)));
        assert_eq!(f.locate("b", 1), Some((3, 2)));
        assert_eq!(f.locate("b", 2), Some((3, 6)));
        assert_eq!(f.locate("b", 3), None);
        assert_eq!(f.locate_after((1, 4), "b"), Some((3, 2)));
        assert_eq!(f.locate_after((3, 2), "b"), Some((3, 2)));
        assert_eq!(f.locate_after((3, 3), "b"), Some((3, 6)));
        // A column past the end of its line continues on the next line.
        assert_eq!(f.locate_after((1, 99), "a"), Some((3, 4)));
        assert_eq!(f.locate_after((9, 1), "a"), None);
        assert_eq!(f.locate_after((1, 1), ""), None);
        // Columns count characters.
        let f = SourceFile::new("u.ron", "(é: \"x\", ü: \"x\")");
        assert_eq!(f.locate_after((1, 6), "\"x\""), Some((1, 13)));
    }
}
