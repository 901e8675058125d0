//! Solver configuration: plain data.

use std::fmt;
use std::str::FromStr;

use cas_ssp::ActionId;

/// The solution algorithm. Every method returns values, Q-values, a policy and the bound it
/// can prove on its error.
///
/// With the feature `serde` it (de)serialises as its variant name (`IntervalIteration`, …),
/// as experiment specs write it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Method {
    /// Interval iteration (sound value iteration): a lower sequence from a proven lower bound
    /// and an upper sequence from a proven upper bound, swept together by block Gauss–Seidel
    /// until half their largest gap plus an allowance for the rounding of the sweeps is at most
    /// `precision`. The default: its bound is proven by construction.
    #[default]
    IntervalIteration,
    /// Jacobi value iteration, parallel over states, until the Bellman residual is at most
    /// `precision`; the bound is then proven a posteriori when possible.
    ValueIteration,
    /// Block Gauss–Seidel value iteration in a backward-from-goal state order, until the
    /// residual is at most `precision`; bound as for [`Method::ValueIteration`].
    GaussSeidel,
    /// Policy iteration from a proper policy, with exact sparse-LU policy evaluation where the
    /// factor fits and Gauss–Seidel evaluation otherwise.
    PolicyIteration,
}

impl Method {
    /// Every method, in documentation order.
    pub const ALL: [Method; 4] = [
        Method::IntervalIteration,
        Method::ValueIteration,
        Method::GaussSeidel,
        Method::PolicyIteration,
    ];

    /// The kebab-case name accepted by [`FromStr`].
    pub fn name(self) -> &'static str {
        match self {
            Method::IntervalIteration => "interval-iteration",
            Method::ValueIteration => "value-iteration",
            Method::GaussSeidel => "gauss-seidel",
            Method::PolicyIteration => "policy-iteration",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is not a [`Method`] (or [`Unreachable`]) name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseNameError {
    what: &'static str,
    given: String,
    expected: &'static [&'static str],
}

impl fmt::Display for ParseNameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown {} `{}`; expected one of: {}",
            self.what,
            self.given,
            self.expected.join(", ")
        )
    }
}

impl std::error::Error for ParseNameError {}

impl FromStr for Method {
    type Err = ParseNameError;
    fn from_str(s: &str) -> Result<Method, ParseNameError> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| ParseNameError {
                what: "method",
                given: s.to_string(),
                expected: &[
                    "interval-iteration",
                    "value-iteration",
                    "gauss-seidel",
                    "policy-iteration",
                ],
            })
    }
}

/// What to do with states from which no policy reaches the goal with probability 1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Unreachable {
    /// Fail with `SolveError::GoalUnreachable` naming them.
    #[default]
    Error,
    /// Give them value +∞ (and every action that may lead to them Q = +∞).
    Infinite,
}

impl Unreachable {
    /// The name accepted by [`FromStr`]: `error` or `infinite`.
    pub fn name(self) -> &'static str {
        match self {
            Unreachable::Error => "error",
            Unreachable::Infinite => "infinite",
        }
    }
}

impl fmt::Display for Unreachable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Unreachable {
    type Err = ParseNameError;
    fn from_str(s: &str) -> Result<Unreachable, ParseNameError> {
        match s {
            "error" => Ok(Unreachable::Error),
            "infinite" => Ok(Unreachable::Infinite),
            _ => Err(ParseNameError {
                what: "unreachable policy",
                given: s.to_string(),
                expected: &["error", "infinite"],
            }),
        }
    }
}

/// Which states a solve computes values for.
///
/// ```
/// use cas_solver::{solve, Envelope, SolverConfig, SparseSsp};
/// use cas_ssp::generate::GridWorld;
///
/// let grid = GridWorld { width: 30, height: 30, slip: 0.1 };
/// let model = SparseSsp::compile(&grid).unwrap();
/// let full = solve(&model, &SolverConfig::default()).unwrap();
/// let cfg = SolverConfig { envelope: Envelope::Greedy, ..SolverConfig::default() };
/// let lao = solve(&model, &cfg).unwrap();
/// let s0 = model.initial_state();
/// // The same V(s₀) within both proven bounds, from the states the greedy policy reaches.
/// assert!((lao.value(s0) - full.value(s0)).abs() <= lao.precision_bound + full.precision_bound);
/// let solved = lao.envelope.as_ref().unwrap();
/// assert!(solved[s0.index()] && lao.policy[s0.index()].is_some());
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Envelope {
    /// Every state.
    #[default]
    All,
    /// The states reachable from s₀ under any policy. Values of other states are NaN and
    /// `Solution::envelope` marks the solved ones.
    Reachable,
    /// LAO*-style: only the states the greedy policy reaches from s₀. The solver expands
    /// states from s₀ as the greedy policy of the current envelope reaches them (fringe states
    /// valued at an admissible lower bound), re-solves the envelope with the configured method,
    /// and stops when the greedy policy's reachable set contains no fringe state; that policy
    /// is then evaluated on its closed reachable set for the upper side of the bound.
    /// `Solution::envelope` marks the states reached (plus the goals and, under
    /// [`Unreachable::Infinite`], the infinite states in reach), whose values carry
    /// `precision_bound`; other values are NaN, and so are the Q-values of rows that lead
    /// there (rows leading to states without a proper policy are +∞). The qualitative precomputation still covers
    /// every state reachable from s₀, so errors are those of [`Envelope::Reachable`].
    Greedy,
}

impl Envelope {
    /// Every variant, in documentation order.
    pub const ALL: [Envelope; 3] = [Envelope::All, Envelope::Reachable, Envelope::Greedy];

    /// The name accepted by [`FromStr`]: `all`, `reachable` or `greedy`.
    pub fn name(self) -> &'static str {
        match self {
            Envelope::All => "all",
            Envelope::Reachable => "reachable",
            Envelope::Greedy => "greedy",
        }
    }
}

impl fmt::Display for Envelope {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Envelope {
    type Err = ParseNameError;
    fn from_str(s: &str) -> Result<Envelope, ParseNameError> {
        Envelope::ALL
            .into_iter()
            .find(|e| e.name() == s)
            .ok_or_else(|| ParseNameError {
                what: "envelope",
                given: s.to_string(),
                expected: &["all", "reachable", "greedy"],
            })
    }
}

/// How to solve: plain data with public fields; [`SolverConfig::new`] fills the defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverConfig {
    /// The algorithm.
    pub method: Method,
    /// The requested absolute precision ε > 0. Interval iteration stops when half of
    /// upper − lower plus its rounding allowance is ≤ ε everywhere (an ε below that allowance
    /// is reported as not converged at once); value iteration and Gauss–Seidel when the
    /// Bellman residual is ≤ ε.
    /// Policy iteration uses it for its iterative (non-LU) evaluations.
    pub precision: f64,
    /// The most sweeps (or, for policy iteration, improvement steps) before
    /// `SolveError::NotConverged`.
    pub max_iterations: u64,
    /// States from which the goal cannot be reached with probability 1.
    pub unreachable: Unreachable,
    /// Which states to solve: all, the reachable ones, or those the greedy policy reaches.
    pub envelope: Envelope,
    /// Number of Gauss–Seidel blocks (the unit of parallelism of Gauss–Seidel sweeps); 0 picks
    /// one from the model size. The partition depends on this and the model only, never on the
    /// thread count, so results are bit-identical for any number of threads.
    pub gauss_seidel_blocks: usize,
    /// Policy evaluation uses sparse LU only up to this many (reduced) states (and only with
    /// the crate's feature `lu`; without it, never).
    pub lu_max_states: usize,
    /// ... and only while the envelope of the policy matrix in the solver's state order
    /// (Σ_s max_t |s − t|, an upper bound on LU fill without reordering) is at most this.
    pub lu_max_profile: usize,
}

impl SolverConfig {
    /// `method` at absolute `precision`, with the defaults for everything else:
    /// 1 000 000 iterations, `Unreachable::Error`, the whole model (`Envelope::All`), automatic blocks, LU up to
    /// 200 000 states and a profile of 10⁷ (a 10⁴-state grid is about 10⁶, a 10⁵-state grid
    /// 3·10⁷).
    pub fn new(method: Method, precision: f64) -> SolverConfig {
        SolverConfig {
            method,
            precision,
            max_iterations: 1_000_000,
            unreachable: Unreachable::Error,
            envelope: Envelope::All,
            gauss_seidel_blocks: 0,
            lu_max_states: 200_000,
            lu_max_profile: 10_000_000,
        }
    }
}

impl Default for SolverConfig {
    /// Interval iteration at precision 1e-6.
    fn default() -> SolverConfig {
        SolverConfig::new(Method::IntervalIteration, 1e-6)
    }
}

/// Where to start a re-solve, typically the previous [`crate::Solution`] after
/// [`crate::SparseSsp::refill`]. Both parts are optional and only hints: a bad hint costs time,
/// never correctness.
#[derive(Clone, Copy, Debug, Default)]
pub struct WarmStart<'a> {
    /// Values per state (as in `Solution::values`). Value iteration and Gauss–Seidel start
    /// from them; interval iteration uses them as a lower start only if they are proven to be
    /// a lower bound on the new model (B·v ≥ v), and as an upper start only if proven to be
    /// an upper bound (B·v ≤ v).
    pub values: Option<&'a [f64]>,
    /// An action per state (as in `Solution::policy`). Policy iteration starts from it
    /// (repairing it where it is improper or invalid). Interval iteration first runs certified
    /// policy iteration from it (evaluation in the topological order of the policy graph,
    /// then an a-posteriori proof of the bound) and returns that if the proven bound meets
    /// the precision; otherwise it sweeps from the bounds proven on the way, or, if none
    /// were, evaluates the hint for its upper bound.
    pub policy: Option<&'a [Option<ActionId>]>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_bad_names_are_explained() {
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>().unwrap(), m);
            assert_eq!(m.to_string(), m.name());
        }
        assert_eq!(Method::default(), Method::IntervalIteration);
        assert_eq!(
            "jacobi".parse::<Method>().unwrap_err().to_string(),
            "unknown method `jacobi`; expected one of: interval-iteration, value-iteration, \
             gauss-seidel, policy-iteration"
        );
        assert_eq!("infinite".parse::<Unreachable>(), Ok(Unreachable::Infinite));
        assert_eq!("error".parse::<Unreachable>(), Ok(Unreachable::Error));
        assert_eq!(
            "inf".parse::<Unreachable>().unwrap_err().to_string(),
            "unknown unreachable policy `inf`; expected one of: error, infinite"
        );
        for e in Envelope::ALL {
            assert_eq!(e.name().parse::<Envelope>().unwrap(), e);
            assert_eq!(e.to_string(), e.name());
        }
        assert_eq!(
            "lao".parse::<Envelope>().unwrap_err().to_string(),
            "unknown envelope `lao`; expected one of: all, reachable, greedy"
        );
        let c = SolverConfig::default();
        assert_eq!(c.envelope, Envelope::All);
        assert_eq!((c.method, c.precision), (Method::IntervalIteration, 1e-6));
    }
}
