//! RON input files: parsing with spans, and errors that name the file, line and column.
//!
//! A file is scanned once, on the first error that needs a position (or when it is parsed,
//! for the duplicate-key check): the start of every line, the comments and the literals.
//! Positions are then found by binary search and forward search from there, so locating many
//! problems of a large file stays linear in its size.

use std::collections::BTreeMap;
use std::fmt;
use std::ops::Range;
use std::sync::{Arc, Mutex, OnceLock};

use serde::de::DeserializeOwned;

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
pub fn in_file_order(errors: Vec<FileError>) -> Vec<FileError> {
    in_file_order_counting(errors, 0)
}

/// `errors` as [`in_file_order`] reports them, with `more` problems that were counted but
/// never built (they could not be among the reported ones).
fn in_file_order_counting(mut errors: Vec<FileError>, more: usize) -> Vec<FileError> {
    errors.sort_by_key(sort_key);
    let total = errors.len() + more;
    if total > MAX_REPORTED {
        let file = errors.first().map(|e| e.file.clone()).unwrap_or_default();
        errors.truncate(MAX_REPORTED);
        errors.push(FileError {
            file,
            line: 0,
            column: 0,
            message: format!("… and {} more problems", total - errors.len()),
        });
    }
    errors
}

type SortKey = (bool, usize, usize);

fn sort_key(e: &FileError) -> SortKey {
    (e.line == 0, e.line, e.column)
}

/// A loader's problems, kept bounded: only the first [`MAX_REPORTED`] in file order can be
/// reported, so once twice that many are held the rest are dropped and counted, and a problem
/// at or after the last one kept is counted without being built ([`Problems::beyond_cap`]).
/// A file with a problem in each of millions of entries then costs no more memory than one
/// with a hundred, and its report is the same as [`in_file_order`]'s.
#[derive(Debug, Default)]
pub struct Problems {
    kept: Vec<FileError>,
    counted: usize,
    /// The key of the last problem kept, once problems have been dropped.
    threshold: Option<SortKey>,
}

impl Problems {
    /// No problem yet.
    pub fn new() -> Problems {
        Problems::default()
    }

    /// Adds one problem (kept, or only counted if it cannot be reported).
    pub fn push(&mut self, error: FileError) {
        if self.threshold.is_some_and(|t| sort_key(&error) >= t) {
            self.counted += 1;
            return;
        }
        self.kept.push(error);
        if self.kept.len() >= 2 * MAX_REPORTED {
            self.kept.sort_by_key(sort_key);
            self.counted += self.kept.len() - MAX_REPORTED;
            self.kept.truncate(MAX_REPORTED);
            self.threshold = self.kept.last().map(sort_key);
        }
    }

    /// Whether a problem at `pos` (line, column) would only be counted: the caller may then
    /// [`Problems::count`] it instead of building its message.
    pub fn beyond_cap(&self, pos: (usize, usize)) -> bool {
        self.threshold
            .is_some_and(|t| (pos.0 == 0, pos.0, pos.1) >= t)
    }

    /// Counts `n` problems that were not built (see [`Problems::beyond_cap`]).
    pub fn count(&mut self, n: usize) {
        self.counted += n;
    }

    /// Whether there is no problem at all.
    pub fn is_empty(&self) -> bool {
        self.kept.is_empty() && self.counted == 0
    }

    /// The number of problems found (kept and counted).
    pub fn len(&self) -> usize {
        self.kept.len() + self.counted
    }

    /// The report: as [`in_file_order`] gives for every problem found.
    pub fn into_sorted(self) -> Vec<FileError> {
        in_file_order_counting(self.kept, self.counted)
    }
}

impl Extend<FileError> for Problems {
    fn extend<I: IntoIterator<Item = FileError>>(&mut self, iter: I) {
        for e in iter {
            self.push(e);
        }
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

    /// Every key given twice in one RON map (`{…}`), at its second appearance, naming the
    /// first. Keys are compared by their text, string keys by their decoded value.
    fn duplicate_keys(&self) -> Vec<FileError> {
        enum Frame {
            /// A map: its keys so far, and where the key being read starts (`None` after `:`,
            /// or before the first character of the next key).
            Map {
                keys: BTreeMap<String, usize>,
                key: Option<Option<usize>>,
                open: usize,
            },
            Other,
        }
        let index = self.index();
        let text = &self.text;
        let b = text.as_bytes();
        // Comments and literals are skipped whole; literals can start a key.
        let mut skips: Vec<(Range<usize>, bool)> = index
            .comments
            .iter()
            .map(|r| (r.clone(), false))
            .chain(
                index
                    .strings
                    .iter()
                    .chain(&index.chars)
                    .map(|r| (r.clone(), true)),
            )
            .collect();
        skips.sort_by_key(|(r, _)| r.start);
        let mut skips = skips.into_iter().peekable();
        let mut stack: Vec<Frame> = Vec::new();
        let mut errors = Vec::new();
        let mut i = 0;
        let starts_key = |stack: &mut Vec<Frame>, at: usize| {
            if let Some(Frame::Map {
                key: Some(k @ None),
                ..
            }) = stack.last_mut()
            {
                *k = Some(at);
            }
        };
        while i < b.len() {
            if let Some((range, literal)) = skips.next_if(|(r, _)| r.start <= i) {
                if literal {
                    starts_key(&mut stack, range.start);
                }
                i = range.end.max(i + 1);
                continue;
            }
            match b[i] {
                b'{' => {
                    starts_key(&mut stack, i);
                    stack.push(Frame::Map {
                        keys: BTreeMap::new(),
                        key: Some(None),
                        open: i,
                    });
                }
                b'(' | b'[' => {
                    starts_key(&mut stack, i);
                    stack.push(Frame::Other);
                }
                b'}' | b')' | b']' => {
                    stack.pop();
                }
                b':' => {
                    if let Some(Frame::Map { keys, key, open }) = stack.last_mut()
                        && let Some(Some(start)) = *key
                    {
                        *key = None;
                        let raw = text[start..i].trim_end();
                        let normal = index.normal_key(text, start..start + raw.len());
                        match keys.get(&normal) {
                            Some(&first) => {
                                let (l1, c1) = self.position(first);
                                let (l2, c2) = self.position(start);
                                errors.push(FileError {
                                    file: self.name.clone(),
                                    line: l2,
                                    column: c2,
                                    message: format!(
                                        "{} gives the key {raw} twice (first at {}:{l1}:{c1}); a map holds one value per key, so one of them would be lost",
                                        map_name(text, *open),
                                        self.name
                                    ),
                                });
                            }
                            None => {
                                keys.insert(normal, start);
                            }
                        }
                    }
                }
                b',' => {
                    if let Some(Frame::Map { key, .. }) = stack.last_mut() {
                        *key = Some(None);
                    }
                }
                c if c.is_ascii_whitespace() => {}
                _ => starts_key(&mut stack, i),
            }
            i += 1;
        }
        errors
    }
}

/// How a message names the map opened at byte `open`: `` `field` `` for `field: {…}` or
/// `"key": {…}`, else "a map".
fn map_name(text: &str, open: usize) -> String {
    let before = text[..open].trim_end();
    let Some(before) = before.strip_suffix(':').map(str::trim_end) else {
        return "a map".to_string();
    };
    let name = if let Some(inner) = before.strip_suffix('"') {
        inner.rfind('"').map(|k| &inner[k + 1..])
    } else {
        let k = before
            .rfind(|c: char| !(c.is_alphanumeric() || c == '_'))
            .map_or(0, |k| k + 1);
        Some(&before[k..])
    };
    match name {
        Some(n) if !n.is_empty() => format!("`{n}`"),
        _ => "a map".to_string(),
    }
}

/// One scan of a file's text: where its lines start, its comments and its literals.
struct Index {
    /// Byte offset of the start of every line (the first is 0).
    line_starts: Vec<usize>,
    /// `//` and nested `/* */` comments, ascending and disjoint.
    comments: Vec<Range<usize>>,
    /// String literals (quotes included), ascending.
    strings: Vec<Range<usize>>,
    /// Character literals, ascending.
    chars: Vec<Range<usize>>,
    /// The decoded value of every string literal (`None` if ron cannot decode it), on first use.
    decoded: OnceLock<Vec<Option<String>>>,
    /// Every verbatim appearance of a needle asked for beyond its first, by needle.
    occurrences: Mutex<BTreeMap<String, Arc<[usize]>>>,
}

impl Index {
    /// Scans `text` by RON's lexical rules: `//` and nested `/* */` comments, `"…"` with `\`
    /// escapes, raw `r#"…"#` strings, `'…'` characters.
    fn build(text: &str) -> Index {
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
    fn comment_at(&self, at: usize) -> Option<&Range<usize>> {
        let k = self.comments.partition_point(|c| c.start <= at);
        self.comments[..k].last().filter(|c| at < c.end)
    }

    /// Whether `range` lies outside every comment.
    fn is_code(&self, range: Range<usize>) -> bool {
        // The comments are disjoint and ascending: only the last one starting before the end
        // of `range` can overlap it.
        let k = self.comments.partition_point(|c| c.start < range.end);
        self.comments[..k]
            .last()
            .is_none_or(|c| c.end <= range.start)
    }

    /// A map key's text (byte range `key`) in a form equal for equal keys: a string literal
    /// decoded, anything else without the blanks and comments between its tokens.
    fn normal_key(&self, text: &str, key: Range<usize>) -> String {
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

    fn decoded(&self, text: &str) -> &[Option<String>] {
        self.decoded.get_or_init(|| {
            self.strings
                .iter()
                .map(|r| ron::from_str::<String>(&text[r.clone()]).ok())
                .collect()
        })
    }

    fn occurrences(&self, needle: &str, find: impl FnOnce() -> Vec<usize>) -> Arc<[usize]> {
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

    #[derive(Debug, serde::Deserialize)]
    #[allow(dead_code)]
    struct Maps {
        a: BTreeMap<String, BTreeMap<String, u32>>,
        b: BTreeMap<(u32, u32), u32>,
    }

    /// Found by an attack with unseen bad inputs (issue 16): a map key given twice kept the
    /// last value silently. Every map of any file is checked, at any depth, keys compared by
    /// value (a string written with an escape is the same key).
    #[test]
    fn a_map_key_given_twice_is_refused_with_both_positions() {
        let text = "(\n  a: {\"x\": {\"k\": 1, \"k\": 2}, \"y\": {}, \"\\u{78}\": {}},\n  b: {(1, 2): 3, (1,2): 4},\n)";
        let f = SourceFile::new("m.ron", text);
        let errors = f.parse_all::<Maps>().unwrap_err();
        let shown: Vec<String> = errors.iter().map(ToString::to_string).collect();
        assert_eq!(
            shown,
            [
                "m.ron:2:21: `x` gives the key \"k\" twice (first at m.ron:2:13); a map holds \
                 one value per key, so one of them would be lost",
                "m.ron:2:39: `a` gives the key \"\\u{78}\" twice (first at m.ron:2:7); a map \
                 holds one value per key, so one of them would be lost",
                "m.ron:3:18: `b` gives the key (1,2) twice (first at m.ron:3:7); a map holds one \
                 value per key, so one of them would be lost",
            ]
        );
        // `parse` gives the first; the same keys in different maps, in comments, strings or
        // character literals are no duplicates.
        assert_eq!(f.parse::<Maps>().unwrap_err(), errors[0]);
        let fine = "( // {\"k\": 1, \"k\": 1}\n  a: {\"x\": {\"k\": 1}, \"y\": {\"k\": 2}},\n  b: {(1, 2): 3, (2, 1): 4},\n)";
        assert!(SourceFile::new("m.ron", fine).parse::<Maps>().is_ok());
        let text = "{'{': \"}\", '}': \"{:\", \"'\": \"a\", \"b\": 'x'}";
        let parsed = SourceFile::new("c.ron", text).parse::<ron::Value>();
        assert!(parsed.is_ok(), "{parsed:?}");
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

    /// Problems keeps only what `in_file_order` reports, whatever the order of discovery.
    #[test]
    fn bounded_problems_report_as_in_file_order() {
        let f = SourceFile::new("k.ron", "");
        let e = |line: usize, column: usize, m: String| FileError {
            line,
            column,
            ..f.error(m)
        };
        // 5000 problems in a scrambled order, some at the same position, some unlocated.
        let all: Vec<FileError> = (0..5000usize)
            .map(|k| {
                let line = (k * 7919) % 1200;
                e(line, k % 3, format!("p{k}"))
            })
            .collect();
        let mut bounded = Problems::new();
        bounded.extend(all.iter().cloned());
        assert_eq!(bounded.len(), 5000);
        assert_eq!(bounded.into_sorted(), in_file_order(all));
        // Counted problems are reported as more.
        let mut p = Problems::new();
        p.push(e(1, 1, "one".into()));
        p.count(3);
        assert!(!p.is_empty());
        let shown: Vec<String> = p.into_sorted().iter().map(ToString::to_string).collect();
        assert_eq!(shown, ["k.ron:1:1: one"]);
        let mut p = Problems::new();
        p.extend((0..MAX_REPORTED).map(|k| e(k + 1, 1, "x".into())));
        p.count(7);
        let r = p.into_sorted();
        assert_eq!(r.len(), MAX_REPORTED + 1);
        assert_eq!(
            r[MAX_REPORTED].to_string(),
            "k.ron:?: … and 7 more problems"
        );
        assert!(Problems::new().is_empty());
    }

    #[test]
    fn beyond_the_cap_problems_need_not_be_built() {
        let f = SourceFile::new("k.ron", "");
        let mut p = Problems::new();
        for line in 1..=2 * MAX_REPORTED {
            assert!(!p.beyond_cap((line, 1)));
            p.push(FileError {
                line,
                column: 1,
                ..f.error("x")
            });
        }
        // The first MAX_REPORTED are kept: anything at or after the last of them is counted.
        assert!(p.beyond_cap((MAX_REPORTED, 1)));
        assert!(p.beyond_cap((0, 0)));
        assert!(!p.beyond_cap((MAX_REPORTED - 1, 9)));
    }
}
