//! [`Error`]: every layer's typed error, in one enum.

use cas_agent::AgentError;
use cas_autonomy::{KappaError, LevelsError, UnknownLevel};
use cas_compose::ComposeError;
use cas_domain::DomainError;
use cas_feedback::FeedbackError;
use cas_solver::{CompileError, SolveError};

/// How many CAS states [`Error::GoalUnreachable`] names before eliding the rest.
const NAMED: usize = 5;

/// Why building, composing, solving or running a CAS failed: the underlying typed error of the
/// layer that refused, with what was being done.
///
/// Every layer's error converts into it with `?`, so a program can return
/// `Result<(), cas::Error>` throughout:
///
/// ```
/// use cas::prelude::*;
///
/// fn build() -> Result<DomainModel, cas::Error> {
///     let schema = FeatureSchema::new([("kind", ["floor"])])?;
///     let mut b = DomainBuilder::new("line", ["go"], schema);
///     let a = b.add_state("a", [("kind", "floor")])?;
///     let z = b.add_state("z", [("kind", "floor")])?;
///     b.add_action(a, "go", 1.0, [(z, 1.0)])?;
///     Ok(b.build(a, [z])?)
/// }
/// assert_eq!(build().unwrap().n_states(), 2);
/// ```
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The domain model could not be built ([`cas_domain::DomainBuilder`]).
    #[error("cannot build the domain model: {0}")]
    Domain(#[from] DomainError),
    /// The levels ℒ could not be built ([`cas_autonomy::Levels::new`]).
    #[error("cannot build the levels of autonomy: {0}")]
    Levels(#[from] LevelsError),
    /// A level name that ℒ does not declare.
    #[error("{what}: {source}")]
    UnknownLevel {
        /// Where the name was given: `start level`, `human cost`, `κ₀(door, open)`.
        what: String,
        /// The name and the known ones.
        #[source]
        source: UnknownLevel,
    },
    /// κ₀ could not be built (an empty level set, a level outside ℒ).
    #[error("cannot build the autonomy profile κ₀: {0}")]
    Kappa(#[from] KappaError),
    /// The human model could not be built (ρ, λ, λᴴ, an estimator).
    #[error("cannot build the human model: {0}")]
    Feedback(#[from] FeedbackError),
    /// A builder setting out of range.
    #[error("invalid {setting}: {reason}")]
    Invalid {
        /// The setting.
        setting: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The parts of the CAS do not fit together.
    #[error("cannot compose the CAS: {0}")]
    Compose(#[from] ComposeError),
    /// The model is not a valid SSP.
    #[error("cannot compile the model: {0}")]
    Compile(#[from] CompileError),
    /// The solver failed (for a CAS, an unreachable goal is [`Error::GoalUnreachable`]).
    #[error("cannot solve the model: {0}")]
    Solve(#[from] SolveError),
    /// Some CAS states cannot reach a goal with probability 1 under any policy that κ allows.
    #[error(
        "cannot solve the CAS: {} CAS state(s) cannot reach a goal with probability 1 \
         under κ: {}{} (allow more levels there, or solve with \
         `Unreachable::Infinite` to value them +∞)",
        states.len(),
        states.iter().take(NAMED).cloned().collect::<Vec<_>>().join(", "),
        if states.len() > NAMED { format!(" and {} more", states.len() - NAMED) } else { String::new() }
    )]
    GoalUnreachable {
        /// Every such state, as `(state,level)`, ascending by CAS state id.
        states: Vec<String>,
    },
    /// A plan that was not made for this CAS.
    #[error("the plan has {got} CAS states, this CAS has {expected}")]
    PlanMismatch {
        /// |S̄| of this CAS.
        expected: usize,
        /// |S̄| of the plan.
        got: usize,
    },
    /// The agent failed.
    #[error("the agent failed: {0}")]
    Agent(#[from] AgentError),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unreachable_goal_names_five_states_then_counts() {
        let states = (0..7).map(|i| format!("(s{i},none)")).collect();
        assert_eq!(
            Error::GoalUnreachable { states }.to_string(),
            "cannot solve the CAS: 7 CAS state(s) cannot reach a goal with probability 1 under \
             κ: (s0,none), (s1,none), (s2,none), (s3,none), (s4,none) and 2 more (allow more \
             levels there, or solve with `Unreachable::Infinite` to value them +∞)"
        );
    }
}
