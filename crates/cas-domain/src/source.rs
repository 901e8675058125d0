//! RON input files: parsing with spans, and errors that name the file, line and column.

use serde::de::DeserializeOwned;

/// A text input and the name it is reported under (usually its path).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SourceFile {
    name: String,
    text: String,
}

/// An error in an input file, located at a line and column (1-based) where known.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{}: {message}", location(*line, *column))]
pub struct FileError {
    /// The file's name or path.
    pub file: String,
    /// The 1-based line, 0 when unknown.
    pub line: usize,
    /// The 1-based column, 0 when unknown.
    pub column: usize,
    /// What is wrong and what was expected.
    pub message: String,
}

fn location(line: usize, column: usize) -> String {
    match (line, column) {
        (0, _) => "?".to_string(),
        (l, 0) => l.to_string(),
        (l, c) => format!("{l}:{c}"),
    }
}

/// Reports at most this many problems of one file, then one line saying how many more.
pub const MAX_REPORTED: usize = 100;

/// `errors` in file order (by line and column, stably, so problems at one position keep the
/// order they were found in; problems without a position last), capped at [`MAX_REPORTED`]
/// plus one unlocated line `… and N more problems`.
///
/// Loaders that report every problem at once return this, so a person reads them top to
/// bottom and a file with thousands of broken rules still gives a short message.
pub fn in_file_order(mut errors: Vec<FileError>) -> Vec<FileError> {
    errors.sort_by_key(|e| (e.line == 0, e.line, e.column));
    if errors.len() > MAX_REPORTED {
        let more = errors.len() - MAX_REPORTED;
        let file = errors[0].file.clone();
        errors.truncate(MAX_REPORTED);
        errors.push(FileError {
            file,
            line: 0,
            column: 0,
            message: format!("… and {more} more problems"),
        });
    }
    errors
}

impl SourceFile {
    /// Wraps `text` read from `name`.
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> SourceFile {
        SourceFile {
            name: name.into(),
            text: text.into(),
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

    /// Parses the whole file as RON into `T`.
    ///
    /// # Errors
    /// A [`FileError`] at the position ron reports (syntax errors, unknown fields with
    /// `deny_unknown_fields`, wrong types, missing fields).
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, FileError> {
        ron::from_str(&self.text).map_err(|e| FileError {
            file: self.name.clone(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })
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
        let (line, column) = self.locate(needle, occurrence).unwrap_or((0, 0));
        FileError {
            file: self.name.clone(),
            line,
            column,
            message: message.into(),
        }
    }

    /// An error about the file's value as a whole, located at its first character of code
    /// (after leading blanks and comments; line 1, column 1 for a file without code).
    pub fn error_at_start(&self, message: impl Into<String>) -> FileError {
        let (code, _) = scan(&self.text);
        let at = self
            .text
            .char_indices()
            .find(|&(k, c)| code[k] && !c.is_whitespace())
            .map_or(0, |(k, _)| k);
        let before = &self.text[..at];
        let line_start = before.rfind('\n').map_or(0, |k| k + 1);
        FileError {
            file: self.name.clone(),
            line: before.matches('\n').count() + 1,
            column: before[line_start..].chars().count() + 1,
            message: message.into(),
        }
    }

    /// An error about the file as a whole (no position).
    pub fn error(&self, message: impl Into<String>) -> FileError {
        FileError {
            file: self.name.clone(),
            line: 0,
            column: 0,
            message: message.into(),
        }
    }

    /// The 1-based (line, column) of the `occurrence`-th appearance of `needle`, skipping
    /// `//` and `/* */` comments (but not `//` inside a string).
    ///
    /// A quoted needle (`"name"`, as the loaders search for names) that does not appear verbatim
    /// is also matched against the decoded value of every string literal, so a name written
    /// with escapes or spread over lines is still found.
    pub fn locate(&self, needle: &str, occurrence: usize) -> Option<(usize, usize)> {
        if needle.is_empty() {
            return None;
        }
        let (code, literals) = scan(&self.text);
        let verbatim = self
            .text
            .match_indices(needle)
            .map(|(at, _)| at)
            .filter(|&at| code[at..at + needle.len()].iter().all(|&c| c));
        let at = match verbatim.clone().nth(occurrence) {
            Some(at) => Some(at),
            None => {
                let name = needle.strip_prefix('"').and_then(|n| n.strip_suffix('"'));
                name.and_then(|name| {
                    literals
                        .iter()
                        .filter(|r| {
                            ron::from_str::<String>(&self.text[(*r).clone()])
                                .is_ok_and(|v| v == name)
                        })
                        .nth(occurrence)
                        .map(|r| r.start)
                })
            }
        }?;
        let before = &self.text[..at];
        let line = before.matches('\n').count() + 1;
        let line_start = before.rfind('\n').map_or(0, |k| k + 1);
        Some((line, before[line_start..].chars().count() + 1))
    }
}

/// For each byte of `text`, whether it is code (not in a comment); and the byte ranges of the
/// string literals (quotes included), for RON's lexical rules: `//` and nested `/* */`
/// comments, `"…"` with `\` escapes, raw `r#"…"#` strings, `'…'` characters.
fn scan(text: &str) -> (Vec<bool>, Vec<std::ops::Range<usize>>) {
    let b = text.as_bytes();
    let mut code = vec![true; b.len()];
    let mut literals = Vec::new();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                let end = b[i..]
                    .iter()
                    .position(|&c| c == b'\n')
                    .map_or(b.len(), |k| i + k);
                code[i..end].fill(false);
                i = end;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                let (mut depth, mut j) = (1, i + 2);
                while j < b.len() && depth > 0 {
                    if b[j] == b'/' && b.get(j + 1) == Some(&b'*') {
                        depth += 1;
                        j += 2;
                    } else if b[j] == b'*' && b.get(j + 1) == Some(&b'/') {
                        depth -= 1;
                        j += 2;
                    } else {
                        j += 1;
                    }
                }
                code[i..j].fill(false);
                i = j;
            }
            b'"' => {
                let mut j = i + 1;
                while j < b.len() && b[j] != b'"' {
                    j += if b[j] == b'\\' { 2 } else { 1 };
                }
                let end = (j + 1).min(b.len());
                literals.push(i..end);
                i = end;
            }
            b'r' if (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_'))
                && matches!(b.get(i + 1), Some(b'#' | b'"')) =>
            {
                let hashes = b[i + 1..].iter().take_while(|&&c| c == b'#').count();
                if b.get(i + 1 + hashes) != Some(&b'"') {
                    i += 1;
                    continue;
                }
                let mut close = vec![b'"'];
                close.extend(std::iter::repeat_n(b'#', hashes));
                let body = i + 2 + hashes;
                let end = b[body..]
                    .windows(close.len())
                    .position(|w| w == close.as_slice())
                    .map_or(b.len(), |k| body + k + close.len());
                literals.push(i..end);
                i = end;
            }
            b'\'' => {
                // A character literal ('x', '\n', '"'); a lone quote is left to ron to reject.
                let len = if b.get(i + 1) == Some(&b'\\') { 4 } else { 3 };
                match b[i + 1..].iter().take(len).position(|&c| c == b'\'') {
                    Some(k) if k > 0 => i += k + 2,
                    _ => i += 1,
                }
            }
            _ => i += 1,
        }
    }
    (code, literals)
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn problems_are_reported_in_file_order_and_capped() {
        let f = SourceFile::new("k.ron", "a\nb\nc");
        let e = |line: usize, column: usize, m: &str| FileError {
            line,
            column,
            ..f.error(m)
        };
        let sorted = in_file_order(vec![
            e(0, 0, "whole"),
            e(3, 1, "c"),
            e(1, 2, "a2"),
            e(1, 2, "a2 again"),
            e(1, 1, "a1"),
        ]);
        let messages: Vec<&str> = sorted.iter().map(|e| e.message.as_str()).collect();
        assert_eq!(messages, ["a1", "a2", "a2 again", "c", "whole"]);
        let many = in_file_order((1..=MAX_REPORTED + 5).map(|l| e(l, 1, "x")).collect());
        assert_eq!(many.len(), MAX_REPORTED + 1);
        assert_eq!(many[MAX_REPORTED - 1].line, MAX_REPORTED);
        assert_eq!(
            many[MAX_REPORTED].to_string(),
            "k.ron:?: … and 5 more problems"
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
    fn errors_about_the_whole_value_point_at_its_start() {
        let f = SourceFile::new("d.ron", "// a comment\n/* another */\n  (x: 1)");
        assert_eq!(f.error_at_start("m").to_string(), "d.ron:3:3: m");
        assert_eq!(
            SourceFile::new("e.ron", "").error_at_start("m").to_string(),
            "e.ron:1:1: m"
        );
    }
}
