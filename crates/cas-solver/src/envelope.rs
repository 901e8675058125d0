//! LAO*-style envelope solves ([`Envelope::Greedy`]): solve only the states the greedy policy
//! reaches from s₀ (Hansen & Zilberstein's LAO*, with ILAO*'s expansion of every fringe state
//! the greedy graph meets).
//!
//! The *envelope* is the set of expanded states; its *fringe* the non-goal successors of their
//! rows that are not expanded. One round:
//!
//! 1. Walk the greedy graph from s₀ (breadth first): an expanded state follows its policy row
//!    from the last envelope solve (or, if it was expanded after that solve, the row of least
//!    one-step lookahead); a fringe state met is expanded, up to a budget of as many states as
//!    the envelope holds (so the envelope at most doubles between two solves and a long greedy
//!    path costs O(log) solves, not one per step).
//! 2. If the walk met no fringe state, stop. Otherwise solve the envelope as an SSP of its own
//!    with the configured method: every row of an expanded state is kept, and a fringe
//!    successor t becomes an exit with the terminal cost h(t) folded into the row cost.
//!
//! **Why the result is proven.** h is admissible (h ≤ V*: it is the deterministic
//! shortest-path cost to the goal over the rows that keep the goal reachable, and every
//! trajectory that reaches the goal pays at least that), and the envelope SSP with exit costs h ≤ V* has value
//! V_env ≤ V* on its states (the optimal policy of the full model, stopped at the fringe,
//! pays at most V* there). So `v − bound_env ≤ V*`. At the end the greedy policy π is closed
//! on the set R it reaches from s₀ (no fringe state is reached), so its value on R does not
//! depend on h at all; evaluating π on R as a Markov chain by interval iteration gives a
//! proven `V_π ≤ v_π + bound_π`, and V* ≤ V_π. The reported value on R is the midpoint of
//! those two bounds and `precision_bound` their half-width.
//!
//! The qualitative precomputation runs once over the states reachable from s₀ under any policy
//! (graph work only): it gives the same errors as [`Envelope::Reachable`] and the rows to keep
//! (those that keep the goal reachable with probability 1); h is a Dijkstra pass over them,
//! run only as far as the states it is asked about.
//! Both are once per solve, not per round.

use cas_ssp::{ActionId, StateId};

use crate::kernel::{self, Csr};
use crate::model::SparseSsp;
use crate::qual::{self, NONE, Qualitative, Reverse};
use crate::solution::Stats;
use crate::solve::{reachable, solve_warm};
use crate::{Envelope, Method, Solution, SolveError, SolverConfig, Unreachable, WarmStart};

/// The fewest states one round may expand before the envelope is solved again.
const MIN_BUDGET: usize = 16;

/// Backups of a fringe-free greedy graph stop (and the envelope is solved) once they change no
/// value by more than this times max(1, |V(s₀)|), ...
const CHEAP_TOLERANCE: f64 = 1e-9;

/// ... or after this many state backups in a row (on a large cyclic greedy graph they converge
/// slowly, and the envelope solve is then the cheaper way; on a CAS's small, nearly acyclic
/// greedy graph they usually settle first, which saves envelope solves).
const MAX_CHEAP_BACKUPS: usize = 200_000;

/// The search state: the envelope, its current values and policy, and the heuristic's inputs.
struct Lao<'a> {
    m: &'a SparseSsp,
    q: Qualitative,
    /// The admissible lower bound h ≤ V*, computed on demand.
    h: std::cell::RefCell<ShortestPaths>,
    /// Per state: its index in the envelope, or [`NONE`].
    local: Vec<u32>,
    /// Envelope index → state, in expansion order.
    order: Vec<u32>,
    /// Per envelope state: the current estimate (last envelope solve, or the start value).
    val: Vec<f64>,
    /// Per envelope state: the compiled row of the last envelope solve's policy, or [`NONE`]
    /// if it was expanded after that solve.
    pol: Vec<u32>,
    /// Per state: the walk that last saw it (a stamp, so walks do not clear a full array).
    seen: Vec<u32>,
    walk: u32,
}

/// A sub-model built from part of `m`, with the compiled row each of its rows came from.
struct Sub {
    model: SparseSsp,
    row_orig: Vec<u32>,
}

impl Sub {
    /// The compiled row of the action `a` of sub-model state `i`.
    fn orig_row(&self, i: usize, a: Option<ActionId>) -> u32 {
        a.and_then(|a| self.model.find_row(StateId::new(i), a))
            .map_or(NONE, |r| self.row_orig[r])
    }
}

impl<'a> Lao<'a> {
    /// The admissible lower bound h(t) ≤ V*(t) (see [`ShortestPaths`]).
    fn h(&self, t: usize) -> f64 {
        self.h.borrow_mut().get(self.m, &self.q, t)
    }

    /// The current estimate of V*(t): 0 at goals, the envelope's value, or h on the fringe.
    fn estimate(&self, t: usize) -> f64 {
        if self.m.goal[t] {
            0.0
        } else if self.local[t] != NONE {
            self.val[self.local[t] as usize]
        } else {
            self.h(t)
        }
    }

    /// The allowed row of `s` with the least one-step lookahead on the current estimates
    /// (the first on ties).
    fn lookahead(&self, s: usize) -> u32 {
        self.backup_of(s).1
    }

    /// The least one-step lookahead of `s` on the current estimates and its row.
    fn backup_of(&self, s: usize) -> (f64, u32) {
        let m = self.m;
        let mut best = (f64::INFINITY, NONE);
        for r in m.rows(StateId::new(s)).filter(|&r| self.q.allowed[r]) {
            let nz = m.nz(r);
            let q = kernel::row_value(
                m.csr.cost[r],
                &m.csr.col[nz.clone()],
                &m.csr.prob[nz],
                |t| self.estimate(t),
            );
            if best.1 == NONE || q < best.0 {
                best = (q, r as u32);
            }
        }
        debug_assert!(best.1 != NONE, "a proper state has an allowed row");
        best
    }

    /// One Bellman backup of each expanded state of a walk, last seen first (ILAO*: a cheap
    /// update of the greedy graph between two envelope solves).
    /// Returns the largest change.
    fn backup(&mut self, walked: &[u32]) -> f64 {
        let mut change = 0.0f64;
        for &s in walked.iter().rev() {
            let s = s as usize;
            if self.m.goal[s] || self.local[s] == NONE {
                continue;
            }
            let (v, r) = self.backup_of(s);
            let i = self.local[s] as usize;
            change = change.max((v - self.val[i]).abs());
            self.val[i] = v;
            self.pol[i] = r;
        }
        change
    }

    fn expand(&mut self, s: usize, start: f64) {
        self.local[s] = self.order.len() as u32;
        self.order.push(s as u32);
        self.val.push(start);
        self.pol.push(NONE);
    }

    /// Walks the greedy graph from s₀ breadth first, expanding up to `budget` fringe states it
    /// meets. Returns whether it met the fringe, and the states it saw in visiting order.
    fn walk(&mut self, budget: usize, warm_v: Option<&[f64]>) -> (bool, Vec<u32>) {
        self.walk += 1;
        let m = self.m;
        let s0 = m.initial.index();
        self.seen[s0] = self.walk;
        let mut queue = vec![s0 as u32];
        let mut head = 0;
        let mut hit = false;
        let mut expanded = 0;
        while head < queue.len() {
            let s = queue[head] as usize;
            head += 1;
            if m.goal[s] {
                continue;
            }
            let row = if self.local[s] == NONE {
                hit = true;
                if expanded >= budget {
                    continue;
                }
                let start = warm_v
                    .map(|v| v[s])
                    .filter(|x| x.is_finite() && *x >= 0.0)
                    .unwrap_or_else(|| self.h(s));
                self.expand(s, start);
                expanded += 1;
                self.lookahead(s)
            } else {
                match self.pol[self.local[s] as usize] {
                    NONE => self.lookahead(s),
                    r => r,
                }
            };
            for &t in &m.csr.col[m.nz(row as usize)] {
                if self.seen[t as usize] != self.walk {
                    self.seen[t as usize] = self.walk;
                    queue.push(t);
                }
            }
        }
        (hit, queue)
    }

    /// The envelope as an SSP: its states in expansion order, then one goal (the exit). Every
    /// allowed row of an expanded state is kept; mass on goals and fringe states goes to the
    /// exit, and each fringe successor adds p·h(t) to the row cost.
    fn envelope_model(&self) -> Sub {
        let m = self.m;
        let k = self.order.len();
        let exit = k as u32;
        let mut b = SubBuilder::new(k);
        let mut entries: Vec<(u32, f64)> = Vec::new();
        for (i, &s) in self.order.iter().enumerate() {
            for r in m.rows(StateId::new(s as usize)) {
                if !self.q.allowed[r] {
                    continue;
                }
                entries.clear();
                let mut cost = m.csr.cost[r];
                let nz = m.nz(r);
                for (&t, &p) in m.csr.col[nz.clone()].iter().zip(&m.csr.prob[nz]) {
                    let t = t as usize;
                    if m.goal[t] {
                        entries.push((exit, p));
                    } else if self.local[t] != NONE {
                        entries.push((self.local[t], p));
                    } else {
                        cost += p * self.h(t);
                        entries.push((exit, p));
                    }
                }
                b.row(&mut entries, cost, m.row_action[r], r);
            }
            b.end_state(i);
        }
        b.finish(self.local[m.initial.index()])
    }
}

/// Assembles a [`SparseSsp`] row by row (entries coalesced and sorted as `compile` does).
struct SubBuilder {
    csr: Csr,
    row_action: Vec<ActionId>,
    row_orig: Vec<u32>,
    n: usize,
}

impl SubBuilder {
    /// A model of `n` states plus one goal state (index `n`).
    fn new(n: usize) -> SubBuilder {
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

    fn row(&mut self, entries: &mut [(u32, f64)], cost: f64, a: ActionId, orig: usize) {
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

    fn end_state(&mut self, i: usize) {
        debug_assert_eq!(self.csr.state_row.len(), i + 1);
        self.csr.state_row.push(self.csr.cost.len());
    }

    fn finish(mut self, initial: u32) -> Sub {
        // The exit: a goal, without rows.
        self.csr.state_row.push(self.csr.cost.len());
        let mut goal = vec![false; self.n + 1];
        goal[self.n] = true;
        Sub {
            model: SparseSsp {
                csr: self.csr,
                initial: StateId::new(initial as usize),
                goal,
                row_action: self.row_action,
                cache: Default::default(),
            },
            row_orig: self.row_orig,
        }
    }
}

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
struct ShortestPaths {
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
    fn new(m: &SparseSsp, q: &Qualitative) -> ShortestPaths {
        let n = m.n_states();
        let Reverse { start, rows } = qual::reverse(m, |r| q.allowed[r]);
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
            relaxed: vec![false; m.n_choices()],
            heap,
        }
    }

    /// The distance of `t`, settling states until it is final.
    fn get(&mut self, m: &SparseSsp, q: &Qualitative, t: usize) -> f64 {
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

fn add_stats(acc: &mut Stats, s: &Stats) {
    acc.bound_sweeps += s.bound_sweeps;
    acc.lu_evaluations += s.lu_evaluations;
    acc.iterative_evaluations += s.iterative_evaluations;
    acc.evaluation_sweeps += s.evaluation_sweeps;
    acc.warm_policy_rounds += s.warm_policy_rounds;
}

/// What the assembled solution holds at the states it solved.
struct Solved<'s> {
    /// Non-goal finite states with their value and compiled row.
    states: &'s [(u32, f64, u32)],
    iterations: u64,
    bound: f64,
}

/// The full-size [`Solution`]: `solved` states, every goal (value 0) and, under
/// `Unreachable::Infinite`, the infinite states reachable from s₀ (value +∞); NaN elsewhere.
/// Only rows of those states get Q-values.
fn assemble(
    m: &SparseSsp,
    cfg: &SolverConfig,
    scope: &[bool],
    q: &Qualitative,
    solved: Solved<'_>,
    stats: Stats,
) -> Solution {
    let n = m.n_states();
    let mut values = vec![f64::NAN; n];
    let mut mask = vec![false; n];
    let mut policy = vec![None; n];
    let mut q_vals = vec![f64::NAN; m.n_choices()];
    let mut infinite = Vec::new();
    for s in 0..n {
        if m.goal[s] {
            values[s] = 0.0;
            mask[s] = scope[s];
        } else if scope[s] && !q.proper[s] {
            values[s] = f64::INFINITY;
            mask[s] = true;
            infinite.push(s);
        }
    }
    for &(s, v, r) in solved.states {
        values[s as usize] = v;
        mask[s as usize] = true;
        policy[s as usize] = Some(m.row_action[r as usize]);
    }
    let solved_states = solved.states.iter().map(|e| e.0 as usize);
    for s in solved_states.chain(infinite) {
        for r in m.rows(StateId::new(s)) {
            let nz = m.nz(r);
            q_vals[r] = kernel::row_value(
                m.csr.cost[r],
                &m.csr.col[nz.clone()],
                &m.csr.prob[nz],
                |t| values[t],
            );
        }
    }
    Solution {
        values,
        q: q_vals,
        policy,
        iterations: solved.iterations,
        precision_bound: solved.bound,
        method: cfg.method,
        envelope: Some(mask),
        stats,
    }
}

/// Solves `m` under [`Envelope::Greedy`]; `cfg` and `warm` were validated by the caller.
pub(crate) fn solve_greedy(
    m: &SparseSsp,
    cfg: &SolverConfig,
    warm: &WarmStart<'_>,
) -> Result<Solution, SolveError> {
    let n = m.n_states();
    let scope = reachable(m);
    let q = qual::qualitative(m, Some(&scope));
    let bad: Vec<StateId> = (0..n)
        .filter(|&s| scope[s] && !m.goal[s] && !q.proper[s])
        .map(StateId::new)
        .collect();
    if cfg.unreachable == Unreachable::Error && !bad.is_empty() {
        return Err(SolveError::GoalUnreachable { states: bad });
    }
    let mut stats = Stats::default();
    let s0 = m.initial.index();
    if m.goal[s0] || !q.proper[s0] {
        let solved = Solved {
            states: &[],
            iterations: 0,
            bound: 0.0,
        };
        return Ok(assemble(m, cfg, &scope, &q, solved, stats));
    }
    let h = std::cell::RefCell::new(ShortestPaths::new(m, &q));
    let mut lao = Lao {
        m,
        q,
        h,
        local: vec![NONE; n],
        order: Vec::new(),
        val: Vec::new(),
        pol: Vec::new(),
        seen: vec![0; n],
        walk: 0,
    };
    let sub_cfg = SolverConfig {
        envelope: Envelope::All,
        unreachable: Unreachable::Error,
        ..cfg.clone()
    };
    let mut iterations = 0u64;
    let mut env_bound = f64::INFINITY;
    // Between envelope solves the greedy graph is grown and updated by cheap backups; the
    // envelope is solved only when those leave no fringe state in reach, and the search ends
    // when the solved policy reaches none either.
    let mut solved = false;
    let mut cheap_backups = 0;
    let reached = loop {
        let budget = lao.order.len().max(MIN_BUDGET);
        let (hit, reached) = lao.walk(budget, warm.values);
        if hit {
            solved = false;
            lao.backup(&reached);
            continue;
        }
        if solved {
            break reached;
        }
        // Not worth an envelope solve while cheap backups still move the values a lot
        // (ILAO*'s residual test, loosely: the solve below is what makes the result exact).
        let scale = lao.val[lao.local[s0] as usize].abs().max(1.0);
        let settled = cheap_backups < MAX_CHEAP_BACKUPS;
        if settled && lao.backup(&reached) > CHEAP_TOLERANCE * scale {
            cheap_backups += reached.len();
            continue;
        }
        cheap_backups = 0;
        solved = true;
        let sub = lao.envelope_model();
        let k = lao.order.len();
        let mut hint_v = lao.val.clone();
        hint_v.push(0.0);
        let mut hint_p: Vec<Option<ActionId>> = (0..k)
            .map(|i| match lao.pol[i] {
                NONE => warm.policy.and_then(|p| p[lao.order[i] as usize]),
                r => Some(m.row_action[r as usize]),
            })
            .collect();
        hint_p.push(None);
        // Settled backups mean a policy that certified policy iteration usually proves at
        // once (a CAS's nearly acyclic greedy graph); after the cap (a cyclic graph such as a
        // slippery grid's) that attempt fails and only costs sweeps, so only values are given.
        let hints = WarmStart {
            values: Some(&hint_v),
            policy: settled.then_some(&hint_p[..]),
        };
        let sol = match solve_warm(&sub.model, &sub_cfg, &hints) {
            Ok(sol) => sol,
            Err(SolveError::NotConverged {
                iterations: it,
                residual,
                partial,
            }) => {
                // Report the envelope's last iterate; it is proven nowhere.
                let states: Vec<(u32, f64, u32)> = (0..k)
                    .map(|i| {
                        let r = sub.orig_row(i, partial.policy[i]);
                        let r = if r == NONE {
                            lao.lookahead(lao.order[i] as usize)
                        } else {
                            r
                        };
                        (lao.order[i], partial.values[i], r)
                    })
                    .collect();
                add_stats(&mut stats, &partial.stats);
                stats.envelope_solves += 1;
                stats.work_states = k;
                stats.work_rows = sub.model.n_choices();
                let solved = Solved {
                    states: &states,
                    iterations: iterations + it,
                    bound: f64::INFINITY,
                };
                let partial = assemble(m, cfg, &scope, &lao.q, solved, stats);
                return Err(SolveError::NotConverged {
                    iterations: iterations + it,
                    residual,
                    partial: Box::new(partial),
                });
            }
            Err(e) => return Err(e),
        };
        iterations += sol.iterations;
        add_stats(&mut stats, &sol.stats);
        stats.envelope_solves += 1;
        stats.work_states = k;
        stats.work_rows = sub.model.n_choices();
        stats.collapsed_states = sol.stats.collapsed_states;
        env_bound = sol.precision_bound;
        for i in 0..k {
            lao.val[i] = sol.values[i];
            // Every envelope state is proper, so the solve gives each an action; the lookahead
            // only keeps the walk and the chain below well defined if that ever changed.
            lao.pol[i] = match sub.orig_row(i, sol.policy[i]) {
                NONE => lao.lookahead(lao.order[i] as usize),
                r => r,
            };
        }
    };

    // The greedy policy is closed on the non-goal states it reaches, all expanded and solved.
    let closed: Vec<u32> = reached
        .into_iter()
        .filter(|&s| !m.goal[s as usize])
        .collect();
    let mut chain_of = vec![NONE; lao.order.len()];
    for (c, &s) in closed.iter().enumerate() {
        chain_of[lao.local[s as usize] as usize] = c as u32;
    }
    let mut b = SubBuilder::new(closed.len());
    let exit = closed.len() as u32;
    let mut entries: Vec<(u32, f64)> = Vec::new();
    for (c, &s) in closed.iter().enumerate() {
        let r = lao.pol[lao.local[s as usize] as usize] as usize;
        entries.clear();
        let nz = m.nz(r);
        for (&t, &p) in m.csr.col[nz.clone()].iter().zip(&m.csr.prob[nz]) {
            let id = if m.goal[t as usize] {
                exit
            } else {
                chain_of[lao.local[t as usize] as usize]
            };
            debug_assert!(id != NONE, "the greedy policy is closed on what it reaches");
            entries.push((id, p));
        }
        b.row(&mut entries, m.csr.cost[r], m.row_action[r], r);
        b.end_state(c);
    }
    let chain = b.finish(0);
    let chain_cfg = SolverConfig {
        method: Method::IntervalIteration,
        ..sub_cfg
    };
    let mut hint_v: Vec<f64> = closed
        .iter()
        .map(|&s| lao.val[lao.local[s as usize] as usize])
        .collect();
    hint_v.push(0.0);
    let mut hint_p: Vec<Option<ActionId>> =
        chain.model.row_action.iter().map(|&a| Some(a)).collect();
    hint_p.push(None);
    let hints = WarmStart {
        values: Some(&hint_v),
        policy: Some(&hint_p),
    };
    // Without a proven upper side the values stay the envelope's and the bound is +∞.
    let upper: Option<(Vec<f64>, f64)> = match solve_warm(&chain.model, &chain_cfg, &hints) {
        Ok(sol) => {
            iterations += sol.iterations;
            add_stats(&mut stats, &sol.stats);
            Some((sol.values, sol.precision_bound))
        }
        Err(SolveError::NotConverged { iterations: it, .. }) => {
            iterations += it;
            None
        }
        Err(e) => return Err(e),
    };
    let mut bound = 0.0f64;
    let states: Vec<(u32, f64, u32)> = closed
        .iter()
        .enumerate()
        .map(|(c, &s)| {
            let i = lao.local[s as usize] as usize;
            let v = lao.val[i];
            let value = match &upper {
                Some((vp, bp)) if bp.is_finite() && env_bound.is_finite() => {
                    let lo = v - env_bound;
                    let hi = (vp[c] + bp).max(lo);
                    bound = bound.max(0.5 * (hi - lo));
                    0.5 * lo + 0.5 * hi
                }
                _ => {
                    bound = f64::INFINITY;
                    v
                }
            };
            (s, value, lao.pol[i])
        })
        .collect();
    let solved = Solved {
        states: &states,
        iterations,
        // Rounding in the midpoint and the half-width.
        bound: bound * (1.0 + 1e-12),
    };
    Ok(assemble(m, cfg, &scope, &lao.q, solved, stats))
}

#[cfg(test)]
mod tests {
    use cas_ssp::generate::{GridWorld, RandomMdp, StartAt, TableSsp};
    use cas_ssp::{Ssp, StateId};
    use proptest::prelude::*;

    use crate::{Envelope, Method, Solution, SolveError, SolverConfig, SparseSsp, Unreachable};

    fn cfg(envelope: Envelope, precision: f64) -> SolverConfig {
        SolverConfig {
            envelope,
            unreachable: Unreachable::Infinite,
            ..SolverConfig::new(Method::IntervalIteration, precision)
        }
    }

    /// The non-goal states the returned policy reaches from s₀, asserting on the way that each
    /// is solved, has a policy, and that the policy reaches the goal with probability 1.
    fn policy_reach(m: &SparseSsp, sol: &Solution) -> Vec<usize> {
        let mask = sol.envelope.as_ref().expect("an envelope solve has a mask");
        let n = m.n_states();
        let mut seen = vec![false; n];
        let mut order = vec![m.initial_state().index()];
        seen[order[0]] = true;
        let mut edges = Vec::new();
        let mut head = 0;
        while head < order.len() {
            let s = order[head];
            head += 1;
            assert!(mask[s], "s{s} is reached but not marked solved");
            if m.is_goal(StateId::new(s)) || sol.values[s].is_infinite() {
                continue;
            }
            let a = sol.policy[s].unwrap_or_else(|| panic!("s{s} is reached but has no action"));
            let r = m.find_row(StateId::new(s), a).unwrap();
            for t in m.successors(r) {
                edges.push((t.state.index(), s));
                if !seen[t.state.index()] {
                    seen[t.state.index()] = true;
                    order.push(t.state.index());
                }
            }
        }
        // Proper: every reached state reaches a goal in the policy graph.
        let mut good: Vec<bool> = (0..n).map(|s| m.is_goal(StateId::new(s))).collect();
        edges.sort_unstable();
        let mut queue: Vec<usize> = (0..n).filter(|&s| good[s]).collect();
        while let Some(t) = queue.pop() {
            let lo = edges.partition_point(|e| e.0 < t);
            for &(_, s) in edges[lo..].iter().take_while(|e| e.0 == t) {
                if !good[s] {
                    good[s] = true;
                    queue.push(s);
                }
            }
        }
        let reached: Vec<usize> = order
            .into_iter()
            .filter(|&s| !m.is_goal(StateId::new(s)))
            .collect();
        for &s in &reached {
            assert!(
                good[s] || sol.values[s].is_infinite(),
                "the policy is improper at s{s}"
            );
        }
        reached
    }

    /// The policy takes a row of least Q (within rounding) among the rows with a known Q.
    fn assert_greedy_on(m: &SparseSsp, sol: &Solution, states: &[usize]) {
        for &s in states {
            let rows = m.rows(StateId::new(s));
            let best = sol.q[rows.clone()]
                .iter()
                .copied()
                .filter(|q| !q.is_nan())
                .fold(f64::INFINITY, f64::min);
            let r = m.find_row(StateId::new(s), sol.policy[s].unwrap()).unwrap();
            let tol = 1e-9 * best.abs().max(1.0) + 2.0 * sol.precision_bound;
            assert!(sol.q[r] <= best + tol, "s{s}: Q {} > best {best}", sol.q[r]);
        }
    }

    /// Envelope and full solve agree within both proven bounds along the policy, and the
    /// policy is proper and greedy there.
    fn check_against_full(m: &SparseSsp, precision: f64) -> (Solution, Solution) {
        let full = crate::solve(m, &cfg(Envelope::All, precision)).unwrap();
        let lao = crate::solve(m, &cfg(Envelope::Greedy, precision)).unwrap();
        assert!(
            lao.precision_bound.is_finite(),
            "bound {}",
            lao.precision_bound
        );
        let reached = policy_reach(m, &lao);
        for &s in &reached {
            let (x, y) = (lao.values[s], full.values[s]);
            if y.is_infinite() {
                assert_eq!(x, y);
                continue;
            }
            assert!(
                (x - y).abs() <= lao.precision_bound + full.precision_bound + 1e-12 * y,
                "s{s}: {x} vs {y} (bounds {} and {})",
                lao.precision_bound,
                full.precision_bound
            );
        }
        assert_greedy_on(m, &lao, &reached);
        (lao, full)
    }

    fn storm_example() -> TableSsp {
        TableSsp {
            rows: vec![
                vec![(0, 1.0, vec![(0, 0.5), (1, 0.5)]), (1, 5.0, vec![(2, 1.0)])],
                vec![(0, 1.0, vec![(0, 0.1), (2, 0.9)]), (1, 1.0, vec![(0, 1.0)])],
                vec![(0, 0.0, vec![(2, 1.0)])],
            ],
            goals: vec![2],
            s0: 0,
        }
    }

    #[test]
    fn the_checked_example_gives_its_exact_values() {
        let m = SparseSsp::compile(&storm_example()).unwrap();
        let sol = crate::solve(&m, &cfg(Envelope::Greedy, 1e-10)).unwrap();
        assert!((sol.values[0] - 10.0 / 3.0).abs() <= 1e-9);
        assert!((sol.values[1] - 4.0 / 3.0).abs() <= 1e-9);
        assert!(
            sol.precision_bound <= 1e-10,
            "bound {}",
            sol.precision_bound
        );
        assert_eq!(sol.envelope, Some(vec![true, true, true]));
        assert!(sol.stats.envelope_solves >= 1);
    }

    #[test]
    fn a_start_near_the_goal_expands_a_small_part_of_a_grid() {
        // Without slip the greedy policy reaches only its path; with slip, every state a
        // chain of slips can reach is in its support, which on a grid is nearly all of it.
        for (slip, most) in [(0.0, 40), (0.1, 3600)] {
            let grid = GridWorld {
                width: 60,
                height: 60,
                slip,
            };
            // Three steps from the goal (the bottom-right corner).
            let near = StartAt {
                model: grid.clone(),
                initial: StateId::new(60 * 59 + 56),
            };
            let m = SparseSsp::compile(&near).unwrap();
            let (lao, full) = check_against_full(&m, 1e-8);
            let s0 = m.initial_state().index();
            assert!((lao.values[s0] - full.values[s0]).abs() <= 1e-7);
            assert!(lao.values[s0] >= 3.0 && lao.values[s0] < 4.0);
            assert!(lao.stats.work_states <= most, "{}", lao.stats.work_states);
            let solved = lao
                .envelope
                .as_ref()
                .unwrap()
                .iter()
                .filter(|&&b| b)
                .count();
            assert!(solved <= lao.stats.work_states + 1);
            assert_eq!(
                lao.values.iter().filter(|v| !v.is_nan()).count(),
                solved,
                "values are given exactly at the solved states"
            );
            // From the far corner it agrees too.
            let m = SparseSsp::compile(&grid).unwrap();
            let (lao, full) = check_against_full(&m, 1e-8);
            assert!((lao.values[0] - full.values[0]).abs() <= 1e-7);
        }
    }

    #[test]
    fn an_unreachable_goal_is_the_same_error_as_a_reachable_solve() {
        // s0 → {s1, s2}; s1 reaches the goal s3, s2 is a dead end (loops on itself); s4 is a
        // dead end that s0 cannot reach.
        let t = TableSsp {
            rows: vec![
                vec![(0, 1.0, vec![(1, 0.5), (2, 0.5)]), (1, 3.0, vec![(1, 1.0)])],
                vec![(0, 1.0, vec![(3, 1.0)])],
                vec![(0, 1.0, vec![(2, 1.0)])],
                vec![],
                vec![(0, 1.0, vec![(4, 1.0)])],
            ],
            goals: vec![3],
            s0: 0,
        };
        let m = SparseSsp::compile(&t).unwrap();
        let err = |e: Envelope| {
            let c = SolverConfig {
                envelope: e,
                ..SolverConfig::default()
            };
            crate::solve(&m, &c).unwrap_err()
        };
        let expected = SolveError::GoalUnreachable {
            states: vec![StateId::new(2)],
        };
        assert_eq!(err(Envelope::Greedy), expected);
        assert_eq!(err(Envelope::Reachable), expected);
        // Under `Infinite` the risky action is avoided: the other one costs 3 + 1.
        let sol = crate::solve(&m, &cfg(Envelope::Greedy, 1e-9)).unwrap();
        assert!((sol.values[0] - 4.0).abs() <= 1e-9);
        assert_eq!(sol.values[2], f64::INFINITY);
        assert!(sol.values[4].is_nan());
        assert_eq!((sol.q[0], sol.q[1]), (f64::INFINITY, 4.0));

        // With s0 itself a dead end: the same error, or +∞ at s0.
        let dead = TableSsp { s0: 2, ..t };
        let m = SparseSsp::compile(&dead).unwrap();
        let c = SolverConfig {
            envelope: Envelope::Greedy,
            ..SolverConfig::default()
        };
        assert_eq!(
            crate::solve(&m, &c).unwrap_err(),
            SolveError::GoalUnreachable {
                states: vec![StateId::new(2)]
            }
        );
        let sol = crate::solve(&m, &cfg(Envelope::Greedy, 1e-9)).unwrap();
        assert_eq!(sol.values[2], f64::INFINITY);
        assert_eq!(sol.policy[2], None);
    }

    #[test]
    fn a_goal_start_and_zero_cost_cycles_are_handled() {
        let goal_start = TableSsp {
            s0: 2,
            ..storm_example()
        };
        let m = SparseSsp::compile(&goal_start).unwrap();
        let sol = crate::solve(&m, &cfg(Envelope::Greedy, 1e-9)).unwrap();
        assert_eq!(sol.values[2], 0.0);
        assert!(sol.values[0].is_nan());
        assert_eq!(sol.precision_bound, 0.0);
        // A zero-cost cycle 0 ↔ 1 with a paid exit from each: V = 2 (exit from 1).
        let zc = TableSsp {
            rows: vec![
                vec![(0, 0.0, vec![(1, 1.0)]), (1, 5.0, vec![(2, 1.0)])],
                vec![(0, 0.0, vec![(0, 1.0)]), (1, 2.0, vec![(2, 1.0)])],
                vec![],
            ],
            goals: vec![2],
            s0: 0,
        };
        let m = SparseSsp::compile(&zc).unwrap();
        let (lao, _) = check_against_full(&m, 1e-9);
        assert!((lao.values[0] - 2.0).abs() <= 1e-9);
    }

    #[test]
    fn running_out_of_iterations_is_reported_with_the_partial_envelope() {
        let m = SparseSsp::compile(&GridWorld {
            width: 20,
            height: 20,
            slip: 0.1,
        })
        .unwrap();
        // Value iteration to a residual far below what the cheap backups leave.
        let c = SolverConfig {
            max_iterations: 1,
            method: Method::ValueIteration,
            ..cfg(Envelope::Greedy, 1e-13)
        };
        match crate::solve(&m, &c) {
            Err(SolveError::NotConverged { partial, .. }) => {
                assert_eq!(partial.precision_bound, f64::INFINITY);
                assert!(partial.envelope.as_ref().unwrap()[0]);
                assert!(partial.values[0].is_finite());
            }
            other => panic!("expected NotConverged, got {other:?}"),
        }
    }

    #[test]
    fn warm_hints_change_the_work_not_the_answer() {
        let grid = GridWorld {
            width: 30,
            height: 30,
            slip: 0.1,
        };
        let m = SparseSsp::compile(&grid).unwrap();
        let c = cfg(Envelope::Greedy, 1e-9);
        let cold = crate::solve(&m, &c).unwrap();
        let full = crate::solve(&m, &cfg(Envelope::All, 1e-9)).unwrap();
        // Good hints (the full solution) and bad ones (values far too high, no policy).
        let high = vec![1e6; m.n_states()];
        for hints in [
            crate::WarmStart {
                values: Some(&full.values),
                policy: Some(&full.policy),
            },
            crate::WarmStart {
                values: Some(&high),
                policy: None,
            },
        ] {
            let warm = crate::solve_warm(&m, &c, &hints).unwrap();
            policy_reach(&m, &warm);
            let bound = warm.precision_bound + cold.precision_bound;
            assert!((warm.values[0] - cold.values[0]).abs() <= bound + 1e-12);
        }
    }

    fn same_bits(x: &Solution, y: &Solution) {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&x.values), bits(&y.values));
        assert_eq!(bits(&x.q), bits(&y.q));
        assert_eq!(x.policy, y.policy);
        assert_eq!(x.envelope, y.envelope);
        assert_eq!(x.iterations, y.iterations);
        assert_eq!(x.precision_bound.to_bits(), y.precision_bound.to_bits());
        assert_eq!(x.stats, y.stats);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        #[test]
        fn random_ssps_agree_with_the_full_solve(
            n in 4usize..150, a in 1usize..4, b in 1usize..5, seed in any::<u64>(),
            s0 in any::<prop::sample::Index>(), method in 0usize..4
        ) {
            let model = RandomMdp::generate(n, a, b, seed);
            let start = StateId::new(s0.index(model.n_states()));
            let m = SparseSsp::compile(&StartAt { model, initial: start }).unwrap();
            let (lao, full) = check_against_full(&m, 1e-10);
            let x = lao.values[start.index()];
            let y = full.values[start.index()];
            prop_assert!((x - y).abs() <= 1e-8 * y.max(1.0), "{} vs {}", x, y);
            // Every method drives the envelope solves to the same answer.
            let c = SolverConfig { method: Method::ALL[method], ..cfg(Envelope::Greedy, 1e-10) };
            let other = crate::solve(&m, &c).unwrap();
            prop_assert!((other.values[start.index()] - y).abs() <= 1e-8 * y.max(1.0));
        }

        #[test]
        fn small_grids_agree_with_the_full_solve(
            w in 2usize..25, h in 2usize..25, slip in 0.0f64..0.5, s0 in any::<prop::sample::Index>()
        ) {
            let grid = GridWorld { width: w, height: h, slip };
            let start = StateId::new(s0.index(w * h));
            let m = SparseSsp::compile(&StartAt { model: grid, initial: start }).unwrap();
            let (lao, full) = check_against_full(&m, 1e-10);
            let (x, y) = (lao.values[start.index()], full.values[start.index()]);
            prop_assert!((x - y).abs() <= 1e-8 * y.max(1.0), "{} vs {}", x, y);
        }

        #[test]
        fn results_are_bit_identical_for_one_and_two_threads(
            n in 4usize..200, a in 1usize..4, b in 1usize..5, seed in any::<u64>(),
            s0 in any::<prop::sample::Index>()
        ) {
            let model = RandomMdp::generate(n, a, b, seed);
            let start = StateId::new(s0.index(model.n_states()));
            let m = SparseSsp::compile(&StartAt { model, initial: start }).unwrap();
            let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
            let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
            let c = cfg(Envelope::Greedy, 1e-9);
            let x = one.install(|| crate::solve(&m, &c)).unwrap();
            let y = two.install(|| crate::solve(&m, &c)).unwrap();
            same_bits(&x, &y);
        }
    }

    #[test]
    fn a_larger_grid_is_bit_identical_for_one_and_two_threads() {
        let grid = GridWorld::square(4_900);
        let near = StartAt {
            initial: StateId::new(grid.n_states() - 1 - 3 * grid.width - 3),
            model: grid,
        };
        let m = SparseSsp::compile(&near).unwrap();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        // Several Gauss–Seidel blocks, so the envelope solves do run in parallel.
        let c = SolverConfig {
            gauss_seidel_blocks: 4,
            ..cfg(Envelope::Greedy, 1e-8)
        };
        let x = one.install(|| crate::solve(&m, &c)).unwrap();
        let y = two.install(|| crate::solve(&m, &c)).unwrap();
        same_bits(&x, &y);
    }
}
