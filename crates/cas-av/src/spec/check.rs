//! The checks `domain.ron`'s fields share, collecting every problem of the file.

use cas_domain::{Entries, FileError, SourceFile, quoted};

use crate::locate::{Pos, error_at_path, locate_path, map_keys_from};

/// How far a distribution's sum may stray from 1 (the same tolerance as the model check).
const SUM_TOLERANCE: f64 = 1e-9;
/// Collects every problem of one file.
pub(super) struct Problems<'a> {
    pub(super) src: &'a SourceFile,
    pub(super) list: Vec<FileError>,
}

impl Problems<'_> {
    pub(super) fn at(&mut self, path: &[&str], message: impl Into<String>) {
        self.list
            .push(error_at_path(self.src, path, message.into()));
    }

    pub(super) fn at_pos(&mut self, pos: Option<Pos>, message: impl Into<String>) {
        self.list.push(self.src.error_at_pos(pos, message));
    }

    /// The position at the end of `path`.
    pub(super) fn pos(&self, path: &[&str]) -> Option<Pos> {
        locate_path(self.src, path)
    }

    /// The key positions of the map starting at `at`.
    pub(super) fn keys(&self, at: Option<Pos>) -> Vec<Pos> {
        at.map(|p| map_keys_from(self.src, p)).unwrap_or_default()
    }
}

pub(super) fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// `x` with at most 10 decimals and no trailing zeros (0.9500000000000002 → "0.95").
pub(super) fn show(x: f64) -> String {
    let s = format!("{x:.10}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

pub(super) fn is_probability(p: f64) -> bool {
    p.is_finite() && (0.0..=1.0).contains(&p)
}

/// Checks a name's spelling; reports at `path` + the quoted name.
pub(super) fn check_name(pr: &mut Problems, path: &[&str], what: &str, name: &str) {
    if !valid_name(name) {
        let q = quoted(name);
        let mut p = path.to_vec();
        p.push(&q);
        pr.at(
            &p,
            format!("{what} `{name}` must be non-empty and use only letters, digits, '-' and '_'"),
        );
    }
}

/// Reports names that occur twice in `names` (at the second occurrence, searched after `path`).
pub(super) fn check_unique(pr: &mut Problems, path: &[&str], what: &str, names: &[&str]) {
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            let q = quoted(n);
            let mut p = path.to_vec();
            p.push(&q);
            p.push(&q);
            pr.at(&p, format!("{what} `{n}` is used twice"));
        }
    }
}

/// Checks a probability field.
pub(super) fn check_probability(pr: &mut Problems, path: &[&str], what: &str, p: f64) {
    if !is_probability(p) {
        pr.at(
            path,
            format!("{what} is {p}, expected a probability in [0, 1]"),
        );
    }
}

/// Resolves and checks a distribution over `values`, written as a map starting at `at`;
/// returns it normalised, or `None`.
pub(super) fn distribution(
    pr: &mut Problems,
    at: Option<Pos>,
    what: &str,
    values: &[&str],
    unseen: &str,
    entries: &Entries<f64>,
) -> Option<Vec<f64>> {
    let keys = pr.keys(at);
    let mut out = vec![0.0; values.len()];
    let mut ok = true;
    let mut sum = 0.0;
    for (i, (name, p)) in entries.0.iter().enumerate() {
        let key = keys.get(i).copied().or(at);
        let Some(k) = values.iter().position(|v| v == name) else {
            ok = false;
            if name == unseen {
                pr.at_pos(
                    key,
                    format!("{what}: `{name}` cannot be an outcome here (the lane is in view)"),
                );
            } else {
                pr.at_pos(
                    key,
                    format!(
                        "{what}: unknown oncoming value `{name}` (known: {})",
                        values.join(", ")
                    ),
                );
            }
            continue;
        };
        // A key given twice was refused when the file was parsed.
        if !is_probability(*p) {
            ok = false;
            pr.at_pos(
                key,
                format!("{what}: probability {p} of `{name}` is not in [0, 1]"),
            );
            continue;
        }
        out[k] = *p;
        sum += p;
    }
    if ok && (sum - 1.0).abs() > SUM_TOLERANCE {
        pr.at_pos(at, format!("{what} sums to {}, expected 1", show(sum)));
        ok = false;
    }
    if !ok {
        return None;
    }
    for p in &mut out {
        *p /= sum;
    }
    Some(out)
}

/// Resolves a `moves` table (rows keyed by in-view value) written as a map starting at `at`;
/// `None` entries are rows not given or invalid.
pub(super) fn moves_table(
    pr: &mut Problems,
    at: Option<Pos>,
    context: &str,
    values: &[&str],
    unseen: &str,
    table: &Entries<Entries<f64>>,
) -> Vec<Option<Vec<f64>>> {
    let keys = pr.keys(at);
    let mut rows: Vec<Option<Vec<f64>>> = vec![None; values.len()];
    for (i, (from, row)) in table.0.iter().enumerate() {
        let key = keys.get(i).copied().or(at);
        let Some(k) = values.iter().position(|v| v == from) else {
            if from == unseen {
                pr.at_pos(
                    key,
                    format!(
                        "{context}: `{from}` has no row (traffic only moves while the lane is in view)"
                    ),
                );
            } else {
                pr.at_pos(
                    key,
                    format!(
                        "{context}: unknown oncoming value `{from}` (known: {})",
                        values.join(", ")
                    ),
                );
            }
            continue;
        };
        // A row given twice was refused when the file was parsed (a map key twice).
        rows[k] = distribution(
            pr,
            key,
            &format!("{context}: the row of `{from}`"),
            values,
            unseen,
            row,
        );
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_are_shown_without_float_noise() {
        assert_eq!(show(0.1 + 0.2 + 0.65), "0.95");
        assert_eq!(show(1.1), "1.1");
        assert_eq!(show(2.0), "2");
    }

    #[test]
    fn names_are_restricted_to_a_safe_alphabet() {
        assert!(valid_name("county-road_2"));
        assert!(!valid_name(""));
        assert!(!valid_name("a/b"));
        assert!(!valid_name("a b"));
    }
}
