//! What a solve returns.

use std::fmt;

use cas_ssp::{ActionId, StateId};

use crate::Method;

/// Counters describing how a solution was obtained (for benchmarks and reports; they do not
/// depend on the thread count either).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stats {
    /// States of the quotient model that was iterated (finite, non-goal, zero-cost end
    /// components collapsed, restricted to the envelope).
    pub quotient_states: usize,
    /// State-action rows of the quotient model.
    pub quotient_rows: usize,
    /// States merged away by collapsing zero-cost end components.
    pub collapsed_states: usize,
    /// Sweeps spent on computing the initial upper bound (interval iteration, value iteration).
    pub bound_sweeps: u64,
    /// Policy evaluations by sparse LU.
    pub lu_evaluations: u64,
    /// Policy evaluations by Gauss–Seidel.
    pub iterative_evaluations: u64,
    /// Sweeps spent in iterative policy evaluations.
    pub evaluation_sweeps: u64,
    /// Whether the warm-start values were proven to be a lower (resp. upper) bound and used.
    pub warm_bounds: (bool, bool),
    /// Rounds of certified policy iteration from the warm-start policy that interval iteration
    /// tried before sweeping (0 if it had no policy hint). When they reached the precision,
    /// `iterations` counts them instead of sweeps.
    pub warm_policy_rounds: u64,
    /// Solves of the envelope (under `Envelope::Greedy`; 0 otherwise). `quotient_states`
    /// and `quotient_rows` are then the expanded states and their rows in the last one.
    pub envelope_solves: u64,
}

/// A solved SSP.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// V per state: 0 at goals, +∞ at states from which the goal cannot be reached with
    /// probability 1 (under `Unreachable::Infinite`), NaN outside the envelope when the solve
    /// was restricted to reachable states.
    pub values: Vec<f64>,
    /// Q per row of the compiled model (`SparseSsp::rows`): C(s, a) + Σ T(s, a, s′)·V(s′),
    /// +∞ if a successor has infinite value, NaN outside the envelope.
    pub q: Vec<f64>,
    /// The chosen action per state: `None` at goals, infinite states and outside the envelope.
    /// It is greedy with respect to `values` and reaches the goal with probability 1 (where
    /// the greedy choice would not, it is repaired toward the goal, and `values` stay as
    /// computed).
    pub policy: Vec<Option<ActionId>>,
    /// Main-loop sweeps (value/interval iteration) or improvement steps (policy iteration).
    pub iterations: u64,
    /// A proven bound on `max_s |values[s] − V*(s)|` over the finite solved states, `V*` the exact
    /// value of the stored numbers, allowing for floating-point rounding: for interval
    /// iteration half the final gap plus a rounding allowance of all its sweeps (about
    /// 2γ·V_max²/C_min, γ ≈ (row length + 2)·2⁻⁵³; 6e-9 on a 3000-step chain), for the other
    /// methods by an a-posteriori check (B·U ≤ U and B·L ≥ L for U, L around the values) whose
    /// backups carry error terms; +∞ if no bound could be proven. Interval iteration's
    /// allowance is a proof when every row of the quotient model has a positive cost or a
    /// positive probability of reaching the goal directly (every bundled domain); where some
    /// row has neither it covers one sweep's rounding only.
    pub precision_bound: f64,
    /// The method used.
    pub method: Method,
    /// `None` when every state was solved; otherwise the mask of solved states.
    pub envelope: Option<Vec<bool>>,
    /// How the solution was obtained.
    pub stats: Stats,
}

impl Solution {
    /// The value of state `s`.
    pub fn value(&self, s: StateId) -> f64 {
        self.values[s.index()]
    }
}

/// Why a solve failed.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum SolveError {
    /// Some states cannot reach the goal with probability 1 under any policy (and
    /// `Unreachable::Error` was asked for). Ascending; all of them.
    GoalUnreachable {
        /// The states.
        states: Vec<StateId>,
    },
    /// The iteration budget ran out before the requested precision was reached. `partial`
    /// holds the last iterate, with the bound that could be proven for it.
    NotConverged {
        /// The sweeps (or improvement steps) performed.
        iterations: u64,
        /// The last residual (value iteration) or half-gap (interval iteration).
        residual: f64,
        /// The last iterate.
        partial: Box<Solution>,
    },
    /// A value, bound or residual stopped being a finite number during the iterations: the
    /// expected costs exceed the range of `f64` (about 1.8e308). Found at once, from the
    /// reductions every sweep computes anyway, instead of after `max_iterations` sweeps.
    Overflow {
        /// The state where it was found (the first in the solver's backward-from-goal order).
        state: StateId,
    },
    /// Policy evaluation met a singular or numerically unusable linear system.
    Singular {
        /// The dimension of the system.
        dimension: usize,
        /// What went wrong.
        reason: String,
    },
    /// The configuration is unusable.
    InvalidConfig {
        /// What is wrong.
        reason: String,
    },
    /// The warm start does not fit the model.
    InvalidWarmStart {
        /// What is wrong.
        reason: String,
    },
}

/// How many states an error message names before eliding the rest.
const NAMED: usize = 5;

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SolveError::GoalUnreachable { states } => {
                let shown: Vec<String> = states.iter().take(NAMED).map(|s| s.to_string()).collect();
                let more = if states.len() > NAMED {
                    format!(" and {} more", states.len() - NAMED)
                } else {
                    String::new()
                };
                write!(
                    f,
                    "no policy reaches the goal with probability 1 from {} state{}: {}{}",
                    states.len(),
                    if states.len() == 1 { "" } else { "s" },
                    shown.join(", "),
                    more
                )?;
                write!(
                    f,
                    " (solve with unreachable = infinite to give them value +inf)"
                )
            }
            SolveError::NotConverged {
                iterations,
                residual,
                partial,
            } => write!(
                f,
                "{} did not converge within {iterations} iterations (residual {residual:e}, proven bound {:e}); raise max_iterations or loosen precision",
                partial.method, partial.precision_bound
            ),
            SolveError::Overflow { state } => write!(
                f,
                "values overflowed: a cost or value is not finite at state {state} (expected \
                 costs beyond about 1.8e308 do not fit in a 64-bit float); scale the costs down"
            ),
            SolveError::Singular { dimension, reason } => write!(
                f,
                "policy evaluation failed on a {dimension}-state linear system: {reason}"
            ),
            SolveError::InvalidConfig { reason } => {
                write!(f, "invalid solver configuration: {reason}")
            }
            SolveError::InvalidWarmStart { reason } => write!(f, "invalid warm start: {reason}"),
        }
    }
}

impl std::error::Error for SolveError {}
