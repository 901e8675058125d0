//! One scan of a file's text, and the positions found from it.

use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::{Arc, Mutex, OnceLock};

/// One scan of a file's text: where its lines start, its comments and its literals.
pub(super) struct Index {
    /// Byte offset of the start of every line (the first is 0).
    pub(super) line_starts: Vec<usize>,
    /// `//` and nested `/* */` comments, ascending and disjoint.
    pub(super) comments: Vec<Range<usize>>,
    /// String literals (quotes included), ascending.
    pub(super) strings: Vec<Range<usize>>,
    /// Character literals, ascending.
    pub(super) chars: Vec<Range<usize>>,
    /// The decoded value of every string literal (`None` if ron cannot decode it), on first use.
    pub(super) decoded: OnceLock<Vec<Option<String>>>,
    /// Every verbatim appearance of a needle asked for beyond its first, by needle.
    pub(super) occurrences: Mutex<BTreeMap<String, Arc<[usize]>>>,
}

impl Index {
    /// Scans `text` by RON's lexical rules: `//` and nested `/* */` comments, `"…"` with `\`
    /// escapes, raw `r#"…"#` strings, `'…'` characters.
    pub(super) fn build(text: &str) -> Index {
        let b = text.as_bytes();
        let mut line_starts = vec![0];
        line_starts.extend(memchr_all(b, b'\n').map(|k| k + 1));
        let mut comments = Vec::new();
        let mut strings = Vec::new();
        let mut chars = Vec::new();
        let mut i = 0;
        while i < b.len() {
            match b[i] {
                b'/' if b.get(i + 1) == Some(&b'/') => {
                    let end = b[i..]
                        .iter()
                        .position(|&c| c == b'\n')
                        .map_or(b.len(), |k| i + k);
                    comments.push(i..end);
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
                    let end = j.min(b.len());
                    comments.push(i..end);
                    i = end;
                }
                b'"' => {
                    let mut j = i + 1;
                    while j < b.len() && b[j] != b'"' {
                        j += if b[j] == b'\\' { 2 } else { 1 };
                    }
                    let end = (j + 1).min(b.len());
                    strings.push(i..end);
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
                    let end = b[body.min(b.len())..]
                        .windows(close.len())
                        .position(|w| w == close.as_slice())
                        .map_or(b.len(), |k| body + k + close.len());
                    strings.push(i..end);
                    i = end;
                }
                b'\'' => {
                    // A character literal ('x', '\n', '"'); a lone quote is left to ron to reject.
                    let len = if b.get(i + 1) == Some(&b'\\') { 4 } else { 3 };
                    match b[i + 1..].iter().take(len).position(|&c| c == b'\'') {
                        Some(k) if k > 0 => {
                            chars.push(i..i + k + 2);
                            i += k + 2;
                        }
                        _ => i += 1,
                    }
                }
                _ => i += 1,
            }
        }
        Index {
            line_starts,
            comments,
            strings,
            chars,
            decoded: OnceLock::new(),
            occurrences: Mutex::new(BTreeMap::new()),
        }
    }

    /// The comment containing byte `at`, if any.
    pub(super) fn comment_at(&self, at: usize) -> Option<&Range<usize>> {
        let k = self.comments.partition_point(|c| c.start <= at);
        self.comments[..k].last().filter(|c| at < c.end)
    }

    /// Whether `range` lies outside every comment.
    pub(super) fn is_code(&self, range: Range<usize>) -> bool {
        // The comments are disjoint and ascending: only the last one starting before the end
        // of `range` can overlap it.
        let k = self.comments.partition_point(|c| c.start < range.end);
        self.comments[..k]
            .last()
            .is_none_or(|c| c.end <= range.start)
    }

    /// A map key's text (byte range `key`) in a form equal for equal keys: a string literal
    /// decoded, anything else without the blanks and comments between its tokens.
    pub(super) fn normal_key(&self, text: &str, key: Range<usize>) -> String {
        let k = self.strings.partition_point(|r| r.start < key.start);
        if self.strings.get(k).is_some_and(|r| *r == key)
            && let Ok(v) = ron::from_str::<String>(&text[key.clone()])
        {
            return format!("{v:?}");
        }
        let mut out = String::new();
        let mut i = key.start;
        while i < key.end {
            let literal = self.strings[k..]
                .iter()
                .chain(&self.chars)
                .find(|r| r.start == i);
            if let Some(r) = literal {
                out.push_str(&text[r.clone()]);
                i = r.end;
            } else if let Some(c) = self.comment_at(i) {
                i = c.end;
            } else {
                let c = text[i..].chars().next().expect("i is inside the text");
                if !c.is_whitespace() {
                    out.push(c);
                }
                i += c.len_utf8();
            }
        }
        out
    }

    pub(super) fn decoded(&self, text: &str) -> &[Option<String>] {
        self.decoded.get_or_init(|| {
            self.strings
                .iter()
                .map(|r| ron::from_str::<String>(&text[r.clone()]).ok())
                .collect()
        })
    }

    pub(super) fn occurrences(
        &self,
        needle: &str,
        find: impl FnOnce() -> Vec<usize>,
    ) -> Arc<[usize]> {
        let mut memo = self
            .occurrences
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        Arc::clone(
            memo.entry(needle.to_string())
                .or_insert_with(|| find().into()),
        )
    }
}

/// The offsets of every `byte` in `b`.
fn memchr_all(b: &[u8], byte: u8) -> impl Iterator<Item = usize> + '_ {
    b.iter()
        .enumerate()
        .filter(move |&(_, &c)| c == byte)
        .map(|(k, _)| k)
}
