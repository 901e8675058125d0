//! Hand-written byte parsers for `.tra`, `.lab` and `.trew`: one pass each, no regex, no
//! allocation per line. One file per file kind; `lines` is the scanner they share.

mod lab;
pub(crate) mod lines;
mod tra;
mod trew;

use cas_ssp::StateId;

use lab::{initial_and_goals, parse_lab};
use tra::parse_tra;
use trew::parse_trew;

use crate::error::{MAX_DIAGNOSTICS, Problem, Sink};
use crate::{ExplicitError, ExplicitMdp, FileNames};

/// Reports the non-goal states of the deadlock runs. Work is bounded by the diagnostics kept
/// plus the goals skipped; the rest is only counted.
fn report_deadlocks(
    runs: &[(u64, u64, usize)],
    goals: &[StateId],
    goal_label: &str,
    file: &str,
    sink: &mut Sink,
) {
    let goals_in = |a: u64, b: u64| {
        goals.partition_point(|g| u64::from(g.raw()) < b)
            - goals.partition_point(|g| u64::from(g.raw()) < a)
    };
    for &(first, end, ln) in runs {
        let mut s = first;
        while s < end && sink.diagnostics.len() < MAX_DIAGNOSTICS {
            if goals
                .binary_search_by_key(&s, |g| u64::from(g.raw()))
                .is_err()
            {
                sink.push(
                    file,
                    ln,
                    Problem::Deadlock {
                        state: s as u32,
                        goal_label: goal_label.to_owned(),
                    },
                );
            }
            s += 1;
        }
        if s < end {
            sink.omitted += (end - s) as usize - goals_in(s, end);
        }
    }
}

/// Parses the three files (as bytes) into a model, collecting every problem.
pub(crate) fn parse_all(
    tra_data: &[u8],
    lab_data: &[u8],
    trew_data: Option<&[u8]>,
    goal_label: &str,
    names: &FileNames,
) -> Result<ExplicitMdp, ExplicitError> {
    let mut tra_sink = Sink::default();
    let mut lab_sink = Sink::default();
    let mut trew_sink = Sink::default();
    let tra = parse_tra(tra_data, &names.tra, &mut tra_sink);
    // Without a header, the state count is the largest id seen: only trust it (for range checks,
    // deadlocks and reward look-ups) when every transition line was read.
    let tra_clean = tra.usable && tra_sink.is_empty();
    let n_states = (tra_clean || (tra.usable && tra.sized_by_header)).then_some(tra.n_states);
    let lab = parse_lab(lab_data, &names.lab, n_states, &mut lab_sink);
    let (initial, goals) = match &lab {
        Some(lab) => initial_and_goals(lab, goal_label, &names.lab, &mut lab_sink),
        None => (None, None),
    };
    if let Some(goals) = goals
        && tra_clean
    {
        report_deadlocks(&tra.deadlocks, goals, goal_label, &names.tra, &mut tra_sink);
    }
    // Rows: the `.tra` file's choices, in file order.
    let n_rows = tra.succ_start.len() - 1;
    let cost = match trew_data {
        Some(data) if tra.usable => parse_trew(
            data,
            &names.trew,
            &names.tra,
            &tra,
            tra_clean,
            &mut trew_sink,
        ),
        _ => vec![1.0; n_rows],
    };
    let mut diagnostics = Vec::new();
    let mut omitted = 0;
    for mut sink in [tra_sink, lab_sink, trew_sink] {
        sink.diagnostics.sort_by_key(|d| d.line);
        omitted += sink.omitted;
        diagnostics.append(&mut sink.diagnostics);
    }
    if diagnostics.len() > MAX_DIAGNOSTICS {
        omitted += diagnostics.len() - MAX_DIAGNOSTICS;
        diagnostics.truncate(MAX_DIAGNOSTICS);
    }
    if !diagnostics.is_empty() || omitted > 0 {
        return Err(ExplicitError::Invalid {
            diagnostics,
            omitted,
        });
    }
    let (Some(initial), Some(goals)) = (initial, goals) else {
        unreachable!("a labelling without problems has an initial state and goals");
    };
    let mut goal = vec![false; tra.n_states];
    for g in goals {
        goal[g.index()] = true;
    }
    let Some(lab) = lab else {
        unreachable!("goals come from a labelling");
    };
    let mut choice_start = Vec::with_capacity(tra.n_states + 1);
    for &(state, row) in &tra.sources {
        // States skipped before `state` (goals without choices) start, and end, at its row.
        choice_start.resize(state + 1, row);
    }
    choice_start.resize(tra.n_states + 1, n_rows);
    Ok(ExplicitMdp {
        n_states: tra.n_states,
        initial,
        goal,
        goal_label: goal_label.to_owned(),
        choice_start,
        succ_start: tra.succ_start,
        succ_state: tra.succ_state,
        succ_prob: tra.succ_prob,
        cost,
        labels: lab.labels,
    })
}
