//! The line and field scanner shared by the three parsers, and the field parsers.

use crate::error::{Problem, Sink};

/// Iterates over `(1-based line number, line bytes)`, without the `\n`.
pub(crate) struct Lines<'a> {
    data: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Lines<'a> {
    pub(crate) fn new(data: &'a [u8]) -> Self {
        Lines {
            data,
            pos: 0,
            line: 0,
        }
    }

    /// The next line that has a non-whitespace byte, with its fields split into `out`.
    /// Returns (line number, line, field count); the count may exceed `out.len()`.
    ///
    /// One pass over the bytes: fields are split while looking for the end of the line.
    #[inline]
    pub(crate) fn next_fields<const N: usize>(
        &mut self,
        out: &mut [&'a [u8]; N],
    ) -> Option<(usize, &'a [u8], usize)> {
        let data = self.data;
        let len = data.len();
        while self.pos < len {
            let start = self.pos;
            let mut i = start;
            let mut n = 0;
            self.line += 1;
            loop {
                while i < len && is_space(data[i]) {
                    i += 1;
                }
                if i == len || data[i] == b'\n' {
                    break;
                }
                let field_start = i;
                while i < len && data[i] != b'\n' && !is_space(data[i]) {
                    i += 1;
                }
                if n < N {
                    out[n] = &data[field_start..i];
                }
                n += 1;
            }
            self.pos = i + 1;
            if n > 0 {
                return Some((self.line, &data[start..i], n));
            }
        }
        None
    }

    /// The number of lines seen so far (the last line's number).
    pub(super) fn last_line(&self) -> usize {
        self.line.max(1)
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a [u8]);

    fn next(&mut self) -> Option<Self::Item> {
        if self.pos >= self.data.len() {
            return None;
        }
        let rest = &self.data[self.pos..];
        let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        self.pos += end + 1;
        self.line += 1;
        Some((self.line, &rest[..end]))
    }
}

#[inline]
pub(super) fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | 0x0b | 0x0c)
}

/// A decimal `u32` without sign or spaces.
#[inline]
pub(crate) fn parse_index(tok: &[u8]) -> Option<u32> {
    if tok.is_empty() || tok.len() > 10 {
        return None;
    }
    let mut v: u64 = 0;
    for &b in tok {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        v = v * 10 + u64::from(d);
    }
    u32::try_from(v).ok()
}

/// Any number `str::parse::<f64>` accepts (finiteness is checked by the caller).
#[inline]
pub(super) fn parse_number(tok: &[u8]) -> Option<f64> {
    std::str::from_utf8(tok).ok()?.parse::<f64>().ok()
}

/// The `src choice dst` indices that open every `.tra` and `.trew` data line, each one that is
/// not an index reported at `file:ln`.
pub(super) fn parse_transition_ids(
    f: &[&[u8]],
    file: &str,
    ln: usize,
    sink: &mut Sink,
) -> [Option<u32>; 3] {
    let ids = [parse_index(f[0]), parse_index(f[1]), parse_index(f[2])];
    for ((id, field), tok) in ids.iter().zip(["src", "choice", "dst"]).zip(f) {
        if id.is_none() {
            sink.push(
                file,
                ln,
                Problem::BadIndex {
                    field,
                    found: shown(tok),
                },
            );
        }
    }
    ids
}

/// The text of a token or line for a message, cut to 60 characters.
pub(super) fn shown(bytes: &[u8]) -> String {
    let s = String::from_utf8_lossy(bytes);
    let s = s.trim();
    if s.chars().count() > 60 {
        let cut: String = s.chars().take(57).collect();
        format!("{cut}...")
    } else {
        s.to_owned()
    }
}
