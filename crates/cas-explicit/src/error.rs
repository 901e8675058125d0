//! Errors: every problem names its file and line.

use std::fmt;
use std::io;

use cas_ssp::ROW_SUM_TOLERANCE;

/// The most diagnostics an [`ExplicitError::Invalid`] keeps; further ones are only counted.
pub const MAX_DIAGNOSTICS: usize = 100;

/// What went wrong while reading or writing explicit model files.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExplicitError {
    /// A file could not be read, written or renamed (no line: the file itself is the problem).
    #[error("{file}: cannot {action}: {source}")]
    Io {
        /// The file, as the caller named it.
        file: String,
        /// What was attempted: `read`, `create`, `write` or `rename into place`.
        action: &'static str,
        /// The operating system's error.
        #[source]
        source: io::Error,
    },
    /// The files (or the model being written) have problems; all of them are listed, one per
    /// line of the message, each as `file:line: what is wrong`.
    #[error("{}", render(diagnostics, *omitted))]
    Invalid {
        /// The problems, in file order (transitions, then labels, then rewards); at most
        /// [`MAX_DIAGNOSTICS`].
        diagnostics: Vec<Diagnostic>,
        /// How many further problems were found but not kept.
        omitted: usize,
    },
}

impl ExplicitError {
    /// The located problems of an [`ExplicitError::Invalid`]; empty for I/O errors.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        match self {
            ExplicitError::Invalid { diagnostics, .. } => diagnostics,
            ExplicitError::Io { .. } => &[],
        }
    }
}

fn render(diagnostics: &[Diagnostic], omitted: usize) -> String {
    let mut out = String::new();
    for (i, d) in diagnostics.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        out.push_str(&d.to_string());
    }
    if omitted > 0 {
        out.push_str(&format!(
            "\n… and {omitted} more problem{}",
            if omitted == 1 { "" } else { "s" }
        ));
    }
    out
}

/// One located problem: `file:line: problem`.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    /// The file, as the caller named it (see [`crate::FileNames`]).
    pub file: String,
    /// The 1-based line number.
    pub line: usize,
    /// What is wrong there.
    pub problem: Problem,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}: {}", self.file, self.line, self.problem)
    }
}

/// What is wrong at a [`Diagnostic`]'s line.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Problem {
    /// The file has no content at all.
    EmptyFile {
        /// What the first line should have been.
        expected: &'static str,
    },
    /// The `.tra` file's first line is neither the hint `mdp` nor a PRISM header.
    MissingHeader {
        /// The first line as found.
        found: String,
    },
    /// The `.tra` model hint names another model type (`dtmc`, `ctmc`, `ma`, …).
    UnsupportedModelType {
        /// The hint as found.
        found: String,
    },
    /// A line has the wrong number of whitespace-separated fields.
    FieldCount {
        /// The expected shape, e.g. `src choice dst prob`.
        expected: &'static str,
        /// How many fields the line has.
        found: usize,
    },
    /// A field that must be a non-negative integer (fitting in 32 bits) is not.
    BadIndex {
        /// The field's name.
        field: &'static str,
        /// The text found.
        found: String,
    },
    /// A field that must be a number is not.
    BadNumber {
        /// The field's name.
        field: &'static str,
        /// The text found.
        found: String,
    },
    /// A transition probability is not in (0, 1] (or not finite).
    BadProbability {
        /// The value.
        value: f64,
    },
    /// A reward (cost) is negative or not finite.
    BadReward {
        /// The value.
        value: f64,
    },
    /// A line's (state, choice) comes before the previous line's.
    NotSorted {
        /// This line's source state.
        state: u32,
        /// This line's choice.
        choice: u32,
        /// The previous line's source state.
        prev_state: u32,
        /// The previous line's choice.
        prev_choice: u32,
    },
    /// A state's choices are not numbered 0, 1, 2, … without gaps.
    ChoiceGap {
        /// The source state.
        state: u32,
        /// The choice number that should come next.
        expected: u32,
        /// The choice number found.
        found: u32,
    },
    /// The same (src, choice, dst) appears on two lines.
    DuplicateTransition {
        /// The source state.
        state: u32,
        /// The choice.
        choice: u32,
        /// The destination.
        dst: u32,
        /// The line of the first occurrence.
        first_line: usize,
    },
    /// The probabilities of one choice do not sum to 1 within [`cas_ssp::ROW_SUM_TOLERANCE`]
    /// (reported at the choice's first line; summed in ascending destination order, as the
    /// solver's compile sums them, so both decide alike).
    RowSum {
        /// The source state.
        state: u32,
        /// The choice.
        choice: u32,
        /// The sum.
        sum: f64,
    },
    /// A state index is not below the number of states.
    StateOutOfRange {
        /// Which field holds it (`src`, `dst`, `state`, …).
        field: &'static str,
        /// The index.
        state: u64,
        /// The number of states.
        n_states: usize,
    },
    /// A PRISM header's count does not match the file.
    HeaderMismatch {
        /// `states`, `choices`, `transitions` or `reward entries`.
        what: &'static str,
        /// The count in the header.
        declared: u64,
        /// The count in the file.
        found: u64,
    },
    /// A non-goal state has no choices (reported where its lines would have started).
    Deadlock {
        /// The state.
        state: u32,
        /// The goal label, to say why the state is not exempt.
        goal_label: String,
    },
    /// The `.tra` file has a header but no transition lines.
    NoTransitions,
    /// The `.lab` file does not start with `#DECLARATION` (or a PRISM label header).
    MissingDeclaration {
        /// The first line as found.
        found: String,
    },
    /// The `.lab` declaration is not closed by `#END` (before the file ends, or before the first
    /// state line).
    MissingEnd {
        /// Whether the file ended (otherwise a state line came first).
        at_eof: bool,
    },
    /// A PRISM-style `.lab` state line lacks the `state:` prefix.
    PrismStateLine {
        /// The line as found.
        found: String,
    },
    /// A label is declared twice.
    DuplicateDeclaration {
        /// The label.
        label: String,
    },
    /// A state line uses a label that the declaration does not list.
    UndeclaredLabel {
        /// The label (for PRISM label files, its index).
        label: String,
        /// The declared labels, space-separated.
        declared: String,
    },
    /// A label the model needs (`init`, or the goal label) is not declared.
    RequiredLabelMissing {
        /// The label.
        label: String,
        /// Its role: `initial state` or `goal`.
        role: &'static str,
        /// The declared labels, space-separated.
        declared: String,
    },
    /// The `init` label does not mark exactly one state.
    InitCount {
        /// The states it marks (at most the first ten).
        states: Vec<u32>,
        /// How many states it marks.
        count: usize,
    },
    /// The goal label marks no state.
    NoGoalState {
        /// The goal label.
        label: String,
    },
    /// A reward is given for a transition that the `.tra` file does not have.
    NoSuchTransition {
        /// The source state.
        state: u32,
        /// The choice.
        choice: u32,
        /// The destination.
        dst: u32,
        /// The transitions file's name.
        tra: String,
    },
    /// The same (src, choice, dst) gets two rewards.
    DuplicateReward {
        /// The source state.
        state: u32,
        /// The choice.
        choice: u32,
        /// The destination.
        dst: u32,
        /// The line of the first occurrence.
        first_line: usize,
    },
    /// The goal label given to the writer cannot be written as a label.
    InvalidLabelName {
        /// The label.
        label: String,
    },
    /// The model being written has a non-goal state without actions.
    NoActions {
        /// The state.
        state: u32,
    },
}

fn list(states: &[u32]) -> String {
    states
        .iter()
        .map(u32::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::EmptyFile { expected } => write!(f, "the file is empty, expected {expected}"),
            Problem::MissingHeader { found } => write!(
                f,
                "expected the model hint `mdp` or a PRISM header `states choices transitions`, \
                 found `{found}`"
            ),
            Problem::UnsupportedModelType { found } => {
                write!(f, "model type `{found}` is not supported, expected `mdp`")
            }
            Problem::FieldCount { expected, found } => write!(
                f,
                "expected `{expected}`, found {found} field{}",
                if *found == 1 { "" } else { "s" }
            ),
            Problem::BadIndex { field, found } => write!(
                f,
                "expected a non-negative 32-bit integer for `{field}`, found `{found}`"
            ),
            Problem::BadNumber { field, found } => {
                write!(f, "expected a number for `{field}`, found `{found}`")
            }
            Problem::BadProbability { value } => {
                write!(f, "probability {value} is not in (0, 1]")
            }
            Problem::BadReward { value } => {
                write!(f, "reward {value} is not a finite non-negative number")
            }
            Problem::NotSorted {
                state,
                choice,
                prev_state,
                prev_choice,
            } => write!(
                f,
                "state {state} choice {choice} comes after state {prev_state} choice \
                 {prev_choice}; lines must be sorted by source state, then choice"
            ),
            Problem::ChoiceGap {
                state,
                expected,
                found,
            } => write!(
                f,
                "state {state} has choice {found} where choice {expected} was expected; the \
                 choices of a state are numbered 0, 1, 2, … without gaps"
            ),
            Problem::DuplicateTransition {
                state,
                choice,
                dst,
                first_line,
            } => write!(
                f,
                "transition `{state} {choice} {dst}` is given twice (first on line {first_line})"
            ),
            Problem::RowSum { state, choice, sum } => write!(
                f,
                "the probabilities of state {state} choice {choice} sum to {sum}, expected 1 \
                 (within {ROW_SUM_TOLERANCE:e})"
            ),
            Problem::StateOutOfRange {
                field,
                state,
                n_states,
            } => write!(
                f,
                "{field} {state} is out of range: the model has {n_states} state{}",
                if *n_states == 1 { "" } else { "s" }
            ),
            Problem::HeaderMismatch {
                what,
                declared,
                found,
            } => write!(
                f,
                "the header declares {declared} {what}, but the file has {found}"
            ),
            Problem::Deadlock { state, goal_label } => write!(
                f,
                "state {state} has no choices and is not labelled `{goal_label}` (Storm would \
                 add a self-loop; cas rejects deadlock states)"
            ),
            Problem::NoTransitions => write!(f, "the file has no transitions"),
            Problem::MissingDeclaration { found } => write!(
                f,
                "expected `#DECLARATION` (or a PRISM label line `0=\"init\" …`), found `{found}`"
            ),
            Problem::MissingEnd { at_eof: true } => write!(f, "the file ends before `#END`"),
            Problem::MissingEnd { at_eof: false } => write!(
                f,
                "expected `#END` to close the label declaration before this state line"
            ),
            Problem::PrismStateLine { found } => {
                write!(f, "expected `state: label-index …`, found `{found}`")
            }
            Problem::DuplicateDeclaration { label } => {
                write!(f, "label `{label}` is declared twice")
            }
            Problem::UndeclaredLabel { label, declared } => write!(
                f,
                "label `{label}` is not declared (declared: {})",
                if declared.is_empty() {
                    "none"
                } else {
                    declared
                }
            ),
            Problem::RequiredLabelMissing {
                label,
                role,
                declared,
            } => write!(
                f,
                "the {role} label `{label}` is not declared (declared: {})",
                if declared.is_empty() {
                    "none"
                } else {
                    declared
                }
            ),
            Problem::InitCount { states, count } => {
                if *count == 0 {
                    write!(f, "label `init` must mark exactly one state, it marks none")
                } else {
                    write!(
                        f,
                        "label `init` must mark exactly one state, it marks {count}: {}{}",
                        list(states),
                        if *count > states.len() { ", …" } else { "" }
                    )
                }
            }
            Problem::NoGoalState { label } => {
                write!(f, "the goal label `{label}` marks no state")
            }
            Problem::NoSuchTransition {
                state,
                choice,
                dst,
                tra,
            } => write!(
                f,
                "reward for transition `{state} {choice} {dst}`, which {tra} does not have"
            ),
            Problem::DuplicateReward {
                state,
                choice,
                dst,
                first_line,
            } => write!(
                f,
                "transition `{state} {choice} {dst}` gets a second reward (first on line \
                 {first_line})"
            ),
            Problem::InvalidLabelName { label } => write!(
                f,
                "`{label}` cannot be the goal label: a label is non-empty, has no whitespace, \
                 does not start with `#` and is not `init`"
            ),
            Problem::NoActions { state } => write!(
                f,
                "state {state} is not a goal and has no action, so it cannot be written"
            ),
        }
    }
}

/// Collects diagnostics up to [`MAX_DIAGNOSTICS`], counting the rest.
#[derive(Debug, Default)]
pub(crate) struct Sink {
    pub(crate) diagnostics: Vec<Diagnostic>,
    pub(crate) omitted: usize,
}

impl Sink {
    pub(crate) fn push(&mut self, file: &str, line: usize, problem: Problem) {
        if self.diagnostics.len() < MAX_DIAGNOSTICS {
            self.diagnostics.push(Diagnostic {
                file: file.to_owned(),
                line,
                problem,
            });
        } else {
            self.omitted += 1;
        }
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.diagnostics.is_empty() && self.omitted == 0
    }

    pub(crate) fn into_error(self) -> ExplicitError {
        ExplicitError::Invalid {
            diagnostics: self.diagnostics,
            omitted: self.omitted,
        }
    }
}
