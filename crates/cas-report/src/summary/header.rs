//! The summary's head: the title, the trials counted and missing, how to read the values, and
//! the run's settings.

use std::fmt::Write as _;

use super::paper::PaperReference;
use crate::Aggregate;
use crate::settings::RunSettings;

fn trial_list(indices: &[u32]) -> String {
    indices
        .iter()
        .map(u32::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The settings table.
fn write_settings(s: &mut String, settings: &RunSettings) {
    if settings.settings.is_empty() {
        return;
    }
    let _ = writeln!(s, "\n## Settings\n");
    let _ = writeln!(
        s,
        "What decides the results (`config.ron` and `inputs/domain/` of this directory hold \
         them in full)."
    );
    let _ = writeln!(s, "\n| Setting | Value |");
    let _ = writeln!(s, "|---------|-------|");
    for (name, value) in &settings.settings {
        let _ = writeln!(s, "| {name} | {value} |");
    }
}

/// The title, the trials counted and missing, how to read the values, and the run's settings.
pub(super) fn write_header(
    s: &mut String,
    aggregate: &Aggregate,
    paper: &PaperReference,
    settings: &RunSettings,
) {
    let last = aggregate.last_episode();
    let n_trials = aggregate.trials.len();
    let indices: Vec<u32> = aggregate.trials.iter().map(|t| t.index).collect();
    let _ = writeln!(s, "# {}: summary\n", paper.experiment);
    let _ = writeln!(
        s,
        "Completed trials: {n_trials} ({}). Episodes: 0–{last}.",
        trial_list(&indices)
    );
    if aggregate.missing.is_empty() {
        let _ = writeln!(s, "Missing trials: none.");
    } else {
        let list: Vec<String> = aggregate
            .missing
            .iter()
            .map(|t| format!("{} ({})", t.index, t.reason))
            .collect();
        let more = aggregate.missing_count - aggregate.missing.len() as u64;
        let more = if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "Missing trials (not counted): {}{more}.",
            list.join(", ")
        );
    }
    let _ = writeln!(
        s,
        "\nEvery `a ± b` is the mean over trials ± its standard error (sample standard deviation \
         with the n − 1 denominator, divided by √n)."
    );
    if paper.has_values() {
        let _ = writeln!(
            s,
            "A value in [brackets] is the paper's (Basich et al., AAMAS 2020, §6), beside this \
             run's: `a ± b [c]` reads \"this run a ± b, the paper c\". The paper states some values as \"∼x\", written `≈x`, or \"fewer than x\", written `<x`. \
             Under each table a note says why the two can differ."
        );
    } else {
        let _ = writeln!(
            s,
            "The paper (Basich et al., AAMAS 2020) reports no values for this experiment."
        );
    }

    write_settings(s, settings);
}
