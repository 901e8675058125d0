#![doc = include_str!("../README.md")]
//!
//! # The format
//!
//! What Storm 2 (`storm --explicit m.tra m.lab --transrew m.trew`, stormpy's
//! `build_model_from_explicit(tra, lab, transition_rewards=trew)`) reads, checked against
//! stormpy 2.0.0:
//!
//! - **`.tra`**: the first line is the model hint `mdp`; then one line `src choice dst prob` per
//!   transition, sorted by source state, then choice. The choices of a state are numbered
//!   0, 1, 2, … without gaps; the destinations of one choice may come in any order but not twice.
//!   Probabilities are in (0, 1] and each choice's sum to 1 within
//!   [`cas_ssp::ROW_SUM_TOLERANCE`] (1e-9, the solver's tolerance too, so a file that reads
//!   compiles). A choice outside it is an error naming its line and its sum, not rescaled: the
//!   numbers written are the numbers solved. Without a header the number of states is the
//!   largest id on any line + 1.
//! - **`.lab`**: `#DECLARATION`, a line with the space-separated label names (e.g. `init goal`),
//!   `#END`, then lines `state label label …`. `init` must mark exactly one state: s₀. The goal
//!   label (usually `goal`) must mark at least one state.
//! - **`.trew`**: lines `src choice dst reward`, sorted by source state, then choice (Storm
//!   rejects other orders), each for a transition the `.tra` file has, at most once. A
//!   transition without a line has reward 0.
//!
//! **PRISM's export** is accepted too: a `.tra` whose first line is `states choices transitions`
//! instead of `mdp` (the counts are verified, and ids must be below `states`; a fifth field, the
//! action label, is allowed; [`choice_lines`] reads it), a `.lab` in PRISM's `0="init" 1="goal"` / `state:
//! label-index …` form, and a `.trew` with a header `states choices entries`. Storm itself does
//! not read the PRISM header (it fails with "Unable to find model hint"); [`write()`] always
//! writes the Storm form.
//!
//! Lines may be separated by `\n` or `\r\n`; fields by any ASCII whitespace; blank lines are
//! skipped. Numbers are whatever [`str::parse::<f64>`] accepts; ids are decimal `u32`.
//!
//! # Costs from transition rewards
//!
//! The cas cost C(s, a) of a state-action pair is written as the **same reward on each
//! transition** of the choice: `s a t C(s, a)` for every successor t. On reading, a choice whose
//! transitions all carry the same reward r gets C = r exactly (bit for bit); otherwise (rewards
//! differ, or some transitions have no line and so reward 0) C = Σₜ P(s, a, t)·R(s, a, t), the
//! probability-weighted expected reward. That is Storm's own reading of transition rewards for
//! `Rmin=? [F "goal"]` (Storm computes Σₜ P·r even when all r are equal, which differs from r only
//! by the rounding of ΣP), so the values of the [`Ssp`] view and Storm's agree. Without a
//! `.trew` file ([`ExplicitMdp::parse`] with `None`) every choice costs 1: the expected number of
//! steps.
//!
//! # Goals are absorbing
//!
//! In the [`Ssp`] view a goal state offers no actions, costs 0, and (if asked) loops to itself,
//! whatever choices and rewards the files list for it (they are still validated). Storm's
//! `Rmin=? [F "goal"]` counts reward only until the goal is first reached, so a goal's choices
//! never affect a value; making goals absorbing gives the same values and meets the
//! [`cas_ssp::Ssp`] contract that `cas_ssp::check` verifies. The file counts
//! ([`ExplicitMdp::n_choices`], [`ExplicitMdp::n_transitions`]) still include the goals' choices,
//! to match Storm's statistics.
//!
//! # Deadlock states
//!
//! A state without any `.tra` line is fine if it carries the goal label. Otherwise it is an error
//! ([`Problem::Deadlock`], reported at the line where its choices would have started): Storm
//! (with its default `fix_deadlocks`) silently adds a self-loop, which makes the state's value
//! infinite, and cas prefers to say so. Storm 2.0's parser fails ("Expected not more than N
//! rows") on a deadlock at the *highest* state id even with `fix_deadlocks`; [`write()`] always
//! writes a self-loop for goals, so its files never have deadlocks.
//!
//! # Errors
//!
//! Reading collects every problem of all three files (up to [`MAX_DIAGNOSTICS`]; the rest are
//! counted) into one [`ExplicitError::Invalid`] whose message has one `file:line: problem` per
//! line. When the `.tra` file has problems, checks that depend on its state count (label states
//! out of range, deadlocks, rewards for missing transitions) are skipped rather than reported
//! falsely.
//!
//! # Performance
//!
//! Each file is read with one `read` and parsed by hand in one pass: fields are split on
//! whitespace, ids parsed as digits, numbers with `str::parse::<f64>`; no regex, no allocation
//! per line.

mod choices;
mod error;
mod parse;
mod write;

use std::path::Path;

use cas_ssp::{ActionId, Ssp, StateId, Successor};

pub use choices::{ChoiceLine, choice_lines};
pub use error::{Diagnostic, ExplicitError, MAX_DIAGNOSTICS, Problem};
pub use write::{WriteSummary, write, write_summary, write_to};

/// The names used for the three files in error messages.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FileNames {
    /// The transitions file.
    pub tra: String,
    /// The labels file.
    pub lab: String,
    /// The transition rewards file.
    pub trew: String,
}

impl Default for FileNames {
    /// `model.tra`, `model.lab`, `model.trew`.
    fn default() -> Self {
        FileNames {
            tra: "model.tra".into(),
            lab: "model.lab".into(),
            trew: "model.trew".into(),
        }
    }
}

impl FileNames {
    /// The paths as displayed (`trew` defaults to `model.trew` when absent).
    pub fn from_paths(tra: &Path, lab: &Path, trew: Option<&Path>) -> FileNames {
        FileNames {
            tra: tra.display().to_string(),
            lab: lab.display().to_string(),
            trew: trew.map_or_else(|| "model.trew".into(), |p| p.display().to_string()),
        }
    }
}

/// A label and the states that carry it.
#[derive(Clone, Debug, PartialEq)]
struct Label {
    name: String,
    /// Ascending, without repeats.
    states: Vec<StateId>,
}

/// An MDP read from explicit files, in compressed sparse row form.
///
/// Implements [`Ssp`]: states are the file's ids, the actions of a non-goal state are its choice
/// numbers `0..k`, costs come from the `.trew` file (see the crate docs), goals are absorbing.
/// The labelling is kept: [`ExplicitMdp::has_label`], [`ExplicitMdp::states_with_label`].
#[derive(Clone, Debug, PartialEq)]
pub struct ExplicitMdp {
    n_states: usize,
    initial: StateId,
    goal: Vec<bool>,
    goal_label: String,
    /// `choice_start[s]..choice_start[s + 1]` are the rows of state s (n_states + 1 entries).
    choice_start: Vec<usize>,
    /// `succ_start[r]..succ_start[r + 1]` are the transitions of row r.
    succ_start: Vec<usize>,
    succ_state: Vec<StateId>,
    succ_prob: Vec<f64>,
    /// C of each row (for goal rows, the file's value; the Ssp view reports 0).
    cost: Vec<f64>,
    labels: Vec<Label>,
}

impl ExplicitMdp {
    /// Reads `tra`, `lab` and (if given) `trew`; the goal states are those labelled
    /// `goal_label`. Each file is read with one `read`; error messages name the paths as given.
    pub fn read(
        tra: &Path,
        lab: &Path,
        trew: Option<&Path>,
        goal_label: &str,
    ) -> Result<ExplicitMdp, ExplicitError> {
        let names = FileNames::from_paths(tra, lab, trew);
        let slurp = |p: &Path, name: &str| {
            std::fs::read(p).map_err(|source| ExplicitError::Io {
                file: name.to_owned(),
                action: "read",
                source,
            })
        };
        let tra_data = slurp(tra, &names.tra)?;
        let lab_data = slurp(lab, &names.lab)?;
        let trew_data = trew.map(|p| slurp(p, &names.trew)).transpose()?;
        parse::parse_all(
            &tra_data,
            &lab_data,
            trew_data.as_deref(),
            goal_label,
            &names,
        )
    }

    /// Parses the files' contents; `names` are used in error messages
    /// ([`FileNames::default`] gives `model.tra` etc.).
    pub fn parse(
        tra: &str,
        lab: &str,
        trew: Option<&str>,
        goal_label: &str,
        names: &FileNames,
    ) -> Result<ExplicitMdp, ExplicitError> {
        parse::parse_all(
            tra.as_bytes(),
            lab.as_bytes(),
            trew.map(str::as_bytes),
            goal_label,
            names,
        )
    }

    /// Like [`ExplicitMdp::parse`], but on the files' raw bytes, as [`ExplicitMdp::read`] sees
    /// them: bytes that are not UTF-8 are a located error, not a precondition.
    pub fn parse_bytes(
        tra: &[u8],
        lab: &[u8],
        trew: Option<&[u8]>,
        goal_label: &str,
        names: &FileNames,
    ) -> Result<ExplicitMdp, ExplicitError> {
        parse::parse_all(tra, lab, trew, goal_label, names)
    }

    /// The number of choices in the `.tra` file, goal states' included (Storm's "Choices").
    pub fn n_choices(&self) -> usize {
        self.succ_start.len() - 1
    }

    /// The number of transition lines in the `.tra` file (Storm's "Transitions").
    pub fn n_transitions(&self) -> usize {
        self.succ_state.len()
    }

    /// The label that marks the goal states.
    pub fn goal_label(&self) -> &str {
        &self.goal_label
    }

    /// The declared labels, in declaration order.
    pub fn label_names(&self) -> impl Iterator<Item = &str> {
        self.labels.iter().map(|l| l.name.as_str())
    }

    /// The states carrying `label`, ascending; `None` if the label is not declared.
    pub fn states_with_label(&self, label: &str) -> Option<&[StateId]> {
        self.labels
            .iter()
            .find(|l| l.name == label)
            .map(|l| l.states.as_slice())
    }

    /// Whether state `s` carries `label` (false for undeclared labels).
    pub fn has_label(&self, s: StateId, label: &str) -> bool {
        self.states_with_label(label)
            .is_some_and(|states| states.binary_search(&s).is_ok())
    }

    /// The labels state `s` carries, in declaration order.
    pub fn labels_of(&self, s: StateId) -> Vec<&str> {
        self.labels
            .iter()
            .filter(|l| l.states.binary_search(&s).is_ok())
            .map(|l| l.name.as_str())
            .collect()
    }

    fn row(&self, s: StateId, a: ActionId) -> usize {
        let r = self.choice_start[s.index()] + a.index();
        assert!(
            r < self.choice_start[s.index() + 1],
            "state {s} has no action {a}"
        );
        r
    }
}

impl Ssp for ExplicitMdp {
    fn n_states(&self) -> usize {
        self.n_states
    }

    fn initial_state(&self) -> StateId {
        self.initial
    }

    fn is_goal(&self, s: StateId) -> bool {
        self.goal[s.index()]
    }

    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        if !self.goal[s.index()] {
            let k = self.choice_start[s.index() + 1] - self.choice_start[s.index()];
            acc.extend((0..k).map(ActionId::new));
        }
    }

    /// # Panics
    /// If `a` is not an action of the non-goal state `s`. For a goal state, any `a` gives the
    /// self-loop.
    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>) {
        if self.goal[s.index()] {
            acc.push(Successor::new(s, 1.0));
            return;
        }
        let r = self.row(s, a);
        let range = self.succ_start[r]..self.succ_start[r + 1];
        acc.extend(
            self.succ_state[range.clone()]
                .iter()
                .zip(&self.succ_prob[range])
                .map(|(&t, &p)| Successor::new(t, p)),
        );
    }

    /// # Panics
    /// If `a` is not an action of the non-goal state `s`.
    fn cost(&self, s: StateId, a: ActionId) -> f64 {
        if self.goal[s.index()] {
            0.0
        } else {
            self.cost[self.row(s, a)]
        }
    }
}
