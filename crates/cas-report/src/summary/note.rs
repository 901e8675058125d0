//! The note under a table on why this run can differ from the paper, with its link into
//! `docs/experiments.md`.

use std::fmt::Write as _;

use crate::settings::RunSettings;

/// The anchor of the section of `docs/experiments.md` the notes link to.
pub const DIFFERENCES_ANCHOR: &str = "#differences-from-the-paper";

/// The note on a difference from the paper, with its link.
pub(super) fn write_note(s: &mut String, note: Option<&String>, settings: &RunSettings) {
    let Some(note) = note else { return };
    let link = match &settings.experiments_doc {
        Some(doc) => {
            format!("[docs/experiments.md, Differences from the paper]({doc}{DIFFERENCES_ANCHOR})")
        }
        None => "`docs/experiments.md`, “Differences from the paper”".to_string(),
    };
    let _ = writeln!(s, "\n*Why it can differ:* {note} ({link})");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn notes_link_to_the_differences_when_the_docs_are_known() {
        let note = "n".to_string();
        let mut s = String::new();
        write_note(&mut s, Some(&note), &RunSettings::named("x"));
        assert!(
            s.contains("`docs/experiments.md`, “Differences from the paper”"),
            "{s}"
        );
        let mut s = String::new();
        let settings = RunSettings {
            experiments_doc: Some("../../docs/experiments.md".into()),
            ..RunSettings::named("x")
        };
        write_note(&mut s, Some(&note), &settings);
        assert!(
            s.contains("](../../docs/experiments.md#differences-from-the-paper)"),
            "{s}"
        );
        let mut s = String::new();
        write_note(&mut s, None, &settings);
        assert!(s.is_empty());
    }
}
