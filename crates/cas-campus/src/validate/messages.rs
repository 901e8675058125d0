//! Pieces of the validator's messages.

/// Names sorted and comma separated, for messages.
pub(crate) fn sorted_names<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let mut names: Vec<&str> = names.collect();
    names.sort_unstable();
    names.join(", ")
}

/// " (and N more cells)" for `count` occurrences of a problem, of which the first is named.
pub(super) fn and_more(count: usize) -> String {
    match count {
        0 | 1 => String::new(),
        2 => " (and 1 more cell)".to_string(),
        n => format!(" (and {} more cells)", n - 1),
    }
}
