//! Finding where in `domain.ron` a value that parsed but means nothing was written.
//!
//! The deserialised file carries no spans, so semantic errors are located by a small lexer over
//! the text: it lists string literals, field names (`name:`) and opening brackets with their
//! 1-based line and column (in characters, as ron and `SourceFile` count), skipping comments.
//! Lookups are relative ("the 3rd string after the field `map`"), so repeated text (identical map
//! rows, the same letter in the legend and in the task) is told apart.

use std::cell::OnceCell;
use std::collections::BTreeMap;

use cas_domain::{FileError, SourceFile};

#[derive(Clone, Debug, PartialEq, Eq)]
enum Kind {
    /// A string literal; the text is its raw contents between the quotes.
    Str(String),
    /// An identifier followed by `:` (a struct field).
    Field(String),
    /// `[`.
    OpenBracket,
}

#[derive(Clone, Debug)]
struct Token {
    kind: Kind,
    line: usize,
    column: usize,
}

/// A position in the file, by token index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct At(usize);

/// The tokens of one source file, with an index per kind, so every lookup is a binary search
/// (a map with a problem in each of its rows is located in linear time).
pub(crate) struct Locator<'a> {
    file: &'a SourceFile,
    /// Lexed on first use: a file without problems is never lexed.
    tokens: OnceCell<Tokens>,
}

/// The tokens in file order and, per kind, the ascending indices of those of that kind.
struct Tokens {
    all: Vec<Token>,
    strs: Vec<usize>,
    str_by_text: BTreeMap<String, Vec<usize>>,
    fields: BTreeMap<String, Vec<usize>>,
    brackets: Vec<usize>,
}

impl Tokens {
    fn new(all: Vec<Token>) -> Tokens {
        let mut t = Tokens {
            all: Vec::new(),
            strs: Vec::new(),
            str_by_text: BTreeMap::new(),
            fields: BTreeMap::new(),
            brackets: Vec::new(),
        };
        for (i, token) in all.iter().enumerate() {
            match &token.kind {
                Kind::Str(s) => {
                    t.strs.push(i);
                    t.str_by_text.entry(s.clone()).or_default().push(i);
                }
                Kind::Field(f) => t.fields.entry(f.clone()).or_default().push(i),
                Kind::OpenBracket => t.brackets.push(i),
            }
        }
        t.all = all;
        t
    }
}

/// The `n`-th (0-based) of the ascending token indices `list` after `from`.
fn nth_after(list: &[usize], from: Option<At>, n: usize) -> Option<At> {
    let start = from.map_or(0, |At(i)| i + 1);
    let k = list.partition_point(|&t| t < start);
    list.get(k.checked_add(n)?).map(|&i| At(i))
}

impl<'a> Locator<'a> {
    pub(crate) fn new(file: &'a SourceFile) -> Locator<'a> {
        Locator {
            file,
            tokens: OnceCell::new(),
        }
    }

    fn tokens(&self) -> &Tokens {
        self.tokens
            .get_or_init(|| Tokens::new(lex(self.file.text())))
    }

    /// The first field `name` at or after `from` (the whole file if `None`).
    pub(crate) fn field(&self, from: Option<At>, name: &str) -> Option<At> {
        self.nth_field(from, name, 0)
    }

    /// The `n`-th (0-based) field `name` after `from`.
    pub(crate) fn nth_field(&self, from: Option<At>, name: &str, n: usize) -> Option<At> {
        nth_after(self.tokens().fields.get(name)?, from, n)
    }

    /// The `n`-th (0-based) string literal after `from`.
    pub(crate) fn nth_str(&self, from: Option<At>, n: usize) -> Option<At> {
        nth_after(&self.tokens().strs, from, n)
    }

    /// The first string literal with contents `text` after `from`.
    pub(crate) fn str_eq(&self, from: Option<At>, text: &str) -> Option<At> {
        nth_after(self.tokens().str_by_text.get(text)?, from, 0)
    }

    /// The `n`-th (0-based) `[` after `from`.
    pub(crate) fn nth_bracket(&self, from: Option<At>, n: usize) -> Option<At> {
        nth_after(&self.tokens().brackets, from, n)
    }

    /// The (line, column) of `at`, `shift` characters to the right.
    pub(crate) fn pos_shifted(&self, at: Option<At>, shift: usize) -> Option<(usize, usize)> {
        at.map(|At(i)| {
            let t = &self.tokens().all[i];
            (t.line, t.column + shift)
        })
    }

    /// The (line, column) of `at`.
    pub(crate) fn pos(&self, at: Option<At>) -> Option<(usize, usize)> {
        self.pos_shifted(at, 0)
    }

    /// An error at `at` (or about the whole file if `None`).
    pub(crate) fn error(&self, at: Option<At>, message: impl Into<String>) -> FileError {
        self.error_shifted(at, 0, message)
    }

    /// An error `shift` characters to the right of the start of `at`.
    pub(crate) fn error_shifted(
        &self,
        at: Option<At>,
        shift: usize,
        message: impl Into<String>,
    ) -> FileError {
        match at {
            Some(At(i)) => FileError {
                file: self.file.name().to_string(),
                line: self.tokens().all[i].line,
                column: self.tokens().all[i].column + shift,
                message: message.into(),
            },
            None => self.file.error(message),
        }
    }
}

/// Line and column bookkeeping over byte offsets that only move forward. The long stretches
/// (string literals, comments) are skipped with `str::find` and counted with `chars().count()`,
/// so a 20 MB map stays cheap even in a debug build.
struct Cursor<'t> {
    text: &'t str,
    i: usize,
    line: usize,
    column: usize,
}

impl Cursor<'_> {
    fn advance_to(&mut self, j: usize) {
        let seg = &self.text[self.i..j];
        match seg.rfind('\n') {
            Some(k) => {
                self.line += seg.matches('\n').count();
                self.column = seg[k + 1..].chars().count() + 1;
            }
            None => self.column += seg.chars().count(),
        }
        self.i = j;
    }
}

/// The byte offset of the `"` closing a string literal whose contents start at `from` (the end
/// of the text if it is never closed).
fn closing_quote(text: &str, from: usize) -> usize {
    let bytes = text.as_bytes();
    let mut pos = from;
    while let Some(k) = text[pos..].find('"') {
        let q = pos + k;
        let backslashes = bytes[from..q]
            .iter()
            .rev()
            .take_while(|&&b| b == b'\\')
            .count();
        if backslashes % 2 == 0 {
            return q;
        }
        pos = q + 1;
    }
    text.len()
}

fn lex(text: &str) -> Vec<Token> {
    let bytes = text.as_bytes();
    let n = bytes.len();
    let mut tokens = Vec::new();
    let mut cur = Cursor {
        text,
        i: 0,
        line: 1,
        column: 1,
    };
    while cur.i < n {
        let i = cur.i;
        let b = bytes[i];
        let next = bytes.get(i + 1).copied();
        if b == b'/' && next == Some(b'/') {
            let j = text[i..].find('\n').map_or(n, |k| i + k);
            cur.advance_to(j);
        } else if b == b'/' && next == Some(b'*') {
            let j = text[i + 2..].find("*/").map_or(n, |k| i + 2 + k + 2);
            cur.advance_to(j);
        } else if b == b'"' {
            let (line, column) = (cur.line, cur.column);
            let end = closing_quote(text, i + 1);
            tokens.push(Token {
                kind: Kind::Str(text[i + 1..end].to_string()),
                line,
                column,
            });
            cur.advance_to((end + 1).min(n));
        } else if b == b'[' {
            tokens.push(Token {
                kind: Kind::OpenBracket,
                line: cur.line,
                column: cur.column,
            });
            cur.advance_to(i + 1);
        } else if b.is_ascii_alphabetic() || b == b'_' {
            let (line, column) = (cur.line, cur.column);
            let end = i + bytes[i..]
                .iter()
                .take_while(|&&c| c.is_ascii_alphanumeric() || c == b'_' || c == b'#')
                .count();
            let ident = &text[i..end];
            let after = text[end..].trim_start();
            if after.starts_with(':') && !after.starts_with("::") {
                let name = ident.strip_prefix("r#").unwrap_or(ident).to_string();
                tokens.push(Token {
                    kind: Kind::Field(name),
                    line,
                    column,
                });
            }
            cur.advance_to(end);
        } else {
            let width = text[i..].chars().next().map_or(1, char::len_utf8);
            cur.advance_to(i + width);
        }
    }
    tokens
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_fields_strings_and_brackets_skipping_comments() {
        let f = SourceFile::new(
            "t.ron",
            "// map: [\"no\"]\n(\n  map: [\"a b\", /* \"c\" */ \"a b\"],\n  task: (start: \"a\"),\n)",
        );
        let l = Locator::new(&f);
        let map = l.field(None, "map");
        assert_eq!(l.error(map, "m").to_string(), "t.ron:3:3: m");
        assert_eq!(l.error(l.nth_str(map, 1), "m").to_string(), "t.ron:3:26: m");
        assert_eq!(
            l.error_shifted(l.nth_str(map, 0), 3, "m").to_string(),
            "t.ron:3:12: m"
        );
        let task = l.field(None, "task");
        let start = l.field(task, "start");
        assert_eq!(
            l.error(l.str_eq(start, "a"), "m").to_string(),
            "t.ron:4:17: m"
        );
        assert_eq!(
            l.error(l.nth_bracket(None, 0), "m").to_string(),
            "t.ron:3:8: m"
        );
        assert_eq!(
            l.error(l.field(None, "nope"), "m").to_string(),
            "t.ron:?: m"
        );
    }
}
