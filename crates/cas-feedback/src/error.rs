//! The error type of the feedback model's constructors and updates.

use cas_autonomy::{Level, Mode};
use cas_domain::{ActionId, StateId};

use crate::Signal;

/// Why a part of the human feedback model could not be built or updated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FeedbackError {
    /// A probability outside [0, 1] (or not finite).
    #[error("λ({state}, {action}, {level}) = {value} is not a probability in [0, 1]")]
    Probability {
        /// The state.
        state: StateId,
        /// The action.
        action: ActionId,
        /// The level.
        level: Level,
        /// The offending value.
        value: f64,
    },
    /// A signal that the level's mode cannot produce (⊕ at a supervised level, …).
    #[error("signal {signal} cannot occur at level {level} ({mode} levels produce {possible})")]
    ImpossibleSignal {
        /// The signal.
        signal: Signal,
        /// The level.
        level: Level,
        /// The level's mode.
        mode: Mode,
        /// The signals the mode can produce.
        possible: String,
    },
    /// A level that is not in ℒ.
    #[error("level {level} is not one of the {n_levels} levels")]
    LevelOutOfRange {
        /// The level.
        level: Level,
        /// |ℒ|.
        n_levels: usize,
    },
    /// The action is not applicable in the state.
    #[error("action {action} is not applicable in state {state}")]
    NotApplicable {
        /// The state.
        state: StateId,
        /// The action.
        action: ActionId,
    },
    /// A per-level vector of the wrong length.
    #[error("{got} values were given for {expected} levels")]
    WrongLength {
        /// |ℒ|.
        expected: usize,
        /// The number given.
        got: usize,
    },
    /// A human cost ρ(l) that is negative or not finite.
    #[error("human cost of level `{level}` must be finite and non-negative, got {value}")]
    HumanCost {
        /// The level's name.
        level: String,
        /// The offending value.
        value: f64,
    },
    /// A signal cost ρ(σ) that is negative or not finite.
    #[error("cost of signal `{signal}` must be finite and non-negative, got {value}")]
    SignalCost {
        /// The signal's name.
        signal: String,
        /// The offending value.
        value: f64,
    },
    /// ε outside [0, 1].
    #[error("epsilon must be a probability in [0, 1], got {0}")]
    Epsilon(f64),
    /// An explicit τ(s, a, ·) that is not a distribution over the domain's states.
    #[error("τ({state}, {action}, ·) is not a distribution: {problem}")]
    HumanTransition {
        /// The state.
        state: StateId,
        /// The action.
        action: ActionId,
        /// What is wrong.
        problem: String,
    },
    /// A simulated human that would grant no level for (s, a).
    #[error("κᴴ({state}, {action}) is empty; the human must allow at least one level")]
    EmptyPermission {
        /// The state.
        state: StateId,
        /// The action.
        action: ActionId,
    },
    /// An estimator parameter out of range.
    #[error("{0}")]
    Estimator(String),
    /// An estimator feature that the domain does not have.
    #[error("unknown feature `{feature}` (known: {known})")]
    UnknownFeature {
        /// The name used.
        feature: String,
        /// The domain's features, comma separated.
        known: String,
    },
    /// An estimator feature that is hidden from the agent.
    #[error("feature `{feature}` is hidden from the agent (only the human sees it)")]
    HiddenFeature {
        /// The feature.
        feature: String,
    },
    /// An estimator feature listed twice.
    #[error("feature `{feature}` is listed twice")]
    DuplicateFeature {
        /// The feature.
        feature: String,
    },
    /// A profile made for another domain layout or level set.
    #[error("the profile was made for another domain or level set")]
    Mismatch,
}
