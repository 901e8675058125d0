//! The admissible heuristic of the greedy envelope: lazy backward Dijkstra over the allowed
//! rows.

use crate::model::SparseSsp;
use crate::reduction::qualitative::{Qualitative, Reverse, reverse};

/// A heap entry of [`ShortestPaths`]: (distance, state), ordered by distance then state, so
/// ties break the same way on every run.
#[derive(PartialEq)]
struct Entry(f64, u32);

impl Eq for Entry {}

impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Entry) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}

impl Ord for Entry {
    fn cmp(&self, o: &Entry) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0).then(self.1.cmp(&o.1))
    }
}

/// The deterministic shortest-path cost to the goal over the allowed rows (a row costs its cost
/// and leads to its cheapest successor), by Dijkstra backward from the goals, run lazily: only
/// as far as the states asked about, so a start near the goal settles a small ball around it.
/// It is a lower bound on V*: every trajectory that reaches the goal pays at least the costs
/// along some path of the support. +∞ for states without an allowed path (not proper).
pub(super) struct ShortestPaths {
    /// Allowed rows by successor: `rows[start[t]..start[t + 1]]`.
    start: Vec<usize>,
    rows: Vec<u32>,
    d: Vec<f64>,
    done: Vec<bool>,
    /// A row is relaxed once, from its first settled (hence cheapest) successor.
    relaxed: Vec<bool>,
    heap: std::collections::BinaryHeap<std::cmp::Reverse<Entry>>,
}

impl ShortestPaths {
    pub(super) fn new(m: &SparseSsp, q: &Qualitative) -> ShortestPaths {
        let n = m.n_states();
        let Reverse { start, rows } = reverse(m, |r| q.allowed[r]);
        let mut d = vec![f64::INFINITY; n];
        let mut heap = std::collections::BinaryHeap::new();
        for s in (0..n).filter(|&s| m.goal[s]) {
            d[s] = 0.0;
            heap.push(std::cmp::Reverse(Entry(0.0, s as u32)));
        }
        ShortestPaths {
            start,
            rows,
            d,
            done: vec![false; n],
            relaxed: vec![false; m.n_rows()],
            heap,
        }
    }

    /// The distance of `t`, settling states until it is final.
    pub(super) fn get(&mut self, m: &SparseSsp, q: &Qualitative, t: usize) -> f64 {
        while !self.done[t] {
            let Some(std::cmp::Reverse(Entry(du, u))) = self.heap.pop() else {
                break;
            };
            let u = u as usize;
            if self.done[u] {
                continue;
            }
            self.done[u] = true;
            for &r in &self.rows[self.start[u]..self.start[u + 1]] {
                let r = r as usize;
                if self.relaxed[r] {
                    continue;
                }
                self.relaxed[r] = true;
                let s = q.owner[r] as usize;
                let cand = m.csr.cost[r] + du;
                if !self.done[s] && cand < self.d[s] {
                    self.d[s] = cand;
                    self.heap.push(std::cmp::Reverse(Entry(cand, s as u32)));
                }
            }
        }
        if self.done[t] {
            self.d[t]
        } else {
            f64::INFINITY
        }
    }
}
