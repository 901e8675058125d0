//! The level sections: percent of actions per level (Table 1) and level-optimality per subset
//! beside the paper's claims.

use std::fmt::Write as _;

use super::note::write_note;
use super::paper::PaperReference;
use crate::Aggregate;
use crate::rows::Subset;
use crate::settings::RunSettings;
use crate::stats::pm;

/// The episodes the level tables show: 0, 25, 100, 150 and the last, those that exist.
fn checkpoints(last: u32) -> Vec<u32> {
    let mut out: Vec<u32> = [0, 25, 100, 150]
        .into_iter()
        .filter(|&e| e <= last)
        .collect();
    if !out.contains(&last) {
        out.push(last);
    }
    out
}

/// Percent of actions per level (Table 1), mean over trials and the first trial.
pub(super) fn write_actions_per_level(
    s: &mut String,
    aggregate: &Aggregate,
    paper: &PaperReference,
    settings: &RunSettings,
) {
    let m = &aggregate.metrics;
    let last = aggregate.last_episode();
    let levels = &aggregate.levels;
    let table1 = levels.len() == 4 && !paper.actions_per_level.is_empty();
    let points = checkpoints(last);
    let _ = writeln!(s, "\n## Percent of actions per level\n");
    let _ = writeln!(
        s,
        "Percent of each episode's actions taken at each level. The paper does not say whether \
         its Table 1 is one trial or the mean over its 10 trials, so both are shown; the paper's \
         Table 1 values (campus-single only) are bracketed in both."
    );
    let header: Vec<String> = levels
        .iter()
        .enumerate()
        .map(|(i, l)| format!("Level {i} ({l})"))
        .collect();
    let paper_cell = |episode: u32, level: usize| -> String {
        if !table1 {
            return String::new();
        }
        paper
            .actions_per_level
            .iter()
            .find(|r| r.episode == episode)
            .map_or(String::new(), |r| format!(" [{:.1}]", r.percent[level]))
    };

    let _ = writeln!(s, "\n### Mean over trials\n");
    let _ = writeln!(s, "| Episode | n | {} |", header.join(" | "));
    let _ = writeln!(s, "|--------:|--:|{}", "------:|".repeat(levels.len()));
    for &e in &points {
        let rows: Vec<_> = m
            .actions_per_level
            .iter()
            .filter(|r| r.episode == e)
            .collect();
        let n = rows.iter().map(|r| r.n).max().unwrap_or(0);
        let cells: Vec<String> = rows
            .iter()
            .enumerate()
            .map(|(l, r)| match (r.mean_percent, r.stderr) {
                (Some(mean), Some(se)) => format!("{}{}", pm(mean, se), paper_cell(e, l)),
                _ => format!("—{}", paper_cell(e, l)),
            })
            .collect();
        let _ = writeln!(s, "| {e} | {n} | {} |", cells.join(" | "));
    }

    let first = &aggregate.trial_actions[0];
    if first.trial == 0 {
        let _ = writeln!(s, "\n### Trial 0\n");
    } else {
        let _ = writeln!(
            s,
            "\n### Trial {} (trial 0 is missing; the lowest completed trial is shown)\n",
            first.trial
        );
    }
    let _ = writeln!(s, "| Episode | {} |", header.join(" | "));
    let _ = writeln!(s, "|--------:|{}", "------:|".repeat(levels.len()));
    for &e in &points {
        let cells: Vec<String> = (0..levels.len())
            .map(|l| match first.percent(e, l) {
                Some(p) => format!("{p:.1}{}", paper_cell(e, l)),
                None => format!("—{}", paper_cell(e, l)),
            })
            .collect();
        let _ = writeln!(s, "| {e} | {} |", cells.join(" | "));
    }
    if table1 {
        write_note(s, paper.notes.actions_per_level.as_ref(), settings);
    }
}

/// Level-optimality at the last episode per subset, beside the paper's claims, and the steps taken at competence.
pub(super) fn write_level_optimality(
    s: &mut String,
    aggregate: &Aggregate,
    paper: &PaperReference,
    settings: &RunSettings,
) {
    let m = &aggregate.metrics;
    let last = aggregate.last_episode();
    let _ = writeln!(s, "\n## Level-optimality at the last episode ({last})\n");
    let _ = writeln!(
        s,
        "Percent of the subset's states whose chosen level is level-optimal; mean ± standard \
         error over the trials in which the subset is non-empty (n)."
    );
    let _ = writeln!(s, "\n| Subset | Episode {last} | n | Paper |");
    let _ = writeln!(s, "|--------|------:|--:|-------|");
    for subset in Subset::ALL {
        let ours = m.level_optimality_at(last, subset);
        let cell = ours.map_or("—".to_string(), |r| match (r.mean, r.stderr) {
            (Some(mean), Some(se)) => pm(100.0 * mean, 100.0 * se),
            _ => "— (no states)".to_string(),
        });
        let n = ours.map_or(0, |r| r.n);
        let claims: Vec<String> = paper
            .level_optimality
            .iter()
            .filter(|c| c.subset == subset)
            .map(|c| match c.episode {
                None => format!("{}% (plateau)", c.claim),
                Some(e) if e == last => format!("{}% at episode {e}", c.claim),
                Some(e) if e > last => {
                    format!("{}% at episode {e} (not reached in this run)", c.claim)
                }
                Some(e) => {
                    let here = m
                        .level_optimality_at(e, subset)
                        .and_then(|r| r.mean.zip(r.stderr))
                        .map_or("—".to_string(), |(mean, se)| pm(100.0 * mean, 100.0 * se));
                    format!("{}% at episode {e} (this run there: {here})", c.claim)
                }
            })
            .collect();
        let paper_text = if claims.is_empty() {
            "—".to_string()
        } else {
            claims.join("; ")
        };
        let _ = writeln!(s, "| {subset} | {cell} | {n} | {paper_text} |");
    }
    if let Some(r) = m.steps_at_competence.iter().find(|r| r.episode == last) {
        let _ = writeln!(
            s,
            "\nOf the steps the agent took in episode {last}, {}% were at one of χ's optimal \
             levels for their (s̄, a) (mean ± standard error over {} trial{}; \
             `metrics/steps_at_competence.csv`).",
            pm(r.mean, r.stderr),
            r.n,
            if r.n == 1 { "" } else { "s" }
        );
    }
    if !paper.level_optimality.is_empty() {
        write_note(s, paper.notes.level_optimality.as_ref(), settings);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoints_keep_those_that_exist_and_the_last() {
        assert_eq!(checkpoints(0), vec![0]);
        assert_eq!(checkpoints(4), vec![0, 4]);
        assert_eq!(checkpoints(25), vec![0, 25]);
        assert_eq!(checkpoints(149), vec![0, 25, 100, 149]);
        assert_eq!(checkpoints(150), vec![0, 25, 100, 150]);
        assert_eq!(checkpoints(499), vec![0, 25, 100, 150, 499]);
    }
}
