//! The `.lab` parser (Storm's `#DECLARATION` form and PRISM's), and the initial state and
//! goals it gives.

use std::collections::HashMap;

use cas_ssp::StateId;

use super::lines::{Lines, is_space, parse_index, shown};
use crate::Label;
use crate::error::{Problem, Sink};

/// The parsed labelling.
pub(crate) struct Lab {
    pub(crate) labels: Vec<Label>,
    /// The line of the label declaration (where missing-label problems are reported).
    pub(crate) decl_line: usize,
    /// The first two lines that gave `init` to a state, with the states.
    init_lines: Vec<(u32, usize)>,
}

pub(super) fn parse_lab(
    data: &[u8],
    file: &str,
    n_states: Option<usize>,
    sink: &mut Sink,
) -> Option<Lab> {
    let mut lines = Lines::new(data);
    let mut f: [&[u8]; 1] = [&[]; 1];
    let Some((first_ln, first, _)) = lines.next_fields(&mut f) else {
        sink.push(
            file,
            1,
            Problem::EmptyFile {
                expected: "`#DECLARATION`",
            },
        );
        return None;
    };
    let mut lab = Lab {
        labels: Vec::new(),
        decl_line: first_ln,
        init_lines: Vec::new(),
    };
    let mut index: HashMap<Vec<u8>, usize> = HashMap::new();
    let prism = if f[0] == b"#DECLARATION" {
        false
    } else if first.contains(&b'=') {
        true
    } else {
        sink.push(
            file,
            first_ln,
            Problem::MissingDeclaration {
                found: shown(first),
            },
        );
        return None;
    };
    // PRISM numbers its labels; `by_number[i]` is the position of label `i` in `lab.labels`.
    let mut by_number: HashMap<u32, usize> = HashMap::new();
    let mut replay: Option<(usize, &[u8])> = None;
    if prism {
        for tok in first.split(|&b| is_space(b)).filter(|t| !t.is_empty()) {
            let parsed = tok.iter().position(|&b| b == b'=').and_then(|eq| {
                let number = parse_index(&tok[..eq])?;
                let name = tok[eq + 1..].strip_prefix(b"\"")?.strip_suffix(b"\"")?;
                (!name.is_empty()).then_some((number, name))
            });
            let Some((number, name)) = parsed else {
                sink.push(
                    file,
                    first_ln,
                    Problem::MissingDeclaration { found: shown(tok) },
                );
                continue;
            };
            declare(&mut lab, &mut index, name, file, first_ln, sink);
            if let Some(&pos) = index.get(name) {
                by_number.insert(number, pos);
            }
        }
    } else {
        let mut ended = false;
        let mut first_decl = true;
        for (ln, line) in lines.by_ref() {
            let line_trim = line.trim_ascii();
            if line_trim == b"#END" {
                ended = true;
                break;
            }
            if line_trim.is_empty() {
                continue;
            }
            let starts_with_state = line_trim
                .split(|&b| is_space(b))
                .next()
                .is_some_and(|t| parse_index(t).is_some());
            if starts_with_state {
                // A state line: the declaration was not closed. Read the states anyway.
                sink.push(file, ln, Problem::MissingEnd { at_eof: false });
                replay = Some((ln, line));
                ended = true;
                break;
            }
            if first_decl {
                lab.decl_line = ln;
                first_decl = false;
            }
            for tok in line.split(|&b| is_space(b)).filter(|t| !t.is_empty()) {
                declare(&mut lab, &mut index, tok, file, ln, sink);
            }
        }
        if !ended {
            sink.push(
                file,
                lines.last_line(),
                Problem::MissingEnd { at_eof: true },
            );
            return None;
        }
    }
    let declared = lab
        .labels
        .iter()
        .map(|l| l.name.as_str())
        .collect::<Vec<_>>()
        .join(" ");
    let init_pos = index.get(b"init".as_slice()).copied();
    for (ln, line) in replay.into_iter().chain(lines) {
        let mut toks = line.split(|&b| is_space(b)).filter(|t| !t.is_empty());
        let Some(first) = toks.next() else {
            continue;
        };
        let state_tok = if prism {
            match first.strip_suffix(b":") {
                Some(t) => t,
                None => {
                    sink.push(file, ln, Problem::PrismStateLine { found: shown(line) });
                    continue;
                }
            }
        } else {
            first
        };
        let Some(state) = parse_index(state_tok) else {
            sink.push(
                file,
                ln,
                Problem::BadIndex {
                    field: "state",
                    found: shown(state_tok),
                },
            );
            continue;
        };
        if let Some(n) = n_states
            && state as usize >= n
        {
            sink.push(
                file,
                ln,
                Problem::StateOutOfRange {
                    field: "state",
                    state: u64::from(state),
                    n_states: n,
                },
            );
            continue;
        }
        for tok in toks {
            let pos = if prism {
                parse_index(tok).and_then(|i| by_number.get(&i).copied())
            } else {
                index.get(tok).copied()
            };
            let Some(pos) = pos else {
                sink.push(
                    file,
                    ln,
                    Problem::UndeclaredLabel {
                        label: shown(tok),
                        declared: declared.clone(),
                    },
                );
                continue;
            };
            lab.labels[pos].states.push(StateId::new(state as usize));
            if Some(pos) == init_pos
                && lab.init_lines.len() < 2
                && lab.init_lines.iter().all(|&(s, _)| s != state)
            {
                lab.init_lines.push((state, ln));
            }
        }
    }
    for l in &mut lab.labels {
        l.states.sort_unstable();
        l.states.dedup();
    }
    Some(lab)
}

fn declare(
    lab: &mut Lab,
    index: &mut HashMap<Vec<u8>, usize>,
    name: &[u8],
    file: &str,
    ln: usize,
    sink: &mut Sink,
) {
    if index.contains_key(name) {
        sink.push(
            file,
            ln,
            Problem::DuplicateDeclaration { label: shown(name) },
        );
        return;
    }
    index.insert(name.to_vec(), lab.labels.len());
    lab.labels.push(Label {
        name: String::from_utf8_lossy(name).into_owned(),
        states: Vec::new(),
    });
}

/// The initial state and the goal states (ascending), from the labelling; problems go to `sink`.
pub(super) fn initial_and_goals<'l>(
    lab: &'l Lab,
    goal_label: &str,
    file: &str,
    sink: &mut Sink,
) -> (Option<StateId>, Option<&'l [StateId]>) {
    let declared = lab
        .labels
        .iter()
        .map(|l| l.name.as_str())
        .collect::<Vec<_>>()
        .join(" ");
    let find = |name: &str| lab.labels.iter().find(|l| l.name == name);
    let initial = match find("init") {
        None => {
            sink.push(
                file,
                lab.decl_line,
                Problem::RequiredLabelMissing {
                    label: "init".into(),
                    role: "initial state",
                    declared: declared.clone(),
                },
            );
            None
        }
        Some(l) if l.states.len() == 1 => Some(l.states[0]),
        Some(l) => {
            let line = lab.init_lines.get(1).map_or(lab.decl_line, |&(_, ln)| ln);
            sink.push(
                file,
                line,
                Problem::InitCount {
                    states: l.states.iter().take(10).map(|s| s.raw()).collect(),
                    count: l.states.len(),
                },
            );
            None
        }
    };
    let goals = match find(goal_label) {
        None => {
            sink.push(
                file,
                lab.decl_line,
                Problem::RequiredLabelMissing {
                    label: goal_label.into(),
                    role: "goal",
                    declared,
                },
            );
            None
        }
        Some(l) => {
            if l.states.is_empty() {
                sink.push(
                    file,
                    lab.decl_line,
                    Problem::NoGoalState {
                        label: goal_label.into(),
                    },
                );
            }
            Some(l.states.as_slice())
        }
    };
    (initial, goals)
}
