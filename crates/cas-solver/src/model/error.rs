//! Why a model does not compile.

use std::fmt;

use cas_ssp::{ActionId, ROW_SUM_TOLERANCE, StateId};

/// A model rejected by [`SparseSsp::compile`](crate::SparseSsp::compile) or [`SparseSsp::refill`](crate::SparseSsp::refill).
///
/// The first defect found, in state order, is reported; `cas_ssp::check` lists them all.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum CompileError {
    /// The initial state is not a valid state id.
    InitialStateOutOfRange {
        /// The offending initial state.
        state: StateId,
        /// The number of states.
        n_states: usize,
    },
    /// A non-goal state offers no action.
    NoActions {
        /// The state.
        state: StateId,
    },
    /// The actions of a state are not strictly ascending (the [`Ssp`](cas_ssp::Ssp) contract).
    ActionsNotAscending {
        /// The state.
        state: StateId,
    },
    /// A successor id is not a valid state.
    SuccessorOutOfRange {
        /// The state.
        state: StateId,
        /// The action.
        action: ActionId,
        /// The offending successor.
        successor: StateId,
    },
    /// A probability is not a finite number in (0, 1] (checked before and after coalescing
    /// duplicate successors).
    BadProbability {
        /// The state.
        state: StateId,
        /// The action.
        action: ActionId,
        /// The successor.
        successor: StateId,
        /// The probability.
        prob: f64,
    },
    /// T(s, a, ·) does not sum to 1 within [`ROW_SUM_TOLERANCE`].
    RowSum {
        /// The state.
        state: StateId,
        /// The action.
        action: ActionId,
        /// The actual sum.
        sum: f64,
    },
    /// A cost is negative or not finite.
    BadCost {
        /// The state.
        state: StateId,
        /// The action.
        action: ActionId,
        /// The cost.
        cost: f64,
    },
    /// The model has more state-action rows or transitions than the solver indexes (2³² − 1
    /// rows).
    TooLarge {
        /// What overflowed.
        what: &'static str,
    },
    /// [`SparseSsp::refill`](crate::SparseSsp::refill) was given a model whose states, goals, actions or successor sets
    /// differ from the compiled ones.
    PatternChanged {
        /// The first state whose pattern differs (or `None` if the state count differs).
        state: Option<StateId>,
        /// What differs.
        detail: String,
    },
}

impl fmt::Display for CompileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CompileError::InitialStateOutOfRange { state, n_states } => write!(
                f,
                "initial state {state} is out of range (the model has {n_states} states)"
            ),
            CompileError::NoActions { state } => {
                write!(f, "state {state} is not a goal and has no action")
            }
            CompileError::ActionsNotAscending { state } => write!(
                f,
                "the actions of state {state} are not ascending without repeats"
            ),
            CompileError::SuccessorOutOfRange {
                state,
                action,
                successor,
            } => write!(
                f,
                "successor {successor} of ({state}, {action}) is out of range"
            ),
            CompileError::BadProbability {
                state,
                action,
                successor,
                prob,
            } => write!(
                f,
                "T({state}, {action}, {successor}) = {prob} is not a probability in (0, 1]"
            ),
            CompileError::RowSum { state, action, sum } => write!(
                f,
                "T({state}, {action}, ·) sums to {sum}, expected 1 (tolerance {ROW_SUM_TOLERANCE:e})"
            ),
            CompileError::BadCost {
                state,
                action,
                cost,
            } => write!(
                f,
                "C({state}, {action}) = {cost} is not a finite non-negative cost"
            ),
            CompileError::TooLarge { what } => {
                write!(f, "the model is too large: {what} exceed 2^32 - 1")
            }
            CompileError::PatternChanged {
                state: Some(state),
                detail,
            } => write!(
                f,
                "refill needs the same sparsity pattern, but at state {state} {detail}"
            ),
            CompileError::PatternChanged {
                state: None,
                detail,
            } => write!(f, "refill needs the same sparsity pattern, but {detail}"),
        }
    }
}

impl std::error::Error for CompileError {}
