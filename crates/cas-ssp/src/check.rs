//! Structural checks of an [`Ssp`]: every defect at once, as data.

use std::fmt;

use crate::{ActionId, Ssp, StateId, Successor, can_reach_goal};

/// How far a row sum Σ_s′ T(s, a, s′) may stray from 1: the one tolerance of the workspace,
/// used by [`check`] (the default [`Tolerance`]), the solver's compile and the explicit-file
/// parser alike, so a model one of them accepts the others accept too.
///
/// 1e-9 is loose enough for probabilities printed with ten significant digits
/// (3 × 0.3333333333 is 1 − 1e-10) and tight enough to catch a typo. It is a tolerance, not a
/// licence to rescale: consumers solve the numbers as given, so closed-form answers stay
/// exact, and rows outside it are rejected with their sum rather than normalised (solving other
/// numbers than the ones written would make results differ silently from other tools').
pub const ROW_SUM_TOLERANCE: f64 = 1e-9;

/// How far a row sum may stray from 1 before it is a defect.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// The largest accepted |Σ_s′ T(s, a, s′) − 1|.
    pub row_sum: f64,
}

impl Default for Tolerance {
    /// [`ROW_SUM_TOLERANCE`].
    fn default() -> Self {
        Tolerance {
            row_sum: ROW_SUM_TOLERANCE,
        }
    }
}

/// One structural defect of a model.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Defect {
    /// The initial state is not a valid state id.
    InitialStateOutOfRange {
        /// The offending initial state.
        state: StateId,
        /// The number of states.
        n_states: usize,
    },
    /// The model has no goal state at all.
    NoGoal,
    /// A non-goal state offers no action.
    NoActions {
        /// The state.
        state: StateId,
    },
    /// The actions of a state are not ascending without repeats.
    ActionsNotAscending {
        /// The state.
        state: StateId,
    },
    /// T(s, a, ·) does not sum to 1.
    RowSum {
        /// The state.
        state: StateId,
        /// The action.
        action: ActionId,
        /// The actual sum.
        sum: f64,
    },
    /// A probability is negative, zero-or-less after coalescing, or not finite.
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
    /// A successor id is not a valid state.
    SuccessorOutOfRange {
        /// The state.
        state: StateId,
        /// The action.
        action: ActionId,
        /// The offending successor.
        successor: StateId,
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
    /// A goal state's action leaves the goal or costs something.
    GoalNotAbsorbing {
        /// The goal state.
        state: StateId,
        /// The action.
        action: ActionId,
    },
    /// No policy reaches any goal from the initial state.
    GoalUnreachable {
        /// The initial state.
        state: StateId,
    },
}

impl fmt::Display for Defect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Defect::InitialStateOutOfRange { state, n_states } => {
                write!(
                    f,
                    "initial state {state} is out of range (the model has {n_states} states)"
                )
            }
            Defect::NoGoal => write!(f, "the model has no goal state"),
            Defect::NoActions { state } => {
                write!(f, "state {state} is not a goal and has no action")
            }
            Defect::ActionsNotAscending { state } => {
                write!(
                    f,
                    "the actions of state {state} are not ascending without repeats"
                )
            }
            Defect::RowSum { state, action, sum } => {
                write!(f, "T({state}, {action}, ·) sums to {sum}, expected 1")
            }
            Defect::BadProbability {
                state,
                action,
                successor,
                prob,
            } => write!(
                f,
                "T({state}, {action}, {successor}) = {prob} is not a probability in (0, 1]"
            ),
            Defect::SuccessorOutOfRange {
                state,
                action,
                successor,
            } => write!(
                f,
                "successor {successor} of ({state}, {action}) is out of range"
            ),
            Defect::BadCost {
                state,
                action,
                cost,
            } => {
                write!(
                    f,
                    "C({state}, {action}) = {cost} is not a finite non-negative cost"
                )
            }
            Defect::GoalNotAbsorbing { state, action } => write!(
                f,
                "goal state {state} is not absorbing with zero cost under action {action}"
            ),
            Defect::GoalUnreachable { state } => {
                write!(f, "no policy reaches a goal from the initial state {state}")
            }
        }
    }
}

/// Checks `m` against the [`Ssp`] contract and returns *every* defect found, in state order.
///
/// An empty vector means the model is well formed: every row is a distribution over valid states,
/// costs are finite and non-negative, goals are absorbing and free, every non-goal state has an
/// action, and some policy reaches a goal from s₀. (Whether *every* state can reach the goal is a
/// solver question: see the qualitative precomputation in `cas-solver`.)
pub fn check(m: &dyn Ssp, tol: Tolerance) -> Vec<Defect> {
    let n = m.n_states();
    let mut defects = Vec::new();
    let s0 = m.initial_state();
    if s0.index() >= n {
        defects.push(Defect::InitialStateOutOfRange {
            state: s0,
            n_states: n,
        });
    }
    let mut any_goal = false;
    let mut actions: Vec<ActionId> = Vec::new();
    let mut succ: Vec<Successor> = Vec::new();
    for i in 0..n {
        let s = StateId::new(i);
        let goal = m.is_goal(s);
        any_goal |= goal;
        actions.clear();
        m.actions(s, &mut actions);
        if actions.is_empty() && !goal {
            defects.push(Defect::NoActions { state: s });
        }
        if actions.windows(2).any(|w| w[0] >= w[1]) {
            defects.push(Defect::ActionsNotAscending { state: s });
        }
        for &a in &actions {
            succ.clear();
            m.successors(s, a, &mut succ);
            let mut sum = 0.0;
            let mut rows_ok = true;
            for t in &succ {
                if t.state.index() >= n {
                    defects.push(Defect::SuccessorOutOfRange {
                        state: s,
                        action: a,
                        successor: t.state,
                    });
                    rows_ok = false;
                }
                if !(t.prob > 0.0 && t.prob <= 1.0 + tol.row_sum) {
                    defects.push(Defect::BadProbability {
                        state: s,
                        action: a,
                        successor: t.state,
                        prob: t.prob,
                    });
                    rows_ok = false;
                }
                sum += t.prob;
            }
            if rows_ok && (sum - 1.0).abs() > tol.row_sum {
                defects.push(Defect::RowSum {
                    state: s,
                    action: a,
                    sum,
                });
            }
            let c = m.cost(s, a);
            if !(c.is_finite() && c >= 0.0) {
                defects.push(Defect::BadCost {
                    state: s,
                    action: a,
                    cost: c,
                });
            }
            if goal && (c != 0.0 || succ.iter().any(|t| t.state != s && t.prob > 0.0)) {
                defects.push(Defect::GoalNotAbsorbing {
                    state: s,
                    action: a,
                });
            }
        }
    }
    if !any_goal {
        defects.push(Defect::NoGoal);
    } else if s0.index() < n && !can_reach_goal(m)[s0.index()] {
        defects.push(Defect::GoalUnreachable { state: s0 });
    }
    defects
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::generate::TableSsp as Table;

    fn messages(t: &Table) -> Vec<String> {
        check(t, Tolerance::default())
            .iter()
            .map(ToString::to_string)
            .collect()
    }

    #[test]
    fn well_formed_model_has_no_defects() {
        let t = Table {
            rows: vec![
                vec![(0, 1.0, vec![(0, 0.5), (1, 0.25), (1, 0.25)])],
                vec![(0, 0.0, vec![(1, 1.0)])],
            ],
            goals: vec![1],
            s0: 0,
        };
        assert_eq!(messages(&t), Vec::<String>::new());
    }

    #[test]
    fn every_defect_is_reported_at_once() {
        let t = Table {
            rows: vec![
                vec![
                    (0, -1.0, vec![(0, 0.5), (1, 0.4)]),
                    (0, 1.0, vec![(7, 1.0)]),
                ],
                vec![],
                vec![(0, 2.0, vec![(0, 1.0)])],
                vec![(1, 1.0, vec![(3, -0.5), (3, 1.5)])],
            ],
            goals: vec![2],
            s0: 0,
        };
        let got = messages(&t);
        assert_eq!(
            got,
            vec![
                "the actions of state 0 are not ascending without repeats",
                "T(0, 0, ·) sums to 0.9, expected 1",
                "C(0, 0) = -1 is not a finite non-negative cost",
                "T(0, 0, ·) sums to 0.9, expected 1",
                "C(0, 0) = -1 is not a finite non-negative cost",
                "state 1 is not a goal and has no action",
                "goal state 2 is not absorbing with zero cost under action 0",
                "T(3, 1, 3) = -0.5 is not a probability in (0, 1]",
                "T(3, 1, 3) = 1.5 is not a probability in (0, 1]",
                "no policy reaches a goal from the initial state 0",
            ]
        );
    }

    #[test]
    fn out_of_range_successor_and_initial_state() {
        let t = Table {
            rows: vec![
                vec![(0, 1.0, vec![(9, 1.0)])],
                vec![(0, 0.0, vec![(1, 1.0)])],
            ],
            goals: vec![1],
            s0: 5,
        };
        assert_eq!(
            messages(&t),
            vec![
                "initial state 5 is out of range (the model has 2 states)",
                "successor 9 of (0, 0) is out of range",
            ]
        );
    }

    #[test]
    fn unreachable_goal_and_missing_goal() {
        let trap = Table {
            rows: vec![
                vec![(0, 1.0, vec![(0, 1.0)])],
                vec![(0, 0.0, vec![(1, 1.0)])],
            ],
            goals: vec![1],
            s0: 0,
        };
        assert_eq!(
            messages(&trap),
            vec!["no policy reaches a goal from the initial state 0"]
        );
        let no_goal = Table {
            rows: vec![vec![(0, 1.0, vec![(0, 1.0)])]],
            goals: vec![],
            s0: 0,
        };
        assert_eq!(messages(&no_goal), vec!["the model has no goal state"]);
    }

    #[test]
    fn reachability_masks() {
        let t = Table {
            rows: vec![
                vec![(0, 1.0, vec![(1, 1.0)])],
                vec![(0, 1.0, vec![(3, 1.0)])],
                vec![(0, 1.0, vec![(2, 1.0)])],
                vec![(0, 0.0, vec![(3, 1.0)])],
            ],
            goals: vec![3],
            s0: 0,
        };
        assert_eq!(
            crate::reachable_from(&t, StateId::new(0)),
            vec![true, true, false, true]
        );
        assert_eq!(crate::can_reach_goal(&t), vec![true, true, false, true]);
    }
}
