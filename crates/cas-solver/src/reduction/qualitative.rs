//! Qualitative analysis on the support of T: which states have a proper policy (Storm's
//! Prob1E), the rows that keep the goal reachable with probability 1, and a
//! backward-from-goal state order.

use crate::kernel::NONE;
use crate::model::SparseSsp;

/// The outcome of the qualitative precomputation.
pub(crate) struct Qualitative {
    /// Per state: a non-goal state in scope from which some policy reaches the goal with
    /// probability 1.
    pub proper: Vec<bool>,
    /// Per row: the row of a proper state whose successors are all proper or goal. Other rows
    /// risk leaving the proper set, so their Q is +∞.
    pub allowed: Vec<bool>,
    /// Proper states in breadth-first discovery order backward from the goals over allowed
    /// rows (so sorted by layer).
    pub order: Vec<u32>,
    /// Per state: 0 for goals, the BFS layer for proper states, [`NONE`] otherwise.
    pub layer: Vec<u32>,
    /// The owner state of each row.
    pub owner: Vec<u32>,
}

/// Reverse adjacency: for each state t, the rows having t as a successor,
/// `rows[start[t]..start[t + 1]]`.
pub(crate) struct Reverse {
    pub start: Vec<usize>,
    pub rows: Vec<u32>,
}

/// The reverse adjacency of the rows `in_scope` keeps.
pub(crate) fn reverse(m: &SparseSsp, in_scope: impl Fn(usize) -> bool) -> Reverse {
    let n = m.n_states();
    let mut start = vec![0usize; n + 1];
    for r in 0..m.n_rows() {
        if in_scope(r) {
            for &t in &m.csr.col[m.nz(r)] {
                start[t as usize + 1] += 1;
            }
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut rows = vec![0u32; start[n]];
    for r in 0..m.n_rows() {
        if in_scope(r) {
            for &t in &m.csr.col[m.nz(r)] {
                rows[fill[t as usize]] = r as u32;
                fill[t as usize] += 1;
            }
        }
    }
    Reverse { start, rows }
}

/// The greatest fixpoint of "can reach the goal using only rows that stay in the set"
/// (de Alfaro's Prob1E), with the BFS layering of its last round. States outside `scope` are
/// ignored; `scope` must be closed under successors.
pub(crate) fn qualitative(m: &SparseSsp, scope: Option<&[bool]>) -> Qualitative {
    let n = m.n_states();
    let owner = m.row_states();
    let rev = reverse(m, |r| scope.is_none_or(|sc| sc[owner[r] as usize]));
    let goal = &m.goal;
    let mut cand: Vec<bool> = (0..n)
        .map(|s| !goal[s] && scope.is_none_or(|sc| sc[s]))
        .collect();
    let mut allowed = vec![false; m.n_rows()];
    let mut layer = vec![NONE; n];
    let mut order: Vec<u32> = Vec::new();
    let mut queue: Vec<u32> = Vec::new();
    loop {
        for (r, a) in allowed.iter_mut().enumerate() {
            *a = cand[owner[r] as usize]
                && m.csr.col[m.nz(r)]
                    .iter()
                    .all(|&t| cand[t as usize] || goal[t as usize]);
        }
        layer.fill(NONE);
        order.clear();
        queue.clear();
        for s in 0..n {
            if goal[s] {
                layer[s] = 0;
                queue.push(s as u32);
            }
        }
        let mut head = 0;
        while head < queue.len() {
            let t = queue[head] as usize;
            head += 1;
            for &r in &rev.rows[rev.start[t]..rev.start[t + 1]] {
                let s = owner[r as usize] as usize;
                if allowed[r as usize] && layer[s] == NONE {
                    layer[s] = layer[t] + 1;
                    queue.push(s as u32);
                    order.push(s as u32);
                }
            }
        }
        let mut changed = false;
        for s in 0..n {
            if cand[s] && layer[s] == NONE {
                cand[s] = false;
                changed = true;
            }
        }
        // Each round removes at least one state, so this terminates within n rounds.
        if !changed {
            break;
        }
    }
    Qualitative {
        proper: cand,
        allowed,
        order,
        layer,
        owner,
    }
}
