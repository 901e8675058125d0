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
    /// `//` comments.
    pub fn locate(&self, needle: &str, occurrence: usize) -> Option<(usize, usize)> {
        if needle.is_empty() {
            return None;
        }
        let mut seen = 0;
        for (i, line) in self.text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            let mut from = 0;
            while let Some(k) = code[from..].find(needle) {
                if seen == occurrence {
                    return Some((i + 1, code[..from + k].chars().count() + 1));
                }
                seen += 1;
                from += k + needle.len();
            }
        }
        None
    }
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
}
