//! `summary.md`: the paper-style tables of a run, beside the paper's reported values.

use std::fmt::Write as _;
use std::path::Path;

use crate::fsio;
use crate::rows::{Signal, Subset};
use crate::settings::RunSettings;
use crate::stats::{mean_stderr, pm};
use crate::{Aggregate, AggregateOptions, ReportError};

mod paper;

pub use paper::{
    Claim, PaperCurve, PaperLevelOptimality, PaperLevelRow, PaperNotes, PaperReference, Relation,
};

/// The summary's file name in the run directory.
pub const SUMMARY_FILE: &str = "summary.md";

/// The anchor of the section of `docs/experiments.md` the notes link to.
pub const DIFFERENCES_ANCHOR: &str = "#differences-from-the-paper";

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

fn trial_list(indices: &[u32]) -> String {
    indices
        .iter()
        .map(u32::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The note on a difference from the paper, with its link.
fn write_note(s: &mut String, note: Option<&String>, settings: &RunSettings) {
    let Some(note) = note else { return };
    let link = match &settings.experiments_doc {
        Some(doc) => {
            format!("[docs/experiments.md, Differences from the paper]({doc}{DIFFERENCES_ANCHOR})")
        }
        None => "`docs/experiments.md`, “Differences from the paper”".to_string(),
    };
    let _ = writeln!(s, "\n*Why it can differ:* {note} ({link})");
}

/// The episode windows the expected-cost table averages over: the first and the last `k`
/// episodes, `k` = 10 or half the run if shorter (at least 1).
fn cost_windows(last: u32) -> [(u32, u32); 2] {
    let episodes = last + 1;
    let k = (episodes / 2).clamp(1, 10);
    [(0, k - 1), (last + 1 - k, last)]
}

/// Mean ± standard error over trials of each trial's mean of `values` over episodes
/// `from..=to` (trials without such episodes left out), with the number of trials.
fn window_stat(
    trials: &[crate::TrialCosts],
    values: impl Fn(&crate::TrialCosts) -> &[f64],
    (from, to): (u32, u32),
) -> Option<(f64, f64, usize)> {
    let means: Vec<f64> = trials
        .iter()
        .filter_map(|t| {
            let v = values(t);
            let w = v.get(from as usize..=(to as usize).min(v.len().checked_sub(1)?))?;
            (!w.is_empty()).then(|| w.iter().sum::<f64>() / w.len() as f64)
        })
        .collect();
    mean_stderr(&means).map(|(m, se)| (m, se, means.len()))
}

fn pm_n(stat: Option<(f64, f64, usize)>) -> (String, String) {
    stat.map_or(("—".into(), "0".into()), |(m, se, n)| {
        (format!("{m:.2} ± {se:.2}"), n.to_string())
    })
}

fn episodes_text((from, to): (u32, u32)) -> String {
    if from == to {
        format!("{from}")
    } else {
        format!("{from}–{to}")
    }
}

/// The expected-cost section: window means over trials, and per start when asked.
fn write_expected_cost(
    s: &mut String,
    aggregate: &Aggregate,
    paper: &PaperReference,
    settings: &RunSettings,
) {
    let last = aggregate.last_episode();
    let costs = &aggregate.trial_costs;
    let figure = paper
        .expected_cost
        .as_ref()
        .map_or(String::new(), |c| format!(" ({})", c.figure));
    let _ = writeln!(s, "\n## Expected cost{figure}\n");
    let _ = writeln!(
        s,
        "The expected cost V̄(s̄₀) of each episode's plan (`plots/expected_cost.{{svg,png}}`), \
         the same plan's V̄(s̄₀) under the human's true λᴴ (what it would predict were λ̂ exact: \
         the values χ is computed from) and the realised cost of the episode as it ran: each \
         trial's mean over the episodes shown, then the mean ± standard error over those \
         trials (n)."
    );
    let [first, tail] = cost_windows(last);
    let _ = writeln!(
        s,
        "\n| Episodes | n | Expected cost | Under λᴴ | Realised cost |"
    );
    let _ = writeln!(s, "|---------|--:|------:|------:|------:|");
    let mut rows = vec![
        ((0, 0), "first episode".to_string()),
        (first, format!("first {}", first.1 - first.0 + 1)),
        (tail, format!("last {}", tail.1 - tail.0 + 1)),
        ((last, last), "last episode".to_string()),
    ];
    rows.dedup_by(|a, b| a.0 == b.0);
    for (window, name) in rows {
        let (exp, n) = pm_n(window_stat(costs, |t| &t.expected, window));
        let (real, _) = pm_n(window_stat(costs, |t| &t.realised, window));
        let (truth, _) = pm_n(window_stat(costs, |t| &t.competence, window));
        let _ = writeln!(
            s,
            "| {} ({name}) | {n} | {exp} | {truth} | {real} |",
            episodes_text(window)
        );
    }
    if settings.cost_by_start {
        write_cost_by_start(s, costs);
    }
    if let Some(curve) = &paper.expected_cost {
        let _ = writeln!(
            s,
            "\nThe paper gives {} as a curve without numbers: “{}”.",
            curve.figure, curve.words
        );
        write_note(s, paper.notes.expected_cost.as_ref(), settings);
    }
}

/// Per episode start: the expected cost at each trial's first and last episode there.
fn write_cost_by_start(s: &mut String, costs: &[crate::TrialCosts]) {
    let mut starts: Vec<&str> = costs
        .iter()
        .flat_map(|t| t.start.iter().map(String::as_str))
        .collect();
    starts.sort_unstable();
    starts.dedup();
    let _ = writeln!(
        s,
        "\nPer start (the start is redrawn every episode): the expected cost at each trial's \
         first and last episode from that start, mean ± standard error over the trials that \
         started there (n).\n"
    );
    let _ = writeln!(
        s,
        "| Start | n | First episode there | Last episode there |"
    );
    let _ = writeln!(s, "|-------|--:|------:|------:|");
    for start in starts {
        let mut firsts = Vec::new();
        let mut lasts = Vec::new();
        for t in costs {
            let at = |i: &usize| t.start[*i] == start;
            let mut idx = 0..t.start.len().min(t.expected.len());
            if let Some(i) = idx.clone().find(at) {
                firsts.push(t.expected[i]);
            }
            if let Some(i) = idx.rfind(at) {
                lasts.push(t.expected[i]);
            }
        }
        let cell = |xs: &[f64]| {
            mean_stderr(xs).map_or("—".to_string(), |(m, se)| format!("{m:.2} ± {se:.2}"))
        };
        let _ = writeln!(
            s,
            "| {start} | {} | {} | {} |",
            firsts.len(),
            cell(&firsts),
            cell(&lasts)
        );
    }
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
fn write_header(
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

/// Percent of actions per level (Table 1), mean over trials and the first trial.
fn write_actions_per_level(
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
fn write_level_optimality(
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

/// The feedback signals, counted both ways, beside the paper's.
fn write_signals(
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
    for signal in Signal::ALL {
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
fn write_truncation(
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

/// The policy maps, or why there are none.
fn write_policy_maps(
    s: &mut String,
    aggregate: &Aggregate,
    _paper: &PaperReference,
    _settings: &RunSettings,
) {
    let p = &aggregate.policy;
    let _ = writeln!(s, "\n## Policy maps\n");
    match p.grid {
        Some((rows, cols)) if crate::plot::drawable(rows, cols).is_none() => {
            let _ = writeln!(
                s,
                "Skipped: {}, so no policy map is drawn.",
                crate::plot::too_large(p.trial, rows, cols)
            );
        }
        Some((rows, cols)) => {
            let _ = writeln!(
                s,
                "`plots/policy_first.{{svg,png}}` (episode {}) and `plots/policy_last.{{svg,png}}` \
                 (episode {}) show trial {}'s policy on the {rows} × {cols} grid. A cell of one \
                 state is coloured by its level; a cell of several states (an obstacle, with its \
                 heading, door or traffic variants) is outlined and split into one stripe per \
                 action and level its states chose, lowest level first, each lettered by the \
                 action; beside the map, the number of obstacle states per action and level.",
                p.first_episode, p.last_episode, p.trial
            );
        }
        None => {
            let _ = writeln!(
                s,
                "Skipped: trial {}'s `policy.csv` has no `row`/`col` (not a grid domain), so no \
                 policy map is drawn.",
                p.trial
            );
        }
    }
}

/// Renders `summary.md` for `aggregate` beside `paper`'s values, with the run's `settings`.
/// Deterministic: numbers are printed with one decimal (`{:.1}`), costs with two.
pub fn render_summary(
    aggregate: &Aggregate,
    paper: &PaperReference,
    settings: &RunSettings,
) -> String {
    let mut s = String::new();
    write_header(&mut s, aggregate, paper, settings);
    write_actions_per_level(&mut s, aggregate, paper, settings);
    write_expected_cost(&mut s, aggregate, paper, settings);
    write_level_optimality(&mut s, aggregate, paper, settings);
    write_signals(&mut s, aggregate, paper, settings);
    write_truncation(&mut s, aggregate, paper, settings);
    write_policy_maps(&mut s, aggregate, paper, settings);
    s
}

/// Reads the run's completed trials (as [`Aggregate::load`] does; `metrics/` is not needed),
/// renders `summary.md` beside `paper` with `settings` and writes it atomically. Returns the
/// text.
pub fn summarize(
    run_dir: &Path,
    paper: &PaperReference,
    settings: &RunSettings,
) -> Result<String, ReportError> {
    let aggregate = Aggregate::load(run_dir, &AggregateOptions::default())?;
    let text = render_summary(&aggregate, paper, settings);
    fsio::write_file(&run_dir.join(SUMMARY_FILE), text.as_bytes())?;
    Ok(text)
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

    fn costs(trial: u32, expected: &[f64], start: &[&str]) -> crate::TrialCosts {
        crate::TrialCosts {
            trial,
            expected: expected.to_vec(),
            realised: expected.iter().map(|c| c + 1.0).collect(),
            competence: Vec::new(),
            start: start.iter().map(|s| s.to_string()).collect(),
        }
    }

    #[test]
    fn cost_windows_are_ten_episodes_or_half_the_run() {
        assert_eq!(cost_windows(0), [(0, 0), (0, 0)]);
        assert_eq!(cost_windows(4), [(0, 1), (3, 4)]);
        assert_eq!(cost_windows(150), [(0, 9), (141, 150)]);
    }

    #[test]
    fn window_means_are_per_trial_then_over_trials() {
        let trials = [
            costs(0, &[4.0, 2.0, 6.0], &["a", "b", "a"]),
            costs(1, &[8.0, 4.0], &["b", "b"]),
        ];
        // Trial means over episodes 0–1: 3 and 6; mean 4.5, stderr 1.5.
        let (m, se, n) = window_stat(&trials, |t| &t.expected, (0, 1)).unwrap();
        assert_eq!((m, se, n), (4.5, 1.5, 2));
        // Episode 2 only in trial 0.
        assert_eq!(
            window_stat(&trials, |t| &t.realised, (2, 2)),
            Some((7.0, 0.0, 1))
        );
        assert_eq!(window_stat(&trials, |t| &t.expected, (5, 6)), None);

        let mut s = String::new();
        write_cost_by_start(&mut s, &trials);
        // a: trial 0 only, first 4, last 6; b: trial 0 (2, 2) and trial 1 (8, 4).
        assert!(s.contains("| a | 1 | 4.00 ± 0.00 | 6.00 ± 0.00 |"), "{s}");
        assert!(s.contains("| b | 2 | 5.00 ± 3.00 | 3.00 ± 1.00 |"), "{s}");
    }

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

    #[test]
    fn claims_print_like_the_paper() {
        assert_eq!(Claim::about(275.0).to_string(), "≈275");
        assert_eq!(Claim::below(60.0).to_string(), "<60");
        assert_eq!(Claim::about(12.5).to_string(), "≈12.5");
    }

    #[test]
    fn known_experiments_have_their_references() {
        assert_eq!(
            PaperReference::for_experiment("campus-single"),
            PaperReference::campus_single()
        );
        assert_eq!(
            PaperReference::for_experiment("campus-random").total_signals,
            Some(Claim::about(375.0))
        );
        assert_eq!(
            PaperReference::for_experiment("av-passing").total_signals,
            Some(Claim::below(60.0))
        );
        let other = PaperReference::for_experiment("toy");
        assert_eq!(other.experiment, "toy");
        assert!(!other.has_values());
        // Table 1 rows each sum to 100 (up to the paper's rounding).
        for r in PaperReference::campus_single().actions_per_level {
            let sum: f64 = r.percent.iter().sum();
            assert!((sum - 100.0).abs() < 0.05, "episode {}: {sum}", r.episode);
        }
    }
}
