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

mod heuristic;
mod sub;

use heuristic::ShortestPaths;
use sub::{Sub, SubBuilder};

use crate::cache::SolveCache;
use crate::kernel::{self, NONE};
use crate::model::SparseSsp;
use crate::reduction::qualitative::{Qualitative, qualitative};
use crate::solution::{Solution, SolveError, Stats};
use crate::solve::solve_quotient;
use crate::{Envelope, Method, SolverConfig, Unreachable, WarmStart};

/// A sub-model's error in the compiled model's terms: `state_of` maps a sub-model state to
/// its compiled state (the exit, a goal, is never named).
fn in_model(e: SolveError, state_of: impl Fn(usize) -> u32) -> SolveError {
    match e {
        SolveError::Overflow { state } => SolveError::Overflow {
            state: StateId::new(state_of(state.index()) as usize),
        },
        e => e,
    }
}

/// A sub-model solve: every envelope and the final chain are solved through the quotient
/// ([`Envelope::All`]), with a cache of their own (each is solved once).
fn solve_sub(
    m: &SparseSsp,
    cfg: &SolverConfig,
    warm: &WarmStart<'_>,
) -> Result<Solution, SolveError> {
    solve_quotient(m, cfg, warm, &mut SolveCache::new())
}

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
    let mut q_vals = vec![f64::NAN; m.n_rows()];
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
    let scope = m.reachable();
    let q = qualitative(m, Some(&scope));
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
        let sol = match solve_sub(&sub.model, &sub_cfg, &hints) {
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
                stats.quotient_states = k;
                stats.quotient_rows = sub.model.n_rows();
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
            Err(e) => return Err(in_model(e, |i| lao.order[i])),
        };
        iterations += sol.iterations;
        add_stats(&mut stats, &sol.stats);
        stats.envelope_solves += 1;
        stats.quotient_states = k;
        stats.quotient_rows = sub.model.n_rows();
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
    let upper: Option<(Vec<f64>, f64)> = match solve_sub(&chain.model, &chain_cfg, &hints) {
        Ok(sol) => {
            iterations += sol.iterations;
            add_stats(&mut stats, &sol.stats);
            Some((sol.values, sol.precision_bound))
        }
        Err(SolveError::NotConverged { iterations: it, .. }) => {
            iterations += it;
            None
        }
        Err(e) => return Err(in_model(e, |i| closed[i])),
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
mod tests;
