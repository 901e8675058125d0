//! Envelope sub-models: an SSP built from part of the compiled model, row by row.

use cas_ssp::{ActionId, StateId};

use crate::kernel::{Csr, NONE};
use crate::model::SparseSsp;

/// A sub-model built from part of `m`, with the compiled row each of its rows came from.
pub(super) struct Sub {
    pub(super) model: SparseSsp,
    pub(super) row_orig: Vec<u32>,
}

impl Sub {
    /// The compiled row of the action `a` of sub-model state `i`.
    pub(super) fn orig_row(&self, i: usize, a: Option<ActionId>) -> u32 {
        a.and_then(|a| self.model.find_row(StateId::new(i), a))
            .map_or(NONE, |r| self.row_orig[r])
    }
}

/// Assembles a [`SparseSsp`] row by row (entries coalesced and sorted as `compile` does).
pub(super) struct SubBuilder {
    csr: Csr,
    row_action: Vec<ActionId>,
    row_orig: Vec<u32>,
    n: usize,
}

impl SubBuilder {
    /// A model of `n` states plus one goal state (index `n`).
    pub(super) fn new(n: usize) -> SubBuilder {
        SubBuilder {
            csr: Csr {
                state_row: vec![0],
                row_nz: vec![0],
                ..Csr::default()
            },
            row_action: Vec::new(),
            row_orig: Vec::new(),
            n,
        }
    }

    pub(super) fn row(&mut self, entries: &mut [(u32, f64)], cost: f64, a: ActionId, orig: usize) {
        // Stable, so duplicates are summed in storage order (reproducible bits).
        entries.sort_by_key(|e| e.0);
        let mut i = 0;
        while i < entries.len() {
            let (t, mut p) = entries[i];
            i += 1;
            while i < entries.len() && entries[i].0 == t {
                p += entries[i].1;
                i += 1;
            }
            self.csr.col.push(t);
            self.csr.prob.push(p);
        }
        self.csr.row_nz.push(self.csr.col.len());
        self.csr.cost.push(cost);
        self.row_action.push(a);
        self.row_orig.push(orig as u32);
    }

    pub(super) fn end_state(&mut self, i: usize) {
        debug_assert_eq!(self.csr.state_row.len(), i + 1);
        self.csr.state_row.push(self.csr.cost.len());
    }

    pub(super) fn finish(mut self, initial: u32) -> Sub {
        // The exit: a goal, without rows.
        self.csr.state_row.push(self.csr.cost.len());
        let mut goal = vec![false; self.n + 1];
        goal[self.n] = true;
        Sub {
            model: SparseSsp::from_parts(
                self.csr,
                StateId::new(initial as usize),
                goal,
                self.row_action,
            ),
            row_orig: self.row_orig,
        }
    }
}
