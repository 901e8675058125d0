//! Re-reading a compiled model from an [`Ssp`] that changed in known places: all of its
//! numbers ([`SparseSsp::refill`]), the numbers of some states' rows
//! ([`SparseSsp::refill_states`]), or some states' rows outright ([`SparseSsp::updated`]).
//!
//! The last two serve callers that know where a model changed (an agent whose λ̂ or κ moved at
//! a few states between two solves): what is not re-read is kept, so the cost is that of the
//! changed rows, not of the model. They trust the caller about the rest of the model; the
//! result is exactly what [`SparseSsp::compile`] of `m` gives whenever `m` agrees with the
//! compiled model outside the listed states.

use cas_ssp::{ActionId, Ssp, StateId, Successor};

use super::build::{Builder, checked_initial, read_row};
use super::{CompileError, SparseSsp, new_stamp};

impl SparseSsp {
    /// Replaces probabilities and costs with those of `m`, which must have the same pattern:
    /// the same state count, goals, actions per state and successor set per (s, a) (after
    /// coalescing). The initial state may change.
    ///
    /// On error `self` is unchanged. Validation is the same as in [`SparseSsp::compile`].
    pub fn refill(&mut self, m: &dyn Ssp) -> Result<(), CompileError> {
        let all: Vec<StateId> = (0..self.n_states()).map(StateId::new).collect();
        self.refill_states(m, &all)
    }

    /// Replaces the probabilities and costs of the rows of `states` with those of `m`, and
    /// the initial state with `m`'s; every other row is kept as it is, without reading `m`.
    ///
    /// For a model that changed only in the numbers of those states' rows, this is
    /// [`SparseSsp::refill`] at the cost of the listed rows. The listed states must keep their
    /// pattern (goal or not, the same actions, the same successor set per action), which is
    /// checked, and are validated as [`SparseSsp::compile`] validates them. That `m` agrees
    /// with this model elsewhere is the caller's to know.
    ///
    /// On error `self` is unchanged.
    ///
    /// ```
    /// use cas_solver::SparseSsp;
    /// use cas_ssp::generate::GridWorld;
    /// use cas_ssp::StateId;
    ///
    /// let grid = GridWorld { width: 4, height: 4, slip: 0.1 };
    /// let mut model = SparseSsp::compile(&grid).unwrap();
    /// // Only state 5's rows are re-read (here with the same numbers).
    /// model.refill_states(&grid, &[StateId::new(5)]).unwrap();
    /// ```
    pub fn refill_states(&mut self, m: &dyn Ssp, states: &[StateId]) -> Result<(), CompileError> {
        let n = self.n_states();
        same_state_count(m, n)?;
        let initial = checked_initial(m, n)?;
        // Every new number is read and checked before any is written.
        let mut rows: Vec<(usize, f64)> = Vec::new();
        let mut probs: Vec<f64> = Vec::new();
        let mut actions: Vec<ActionId> = Vec::new();
        let mut succ: Vec<Successor> = Vec::new();
        for &s in states {
            listed_state(s, n)?;
            let i = s.index();
            if m.is_goal(s) != self.goal[i] {
                return Err(CompileError::PatternChanged {
                    state: Some(s),
                    detail: if self.goal[i] {
                        "the goal state is no longer a goal".to_string()
                    } else {
                        "the state became a goal".to_string()
                    },
                });
            }
            if self.goal[i] {
                continue;
            }
            actions.clear();
            m.actions(s, &mut actions);
            let own = self.rows(s);
            if actions.as_slice() != &self.row_action[own.clone()] {
                return Err(CompileError::PatternChanged {
                    state: Some(s),
                    detail: format!(
                        "the actions are {:?} instead of {:?}",
                        actions, &self.row_action[own]
                    ),
                });
            }
            for (r, &a) in own.zip(&actions) {
                let c = read_row(m, n, s, a, &mut succ)?;
                let nz = self.nz(r);
                let same = succ.len() == nz.len()
                    && succ
                        .iter()
                        .zip(&self.csr.col[nz])
                        .all(|(t, &j)| t.state.raw() == j);
                if !same {
                    return Err(CompileError::PatternChanged {
                        state: Some(s),
                        detail: format!("the successor set of action {a} changed"),
                    });
                }
                probs.extend(succ.iter().map(|t| t.prob));
                rows.push((r, c));
            }
        }
        let mut k = 0;
        for &(r, c) in &rows {
            let nz = self.nz(r);
            let len = nz.len();
            self.csr.prob[nz].copy_from_slice(&probs[k..k + len]);
            k += len;
            self.csr.cost[r] = c;
        }
        if !states.is_empty() || self.initial != initial {
            self.numbers = new_stamp();
        }
        self.initial = initial;
        Ok(())
    }

    /// A model whose listed `states` have their rows compiled anew from `m` (their actions and
    /// successor sets may differ from this model's), every other state's rows copied from this
    /// one, and `m`'s initial state.
    ///
    /// For a model that changed only at those states (κ widened or narrowed there), this is
    /// [`SparseSsp::compile`] of `m` at the cost of the listed states' rows plus a copy.
    /// The listed states are validated as `compile` validates them; every state's goal flag is
    /// checked against `m`; that `m` agrees with this model elsewhere is the caller's to know.
    /// The result has a new pattern: a [`crate::SolveCache`] rebuilds for it.
    pub fn updated(&self, m: &dyn Ssp, states: &[StateId]) -> Result<SparseSsp, CompileError> {
        let n = self.n_states();
        same_state_count(m, n)?;
        let initial = checked_initial(m, n)?;
        let mut listed = vec![false; n];
        for &s in states {
            listed_state(s, n)?;
            listed[s.index()] = true;
        }
        // The update is usually a few states: the old sizes are close.
        let mut b = Builder::with_capacity(n, self.n_rows(), self.n_transitions());
        for (i, &read) in listed.iter().enumerate() {
            let s = StateId::new(i);
            let is_goal = m.is_goal(s);
            if !read && is_goal != self.goal[i] {
                return Err(CompileError::PatternChanged {
                    state: Some(s),
                    detail: "the goal flag changed at a state not listed for update".to_string(),
                });
            }
            b.goal.push(is_goal);
            if !is_goal {
                if read {
                    b.read_state(m, n, s)?;
                } else {
                    b.copy_state(self, s);
                }
            }
            b.end_state();
        }
        b.finish(initial)
    }
}

fn same_state_count(m: &dyn Ssp, n: usize) -> Result<(), CompileError> {
    if m.n_states() == n {
        Ok(())
    } else {
        Err(CompileError::PatternChanged {
            state: None,
            detail: format!("the model has {} states instead of {n}", m.n_states()),
        })
    }
}

fn listed_state(s: StateId, n: usize) -> Result<(), CompileError> {
    if s.index() < n {
        Ok(())
    } else {
        Err(CompileError::PatternChanged {
            state: Some(s),
            detail: format!("the state is listed for update but the model has {n} states"),
        })
    }
}

#[cfg(test)]
mod tests {
    use cas_ssp::generate::{GridWorld, Perturbed, TableSsp as Table};

    use super::*;

    fn same_arrays(a: &SparseSsp, b: &SparseSsp) -> bool {
        a.same_model(b)
    }

    #[test]
    fn refilling_the_changed_states_equals_compiling_the_changed_model() {
        let grid = GridWorld {
            width: 5,
            height: 4,
            slip: 0.1,
        };
        let base = SparseSsp::compile(&grid).unwrap();
        // A perturbation of every row; refilling every state must give its compile.
        let next = Perturbed {
            inner: &grid,
            eps: 0.05,
            cost: 2.0,
        };
        let mut m = base.clone();
        let all: Vec<StateId> = (0..m.n_states()).map(StateId::new).collect();
        m.refill_states(&next, &all).unwrap();
        assert!(same_arrays(&m, &SparseSsp::compile(&next).unwrap()));
        assert_ne!(m.numbers, base.numbers);
        // Nothing listed, nothing changed: the numbers stamp stays (a cache stays valid).
        let mut same = base.clone();
        same.refill_states(&next, &[]).unwrap();
        assert!(same_arrays(&same, &base));
        assert_eq!(same.numbers, base.numbers);
    }

    /// Two actions in state 0, one of which changes its numbers or its successors.
    fn table(p: f64, second: Vec<(usize, f64)>) -> Table {
        Table {
            rows: vec![
                vec![(0, 1.0, vec![(1, p), (2, 1.0 - p)]), (1, 2.0, second)],
                vec![(0, 1.0, vec![(2, 1.0)])],
                vec![],
            ],
            goals: vec![2],
            s0: 0,
        }
    }

    #[test]
    fn a_refill_of_some_states_reads_only_those_and_refuses_a_pattern_change() {
        let before = table(0.5, vec![(2, 1.0)]);
        let mut m = SparseSsp::compile(&before).unwrap();
        let after = table(0.25, vec![(2, 1.0)]);
        // State 1 is listed, state 0 is not: its old numbers stay.
        m.refill_states(&after, &[StateId::new(1)]).unwrap();
        assert!(same_arrays(&m, &SparseSsp::compile(&before).unwrap()));
        m.refill_states(&after, &[StateId::new(0)]).unwrap();
        assert!(same_arrays(&m, &SparseSsp::compile(&after).unwrap()));
        let snapshot = m.clone();
        let other = table(0.25, vec![(1, 1.0)]);
        let e = m.refill_states(&other, &[StateId::new(0)]).unwrap_err();
        assert!(e.to_string().contains("successor set of action 1"), "{e}");
        assert!(
            same_arrays(&m, &snapshot),
            "a refused refill changes nothing"
        );
        let e = m.refill_states(&other, &[StateId::new(7)]).unwrap_err();
        assert!(e.to_string().contains("model has 3 states"), "{e}");
    }

    #[test]
    fn an_update_of_some_states_equals_compiling_the_changed_model() {
        let before = table(0.5, vec![(2, 1.0)]);
        let m = SparseSsp::compile(&before).unwrap();
        // The second action of state 0 now has another successor set, and state 0 is listed.
        let after = table(0.5, vec![(1, 0.5), (2, 0.5)]);
        let up = m.updated(&after, &[StateId::new(0)]).unwrap();
        assert!(same_arrays(&up, &SparseSsp::compile(&after).unwrap()));
        assert_ne!(up.pattern, m.pattern);
        // One action fewer at state 0.
        let fewer = Table {
            rows: vec![
                vec![(0, 1.0, vec![(1, 0.5), (2, 0.5)])],
                vec![(0, 1.0, vec![(2, 1.0)])],
                vec![],
            ],
            goals: vec![2],
            s0: 1,
        };
        let up = m.updated(&fewer, &[StateId::new(0)]).unwrap();
        assert!(same_arrays(&up, &SparseSsp::compile(&fewer).unwrap()));
        // A goal flag changed where nothing was listed is refused.
        let moved = Table {
            goals: vec![1, 2],
            ..before.clone()
        };
        let e = m.updated(&moved, &[StateId::new(0)]).unwrap_err();
        assert!(e.to_string().contains("not listed for update"), "{e}");
        // A listed state is validated as compile validates it.
        let bad = table(0.5, vec![(2, 0.5)]);
        let e = m.updated(&bad, &[StateId::new(0)]).unwrap_err();
        assert_eq!(
            e.to_string(),
            SparseSsp::compile(&bad).unwrap_err().to_string()
        );
    }
}
