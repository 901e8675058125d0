//! Hand-written byte parsers for `.tra`, `.lab` and `.trew`: one pass each, no regex, no
//! allocation per line.

use std::collections::HashMap;

use cas_ssp::StateId;

use crate::error::{MAX_DIAGNOSTICS, Problem, Sink};
use crate::{ExplicitError, ExplicitMdp, FileNames, Label};

/// Largest accepted |Σ p − 1| of one choice.
pub(crate) const ROW_SUM_TOLERANCE: f64 = 1e-6;

/// Model-type hints Storm knows besides `mdp`; named in the error so the user sees the cause.
const OTHER_MODEL_TYPES: [&str; 6] = ["dtmc", "ctmc", "ma", "pomdp", "smg", "ctmdp"];

const TRA_LINE: &str = "src choice dst prob";
const TREW_LINE: &str = "src choice dst reward";

/// Iterates over `(1-based line number, line bytes)`, without the `\n`.
struct Lines<'a> {
    data: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Lines<'a> {
    fn new(data: &'a [u8]) -> Self {
        Lines {
            data,
            pos: 0,
            line: 0,
        }
    }

    /// The next line that has a non-whitespace byte, with its fields split into `out`.
    /// Returns (line number, line, field count); the count may exceed `out.len()`.
    ///
    /// One pass over the bytes: fields are split while looking for the end of the line.
    #[inline]
    fn next_fields<const N: usize>(
        &mut self,
        out: &mut [&'a [u8]; N],
    ) -> Option<(usize, &'a [u8], usize)> {
        let data = self.data;
        let len = data.len();
        while self.pos < len {
            let start = self.pos;
            let mut i = start;
            let mut n = 0;
            self.line += 1;
            loop {
                while i < len && is_space(data[i]) {
                    i += 1;
                }
                if i == len || data[i] == b'\n' {
                    break;
                }
                let field_start = i;
                while i < len && data[i] != b'\n' && !is_space(data[i]) {
                    i += 1;
                }
                if n < N {
                    out[n] = &data[field_start..i];
                }
                n += 1;
            }
            self.pos = i + 1;
            if n > 0 {
                return Some((self.line, &data[start..i], n));
            }
        }
        None
    }

    /// The number of lines seen so far (the last line's number).
    fn last_line(&self) -> usize {
        self.line.max(1)
    }
}

impl<'a> Iterator for Lines<'a> {
    type Item = (usize, &'a [u8]);

    fn next(&mut self) -> Option<Self::Item> {
        if self.pos >= self.data.len() {
            return None;
        }
        let rest = &self.data[self.pos..];
        let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        self.pos += end + 1;
        self.line += 1;
        Some((self.line, &rest[..end]))
    }
}

#[inline]
fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | 0x0b | 0x0c)
}

/// A decimal `u32` without sign or spaces.
#[inline]
fn parse_index(tok: &[u8]) -> Option<u32> {
    if tok.is_empty() || tok.len() > 10 {
        return None;
    }
    let mut v: u64 = 0;
    for &b in tok {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        v = v * 10 + u64::from(d);
    }
    u32::try_from(v).ok()
}

/// Any number `str::parse::<f64>` accepts (finiteness is checked by the caller).
#[inline]
fn parse_number(tok: &[u8]) -> Option<f64> {
    std::str::from_utf8(tok).ok()?.parse::<f64>().ok()
}

/// The `src choice dst` indices that open every `.tra` and `.trew` data line, each one that is
/// not an index reported at `file:ln`.
fn parse_transition_ids(f: &[&[u8]], file: &str, ln: usize, sink: &mut Sink) -> [Option<u32>; 3] {
    let ids = [parse_index(f[0]), parse_index(f[1]), parse_index(f[2])];
    for ((id, field), tok) in ids.iter().zip(["src", "choice", "dst"]).zip(f) {
        if id.is_none() {
            sink.push(
                file,
                ln,
                Problem::BadIndex {
                    field,
                    found: shown(tok),
                },
            );
        }
    }
    ids
}

/// The text of a token or line for a message, cut to 60 characters.
fn shown(bytes: &[u8]) -> String {
    let s = String::from_utf8_lossy(bytes);
    let s = s.trim();
    if s.chars().count() > 60 {
        let cut: String = s.chars().take(57).collect();
        format!("{cut}...")
    } else {
        s.to_owned()
    }
}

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
    fn rows(&self, s: usize) -> std::ops::Range<usize> {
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
    sum: f64,
    poisoned: bool,
}

fn parse_tra(data: &[u8], file: &str, sink: &mut Sink) -> Tra {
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
    let mut scratch: Vec<(u32, usize)> = Vec::new();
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
                sum: 0.0,
                poisoned: std::mem::take(&mut poison_next),
            });
        }
        let o = open.as_mut().expect("a choice is open");
        let (true, Some(dst), Some(prob)) = (usable, dst, prob) else {
            o.poisoned = true;
            continue;
        };
        o.sum += prob;
        scratch.push((dst, ln));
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

/// Ends the open choice: duplicate destinations and the row sum.
fn close_choice(
    tra: &mut Tra,
    o: &OpenChoice,
    scratch: &mut Vec<(u32, usize)>,
    file: &str,
    sink: &mut Sink,
) {
    tra.succ_start.push(tra.succ_state.len());
    if scratch.len() > 1 {
        scratch.sort_unstable();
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
    scratch.clear();
    if !o.poisoned && (o.sum - 1.0).abs() > ROW_SUM_TOLERANCE {
        sink.push(
            file,
            o.first_line,
            Problem::RowSum {
                state: o.state,
                choice: o.choice,
                sum: o.sum,
            },
        );
    }
}

/// The parsed labelling.
pub(crate) struct Lab {
    pub(crate) labels: Vec<Label>,
    /// The line of the label declaration (where missing-label problems are reported).
    pub(crate) decl_line: usize,
    /// The first two lines that gave `init` to a state, with the states.
    init_lines: Vec<(u32, usize)>,
}

fn parse_lab(data: &[u8], file: &str, n_states: Option<usize>, sink: &mut Sink) -> Option<Lab> {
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
fn initial_and_goals<'l>(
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

/// Per-choice costs from a `.trew` file (see the crate docs for the mapping).
///
/// With `tra_clean` false (the `.tra` file had problems), rewards for transitions it lacks are
/// not reported: the transition may be on a line that could not be read.
fn parse_trew(
    data: &[u8],
    file: &str,
    tra_file: &str,
    tra: &Tra,
    tra_clean: bool,
    sink: &mut Sink,
) -> Vec<f64> {
    let n_choices = tra.succ_start.len() - 1;
    let mut cost = vec![0.0; n_choices];
    let mut lines = Lines::new(data);
    let mut f: [&[u8]; 5] = [&[]; 5];
    let Some((first_ln, _, n)) = lines.next_fields(&mut f) else {
        sink.push(
            file,
            1,
            Problem::EmptyFile {
                expected: "lines `src choice dst reward`",
            },
        );
        return cost;
    };
    // Optional PRISM header `states choices entries`.
    let mut prism: Option<(usize, [u32; 3])> = None;
    let mut pending = None;
    if let (3, Some(a), Some(b), Some(c)) =
        (n, parse_index(f[0]), parse_index(f[1]), parse_index(f[2]))
    {
        prism = Some((first_ln, [a, b, c]));
    } else {
        pending = Some((first_ln, n));
    }
    let max_fields = if prism.is_some() { 5 } else { 4 };
    let mut group: Option<RewardGroup> = None;
    let mut entries: u64 = 0;
    loop {
        let (ln, n) = match pending.take() {
            Some(p) => p,
            None => match lines.next_fields(&mut f) {
                Some((ln, _, n)) => (ln, n),
                None => break,
            },
        };
        entries += 1;
        if n != 4 && n != max_fields {
            sink.push(
                file,
                ln,
                Problem::FieldCount {
                    expected: TREW_LINE,
                    found: n,
                },
            );
            continue;
        }
        let [src, choice, dst] = parse_transition_ids(&f, file, ln, sink);
        let reward = parse_number(f[3]);
        if reward.is_none() {
            sink.push(
                file,
                ln,
                Problem::BadNumber {
                    field: "reward",
                    found: shown(f[3]),
                },
            );
        }
        let (Some(src), Some(choice), Some(dst), Some(reward)) = (src, choice, dst, reward) else {
            continue;
        };
        let reward_ok = reward.is_finite() && reward >= 0.0;
        if !reward_ok {
            sink.push(file, ln, Problem::BadReward { value: reward });
        }
        if let Some(g) = &group
            && (src, choice) < (g.state, g.choice)
        {
            sink.push(
                file,
                ln,
                Problem::NotSorted {
                    state: src,
                    choice,
                    prev_state: g.state,
                    prev_choice: g.choice,
                },
            );
            continue;
        }
        if group
            .as_ref()
            .is_none_or(|g| (g.state, g.choice) != (src, choice))
        {
            if let Some(g) = group.take() {
                g.close(&mut cost);
            }
            let s = src as usize;
            let rows = tra.rows(s);
            let row = ((choice as usize) < rows.len()).then_some(rows.start + choice as usize);
            group = Some(RewardGroup::open(src, choice, row, tra));
        }
        let g = group.as_mut().expect("a group is open");
        let Some(pos) = g.find(dst, tra) else {
            if !tra_clean {
                continue;
            }
            sink.push(
                file,
                ln,
                Problem::NoSuchTransition {
                    state: src,
                    choice,
                    dst,
                    tra: tra_file.to_owned(),
                },
            );
            continue;
        };
        if g.seen[pos] != 0 {
            sink.push(
                file,
                ln,
                Problem::DuplicateReward {
                    state: src,
                    choice,
                    dst,
                    first_line: g.seen[pos],
                },
            );
            continue;
        }
        g.seen[pos] = ln;
        if reward_ok {
            g.add(pos, reward, tra);
        }
    }
    if let Some(g) = group.take() {
        g.close(&mut cost);
    }
    if let Some((ln, [n_states, n_ch, n_entries])) = prism
        && sink.is_empty()
    {
        for (what, declared, found) in [
            ("states", u64::from(n_states), tra.n_states as u64),
            ("choices", u64::from(n_ch), n_choices as u64),
            ("reward entries", u64::from(n_entries), entries),
        ] {
            if declared != found {
                sink.push(
                    file,
                    ln,
                    Problem::HeaderMismatch {
                        what,
                        declared,
                        found,
                    },
                );
            }
        }
    }
    cost
}

/// The reward lines of one (state, choice).
struct RewardGroup {
    state: u32,
    choice: u32,
    /// The choice's row in the CSR, if the `.tra` file has it.
    row: Option<usize>,
    /// The line that gave each transition of the row its reward (0: none yet).
    seen: Vec<usize>,
    /// For wide rows: (dst, position) sorted by dst.
    index: Vec<(u32, usize)>,
    listed: usize,
    first: f64,
    all_same: bool,
    weighted: f64,
}

impl RewardGroup {
    const LINEAR_SCAN: usize = 16;

    fn open(state: u32, choice: u32, row: Option<usize>, tra: &Tra) -> Self {
        let (k, index) = match row {
            Some(r) => {
                let range = tra.succ_start[r]..tra.succ_start[r + 1];
                let k = range.len();
                let mut index = Vec::new();
                if k > Self::LINEAR_SCAN {
                    index = range
                        .clone()
                        .map(|i| (tra.succ_state[i].raw(), i - range.start))
                        .collect();
                    index.sort_unstable();
                }
                (k, index)
            }
            None => (0, Vec::new()),
        };
        RewardGroup {
            state,
            choice,
            row,
            seen: vec![0; k],
            index,
            listed: 0,
            first: 0.0,
            all_same: true,
            weighted: 0.0,
        }
    }

    /// The position of `dst` within the row.
    fn find(&self, dst: u32, tra: &Tra) -> Option<usize> {
        let r = self.row?;
        let start = tra.succ_start[r];
        if self.index.is_empty() {
            tra.succ_state[start..tra.succ_start[r + 1]]
                .iter()
                .position(|s| s.raw() == dst)
        } else {
            let i = self.index.partition_point(|&(d, _)| d < dst);
            self.index
                .get(i)
                .filter(|&&(d, _)| d == dst)
                .map(|&(_, p)| p)
        }
    }

    fn add(&mut self, pos: usize, reward: f64, tra: &Tra) {
        let r = self.row.expect("found transitions have a row");
        if self.listed == 0 {
            self.first = reward;
        } else if reward != self.first {
            self.all_same = false;
        }
        self.listed += 1;
        self.weighted += tra.succ_prob[tra.succ_start[r] + pos] * reward;
    }

    fn close(self, cost: &mut [f64]) {
        if let Some(r) = self.row {
            cost[r] = if self.listed == self.seen.len() && self.all_same {
                self.first
            } else {
                self.weighted
            };
        }
    }
}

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
    let n_choices = tra.succ_start.len() - 1;
    let cost = match trew_data {
        Some(data) if tra.usable => parse_trew(
            data,
            &names.trew,
            &names.tra,
            &tra,
            tra_clean,
            &mut trew_sink,
        ),
        _ => vec![1.0; n_choices],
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
    let n_rows = tra.succ_start.len() - 1;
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
