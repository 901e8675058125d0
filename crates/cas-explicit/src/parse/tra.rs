//! The `.tra` parser: transitions in CSR form, with every problem located.

use cas_ssp::{ROW_SUM_TOLERANCE, StateId};

use super::lines::{Lines, parse_index, parse_number, parse_transition_ids, shown};
use crate::error::{Problem, Sink};

/// Model-type hints Storm knows besides `mdp`; named in the error so the user sees the cause.
const OTHER_MODEL_TYPES: [&str; 6] = ["dtmc", "ctmc", "ma", "pomdp", "smg", "ctmdp"];

const TRA_LINE: &str = "src choice dst prob";

/// The parsed transition structure, in CSR form.
pub(crate) struct Tra {
    pub(crate) n_states: usize,
    /// Each source state with the first of its rows, ascending by state. Sparse, so that ids
    /// skipped between sources (a mistyped huge id) cost nothing; made dense only for a valid
    /// model, whose states are bounded by the files' lines.
    pub(crate) sources: Vec<(usize, usize)>,
    pub(crate) succ_start: Vec<usize>,
    pub(crate) succ_state: Vec<StateId>,
    pub(crate) succ_prob: Vec<f64>,
    /// Runs `first..end` of states without choices, with the line where their choices would
    /// have started. (Runs, not states: a mistyped huge id must not cost memory per state.)
    pub(crate) deadlocks: Vec<(u64, u64, usize)>,
    /// Whether the parse got far enough for the state count to mean something.
    pub(crate) usable: bool,
    /// Whether a PRISM header fixed the state count (otherwise it is the largest id + 1).
    pub(crate) sized_by_header: bool,
}

impl Tra {
    /// The rows of state `s` (empty for states after the last source state).
    pub(super) fn rows(&self, s: usize) -> std::ops::Range<usize> {
        let end = self.succ_start.len() - 1;
        match self.sources.binary_search_by_key(&s, |&(state, _)| state) {
            Ok(i) => self.sources[i].1..self.sources.get(i + 1).map_or(end, |&(_, row)| row),
            Err(_) => end..end,
        }
    }
}

/// The choice being read.
struct OpenChoice {
    state: u32,
    choice: u32,
    first_line: usize,
    poisoned: bool,
}

pub(super) fn parse_tra(data: &[u8], file: &str, sink: &mut Sink) -> Tra {
    let mut tra = Tra {
        n_states: 0,
        sources: Vec::new(),
        succ_start: vec![0],
        succ_state: Vec::new(),
        succ_prob: Vec::new(),
        deadlocks: Vec::new(),
        usable: false,
        sized_by_header: false,
    };
    let mut lines = Lines::new(data);
    let mut f: [&[u8]; 5] = [&[]; 5];
    let Some((header_line, first, n)) = lines.next_fields(&mut f) else {
        sink.push(
            file,
            1,
            Problem::EmptyFile {
                expected: "the model hint `mdp`",
            },
        );
        return tra;
    };
    // Header: `mdp`, or PRISM's `states choices transitions`.
    let mut prism: Option<[u32; 3]> = None;
    let mut replay_first = false;
    if n == 1 && f[0] == b"mdp" {
        // Storm's model hint: nothing more to read.
    } else if n == 1 && OTHER_MODEL_TYPES.iter().any(|t| t.as_bytes() == f[0]) {
        sink.push(
            file,
            header_line,
            Problem::UnsupportedModelType { found: shown(f[0]) },
        );
        return tra;
    } else if let (3, Some(a), Some(b), Some(c)) =
        (n, parse_index(f[0]), parse_index(f[1]), parse_index(f[2]))
    {
        prism = Some([a, b, c]);
    } else {
        sink.push(
            file,
            header_line,
            Problem::MissingHeader {
                found: shown(first),
            },
        );
        // A file that simply lacks the hint: still check its transitions.
        replay_first = n == 4;
        if !replay_first {
            return tra;
        }
    }
    tra.usable = true;
    tra.sized_by_header = prism.is_some();
    // A transition line has at least 8 bytes; most generated ones about 20.
    let estimate = data.len() / 20;
    tra.succ_state.reserve(estimate);
    tra.succ_prob.reserve(estimate);
    let max_fields = if prism.is_some() { 5 } else { 4 };
    let mut open: Option<OpenChoice> = None;
    let mut scratch: Vec<(u32, usize, f64)> = Vec::new();
    let mut max_id: Option<u32> = None;
    let mut last_line = header_line;
    let mut data_lines: u64 = 0;
    let mut pending = replay_first.then_some((header_line, n));
    let mut poison_next = false;
    loop {
        let (ln, n) = match pending.take() {
            Some(p) => p,
            None => match lines.next_fields(&mut f) {
                Some((ln, _, n)) => (ln, n),
                None => break,
            },
        };
        last_line = ln;
        data_lines += 1;
        if n != 4 && n != max_fields {
            sink.push(
                file,
                ln,
                Problem::FieldCount {
                    expected: TRA_LINE,
                    found: n,
                },
            );
            poison_around(&mut open, &mut poison_next);
            continue;
        }
        let [src, choice, dst] = parse_transition_ids(&f, file, ln, sink);
        let prob = parse_number(f[3]);
        if prob.is_none() {
            sink.push(
                file,
                ln,
                Problem::BadNumber {
                    field: "prob",
                    found: shown(f[3]),
                },
            );
        }
        let (Some(src), Some(choice)) = (src, choice) else {
            poison_around(&mut open, &mut poison_next);
            continue;
        };
        // A transition that cannot be used still belongs to its choice: it `poisons` the choice
        // (no row-sum check, which would only repeat the problem).
        let mut usable = dst.is_some() && prob.is_some();
        if let Some([n_states, _, _]) = prism {
            for (name, v) in [("src", Some(src)), ("dst", dst)] {
                if let Some(v) = v
                    && v >= n_states
                {
                    sink.push(
                        file,
                        ln,
                        Problem::StateOutOfRange {
                            field: name,
                            state: u64::from(v),
                            n_states: n_states as usize,
                        },
                    );
                    usable = false;
                }
            }
            if src >= n_states {
                continue;
            }
        }
        if let Some(p) = prob
            && !(p > 0.0 && p <= 1.0)
        {
            sink.push(file, ln, Problem::BadProbability { value: p });
            usable = false;
        }
        // Place the line in the (state, choice) structure.
        let same_choice = match &open {
            None => {
                if src > 0 {
                    tra.deadlocks.push((0, u64::from(src), ln));
                }
                if choice != 0 {
                    sink.push(
                        file,
                        ln,
                        Problem::ChoiceGap {
                            state: src,
                            expected: 0,
                            found: choice,
                        },
                    );
                }
                false
            }
            Some(o) if (src, choice) < (o.state, o.choice) => {
                sink.push(
                    file,
                    ln,
                    Problem::NotSorted {
                        state: src,
                        choice,
                        prev_state: o.state,
                        prev_choice: o.choice,
                    },
                );
                continue;
            }
            Some(o) if (src, choice) == (o.state, o.choice) => true,
            Some(o) => {
                let expected = if src == o.state {
                    o.choice + 1
                } else {
                    if src > o.state + 1 {
                        tra.deadlocks
                            .push((u64::from(o.state) + 1, u64::from(src), ln));
                    }
                    0
                };
                if choice != expected {
                    sink.push(
                        file,
                        ln,
                        Problem::ChoiceGap {
                            state: src,
                            expected,
                            found: choice,
                        },
                    );
                }
                false
            }
        };
        if !same_choice {
            if let Some(o) = open.take() {
                close_choice(&mut tra, &o, &mut scratch, file, sink);
            }
            if tra
                .sources
                .last()
                .is_none_or(|&(last, _)| last < src as usize)
            {
                tra.sources.push((src as usize, tra.succ_start.len() - 1));
            }
            open = Some(OpenChoice {
                state: src,
                choice,
                first_line: ln,
                poisoned: std::mem::take(&mut poison_next),
            });
        }
        let o = open.as_mut().expect("a choice is open");
        let (true, Some(dst), Some(prob)) = (usable, dst, prob) else {
            o.poisoned = true;
            continue;
        };
        scratch.push((dst, ln, prob));
        tra.succ_state.push(StateId::new(dst as usize));
        tra.succ_prob.push(prob);
        max_id = Some(max_id.map_or(src.max(dst), |m| m.max(src).max(dst)));
    }
    if let Some(o) = open.take() {
        close_choice(&mut tra, &o, &mut scratch, file, sink);
    }
    tra.n_states = match prism {
        Some([n, _, _]) => n as usize,
        None => max_id.map_or(0, |m| m as usize + 1),
    };
    // `ExplicitMdp` gets a dense `choice_start` over all states only once the files are known
    // to be valid (a mistyped huge id must not allocate).
    let after_last_src = tra.sources.last().map_or(0, |&(last, _)| last + 1);
    if tra.n_states > after_last_src {
        tra.deadlocks
            .push((after_last_src as u64, tra.n_states as u64, last_line));
    }
    if data_lines == 0 {
        sink.push(file, header_line, Problem::NoTransitions);
        tra.usable = false;
    } else if let Some([_, choices, transitions]) = prism
        && sink.is_empty()
    {
        let n_choices = (tra.succ_start.len() - 1) as u64;
        let n_transitions = tra.succ_state.len() as u64;
        for (what, declared, found) in [
            ("choices", u64::from(choices), n_choices),
            ("transitions", u64::from(transitions), n_transitions),
        ] {
            if declared != found {
                sink.push(
                    file,
                    header_line,
                    Problem::HeaderMismatch {
                        what,
                        declared,
                        found,
                    },
                );
            }
        }
    }
    tra
}

/// A line that cannot be placed may belong to the open choice or to the next one: neither gets
/// a row-sum check (it would only repeat the problem).
fn poison_around(open: &mut Option<OpenChoice>, poison_next: &mut bool) {
    if let Some(o) = open {
        o.poisoned = true;
    }
    *poison_next = true;
}

/// Ends the open choice: duplicate destinations and the row sum. The sum is taken in
/// ascending destination order, the order `cas_solver::SparseSsp::compile` sums a row in, so
/// the parser and the solver accept the same rows (the same bits, the same tolerance).
fn close_choice(
    tra: &mut Tra,
    o: &OpenChoice,
    scratch: &mut Vec<(u32, usize, f64)>,
    file: &str,
    sink: &mut Sink,
) {
    tra.succ_start.push(tra.succ_state.len());
    if scratch.len() > 1 {
        scratch.sort_unstable_by_key(|&(dst, ln, _)| (dst, ln));
        for w in scratch.windows(2) {
            if w[0].0 == w[1].0 {
                sink.push(
                    file,
                    w[1].1,
                    Problem::DuplicateTransition {
                        state: o.state,
                        choice: o.choice,
                        dst: w[1].0,
                        first_line: w[0].1,
                    },
                );
            }
        }
    }
    let sum = scratch.iter().fold(0.0, |sum, &(_, _, p)| sum + p);
    scratch.clear();
    if !o.poisoned && (sum - 1.0).abs() > ROW_SUM_TOLERANCE {
        sink.push(
            file,
            o.first_line,
            Problem::RowSum {
                state: o.state,
                choice: o.choice,
                sum,
            },
        );
    }
}
