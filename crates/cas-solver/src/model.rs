//! The compiled model: CSR over state-action rows, validated once (`build`), refillable in
//! place or in part (`update`).

mod build;
mod error;
mod update;

use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};

use cas_ssp::{ActionId, StateId, Successor};
use rayon::prelude::*;

pub use error::CompileError;

use crate::kernel::{self, Csr};

/// An [`Ssp`](cas_ssp::Ssp) compiled into compressed sparse rows: one row per (non-goal state, action), with
/// duplicate successors coalesced and sorted by successor id.
///
/// Goal states get no rows; their value is fixed at 0. Row indices are dense in
/// `0..n_rows()` and the rows of a state are contiguous ([`SparseSsp::rows`]), in the
/// model's ascending action order.
///
/// A clone is the same model: it may share a [`crate::SolveCache`] with the original until
/// either is refilled.
#[derive(Clone, Debug)]
pub struct SparseSsp {
    pub(crate) csr: Csr,
    pub(crate) initial: StateId,
    pub(crate) goal: Vec<bool>,
    pub(crate) row_action: Vec<ActionId>,
    /// Which compiled sparsity pattern (and so which structure a solve derives) this is.
    pub(crate) pattern: u64,
    /// Which probabilities, costs and initial state this holds; new at every compile and
    /// refill, so a cache can tell that the numbers changed.
    pub(crate) numbers: u64,
}

/// Stamps for [`SparseSsp::pattern`] and [`SparseSsp::numbers`]: unique within the process.
static STAMPS: AtomicU64 = AtomicU64::new(1);

/// A stamp never handed out before.
fn new_stamp() -> u64 {
    STAMPS.fetch_add(1, Ordering::Relaxed)
}

impl SparseSsp {
    /// Whether `other` is the same model, bit for bit: states, goals, initial state, rows,
    /// actions, successors, probabilities and costs (what a compile of the same [`Ssp`](cas_ssp::Ssp)
    /// gives twice). Which solve caches each belongs to is not compared.
    pub fn same_model(&self, other: &SparseSsp) -> bool {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        self.initial == other.initial
            && self.goal == other.goal
            && self.row_action == other.row_action
            && self.csr.state_row == other.csr.state_row
            && self.csr.row_nz == other.csr.row_nz
            && self.csr.col == other.csr.col
            && bits(&self.csr.prob) == bits(&other.csr.prob)
            && bits(&self.csr.cost) == bits(&other.csr.cost)
    }

    /// The number of states (goal states included).
    pub fn n_states(&self) -> usize {
        self.goal.len()
    }

    /// The number of state-action rows (goal states have none).
    pub fn n_rows(&self) -> usize {
        self.row_action.len()
    }

    /// The number of stored transitions (coalesced successor entries).
    pub fn n_transitions(&self) -> usize {
        self.csr.col.len()
    }

    /// The initial state s₀.
    pub fn initial_state(&self) -> StateId {
        self.initial
    }

    /// Whether `s` is a goal state.
    ///
    /// # Panics
    /// If `s` is out of range.
    pub fn is_goal(&self, s: StateId) -> bool {
        self.goal[s.index()]
    }

    /// The row indices of state `s` (empty for goals), in ascending action order.
    ///
    /// # Panics
    /// If `s` is out of range.
    pub fn rows(&self, s: StateId) -> Range<usize> {
        self.csr.state_row[s.index()]..self.csr.state_row[s.index() + 1]
    }

    /// The action of row `r`.
    ///
    /// # Panics
    /// If `r` is out of range.
    pub fn row_action(&self, r: usize) -> ActionId {
        self.row_action[r]
    }

    /// The cost C(s, a) of row `r`.
    ///
    /// # Panics
    /// If `r` is out of range.
    pub fn row_cost(&self, r: usize) -> f64 {
        self.csr.cost[r]
    }

    /// The coalesced successors of row `r`, ascending by state.
    ///
    /// # Panics
    /// If `r` is out of range.
    pub fn successors(&self, r: usize) -> impl Iterator<Item = Successor> + '_ {
        let nz = self.nz(r);
        self.csr.col[nz.clone()]
            .iter()
            .zip(&self.csr.prob[nz])
            .map(|(&j, &p)| Successor::new(StateId::new(j as usize), p))
    }

    /// The row of action `a` in state `s`, if `s` offers it.
    pub fn find_row(&self, s: StateId, a: ActionId) -> Option<usize> {
        let rows = self.rows(s);
        let start = rows.start;
        self.row_action[rows]
            .binary_search(&a)
            .ok()
            .map(|k| start + k)
    }

    /// One parallel Jacobi Bellman backup over the whole model:
    /// `out[s] = min_a C(s, a) + Σ T(s, a, s′)·v[s′]` for non-goal `s`, `out[g] = 0` for goals.
    /// Returns `max_s |out[s] − v[s]|`.
    ///
    /// Use it to check a solution (its return value on `Solution::values` is the Bellman
    /// residual) or to measure the sweep kernel. The result does not depend on the number of
    /// threads. Infinite entries of `v` propagate as +∞ (their difference counts as 0 when both
    /// sides are +∞).
    ///
    /// # Panics
    /// If `v` or `out` does not have `n_states()` entries.
    pub fn bellman_sweep(&self, v: &[f64], out: &mut [f64]) -> f64 {
        let n = self.n_states();
        assert!(
            v.len() == n && out.len() == n,
            "bellman_sweep: vectors must have n_states() entries"
        );
        let csr = &self.csr;
        out.par_chunks_mut(kernel::CHUNK)
            .enumerate()
            .map(|(ci, chunk)| {
                let base = ci * kernel::CHUNK;
                let mut res = 0.0f64;
                for (k, o) in chunk.iter_mut().enumerate() {
                    let s = base + k;
                    let rows = csr.state_row[s]..csr.state_row[s + 1];
                    let nv = if rows.is_empty() {
                        0.0
                    } else {
                        kernel::backup(csr, rows, |c| c, |j| v[j])
                    };
                    let d = if nv == v[s] { 0.0 } else { (nv - v[s]).abs() };
                    res = res.max(d);
                    *o = nv;
                }
                res
            })
            .reduce(|| 0.0, f64::max)
    }

    /// Q(s, a) = C(s, a) + Σ T(s, a, s′)·v[s′] for every row, with `v` indexed by state.
    ///
    /// # Panics
    /// If `v` does not have `n_states()` entries.
    pub fn q_values(&self, v: &[f64]) -> Vec<f64> {
        assert_eq!(
            v.len(),
            self.n_states(),
            "q_values: v must have n_states() entries"
        );
        let csr = &self.csr;
        (0..self.n_rows())
            .into_par_iter()
            .with_min_len(kernel::CHUNK)
            .map(|r| {
                let nz = csr.row_nz[r]..csr.row_nz[r + 1];
                kernel::row_value(csr.cost[r], &csr.col[nz.clone()], &csr.prob[nz], |j| v[j])
            })
            .collect()
    }

    pub(crate) fn nz(&self, r: usize) -> Range<usize> {
        self.csr.row_nz[r]..self.csr.row_nz[r + 1]
    }

    /// A model assembled from parts that are valid by construction (the greedy envelope's
    /// sub-models), with new stamps.
    pub(crate) fn from_parts(
        csr: Csr,
        initial: StateId,
        goal: Vec<bool>,
        row_action: Vec<ActionId>,
    ) -> SparseSsp {
        SparseSsp {
            csr,
            initial,
            goal,
            row_action,
            pattern: new_stamp(),
            numbers: new_stamp(),
        }
    }

    /// The states reachable from s₀ under some policy.
    pub(crate) fn reachable(&self) -> Vec<bool> {
        let mut seen = vec![false; self.n_states()];
        let s0 = self.initial.index();
        seen[s0] = true;
        let mut stack = vec![s0];
        while let Some(s) = stack.pop() {
            for r in self.csr.rows(s) {
                for &t in &self.csr.col[self.nz(r)] {
                    if !seen[t as usize] {
                        seen[t as usize] = true;
                        stack.push(t as usize);
                    }
                }
            }
        }
        seen
    }

    /// The state owning each row.
    pub(crate) fn row_states(&self) -> Vec<u32> {
        let mut owner = vec![0u32; self.n_rows()];
        for s in 0..self.n_states() {
            let rows = self.csr.state_row[s]..self.csr.state_row[s + 1];
            owner[rows].fill(s as u32);
        }
        owner
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use cas_ssp::generate::TableSsp as Table;

    fn err(t: &Table) -> String {
        SparseSsp::compile(t).unwrap_err().to_string()
    }

    #[test]
    fn duplicates_are_coalesced_in_order_and_sorted() {
        let t = Table {
            rows: vec![vec![(0, 1.0, vec![(1, 0.25), (0, 0.5), (1, 0.25)])], vec![]],
            goals: vec![1],
            s0: 0,
        };
        let m = SparseSsp::compile(&t).unwrap();
        assert_eq!(m.n_states(), 2);
        assert_eq!(m.n_rows(), 1);
        assert_eq!(m.n_transitions(), 2);
        let succ: Vec<(usize, f64)> = m.successors(0).map(|t| (t.state.index(), t.prob)).collect();
        assert_eq!(succ, vec![(0, 0.5), (1, 0.5)]);
        assert_eq!(m.rows(StateId::new(1)), 1..1);
        assert!(m.is_goal(StateId::new(1)));
        assert_eq!(m.row_action(0), ActionId::new(0));
        assert_eq!(m.row_cost(0), 1.0);
        assert_eq!(m.find_row(StateId::new(0), ActionId::new(0)), Some(0));
        assert_eq!(m.find_row(StateId::new(0), ActionId::new(1)), None);
    }

    #[test]
    fn every_compile_error_message() {
        let base = |rows| Table {
            rows,
            goals: vec![1],
            s0: 0,
        };
        assert_eq!(
            err(&Table {
                rows: vec![vec![]],
                goals: vec![0],
                s0: 3
            }),
            "initial state 3 is out of range (the model has 1 states)"
        );
        assert_eq!(
            err(&base(vec![vec![], vec![]])),
            "state 0 is not a goal and has no action"
        );
        assert_eq!(
            err(&base(vec![
                vec![(1, 1.0, vec![(1, 1.0)]), (0, 1.0, vec![(1, 1.0)])],
                vec![]
            ])),
            "the actions of state 0 are not ascending without repeats"
        );
        assert_eq!(
            err(&base(vec![vec![(0, 1.0, vec![(7, 1.0)])], vec![]])),
            "successor 7 of (0, 0) is out of range"
        );
        assert_eq!(
            err(&base(vec![
                vec![(0, 1.0, vec![(1, 0.0), (0, 1.0)])],
                vec![]
            ])),
            "T(0, 0, 1) = 0 is not a probability in (0, 1]"
        );
        assert_eq!(
            err(&base(vec![vec![(0, 1.0, vec![(1, f64::NAN)])], vec![]])),
            "T(0, 0, 1) = NaN is not a probability in (0, 1]"
        );
        // Each entry is fine, but the coalesced one is not.
        assert_eq!(
            err(&base(vec![
                vec![(0, 1.0, vec![(1, 0.75), (1, 0.75)])],
                vec![]
            ])),
            "T(0, 0, 1) = 1.5 is not a probability in (0, 1]"
        );
        assert_eq!(
            err(&base(vec![
                vec![(0, 1.0, vec![(1, 0.5), (0, 0.4)])],
                vec![]
            ])),
            "T(0, 0, ·) sums to 0.9, expected 1 (tolerance 1e-9)"
        );
        assert_eq!(
            err(&base(vec![vec![(0, -1.0, vec![(1, 1.0)])], vec![]])),
            "C(0, 0) = -1 is not a finite non-negative cost"
        );
        assert_eq!(
            err(&base(vec![
                vec![(0, f64::INFINITY, vec![(1, 1.0)])],
                vec![]
            ])),
            "C(0, 0) = inf is not a finite non-negative cost"
        );
        assert_eq!(
            CompileError::TooLarge {
                what: "state-action rows"
            }
            .to_string(),
            "the model is too large: state-action rows exceed 2^32 - 1"
        );
    }

    #[test]
    fn goal_actions_are_ignored() {
        let t = Table {
            rows: vec![
                vec![(0, 1.0, vec![(1, 1.0)])],
                vec![(0, 5.0, vec![(0, 1.0)])],
            ],
            goals: vec![1],
            s0: 0,
        };
        let m = SparseSsp::compile(&t).unwrap();
        assert_eq!(m.n_rows(), 1);
    }

    fn chain(p: f64, c: f64) -> Table {
        Table {
            rows: vec![
                vec![(0, c, vec![(0, 1.0 - p), (1, p)]), (2, 1.0, vec![(1, 1.0)])],
                vec![],
            ],
            goals: vec![1],
            s0: 0,
        }
    }

    #[test]
    fn refill_replaces_numbers_and_rejects_pattern_changes() {
        let mut m = SparseSsp::compile(&chain(0.5, 1.0)).unwrap();
        m.refill(&chain(0.25, 3.0)).unwrap();
        assert_eq!(m.row_cost(0), 3.0);
        assert_eq!(
            m.successors(0).map(|t| t.prob).collect::<Vec<_>>(),
            vec![0.75, 0.25]
        );
        let before = m.clone();
        // Dropping the self-loop changes the successor set.
        let mut direct = chain(0.5, 1.0);
        direct.rows[0][0].2 = vec![(1, 1.0)];
        assert_eq!(
            m.refill(&direct).unwrap_err().to_string(),
            "refill needs the same sparsity pattern, but at state 0 the successor set of action 0 changed"
        );
        assert_eq!(m.csr.prob, before.csr.prob);
        let mut other = chain(0.5, 1.0);
        other.rows[0][1].0 = 1;
        assert_eq!(
            m.refill(&other).unwrap_err().to_string(),
            "refill needs the same sparsity pattern, but at state 0 the actions are [a0, a1] instead of [a0, a2]"
        );
        let mut bigger = chain(0.5, 1.0);
        bigger.rows.push(vec![]);
        assert_eq!(
            m.refill(&bigger).unwrap_err().to_string(),
            "refill needs the same sparsity pattern, but the model has 3 states instead of 2"
        );
        let mut moved = chain(0.5, 1.0);
        moved.goals = vec![0];
        assert_eq!(
            m.refill(&moved).unwrap_err().to_string(),
            "refill needs the same sparsity pattern, but at state 0 the state became a goal"
        );
        let mut lost = chain(0.5, 1.0);
        lost.goals = vec![];
        lost.rows[1] = vec![(0, 1.0, vec![(1, 1.0)])];
        assert_eq!(
            m.refill(&lost).unwrap_err().to_string(),
            "refill needs the same sparsity pattern, but at state 1 the goal state is no longer a goal"
        );
        // Validation errors surface from refill too, leaving the model unchanged.
        assert_eq!(
            m.refill(&chain(0.5, -2.0)).unwrap_err().to_string(),
            "C(0, 0) = -2 is not a finite non-negative cost"
        );
        assert_eq!(m.csr.cost, before.csr.cost);
    }

    #[test]
    fn bellman_sweep_and_q_values() {
        let m = SparseSsp::compile(&chain(0.5, 1.0)).unwrap();
        let v = [2.0, 0.0];
        let mut out = [0.0; 2];
        // Q(0, a0) = 1 + 0.5·2 = 2, Q(0, a2) = 1: the backup is 1.
        assert_eq!(m.bellman_sweep(&v, &mut out), 1.0);
        assert_eq!(out, [1.0, 0.0]);
        assert_eq!(m.q_values(&v), vec![2.0, 1.0]);
    }
}
