//! What the episodes counted: the feedback signals beside the paper's, and the episodes that
//! hit the step cap.

use std::fmt::Write as _;

use super::note::write_note;
use super::paper::PaperReference;
use crate::Aggregate;
use crate::rows::FeedbackEvent;
use crate::settings::RunSettings;
use crate::stats::pm;

/// The feedback signals, counted both ways, beside the paper's.
pub(super) fn write_signals(
    s: &mut String,
    aggregate: &Aggregate,
    paper: &PaperReference,
    settings: &RunSettings,
) {
    let m = &aggregate.metrics;
    let last = aggregate.last_episode();
    let _ = writeln!(s, "\n## Feedback signals\n");
    if let (Some(total), Some(all)) = (m.cumulative_signals.last(), m.cumulative_signals_all.last())
    {
        let bracket = paper
            .total_signals
            .map_or(String::new(), |c| format!(" [paper: {c}]"));
        let _ = writeln!(
            s,
            "Signals received by the end of episode {last}, mean ± standard error over {} \
             trial{}: **{}** counting all four (∅ \"no feedback\" included: the paper's Fig. 1 \
             lists it among the signals and \"all assistive actions produce feedback\"){bracket}; \
             **{}** counting ⊕ ⊖ ⊘ only.",
            total.n,
            if total.n == 1 { "" } else { "s" },
            pm(all.mean, all.stderr),
            pm(total.mean, total.stderr)
        );
    }
    let _ = writeln!(s, "\n| Signal | Cumulative at episode {last} |");
    let _ = writeln!(s, "|--------|------:|");
    for signal in FeedbackEvent::ALL {
        if let Some(r) = m
            .cumulative_signals_by_type
            .iter()
            .rev()
            .find(|r| r.episode == last && r.signal == signal)
        {
            let _ = writeln!(s, "| {signal} | {} |", pm(r.mean, r.stderr));
        }
    }
    if paper.total_signals.is_some() {
        write_note(s, paper.notes.signals.as_ref(), settings);
    }
}

/// How many episodes hit the step cap.
pub(super) fn write_truncation(
    s: &mut String,
    aggregate: &Aggregate,
    _paper: &PaperReference,
    _settings: &RunSettings,
) {
    let n_trials = aggregate.trials.len();
    let truncated: u64 = aggregate.trials.iter().map(|t| t.truncated).sum();
    let episodes: u64 = aggregate.trials.iter().map(|t| u64::from(t.episodes)).sum();
    let _ = writeln!(s, "\n## Truncated episodes\n");
    let _ = write!(
        s,
        "{truncated} of {episodes} episodes over {n_trials} trials hit the step cap"
    );
    let per_trial: Vec<String> = aggregate
        .trials
        .iter()
        .filter(|t| t.truncated > 0)
        .map(|t| format!("trial {}: {}", t.index, t.truncated))
        .collect();
    if per_trial.is_empty() {
        let _ = writeln!(s, ".");
    } else {
        let _ = writeln!(s, " ({}).", per_trial.join(", "));
    }
}
