//! The agent's error type.

use cas_autonomy::{KappaError, Level};
use cas_compose::ComposeError;
use cas_domain::{ActionId, StateId};
use cas_feedback::{FeedbackError, Signal};
use cas_solver::{CompileError, Solution, SolveError};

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
    /// The solver's values stopped being finite numbers: costs so large that their sums
    /// overflow `f64` (the loaders refuse any single cost above [`cas_domain::MAX_COST`], so
    /// this means a combination the bound does not cover).
    #[error(
        "{context}: cannot solve the CAS: the values overflowed ({detail}): the costs of the \
         domain (domain.ron), of autonomy (levels.ron), of the human (feedback.ron) or their \
         weights (cas.ron) are so large that the expected cost of a path is not a finite \
         number; scale them down"
    )]
    Overflow {
        /// Which plan.
        context: String,
        /// What was not finite.
        detail: String,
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
    /// The human, taking over, chose an action that is not applicable in the state (or not an
    /// action of the domain at all) ([`cas_feedback::Human::take_over`]).
    #[error(
        "the human took over in state {state} (the agent had planned action {planned}) and \
         chose action {chosen}, which is not applicable there"
    )]
    TakeoverAction {
        /// The domain state.
        state: StateId,
        /// The action the agent had planned.
        planned: ActionId,
        /// The action the human chose.
        chosen: ActionId,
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

impl AgentError {
    /// The error of a failed solve: [`AgentError::Overflow`] when the iteration ran into
    /// non-finite numbers (the budget was spent on values that could never converge), else
    /// [`AgentError::Solve`].
    pub(crate) fn solve(context: String, source: SolveError) -> AgentError {
        // The solver names the first state whose value stopped being a number.
        if let SolveError::Overflow { state } = &source {
            return AgentError::Overflow {
                context,
                detail: format!("the value of CAS state {state} is not a finite number"),
            };
        }
        if let SolveError::NotConverged {
            residual, partial, ..
        } = &source
        {
            let detail = if !residual.is_finite() {
                Some(format!(
                    "{} stopped with residual {residual} after {} iterations",
                    partial.method, partial.iterations
                ))
            } else {
                not_finite(partial)
            };
            if let Some(detail) = detail {
                return AgentError::Overflow { context, detail };
            }
        }
        AgentError::Solve { context, source }
    }

    /// `solution` if its values are numbers (a solved state's value may be +∞ only as the
    /// solver's mark of an unreachable goal, never NaN), else [`AgentError::Overflow`].
    pub(crate) fn check_finite(
        context: impl FnOnce() -> String,
        solution: Solution,
    ) -> Result<Solution, AgentError> {
        match not_finite(&solution) {
            None => Ok(solution),
            Some(detail) => Err(AgentError::Overflow {
                context: context(),
                detail,
            }),
        }
    }
}

/// Which solved value of `solution` is NaN, if one is (values outside its envelope are NaN by
/// design and not looked at).
fn not_finite(solution: &Solution) -> Option<String> {
    let solved = |s: usize| solution.envelope.as_ref().is_none_or(|e| e[s]);
    let s = (0..solution.values.len()).find(|&s| solved(s) && solution.values[s].is_nan())?;
    Some(format!("the value of CAS state {s} is NaN"))
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;

    use super::*;
    use crate::testutil::{ScriptedHuman, config, corridor_costing};
    use crate::{Agent, Exploration};

    /// A cost of 1e308 ran the solver to its iteration cap and ended "did not converge … raise
    /// max_iterations" (issue 16). Costs built in code are not bounded by the loaders: a path
    /// whose cost sum overflows is reported as an overflow, naming the files to look at.
    #[test]
    fn values_that_overflow_are_reported_as_such() {
        let f = corridor_costing(8, &[7], 1e308);
        let mut agent = Agent::new(f.kappa0(&[]), f.estimator(), config(Exploration::Off));
        let mut human = ScriptedHuman::new([], true);
        let err = agent
            .run_episode(&f.world(), &mut human, &mut ChaCha8Rng::seed_from_u64(1))
            .unwrap_err();
        assert!(matches!(err, AgentError::Overflow { .. }), "{err:?}");
        let text = err.to_string();
        assert!(
            text.starts_with("episode start: cannot solve the CAS: the values overflowed ("),
            "{text}"
        );
        assert!(
            text.ends_with(
                "): the costs of the domain (domain.ron), of autonomy (levels.ron), of the human \
                 (feedback.ron) or their weights (cas.ron) are so large that the expected cost \
                 of a path is not a finite number; scale them down"
            ),
            "{text}"
        );
        // The same corridor at cost 1 solves.
        let f = corridor_costing(8, &[7], 1.0);
        let mut agent = Agent::new(f.kappa0(&[]), f.estimator(), config(Exploration::Off));
        assert!(
            agent
                .run_episode(&f.world(), &mut human, &mut ChaCha8Rng::seed_from_u64(1))
                .is_ok()
        );
    }
}
