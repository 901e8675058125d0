//! The expected-cost section: window means over trials, and per episode start when asked.

use std::fmt::Write as _;

use super::note::write_note;
use super::paper::PaperReference;
use crate::settings::RunSettings;
use crate::stats::mean_stderr;
use crate::{Aggregate, TrialCosts};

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
    trials: &[TrialCosts],
    values: impl Fn(&TrialCosts) -> &[f64],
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
pub(super) fn write_expected_cost(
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
fn write_cost_by_start(s: &mut String, costs: &[TrialCosts]) {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn costs(trial: u32, expected: &[f64], start: &[&str]) -> TrialCosts {
        TrialCosts {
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
}
