//! Where each part of a RON value starts in its text: a skeleton of the file, so a semantic
//! error (an unknown state in the third transition) is placed at the entry and field it is
//! about instead of at the first appearance of a name.
//!
//! Only text that ron has already parsed is outlined, so the scanner can be lenient: it knows
//! comments, string and character literals, and the brackets; everything else is a scalar.

/// A value of the file and the byte offset where it starts.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Node {
    /// The byte offset of the value's first character.
    pub(crate) start: usize,
    /// What the value is.
    pub(crate) kind: Kind,
}

/// The shape of a value.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Kind {
    /// A number, a name, a string, `true`, …: nothing inside is located.
    Scalar,
    /// `(field: value, …)` or `Name(field: value, …)`: the fields with their name's offset.
    Struct(Vec<(String, usize, Node)>),
    /// `[a, b]`, `(a, b)` or `Name(a, b)`: the elements.
    Seq(Vec<Node>),
    /// `{key: value, …}`: the keys and values.
    Map(Vec<(Node, Node)>),
}

impl Node {
    /// The field `name` of a struct value.
    pub(crate) fn field(&self, name: &str) -> Option<&Node> {
        match &self.kind {
            Kind::Struct(fields) => fields.iter().find(|(n, _, _)| n == name).map(|f| &f.2),
            _ => None,
        }
    }

    /// Where the field `name` of a struct value is written (its name), else this value's start.
    pub(crate) fn field_start(&self, name: &str) -> usize {
        match &self.kind {
            Kind::Struct(fields) => fields
                .iter()
                .find(|(n, _, _)| n == name)
                .map_or(self.start, |f| f.1),
            _ => self.start,
        }
    }

    /// The `k`-th element of a list.
    pub(crate) fn element(&self, k: usize) -> Option<&Node> {
        match &self.kind {
            Kind::Seq(items) => items.get(k),
            _ => None,
        }
    }

    /// The `k`-th entry of a map: its key and its value.
    pub(crate) fn entry(&self, k: usize) -> Option<(&Node, &Node)> {
        match &self.kind {
            Kind::Map(entries) => entries.get(k).map(|(key, value)| (key, value)),
            _ => None,
        }
    }
}

/// The outline of `text`'s top value (`None` only for text without a value).
pub(crate) fn outline(text: &str) -> Option<Node> {
    let mut p = Scanner {
        b: text.as_bytes(),
        at: 0,
    };
    p.value()
}

struct Scanner<'a> {
    b: &'a [u8],
    at: usize,
}

impl Scanner<'_> {
    /// Skips blanks and comments.
    fn blank(&mut self) {
        // An escape at the very end of the text may step past it; every slice starts here.
        self.at = self.at.min(self.b.len());
        loop {
            while self.at < self.b.len() && self.b[self.at].is_ascii_whitespace() {
                self.at += 1;
            }
            if self.b[self.at..].starts_with(b"//") {
                while self.at < self.b.len() && self.b[self.at] != b'\n' {
                    self.at += 1;
                }
            } else if self.b[self.at..].starts_with(b"/*") {
                let mut depth = 0usize;
                while self.at < self.b.len() {
                    if self.b[self.at..].starts_with(b"/*") {
                        depth += 1;
                        self.at += 2;
                    } else if self.b[self.at..].starts_with(b"*/") {
                        depth -= 1;
                        self.at += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        self.at += 1;
                    }
                }
            } else {
                return;
            }
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.blank();
        self.b.get(self.at).copied()
    }

    /// A quoted literal from its opening `quote`, escapes honoured.
    fn quoted(&mut self, quote: u8) {
        self.at += 1;
        while self.at < self.b.len() {
            match self.b[self.at] {
                b'\\' => self.at += 2,
                c if c == quote => {
                    self.at += 1;
                    return;
                }
                _ => self.at += 1,
            }
        }
    }

    /// A raw string `r"…"` or `r#"…"#` from its `r`.
    fn raw(&mut self) {
        self.at += 1;
        let mut hashes = 0;
        while self.b.get(self.at) == Some(&b'#') {
            hashes += 1;
            self.at += 1;
        }
        self.at += 1;
        while self.at < self.b.len() {
            if self.b[self.at] == b'"'
                && self.b[(self.at + 1).min(self.b.len())..]
                    .iter()
                    .take(hashes)
                    .filter(|&&c| c == b'#')
                    .count()
                    == hashes
            {
                self.at = (self.at + 1 + hashes).min(self.b.len());
                return;
            }
            self.at += 1;
        }
    }

    /// A bare word (a name, a number, `true`); returns it.
    fn word(&mut self) -> &str {
        let from = self.at;
        while self.at < self.b.len() {
            let c = self.b[self.at];
            if c.is_ascii_whitespace() || b"()[]{},:\"'/".contains(&c) {
                break;
            }
            self.at += 1;
        }
        std::str::from_utf8(&self.b[from..self.at]).unwrap_or("")
    }

    fn value(&mut self) -> Option<Node> {
        let c = self.peek()?;
        let start = self.at;
        let kind = match c {
            b'"' => {
                self.quoted(b'"');
                Kind::Scalar
            }
            b'\'' => {
                self.quoted(b'\'');
                Kind::Scalar
            }
            b'r' if matches!(self.b.get(self.at + 1), Some(b'"' | b'#')) => {
                self.raw();
                Kind::Scalar
            }
            b'[' => {
                self.at += 1;
                Kind::Seq(self.items(b']'))
            }
            b'{' => {
                self.at += 1;
                Kind::Map(self.entries())
            }
            b'(' => {
                self.at += 1;
                self.group()
            }
            _ => {
                let _ = self.word();
                if self.peek() == Some(b'(') {
                    self.at += 1;
                    self.group()
                } else {
                    Kind::Scalar
                }
            }
        };
        Some(Node { start, kind })
    }

    /// The inside of `(…)`: a struct if it starts with `name:`, else a tuple.
    fn group(&mut self) -> Kind {
        let save = self.at;
        self.blank();
        let first = self.word().to_string();
        let named = !first.is_empty() && self.peek() == Some(b':');
        self.at = save;
        if !named {
            return Kind::Seq(self.items(b')'));
        }
        let mut fields = Vec::new();
        loop {
            match self.peek() {
                None => break,
                Some(b')') => {
                    self.at += 1;
                    break;
                }
                Some(b',') => self.at += 1,
                Some(_) => {
                    let name_at = self.at;
                    let name = self.word().to_string();
                    if name.is_empty() {
                        self.at += 1;
                        continue;
                    }
                    if self.peek() == Some(b':') {
                        self.at += 1;
                    }
                    if let Some(v) = self.value() {
                        fields.push((name, name_at, v));
                    }
                }
            }
        }
        Kind::Struct(fields)
    }

    fn items(&mut self, close: u8) -> Vec<Node> {
        let mut out = Vec::new();
        loop {
            match self.peek() {
                None => break,
                Some(c) if c == close => {
                    self.at += 1;
                    break;
                }
                Some(b',') => self.at += 1,
                Some(b')' | b']' | b'}') => {
                    self.at += 1;
                    break;
                }
                Some(_) => match self.value() {
                    Some(v) => out.push(v),
                    None => break,
                },
            }
        }
        out
    }

    fn entries(&mut self) -> Vec<(Node, Node)> {
        let mut out = Vec::new();
        loop {
            match self.peek() {
                None => break,
                Some(b'}' | b')' | b']') => {
                    self.at += 1;
                    break;
                }
                Some(b',') => self.at += 1,
                Some(_) => {
                    let Some(key) = self.value() else { break };
                    if self.peek() == Some(b':') {
                        self.at += 1;
                    }
                    match self.value() {
                        Some(v) => out.push((key, v)),
                        None => break,
                    }
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_elements_and_entries_are_found_past_comments_and_strings() {
        let text = "// a \"comment\" (with brackets]\n(\n  name: \"x)\",\n  list: [(a: 1), (a: 2)],\n  map: {\"k\": Some(\"v\")},\n)";
        let top = outline(text).unwrap();
        let list = top.field("list").unwrap();
        let second = list.element(1).unwrap();
        assert_eq!(&text[second.start..second.start + 7], "(a: 2)]");
        assert_eq!(&text[second.field_start("a")..][..1], "a");
        let (key, value) = top.field("map").unwrap().entry(0).unwrap();
        assert_eq!(&text[key.start..key.start + 3], "\"k\"");
        assert_eq!(&text[value.start..value.start + 4], "Some");
        assert!(top.field("missing").is_none());
        assert_eq!(top.field_start("missing"), top.start);
    }
}
