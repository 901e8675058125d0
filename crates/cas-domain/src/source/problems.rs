//! The problems a loader reports: [`FileError`], their file order and the cap on how many.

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

impl FileError {
    /// The (line, column) of the error, if it has one (to resume a search after it).
    pub fn position(&self) -> Option<(usize, usize)> {
        (self.line > 0).then_some((self.line, self.column))
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SourceFile;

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
