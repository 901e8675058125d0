//! Locating semantic errors in `domain.ron`: a path of tokens, each searched after the previous.
//!
//! The deserialised file carries no spans, so an error about, say, the `reveal` of location
//! `main-street` is placed by finding `locations`, then `"main-street"` after it, then `reveal`
//! after that. Identifier tokens match only as whole words, and `//` comments are skipped.

use cas_domain::{FileError, SourceFile};

/// A (line, column) position, both 1-based.
pub(crate) type Pos = (usize, usize);

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// The first occurrence of `needle` strictly after `after` (or anywhere if `None`).
fn find_after(text: &str, needle: &str, after: Option<Pos>) -> Option<Pos> {
    if needle.is_empty() {
        return None;
    }
    let word_start = needle.chars().next().is_some_and(is_ident);
    let word_end = needle.chars().last().is_some_and(is_ident);
    for (i, line) in text.lines().enumerate() {
        let code = code_part(line);
        let mut from = 0;
        while let Some(k) = code[from..].find(needle) {
            let start = from + k;
            let end = start + needle.len();
            from = start + needle.len().max(1);
            let before_ok = !word_start || !code[..start].chars().next_back().is_some_and(is_ident);
            let after_ok = !word_end || !code[end..].chars().next().is_some_and(is_ident);
            if !(before_ok && after_ok) {
                continue;
            }
            let pos = (i + 1, code[..start].chars().count() + 1);
            if after.is_none_or(|a| pos > a) {
                return Some(pos);
            }
        }
    }
    None
}

/// The part of `line` before a `//` comment that is not inside a string.
fn code_part(line: &str) -> &str {
    let mut in_string = false;
    let mut escaped = false;
    let bytes = line.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        if in_string {
            match (escaped, b) {
                (true, _) => escaped = false,
                (false, b'\\') => escaped = true,
                (false, b'"') => in_string = false,
                _ => {}
            }
        } else if b == b'"' {
            in_string = true;
        } else if b == b'/' && bytes.get(i + 1) == Some(&b'/') {
            return &line[..i];
        }
    }
    line
}

/// Follows `path`: each token is searched after the position of the previous one. Returns the
/// position of the last token found (so a missing tail still points at the closest context).
pub(crate) fn locate_path(src: &SourceFile, path: &[&str]) -> Option<Pos> {
    let mut at: Option<Pos> = None;
    for needle in path {
        match find_after(src.text(), needle, at) {
            Some(pos) => at = Some(pos),
            None => break,
        }
    }
    at
}

/// The positions of the keys of the RON map that starts at the first `{` at or after `start`,
/// in file order (duplicates included). Keys are the strings at depth 1 followed by `:`.
pub(crate) fn map_keys_from(src: &SourceFile, start: Pos) -> Vec<Pos> {
    let mut keys = Vec::new();
    let mut depth = 0usize;
    let mut opened = false;
    for (i, line) in src.text().lines().enumerate().skip(start.0 - 1) {
        let code = code_part(line);
        let chars: Vec<char> = code.chars().collect();
        let mut c = if i + 1 == start.0 { start.1 - 1 } else { 0 };
        while c < chars.len() {
            let ch = chars[c];
            if !opened {
                if ch == '{' {
                    opened = true;
                    depth = 1;
                }
                c += 1;
                continue;
            }
            match ch {
                '"' => {
                    let begin = c;
                    c += 1;
                    while c < chars.len() && chars[c] != '"' {
                        c += if chars[c] == '\\' { 2 } else { 1 };
                    }
                    c += 1;
                    let mut k = c;
                    while k < chars.len() && chars[k].is_whitespace() {
                        k += 1;
                    }
                    if depth == 1 && chars.get(k) == Some(&':') {
                        keys.push((i + 1, begin + 1));
                    }
                    continue;
                }
                '{' | '(' | '[' => depth += 1,
                '}' | ')' | ']' => {
                    depth -= 1;
                    if depth == 0 {
                        return keys;
                    }
                }
                _ => {}
            }
            c += 1;
        }
    }
    keys
}

/// A [`FileError`] at the end of `path` (see [`locate_path`]).
pub(crate) fn error_at_path(src: &SourceFile, path: &[&str], message: String) -> FileError {
    src.error_at_pos(locate_path(src, path), message)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_follow_context_whole_words_and_skip_comments() {
        let src = SourceFile::new(
            "d.ron",
            "(\n  // reveal \"b\" in a comment\n  a: (reveals: 1, reveal: {\"b\": 1}),\n  b: (reveal: {\"b\": 2}),\n)",
        );
        assert_eq!(locate_path(&src, &["reveal"]), Some((3, 19)));
        assert_eq!(locate_path(&src, &["b:", "reveal", "\"b\""]), Some((4, 16)));
        // A missing tail keeps the last position found; nothing found at all is `None`.
        assert_eq!(locate_path(&src, &["b:", "nope"]), Some((4, 3)));
        assert_eq!(locate_path(&src, &["nope"]), None);
        assert_eq!(
            error_at_path(&src, &["nope"], "m".into()).to_string(),
            "d.ron:?: m"
        );
    }

    #[test]
    fn map_keys_are_found_structurally() {
        let src = SourceFile::new(
            "d.ron",
            "x: {\n  \"a\": {\"b\": 1, \"a\": 2}, // \"c\": 0\n  \"b\" : (\"q\"), \"a\": {}\n}",
        );
        assert_eq!(map_keys_from(&src, (1, 1)), vec![(2, 3), (3, 3), (3, 16)]);
        assert_eq!(map_keys_from(&src, (2, 6)), vec![(2, 9), (2, 17)]);
    }

    #[test]
    fn comment_markers_inside_strings_are_code() {
        assert_eq!(code_part(r#"  "a//b", // c"#), r#"  "a//b", "#);
        assert_eq!(code_part(r#""x\"//y" z"#), r#""x\"//y" z"#);
    }
}
