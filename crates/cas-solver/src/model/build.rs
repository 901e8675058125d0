//! Compiling an [`Ssp`] into a [`SparseSsp`]: every row read, validated and coalesced, state
//! by state ([`Builder`], which [`SparseSsp::updated`] shares).

use cas_ssp::{ActionId, ROW_SUM_TOLERANCE, Ssp, StateId, Successor};

use super::{CompileError, SparseSsp, new_stamp};
use crate::kernel::Csr;

/// Coalesces `succ` in place: sorted by successor, duplicates summed in the order given.
/// Validates and coalesces one row, returning its successors in `succ`.
pub(super) fn read_row(
    m: &dyn Ssp,
    n: usize,
    s: StateId,
    a: ActionId,
    succ: &mut Vec<Successor>,
) -> Result<f64, CompileError> {
    succ.clear();
    m.successors(s, a, succ);
    for t in succ.iter() {
        if t.state.index() >= n {
            return Err(CompileError::SuccessorOutOfRange {
                state: s,
                action: a,
                successor: t.state,
            });
        }
        if !(t.prob > 0.0 && t.prob <= 1.0 + ROW_SUM_TOLERANCE) {
            return Err(CompileError::BadProbability {
                state: s,
                action: a,
                successor: t.state,
                prob: t.prob,
            });
        }
    }
    cas_ssp::coalesce(succ, 0);
    let mut sum = 0.0;
    for t in succ.iter() {
        if t.prob > 1.0 + ROW_SUM_TOLERANCE {
            return Err(CompileError::BadProbability {
                state: s,
                action: a,
                successor: t.state,
                prob: t.prob,
            });
        }
        sum += t.prob;
    }
    if sum.is_nan() || (sum - 1.0).abs() > ROW_SUM_TOLERANCE {
        return Err(CompileError::RowSum {
            state: s,
            action: a,
            sum,
        });
    }
    let c = m.cost(s, a);
    if !(c.is_finite() && c >= 0.0) {
        return Err(CompileError::BadCost {
            state: s,
            action: a,
            cost: c,
        });
    }
    Ok(c)
}

/// s₀ of `m`, checked to be one of its `n` states.
pub(super) fn checked_initial(m: &dyn Ssp, n: usize) -> Result<StateId, CompileError> {
    let initial = m.initial_state();
    if initial.index() >= n {
        return Err(CompileError::InitialStateOutOfRange {
            state: initial,
            n_states: n,
        });
    }
    Ok(initial)
}

/// A [`SparseSsp`] under construction, state by state: rows read from an [`Ssp`] (validated)
/// or copied from a compiled model.
pub(super) struct Builder {
    pub(super) goal: Vec<bool>,
    state_row: Vec<usize>,
    row_nz: Vec<usize>,
    row_action: Vec<ActionId>,
    cost: Vec<f64>,
    col: Vec<u32>,
    prob: Vec<f64>,
    actions: Vec<ActionId>,
    succ: Vec<Successor>,
}

impl Builder {
    /// For `n` states, about `rows` rows and `nnz` successor entries.
    pub(super) fn with_capacity(n: usize, rows: usize, nnz: usize) -> Builder {
        let mut state_row = Vec::with_capacity(n + 1);
        state_row.push(0);
        let mut row_nz = Vec::with_capacity(rows + 1);
        row_nz.push(0);
        Builder {
            goal: Vec::with_capacity(n),
            state_row,
            row_nz,
            row_action: Vec::with_capacity(rows),
            cost: Vec::with_capacity(rows),
            col: Vec::with_capacity(nnz),
            prob: Vec::with_capacity(nnz),
            actions: Vec::new(),
            succ: Vec::new(),
        }
    }

    /// Reads and validates the rows of the non-goal state `s` of `m` (of `n` states).
    pub(super) fn read_state(
        &mut self,
        m: &dyn Ssp,
        n: usize,
        s: StateId,
    ) -> Result<(), CompileError> {
        self.actions.clear();
        m.actions(s, &mut self.actions);
        if self.actions.is_empty() {
            return Err(CompileError::NoActions { state: s });
        }
        if self.actions.windows(2).any(|w| w[0] >= w[1]) {
            return Err(CompileError::ActionsNotAscending { state: s });
        }
        for &a in &self.actions {
            let c = read_row(m, n, s, a, &mut self.succ)?;
            self.col.extend(self.succ.iter().map(|t| t.state.raw()));
            self.prob.extend(self.succ.iter().map(|t| t.prob));
            self.row_nz.push(self.col.len());
            self.row_action.push(a);
            self.cost.push(c);
        }
        Ok(())
    }

    /// Copies the rows of state `s` from `from`.
    pub(super) fn copy_state(&mut self, from: &SparseSsp, s: StateId) {
        for r in from.rows(s) {
            let nz = from.nz(r);
            self.col.extend_from_slice(&from.csr.col[nz.clone()]);
            self.prob.extend_from_slice(&from.csr.prob[nz]);
            self.row_nz.push(self.col.len());
            self.row_action.push(from.row_action[r]);
            self.cost.push(from.csr.cost[r]);
        }
    }

    /// Closes the current state's rows.
    pub(super) fn end_state(&mut self) {
        self.state_row.push(self.row_action.len());
    }

    pub(super) fn finish(self, initial: StateId) -> Result<SparseSsp, CompileError> {
        if self.row_action.len() >= u32::MAX as usize {
            return Err(CompileError::TooLarge {
                what: "state-action rows",
            });
        }
        Ok(SparseSsp {
            csr: Csr {
                state_row: self.state_row,
                row_nz: self.row_nz,
                cost: self.cost,
                col: self.col,
                prob: self.prob,
            },
            initial,
            goal: self.goal,
            row_action: self.row_action,
            pattern: new_stamp(),
            numbers: new_stamp(),
        })
    }
}

impl SparseSsp {
    /// Compiles `m`, validating it against the [`Ssp`] contract.
    ///
    /// Duplicate successors of one (s, a) are coalesced (their probabilities added, in the
    /// order listed). Each listed probability must be in (0, 1], each coalesced row must sum to
    /// 1 within [`ROW_SUM_TOLERANCE`], successors must be valid states, costs finite and
    /// non-negative, and every non-goal state must offer at least one action, in ascending
    /// order. The actions of goal states are ignored.
    pub fn compile(m: &dyn Ssp) -> Result<SparseSsp, CompileError> {
        let n = m.n_states();
        let initial = checked_initial(m, n)?;
        let mut b = Builder::with_capacity(n, 0, 0);
        for i in 0..n {
            let s = StateId::new(i);
            let is_goal = m.is_goal(s);
            b.goal.push(is_goal);
            if !is_goal {
                b.read_state(m, n, s)?;
            }
            b.end_state();
        }
        b.finish(initial)
    }
}
