//! The check that no RON map gives a key twice.

use std::collections::BTreeMap;
use std::ops::Range;

use super::{FileError, SourceFile};

impl SourceFile {
    /// Every key given twice in one RON map (`{…}`), at its second appearance, naming the
    /// first. Keys are compared by their text, string keys by their decoded value.
    pub(super) fn duplicate_keys(&self) -> Vec<FileError> {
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

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use crate::SourceFile;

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
}
