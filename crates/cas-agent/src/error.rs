//! The agent's error type.

use cas_autonomy::{KappaError, Level};
use cas_compose::ComposeError;
use cas_domain::{ActionId, StateId};
use cas_feedback::{FeedbackError, Signal};
use cas_solver::{CompileError, SolveError};

/// Why an episode, or a metric, could not be computed.
///
/// `context` fields say which plan failed: `"episode start"`, `"re-plan after ⊖ at state 12"`,
/// `"competence"`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AgentError {
    /// The configuration is unusable.
    #[error("invalid agent configuration: {reason}")]
    InvalidConfig {
        /// What is wrong.
        reason: String,
    },
    /// The CAS could not be composed (κ, λ̂, ρ or τ made for another domain or level set).
    #[error("{context}: cannot compose the CAS: {source}")]
    Compose {
        /// Which plan.
        context: String,
        /// The composer's error.
        #[source]
        source: ComposeError,
    },
    /// The composed CAS could not be compiled for the solver.
    #[error("{context}: cannot compile the CAS: {source}")]
    Compile {
        /// Which plan.
        context: String,
        /// The solver's error.
        #[source]
        source: CompileError,
    },
    /// The solver failed.
    #[error("{context}: cannot solve the CAS: {source}")]
    Solve {
        /// Which plan.
        context: String,
        /// The solver's error.
        #[source]
        source: SolveError,
    },
    /// The estimator refused an observation (the human gave a signal the level's mode cannot
    /// produce).
    #[error(
        "cannot record signal {signal} for action {action} in state {state} at level {level}: {source}"
    )]
    Feedback {
        /// The domain state.
        state: StateId,
        /// The domain action.
        action: ActionId,
        /// The level.
        level: Level,
        /// The signal.
        signal: Signal,
        /// The estimator's error.
        #[source]
        source: FeedbackError,
    },
    /// The human's truth does not fit the world (another domain layout or level set).
    #[error("{context}: {source}")]
    Truth {
        /// What was being computed.
        context: String,
        /// The feedback model's error.
        #[source]
        source: FeedbackError,
    },
    /// κ could not be updated.
    #[error("cannot update κ: {0}")]
    Kappa(#[from] KappaError),
    /// The plan gives no action in a non-goal CAS state the agent is in (the state cannot reach
    /// the goal).
    #[error("the plan has no action in CAS state {state} (domain state {domain_state})")]
    NoPolicy {
        /// The CAS state.
        state: StateId,
        /// Its domain state.
        domain_state: StateId,
    },
    /// The human halted the episode ([`crate::Observer::halt`]: an operator quit, or a
    /// replayed log had no answer and its fallback is to stop). κ and λ̂ keep every answer
    /// given before the halt.
    #[error("the episode was halted: {reason}")]
    Halted {
        /// Why, in the human's words.
        reason: String,
    },
}
