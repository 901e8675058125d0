//! `summary.md`: the paper-style tables of a run, beside the paper's reported values.

use std::fmt::{self, Write as _};
use std::path::Path;

use crate::fsio;
use crate::rows::{Signal, Subset};
use crate::{Aggregate, AggregateOptions, ReportError};

/// The summary's file name in the run directory.
pub const SUMMARY_FILE: &str = "summary.md";

/// How a paper's number is stated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Relation {
    /// "∼x" in the paper; written `≈x`.
    About,
    /// "fewer than x"; written `<x`.
    Below,
}

/// A number the paper reports, with how it is stated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Claim {
    /// How the number is stated.
    pub relation: Relation,
    /// The number (percent for level-optimality, a count for signals).
    pub value: f64,
}

impl Claim {
    /// `≈value`.
    pub fn about(value: f64) -> Claim {
        Claim {
            relation: Relation::About,
            value,
        }
    }

    /// `<value`.
    pub fn below(value: f64) -> Claim {
        Claim {
            relation: Relation::Below,
            value,
        }
    }
}

impl fmt::Display for Claim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.relation {
            Relation::About => write!(f, "≈{}", self.value),
            Relation::Below => write!(f, "<{}", self.value),
        }
    }
}

/// One row of the paper's Table 1: percent of actions at levels 0–3 at one episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperLevelRow {
    /// The episode.
    pub episode: u32,
    /// Percent at levels 0, 1, 2, 3.
    pub percent: [f64; 4],
}

/// A level-optimality value the paper reports for one subset.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperLevelOptimality {
    /// The subset.
    pub subset: Subset,
    /// The episode the value is stated for; `None` for a plateau with no stated episode.
    pub episode: Option<u32>,
    /// The value, in percent.
    pub claim: Claim,
}

/// What the paper (Basich et al., AAMAS 2020, §6) reports for one experiment; the runner picks
/// it, and [`render_summary`] prints the values beside the run's.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperReference {
    /// The experiment's name, used as the summary's title (e.g. `campus-single`).
    pub experiment: String,
    /// Table 1 rows (percent of actions per level), if the paper has them for this experiment.
    pub actions_per_level: Vec<PaperLevelRow>,
    /// Level-optimality values (Figure 2).
    pub level_optimality: Vec<PaperLevelOptimality>,
    /// The total number of feedback signals received (Figure 2, §6).
    pub total_signals: Option<Claim>,
}

impl PaperReference {
    /// An experiment the paper reports nothing for.
    pub fn none(experiment: impl Into<String>) -> PaperReference {
        PaperReference {
            experiment: experiment.into(),
            actions_per_level: Vec::new(),
            level_optimality: Vec::new(),
            total_signals: None,
        }
    }

    /// The campus delivery robot with a single task: Table 1; ≈90% level-optimality over all and
    /// visited states and ≈100% over reachable states by episode 150 (Figure 2a); ≈275 signals.
    pub fn campus_single() -> PaperReference {
        let row = |episode, percent| PaperLevelRow { episode, percent };
        let at = |subset, value| PaperLevelOptimality {
            subset,
            episode: Some(150),
            claim: Claim::about(value),
        };
        PaperReference {
            experiment: "campus-single".into(),
            actions_per_level: vec![
                row(0, [12.5, 45.8, 0.0, 41.7]),
                row(25, [25.0, 12.5, 50.0, 12.5]),
                row(100, [18.2, 0.0, 0.0, 81.8]),
                row(150, [12.5, 0.0, 0.0, 87.5]),
            ],
            level_optimality: vec![
                at(Subset::All, 90.0),
                at(Subset::Visited, 90.0),
                at(Subset::Reachable, 100.0),
            ],
            total_signals: Some(Claim::about(275.0)),
        }
    }

    /// The campus delivery robot with random tasks: ≈95% level-optimality over all states at
    /// episode 150 and ≈100% by episode 450 (Figure 2b); ≈375 signals.
    pub fn campus_random() -> PaperReference {
        let all = |episode, value| PaperLevelOptimality {
            subset: Subset::All,
            episode: Some(episode),
            claim: Claim::about(value),
        };
        PaperReference {
            experiment: "campus-random".into(),
            actions_per_level: Vec::new(),
            level_optimality: vec![all(150, 95.0), all(450, 100.0)],
            total_signals: Some(Claim::about(375.0)),
        }
    }

    /// The AV obstacle-passing experiment: a plateau of ≈90% level-optimality over all and
    /// visited states (Figure 2c); fewer than 60 signals.
    pub fn av_passing() -> PaperReference {
        let plateau = |subset| PaperLevelOptimality {
            subset,
            episode: None,
            claim: Claim::about(90.0),
        };
        PaperReference {
            experiment: "av-passing".into(),
            actions_per_level: Vec::new(),
            level_optimality: vec![plateau(Subset::All), plateau(Subset::Visited)],
            total_signals: Some(Claim::below(60.0)),
        }
    }

    /// The reference for a known experiment name (`campus-single`, `campus-random`,
    /// `av-passing`), or [`PaperReference::none`] for any other name.
    pub fn for_experiment(name: &str) -> PaperReference {
        match name {
            "campus-single" => PaperReference::campus_single(),
            "campus-random" => PaperReference::campus_random(),
            "av-passing" => PaperReference::av_passing(),
            other => PaperReference::none(other),
        }
    }

    fn has_values(&self) -> bool {
        !self.actions_per_level.is_empty()
            || !self.level_optimality.is_empty()
            || self.total_signals.is_some()
    }
}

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

fn pm(mean: f64, stderr: f64) -> String {
    format!("{mean:.1} ± {stderr:.1}")
}

fn trial_list(indices: &[u32]) -> String {
    indices
        .iter()
        .map(u32::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Renders `summary.md` for `aggregate` beside `paper`'s values. Deterministic: numbers are
/// printed with one decimal (`{:.1}`).
pub fn render_summary(aggregate: &Aggregate, paper: &PaperReference) -> String {
    let mut s = String::new();
    let m = &aggregate.metrics;
    let last = aggregate.last_episode();
    let n_trials = aggregate.trials.len();
    let indices: Vec<u32> = aggregate.trials.iter().map(|t| t.index).collect();
    let levels = &aggregate.levels;
    let table1 = levels.len() == 4 && !paper.actions_per_level.is_empty();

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
            "Values in [brackets] are the paper's (Basich et al., AAMAS 2020, §6)."
        );
    } else {
        let _ = writeln!(
            s,
            "The paper (Basich et al., AAMAS 2020) reports no values for this experiment."
        );
    }

    // Percent of actions per level.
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

    // Level-optimality.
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

    // Signals.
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

    // Truncation.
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

    // Policy maps.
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
                 (episode {}) show trial {}'s policy on the {rows} × {cols} grid. Each cell is \
                 coloured by the level chosen most often among the cell's states (headings, \
                 door or traffic variants); ties go to the lower level.",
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
    s
}

/// Reads the run's completed trials (as [`Aggregate::load`] does; `metrics/` is not needed),
/// renders `summary.md` beside `paper` and writes it atomically. Returns the text.
pub fn summarize(run_dir: &Path, paper: &PaperReference) -> Result<String, ReportError> {
    let aggregate = Aggregate::load(run_dir, &AggregateOptions::default())?;
    let text = render_summary(&aggregate, paper);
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
