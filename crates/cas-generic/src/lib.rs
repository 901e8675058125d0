#![doc = include_str!("../README.md")]
//!
//! # Design decisions
//! - The file *is* the model: every state, feature value, transition and cost is written out,
//!   so the loader checks each against the others and nothing is derived but the goals'
//!   absorbing rows (which [`cas_domain::DomainBuilder`] adds).
//! - Every problem is reported at the entry and field it is about (`file:line:col`), found
//!   through an outline of the file (module `outline`), not by searching for a name that may appear
//!   in many entries.
//! - "The goal is reachable" means more than the model check's "from the start": from every
//!   state the agent can get to from a start, some goal must still be reachable, so the SSP of
//!   every task is proper and no episode can be stuck in a dead end.
//! - τ is data, like T: a first-match list of rules over the same patterns as κ₀ and the
//!   simulated human, each naming the state the human takes the agent to, or none (the human
//!   performs the attempted action as the domain does, T(s, a, ·)).
//! - A `model: (tra, lab, trew, features, goal_label)` instead of the inline fields reads the
//!   SSP from a Storm/PRISM explicit triple, which `cas-explicit` parses and checks (row sums
//!   with the solver's tolerance, rewards ≥ 0, the `init` and goal labels), and a features file
//!   (RON) with each state's index, name and features and the action alphabet. Actions are
//!   named by the `.tra`'s action labels (PRISM's fifth field), each one declared in the
//!   alphabet, whose order is the model's action ids: a `.tra` without labels is refused rather
//!   than named `a0, a1, …` by choice number, since choice 0 is a different action in each state
//!   and κ₀, the feedback model and the simulated human name actions. The `.trew` is required:
//!   costs are part of the model (cas-explicit's cost 1 per choice without one would silently
//!   make every domain a shortest-path problem).

use std::path::{Path, PathBuf};

mod file;
mod outline;
mod validate;

use cas_domain::{
    ActionId, CompiledPattern, DomainError, DomainModel, FileError, SourceFile, StateId,
};

/// The kind `domain.ron` names for this loader: `kind: "generic"`.
pub const KIND: &str = "generic";

/// How far a transition's probabilities may stray from summing to 1: the model check's
/// tolerance, [`cas_domain::ROW_SUM_TOLERANCE`], so a file the loader accepts is never refused
/// by the solver for its sums.
pub const SUM_TOLERANCE: f64 = cas_domain::ROW_SUM_TOLERANCE;

/// The toy five-state domain shipped in `domains/examples/five-state/`, compiled in.
pub mod bundled {
    use cas_domain::SourceFile;

    /// Where the files live in the repository.
    pub const DIR: &str = "domains/examples/five-state";
    /// `domain.ron`: states, features, transitions, start, goal, τ (parsed by this crate).
    pub const DOMAIN: &str = include_str!("../../../domains/examples/five-state/domain.ron");
    /// `levels.ron`: the four levels (parsed by `cas-autonomy`).
    pub const LEVELS: &str = include_str!("../../../domains/examples/five-state/levels.ron");
    /// `kappa.ron`: κ₀ (parsed by `cas-autonomy`).
    pub const KAPPA: &str = include_str!("../../../domains/examples/five-state/kappa.ron");
    /// `feedback.ron`: the λ̂ estimator, ρ, τ (parsed by `cas-feedback`).
    pub const FEEDBACK: &str = include_str!("../../../domains/examples/five-state/feedback.ron");
    /// `cas.ron`: cost weights, override semantics, start level (parsed by `cas-compose`).
    pub const CAS: &str = include_str!("../../../domains/examples/five-state/cas.ron");
    /// `human.ron`: the simulated human authority (parsed by `cas-feedback`).
    pub const HUMAN: &str = include_str!("../../../domains/examples/five-state/human.ron");

    /// Every bundled file as (file name, text).
    pub const FILES: [(&str, &str); 6] = [
        ("domain.ron", DOMAIN),
        ("levels.ron", LEVELS),
        ("kappa.ron", KAPPA),
        ("feedback.ron", FEEDBACK),
        ("cas.ron", CAS),
        ("human.ron", HUMAN),
    ];

    /// The bundled `domain.ron`, reported as `domains/examples/five-state/domain.ron`.
    pub fn domain_source() -> SourceFile {
        SourceFile::new(format!("{DIR}/domain.ron"), DOMAIN)
    }
}

/// How [`Generic::from_sources_with`] reads the files a `model` names: the path (relative
/// paths joined to the directory of `domain.ron`) to the file's bytes.
pub type ReadFile<'a> = &'a mut dyn FnMut(&Path) -> std::io::Result<Vec<u8>>;

/// Why a generic domain could not be loaded: every problem of `domain.ron` (and of the files
/// its `model` names), located.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", .problems.iter().map(ToString::to_string).collect::<Vec<_>>().join("\n"))]
pub struct GenericError {
    /// The problems in file order (at least one): `domain.ron`'s, then the features file's,
    /// then the explicit files'.
    pub problems: Vec<FileError>,
}

/// One takeover rule: which (s, a) it covers and where the human takes the agent.
#[derive(Clone, Debug, PartialEq)]
struct TakeoverRule {
    pattern: CompiledPattern,
    to: Option<StateId>,
}

/// A generic domain: the model `domain.ron` writes out, its start and goal sets, and its τ.
#[derive(Clone, Debug, PartialEq)]
pub struct Generic {
    model: DomainModel,
    starts: Vec<StateId>,
    goals: Vec<StateId>,
    takeover: Option<Vec<TakeoverRule>>,
    /// The files a `model` named, relative to the directory of `domain.ron`, as read.
    model_files: Vec<(PathBuf, Vec<u8>)>,
}

impl Generic {
    /// Loads `domain.ron`.
    ///
    /// # Errors
    /// A RON syntax or schema error alone; else every semantic problem, in file order, each
    /// at its entry and field: duplicate names, an unknown state, action, feature or value, a
    /// feature left out, probabilities outside (0, 1] or not summing to 1, a cost that is
    /// negative, not finite or too large, an empty start or goal set, a start that is a goal,
    /// a non-goal state without transitions, a goal not reachable, a takeover rule naming
    /// what the domain does not have.
    ///
    /// A `domain.ron` with a `model` reads the files it names from the file system, relative
    /// to the directory `src` is named in (its [`SourceFile::name`] is taken for its path);
    /// [`Generic::from_sources_with`] reads them some other way.
    pub fn from_sources(src: &SourceFile) -> Result<Generic, GenericError> {
        Generic::from_sources_with(src, &mut |path| std::fs::read(path))
    }

    /// Loads `domain.ron` as [`Generic::from_sources`] does, reading the files a `model` names
    /// with `read` (given each path joined to the directory of `src`'s name).
    ///
    /// # Errors
    /// As [`Generic::from_sources`]; besides, for a `model`: a file `read` cannot give (at the
    /// `model` field naming it), every problem of the `.tra`, `.lab`, `.trew` and features
    /// files at their lines, and what is wrong between them (a state without an entry in the
    /// features file or an index the model does not have, a choice without an action label
    /// or with an undeclared one, a goal not reachable).
    pub fn from_sources_with(
        src: &SourceFile,
        read: ReadFile<'_>,
    ) -> Result<Generic, GenericError> {
        // The model's files are kept as read, so that a run directory can hold the exact
        // inputs it ran on (`model_files`).
        let dir = Path::new(src.name())
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let mut read_files = Vec::new();
        let mut recording = |path: &Path| -> std::io::Result<Vec<u8>> {
            let bytes = read(path)?;
            let relative = path.strip_prefix(&dir).unwrap_or(path).to_path_buf();
            read_files.push((relative, bytes.clone()));
            Ok(bytes)
        };
        let mut generic =
            validate::load(src, &mut recording).map_err(|problems| GenericError { problems })?;
        generic.model_files = read_files;
        Ok(generic)
    }

    /// The files `domain.ron`'s `model` named (the `.tra`, `.lab`, `.trew` and features
    /// files), each as its path relative to the directory of `domain.ron` and its bytes as
    /// read; empty for a model written inline.
    pub fn model_files(&self) -> &[(PathBuf, Vec<u8>)] {
        &self.model_files
    }

    /// The bundled toy five-state domain ([`bundled`]).
    ///
    /// # Errors
    /// Only if the bundled file is broken (tested not to be).
    pub fn bundled() -> Result<Generic, GenericError> {
        Generic::from_sources(&bundled::domain_source())
    }

    /// The domain model, starting at the first start state.
    pub fn model(&self) -> &DomainModel {
        &self.model
    }

    /// The start states, in file order (an episode starts at one of them).
    pub fn starts(&self) -> &[StateId] {
        &self.starts
    }

    /// The goal states, in file order.
    pub fn goals(&self) -> &[StateId] {
        &self.goals
    }

    /// The model of a task that starts at `start` (one of [`Generic::starts`]; the goals stay).
    ///
    /// # Errors
    /// A state id out of range.
    pub fn model_from(&self, start: StateId) -> Result<DomainModel, DomainError> {
        if start == cas_domain::Ssp::initial_state(&self.model) {
            return Ok(self.model.clone());
        }
        self.model.with_task(start, self.goals.iter().copied())
    }

    /// Whether `domain.ron` has a `takeover` list (then `feedback.ron` may say
    /// `human_transition: DomainTakeover`).
    pub fn has_takeover(&self) -> bool {
        self.takeover.is_some()
    }

    /// τ(s, a, ·): where the human takes the agent that attempted `a` in `s`. The first rule
    /// matching (s, a) decides: its state, with probability 1, or T(s, a, ·) for a rule
    /// without one; no matching rule (or no `takeover` list) is T(s, a, ·) too. At a goal the
    /// agent stays.
    pub fn takeover(&self, s: StateId, a: ActionId) -> Vec<(StateId, f64)> {
        let dm = &self.model;
        if cas_domain::Ssp::is_goal(dm, s) {
            return vec![(s, 1.0)];
        }
        let rule = self
            .takeover
            .iter()
            .flatten()
            .find(|r| r.pattern.matches(dm, s, a));
        match rule.and_then(|r| r.to) {
            Some(t) => vec![(t, 1.0)],
            None => dm
                .row_of(s, a)
                .map(|r| {
                    dm.row_successors(r)
                        .iter()
                        .map(|x| (x.state, x.prob))
                        .collect()
                })
                .unwrap_or_else(|| vec![(s, 1.0)]),
        }
    }
}

#[cfg(test)]
mod tests;
