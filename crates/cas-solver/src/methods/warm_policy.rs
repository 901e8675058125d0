//! Certified policy iteration from a warm policy, evaluated along the policy graph: the first
//! thing interval iteration tries on a re-solve.

use rayon::prelude::*;

use crate::SolverConfig;
use crate::kernel::{CHUNK, change};
use crate::methods::certify::{certify_kappa, certify_with};
use crate::methods::policy_rows::PolicyRows;
use crate::methods::shared::{Outcome, max_value, min_cost, q_row};
use crate::reduction::end_components::tarjan;
use crate::reduction::quotient::Quotient;

/// Size of the largest cyclic component of a policy graph from which [`warm_policy`] sweeps
/// over [`PolicyRows`].
const COMPACT_COMPONENT: usize = 256;

/// Policy iterations before [`warm_policy`] gives up on reaching ε.
const WARM_POLICY_ROUNDS: u64 = 16;

/// The Gauss–Seidel sweeps [`warm_policy`] may spend in cyclic components, in all.
const WARM_POLICY_SWEEPS: u64 = 1000;

/// What [`warm_policy`] achieved.
pub(crate) enum WarmPolicy {
    /// Values with a proven bound ≤ ε, and their (proper, greedy) policy.
    Done(Outcome),
    /// Proven bounds `lower ≤ V* ≤ upper` that are not yet within 2ε, to start interval
    /// iteration from, and the rounds spent.
    Bounds(Vec<f64>, Vec<f64>, u64),
    /// The policy is improper (repair it and try again).
    Improper,
    /// Nothing proven (the a-posteriori check failed, or the values are unusable).
    Failed,
}

/// A warm start for interval iteration from a proper policy `pol` (the previous solution's)
/// and values `v`: policy iteration whose evaluations follow the policy graph in reverse
/// topological order, so a policy whose graph is acyclic apart from self-loops (the usual CAS
/// plan) is evaluated exactly in one pass over its rows; then the result is certified a
/// posteriori as in [`certify`] (U = v + δ(v + κ) with B·U ≤ U, L = v − δ(v + κ) with
/// B·L ≥ L, checked allowing for rounding). The bound is a proof whatever the evaluation's
/// accuracy; if it is above ε the proven L and U are handed back for interval iteration.
pub(crate) fn warm_policy(
    w: &Quotient,
    cfg: &SolverConfig,
    mut pol: Vec<u32>,
    mut v: Vec<f64>,
) -> WarmPolicy {
    let n = w.n();
    if n == 0 {
        return WarmPolicy::Failed;
    }
    let c_min = min_cost(w);
    let mut rounds = 0u64;
    let mut stable;
    // Sweeps of the policy's rows inside cyclic components, over all rounds: each costs a
    // fraction of an interval-iteration sweep, and beyond this interval iteration is better.
    let mut budget = WARM_POLICY_SWEEPS;
    let (delta0, kappa) = loop {
        rounds += 1;
        let ord = policy_order(w, &pol);
        let scale = v.iter().copied().fold(1.0f64, f64::max);
        let c_eff = if c_min > 0.0 { c_min } else { 1.0 };
        // The certified bound is about 2·residual·max V / c_min; this leaves it a few times
        // below ε, also with the switching tolerance below.
        let eta = (cfg.precision * c_eff / (32.0 * scale)).max(1e-15 * scale);
        // Sweeps of a large component read the policy's rows faster copied out (a few
        // dozen sweeps pay for the copy).
        let largest = ord.comp.windows(2).map(|c| c[1] - c[0]).max().unwrap_or(0);
        let rows = (largest >= COMPACT_COMPONENT)
            .then(|| PolicyRows::new(w, &pol))
            .flatten();
        let Some(exact) = evaluate_ordered(w, &pol, &ord, &mut v, eta, &mut budget, rows.as_ref())
        else {
            return WarmPolicy::Improper;
        };
        // Switch only on a clear improvement, so an inexact evaluation cannot make near-tied
        // rows flip back and forth.
        let noise = if exact { 0.0 } else { 2.0 * eta };
        let max_v = max_value(&v);
        if !max_v.is_finite() {
            return WarmPolicy::Failed;
        }
        let kappa = certify_kappa(c_min, max_v);
        // One pass: the improved policy and δ₀ of `certify` for the current values.
        let (next, delta0): (Vec<u32>, f64) = {
            let per: Vec<(u32, f64)> = (0..n)
                .into_par_iter()
                .with_min_len(CHUNK)
                .map(|s| {
                    let cur = pol[s] as usize;
                    let q_cur = q_row(w, cur, &v);
                    let mut best = (q_cur, cur as u32);
                    let mut denom = f64::INFINITY;
                    for r in w.csr.rows(s) {
                        let q = q_row(w, r, &v);
                        if q < best.0 {
                            best = (q, r as u32);
                        }
                        denom = denom.min(w.csr.cost[r] + kappa * w.goal_mass[r]);
                    }
                    let res = change(v[s], best.0.min(q_cur));
                    let d = if res == 0.0 {
                        0.0
                    } else if denom > 0.0 {
                        res / denom
                    } else {
                        f64::INFINITY
                    };
                    let tol = (1e-12 * v[s].abs().max(1.0)).max(noise);
                    let r = if best.0 < q_cur - tol {
                        best.1
                    } else {
                        cur as u32
                    };
                    (r, d)
                })
                .collect();
            let d = per.iter().fold(0.0f64, |m, e| m.max(e.1));
            (per.into_iter().map(|e| e.0).collect(), d)
        };
        stable = next == pol;
        if stable || rounds >= WARM_POLICY_ROUNDS || budget == 0 {
            break (delta0, kappa);
        }
        pol = next;
    };
    let Some((bound, delta)) = certify_with(w, &v, delta0, kappa) else {
        return WarmPolicy::Failed;
    };
    if bound <= cfg.precision {
        return WarmPolicy::Done(Outcome {
            values: v,
            // Only a stable policy is known to be greedy for `v`.
            policy: stable.then_some(pol),
            iterations: rounds,
            bound,
            converged: true,
            residual: bound,
        });
    }
    let upper = v.iter().map(|&x| x + delta * (x + kappa)).collect();
    let lower = v.iter().map(|&x| x - delta * (x + kappa)).collect();
    WarmPolicy::Bounds(lower, upper, rounds)
}

/// The evaluation order of a policy: its states grouped by strongly connected component of
/// the policy graph (self-loops aside), components in reverse topological order (every
/// successor's component comes first). `order[comp[k]..comp[k+1]]` is component k.
struct PolicyOrder {
    order: Vec<u32>,
    comp: Vec<usize>,
}

fn policy_order(w: &Quotient, pol: &[u32]) -> PolicyOrder {
    let n = w.n();
    let mut start = Vec::with_capacity(n + 1);
    start.push(0usize);
    let mut adj: Vec<u32> = Vec::with_capacity(n + n / 2);
    for (s, &r) in pol.iter().enumerate() {
        adj.extend(
            w.csr.col[w.csr.nz(r as usize)]
                .iter()
                .filter(|&&t| t as usize != s),
        );
        start.push(adj.len());
    }
    // Tarjan numbers components as they complete, which is reverse topological order.
    let id = tarjan(n, &start, &adj);
    let count = id.iter().map(|&c| c as usize + 1).max().unwrap_or(0);
    let mut comp = vec![0usize; count + 1];
    for &c in &id {
        comp[c as usize + 1] += 1;
    }
    for k in 0..count {
        comp[k + 1] += comp[k];
    }
    let mut fill = comp.clone();
    let mut order = vec![0u32; n];
    for (s, &c) in id.iter().enumerate() {
        order[fill[c as usize]] = s as u32;
        fill[c as usize] += 1;
    }
    PolicyOrder { order, comp }
}

/// C(s, a) + Σ_{t ≠ s} P(s, a, t)·v(t) and P(s, a, s) for row `r` of state `s`.
#[inline]
fn row_off_diagonal(w: &Quotient, r: usize, s: usize, v: &[f64]) -> (f64, f64) {
    let nz = w.csr.nz(r);
    let mut acc = w.csr.cost[r];
    let mut stay = 0.0;
    for (&t, &p) in w.csr.col[nz.clone()].iter().zip(&w.csr.prob[nz]) {
        if t as usize == s {
            stay += p;
        } else {
            acc += p * v[t as usize];
        }
    }
    (acc, stay)
}

/// Evaluates the policy in `ord` into `v`: a state alone in its component is solved exactly
/// from its (already final) successors, v(s) = (C + Σ_{t≠s} P·v(t)) / (1 − P(s, s)); a larger
/// component by Gauss–Seidel sweeps of the same update from the current `v` until the largest
/// change is at most `eta` (while `budget`, a count of sweeps, lasts). Returns `None` if the policy is improper (a
/// component without an exit), else whether every component was a single state (then the
/// evaluation is exact up to rounding).
fn evaluate_ordered(
    w: &Quotient,
    pol: &[u32],
    ord: &PolicyOrder,
    v: &mut [f64],
    eta: f64,
    budget: &mut u64,
    rows: Option<&PolicyRows>,
) -> Option<bool> {
    let mut exact = true;
    for k in 0..ord.comp.len() - 1 {
        let members = &ord.order[ord.comp[k]..ord.comp[k + 1]];
        if let [s] = *members {
            let s = s as usize;
            let r = pol[s] as usize;
            let (acc, stay) = row_off_diagonal(w, r, s, v);
            if stay >= 1.0 {
                return None;
            }
            v[s] = acc / (1.0 - stay);
            continue;
        }
        exact = false;
        // A component is left with probability 1 from each member iff some member's row
        // leaves it (the goal or an earlier component): it is strongly connected and finite.
        let exits = members.iter().any(|&s| {
            let r = pol[s as usize] as usize;
            w.goal_mass[r] > 0.0
                || w.csr.col[w.csr.nz(r)]
                    .iter()
                    .any(|&t| members.binary_search(&t).is_err())
        });
        if !exits {
            return None;
        }
        while *budget > 0 {
            *budget -= 1;
            let mut change_max = 0.0f64;
            if let Some(pr) = rows {
                for &s in members {
                    let s = s as usize;
                    let nv = pr.update(s, v);
                    change_max = change_max.max(change(v[s], nv));
                    v[s] = nv;
                }
            } else {
                for &s in members {
                    let s = s as usize;
                    let (acc, stay) = row_off_diagonal(w, pol[s] as usize, s, v);
                    let nv = acc / (1.0 - stay);
                    change_max = change_max.max(change(v[s], nv));
                    v[s] = nv;
                }
            }
            if change_max <= eta {
                break;
            }
        }
    }
    Some(exact)
}
