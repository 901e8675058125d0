//! The algorithms, on the reduced model ([`Work`]).
//!
//! The reduced model satisfies the standard SSP assumptions (Bertsekas & Tsitsiklis): every
//! state has a proper policy (qualitative precomputation) and every end component contains a
//! positive-cost row (zero-cost ones are collapsed). Hence the Bellman operator B has the
//! unique fixed point V*, value iteration converges to it from any start, and
//!
//! * B is monotone and V* = B·V*, so any U ≥ V* stays ≥ V* under (Jacobi or Gauss–Seidel)
//!   sweeps, and any L ≤ V* stays ≤ V* — this alone makes interval iteration sound, whether
//!   or not the upper start is a super-solution;
//! * any U with B·U ≤ U is ≥ V*, and any L with B·L ≥ L is ≤ V* (iterate to the fixed point),
//!   which is how bounds are proven a posteriori for the other methods and for warm starts.

use rayon::prelude::*;

use crate::kernel::{self, CHUNK, Csr, change};
use crate::lu;
use crate::qual::NONE;
use crate::solution::Stats;
use crate::work::Work;
use crate::{SolveError, SolverConfig};

/// Unit roundoff of f64.
const U: f64 = f64::EPSILON / 2.0;

/// The result of a method on the reduced model.
pub(crate) struct Outcome {
    pub values: Vec<f64>,
    /// A proper policy (work rows), if the method produced one.
    pub policy: Option<Vec<u32>>,
    pub iterations: u64,
    /// Proven bound, or +∞.
    pub bound: f64,
    pub converged: bool,
    /// Last residual or half-gap.
    pub residual: f64,
}

fn q_row(w: &Work, r: usize, v: &[f64]) -> f64 {
    let nz = w.csr.nz(r);
    kernel::row_value(
        w.csr.cost[r],
        &w.csr.col[nz.clone()],
        &w.csr.prob[nz],
        |j| v[j],
    )
}

/// The greedy policy for `v`: per class the first row of minimal Q.
pub(crate) fn greedy(w: &Work, v: &[f64]) -> Vec<u32> {
    (0..w.n())
        .into_par_iter()
        .with_min_len(CHUNK)
        .map(|s| {
            let mut best = (f64::INFINITY, NONE);
            for r in w.csr.rows(s) {
                let q = q_row(w, r, v);
                if q < best.0 || best.1 == NONE {
                    best = (q, r as u32);
                }
            }
            best.1
        })
        .collect()
}

/// Classes from which `pol` does not reach the goal with probability 1.
pub(crate) fn improper_states(w: &Work, pol: &[u32]) -> Vec<bool> {
    let n = w.n();
    // Reverse edges of the chain.
    let mut start = vec![0usize; n + 1];
    for &r in pol {
        for &t in &w.csr.col[w.csr.nz(r as usize)] {
            start[t as usize + 1] += 1;
        }
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut preds = vec![0u32; start[n]];
    for (s, &r) in pol.iter().enumerate() {
        for &t in &w.csr.col[w.csr.nz(r as usize)] {
            preds[fill[t as usize]] = s as u32;
            fill[t as usize] += 1;
        }
    }
    let bfs = |seed: &mut Vec<bool>| {
        let mut queue: Vec<u32> = (0..n as u32).filter(|&s| seed[s as usize]).collect();
        let mut head = 0;
        while head < queue.len() {
            let t = queue[head] as usize;
            head += 1;
            for &p in &preds[start[t]..start[t + 1]] {
                if !seed[p as usize] {
                    seed[p as usize] = true;
                    queue.push(p);
                }
            }
        }
    };
    let mut reach_goal: Vec<bool> = pol.iter().map(|&r| w.goal_mass[r as usize] > 0.0).collect();
    bfs(&mut reach_goal);
    // States that can reach a state that cannot reach the goal are improper too.
    let mut bad: Vec<bool> = reach_goal.iter().map(|&g| !g).collect();
    bfs(&mut bad);
    bad
}

/// Makes `pol` proper: classes from which it fails are re-assigned layer by layer, backward
/// from the proper part, each to the row with the lowest `score` among those with a positive
/// probability of reaching an already fixed class or the goal. Returns how many changed.
pub(crate) fn repair(w: &Work, pol: &mut [u32], score: impl Fn(usize) -> f64) -> usize {
    let bad = improper_states(w, pol);
    if !bad.iter().any(|&b| b) {
        return 0;
    }
    let n = w.n();
    let mut fixed: Vec<bool> = bad.iter().map(|&b| !b).collect();
    // (successor, bad class) edges over all rows of bad classes.
    let mut edges: Vec<(u32, u32)> = Vec::new();
    for s in (0..n).filter(|&s| bad[s]) {
        for r in w.csr.rows(s) {
            for &t in &w.csr.col[w.csr.nz(r)] {
                edges.push((t, s as u32));
            }
        }
    }
    edges.sort_unstable();
    edges.dedup();
    let mut frontier: Vec<u32> = (0..n as u32).filter(|&s| fixed[s as usize]).collect();
    let mut candidates: Vec<u32> = (0..n as u32)
        .filter(|&s| bad[s as usize] && w.csr.rows(s as usize).any(|r| w.goal_mass[r] > 0.0))
        .collect();
    let mut changed = 0;
    loop {
        for &t in &frontier {
            let lo = edges.partition_point(|e| e.0 < t);
            for &(_, s) in edges[lo..].iter().take_while(|e| e.0 == t) {
                if !fixed[s as usize] {
                    candidates.push(s);
                }
            }
        }
        candidates.sort_unstable();
        candidates.dedup();
        if candidates.is_empty() {
            break;
        }
        let chosen: Vec<(u32, u32)> = candidates
            .iter()
            .map(|&s| {
                let mut best = (f64::INFINITY, NONE);
                for r in w.csr.rows(s as usize) {
                    let ok = w.goal_mass[r] > 0.0
                        || w.csr.col[w.csr.nz(r)].iter().any(|&t| fixed[t as usize]);
                    if ok && (best.1 == NONE || score(r) < best.0) {
                        best = (score(r), r as u32);
                    }
                }
                (s, best.1)
            })
            .collect();
        for &(s, r) in &chosen {
            fixed[s as usize] = true;
            if pol[s as usize] != r {
                pol[s as usize] = r;
                changed += 1;
            }
        }
        frontier = chosen.iter().map(|&(s, _)| s).collect();
        candidates.clear();
    }
    debug_assert!(fixed.iter().all(|&f| f), "repair left a class unfixed");
    changed
}

/// An upper bound on V* from the proper policy `pol`, in the style of sound value iteration
/// (Quatmann & Katoen 2018) but with Gauss–Seidel sweeps: iterate x (cost so far, from 0) and
/// y (probability of not having reached the goal, from 1) together. Each iterate is the
/// expectation up to one common stopping time, so V_π(s) ≤ x(s) + y(s)·M with
/// M = max_s x(s) / (1 − y(s)) once every y < 1; and V* ≤ V_π. Sweeps stop when every y ≤ ½
/// or M stops improving by 2% a sweep. Returns the bound and the sweeps spent.
pub(crate) fn policy_upper(w: &Work, pol: &[u32], cap: u64) -> Option<(Vec<f64>, u64)> {
    let n = w.n();
    let mut xy = vec![[0.0f64, 1.0f64]; n];
    let mut snap = Vec::new();
    let rows_of = |s: usize| pol[s] as usize..pol[s] as usize + 1;
    let init = |c: f64| [c, 0.0];
    let stat = |_: [f64; 2], nw: [f64; 2]| nw[1];
    let mut prev_m = f64::INFINITY;
    let mut sweeps = 0u64;
    loop {
        let max_y = kernel::gauss_seidel(
            &w.csr, &w.blocks, &rows_of, &init, &stat, &mut xy, &mut snap,
        );
        sweeps += 1;
        if max_y < 1.0 {
            let m = xy
                .par_iter()
                .with_min_len(CHUNK)
                .map(|e| e[0] / (1.0 - e[1]))
                .reduce(|| 0.0, f64::max);
            if m.is_finite() && (max_y <= 0.5 || m >= 0.98 * prev_m || sweeps >= cap) {
                let u = xy.iter().map(|e| e[0] + e[1] * m).collect();
                return Some((u, sweeps));
            }
            prev_m = m;
        }
        if sweeps >= cap {
            return None;
        }
    }
}

/// Rounding allowance for a row value computed in floating point: the dot product error
/// bound γ_k·(c + Σ p·|v|), with a safety factor of 2.
fn q_with_error(csr: &Csr, r: usize, v: &[f64]) -> (f64, f64) {
    let nz = csr.nz(r);
    let c = csr.cost[r];
    let mut q = c;
    let mut abs = c;
    for (&j, &p) in csr.col[nz.clone()].iter().zip(&csr.prob[nz.clone()]) {
        let x = v[j as usize];
        q += p * x;
        abs += p * x.abs();
    }
    let k = (nz.len() + 2) as f64;
    (q, 2.0 * k * U / (1.0 - k * U) * abs)
}

fn row_with_error(w: &Work, r: usize, v: &[f64]) -> (f64, f64) {
    q_with_error(&w.csr, r, v)
}

/// Whether B·u ≤ u provably (allowing for rounding in computing B·u).
fn is_super_solution(w: &Work, u: &[f64]) -> bool {
    (0..w.n()).into_par_iter().with_min_len(CHUNK).all(|s| {
        w.csr.rows(s).any(|r| {
            let (q, e) = row_with_error(w, r, u);
            q + e <= u[s]
        })
    })
}

/// Whether B·l ≥ l provably.
fn is_sub_solution(w: &Work, l: &[f64]) -> bool {
    (0..w.n()).into_par_iter().with_min_len(CHUNK).all(|s| {
        w.csr.rows(s).all(|r| {
            let (q, e) = row_with_error(w, r, l);
            q - e >= l[s]
        })
    })
}

/// The largest entry of `v`, at least 0 (an exact reduction, so thread-independent).
fn max_value(v: &[f64]) -> f64 {
    v.par_iter()
        .with_min_len(CHUNK)
        .copied()
        .reduce(|| 0.0, f64::max)
}

/// The cheapest row cost, +∞ for a model without rows (exact, so thread-independent).
fn min_cost(w: &Work) -> f64 {
    w.csr
        .cost
        .par_iter()
        .with_min_len(CHUNK)
        .copied()
        .reduce(|| f64::INFINITY, f64::min)
}

/// Proves a bound on |v − V*| a posteriori: finds δ such that U = v + δ·(v + κ) satisfies
/// B·U ≤ U and L = v − δ·(v + κ) satisfies B·L ≥ L, with δ from the residual
/// (δ ≈ max_s |B·v − v|(s) / min_a (C(s, a) + κ·P(s, a, goal))). Returns +∞ if no candidate
/// verifies (e.g. a zero-cost row with positive residual).
pub(crate) fn certify(w: &Work, v: &[f64]) -> f64 {
    let n = w.n();
    if n == 0 {
        return 0.0;
    }
    if v.iter().any(|x| !x.is_finite() || *x < 0.0) {
        return f64::INFINITY;
    }
    let max_v = max_value(v);
    // κ only matters for zero-cost rows (their slack comes from goal mass); with positive
    // costs κ = 0 halves the bound.
    let c_min = min_cost(w);
    let kappa = certify_kappa(c_min, max_v);
    let delta0 = (0..n)
        .into_par_iter()
        .with_min_len(CHUNK)
        .map(|s| {
            let mut best = f64::INFINITY;
            let mut denom = f64::INFINITY;
            for r in w.csr.rows(s) {
                best = best.min(q_row(w, r, v));
                denom = denom.min(w.csr.cost[r] + kappa * w.goal_mass[r]);
            }
            let res = change(v[s], best);
            if res == 0.0 {
                0.0
            } else if denom > 0.0 {
                res / denom
            } else {
                f64::INFINITY
            }
        })
        .reduce(|| 0.0, f64::max);
    certify_with(w, v, delta0, kappa).map_or(f64::INFINITY, |(b, _)| b)
}

/// A lower bound on V*: the deterministic shortest-path cost to the goal over the support
/// (every trajectory that reaches the goal pays at least that). It has the right shape — it
/// grows with the distance to the goal — which matters: from a lower start of 0, the minimum
/// in each backup prefers rows leading to far, not-yet-raised states, which the backward sweep
/// order visits last, and interval iteration needs ~10× more sweeps on grids.
///
/// Computed by min-plus Gauss–Seidel sweeps in BFS order from +∞ (iterates decrease to the
/// greatest fixed point, which is the shortest-path cost), stopping at an exact fixed point.
/// Returns zeros if that takes more than `cap` sweeps, and the sweeps spent.
pub(crate) fn shortest_path_lower(w: &Work, cap: u64) -> (Vec<f64>, u64) {
    let n = w.n();
    let mut d = vec![f64::INFINITY; n];
    let csr = &w.csr;
    for sweep in 1..=cap {
        let mut changed = false;
        for s in 0..n {
            let mut best = f64::INFINITY;
            for r in csr.rows(s) {
                let mut next = if w.goal_mass[r] > 0.0 {
                    0.0
                } else {
                    f64::INFINITY
                };
                for &t in &csr.col[csr.nz(r)] {
                    next = next.min(d[t as usize]);
                }
                best = best.min(csr.cost[r] + next);
            }
            if best < d[s] {
                d[s] = best;
                changed = true;
            }
        }
        if !changed {
            return (d, sweep);
        }
    }
    (vec![0.0; n], cap)
}

/// A proven lower start from warm values: the largest tried (1 − δ)·v with B·L ≥ L.
pub(crate) fn warm_lower(w: &Work, v: &[f64]) -> Option<Vec<f64>> {
    // (1 − δ)·v is a sub-solution once δ ≥ ρ⁻ / (ρ⁻ + c_min) at every state, where
    // ρ⁻ = max(0, v − B·v) and c_min is the cheapest row (expand B((1 − δ)v)).
    let need = (0..w.n())
        .into_par_iter()
        .with_min_len(CHUNK)
        .map(|s| {
            let mut best = f64::INFINITY;
            let mut cmin = f64::INFINITY;
            for r in w.csr.rows(s) {
                best = best.min(q_row(w, r, v));
                cmin = cmin.min(w.csr.cost[r]);
            }
            let rho = (v[s] - best).max(0.0);
            if rho == 0.0 { 0.0 } else { rho / (rho + cmin) }
        })
        .reduce(|| 0.0, f64::max);
    for delta in [need, need * 1.01 + 1e-12, need * 1.1 + 1e-9] {
        if delta >= 1.0 {
            return None;
        }
        let l: Vec<f64> = v.iter().map(|&x| (1.0 - delta) * x).collect();
        if is_sub_solution(w, &l) {
            return Some(l);
        }
    }
    None
}

/// A proven upper start from warm values: the smallest tried (1 + δ)·v with B·U ≤ U.
pub(crate) fn warm_upper(w: &Work, v: &[f64]) -> Option<Vec<f64>> {
    // B((1 + δ)v) ≤ (1 + δ)·B·v − δ·c* for the greedy row, so δ ≥ ρ⁺ / (c* − ρ⁺) suffices,
    // where ρ⁺ = max(0, B·v − v).
    let need = (0..w.n())
        .into_par_iter()
        .with_min_len(CHUNK)
        .map(|s| {
            let mut best = (f64::INFINITY, 0.0);
            for r in w.csr.rows(s) {
                let q = q_row(w, r, v);
                if q < best.0 {
                    best = (q, w.csr.cost[r]);
                }
            }
            let rho = (best.0 - v[s]).max(0.0);
            if rho == 0.0 {
                0.0
            } else if best.1 > rho {
                rho / (best.1 - rho)
            } else {
                f64::INFINITY
            }
        })
        .reduce(|| 0.0, f64::max);
    if !need.is_finite() {
        return None;
    }
    for delta in [need, need * 1.01 + 1e-12, need * 1.1 + 1e-9] {
        let u: Vec<f64> = v.iter().map(|&x| (1.0 + delta) * x).collect();
        if is_super_solution(w, &u) {
            return Some(u);
        }
    }
    None
}

/// Sweeps between two action-elimination passes of interval iteration (a pass costs about
/// one sweep).
const ELIMINATION_PERIOD: u64 = 16;

/// Interval iteration from `lower ≤ V* ≤ upper`: both swept together by block Gauss–Seidel
/// (the matrix is read once per sweep for both) until upper − lower ≤ 2ε everywhere.
///
/// Rows proven suboptimal are dropped along the way (every [`ELIMINATION_PERIOD`] sweeps): if
/// Q_L(s, a) > U(s) then Q*(s, a) ≥ Q_L(s, a) > U(s) ≥ V*(s), so a is optimal nowhere, every
/// optimal row survives, V* stays the fixed point of the reduced operator, and both sequences
/// stay bounds. On grids this leaves one or two of the four moves after a few dozen sweeps.
pub(crate) fn interval(w: &Work, cfg: &SolverConfig, lower: &[f64], upper: &[f64]) -> Outcome {
    let mut lu: Vec<[f64; 2]> = lower
        .iter()
        .zip(upper)
        .map(|(&l, &u)| [l, u.max(l)])
        .collect();
    let gap_of = |e: &[f64; 2]| e[1] - e[0];
    let mut gap = lu
        .par_iter()
        .with_min_len(CHUNK)
        .map(gap_of)
        .reduce(|| 0.0, f64::max);
    let mut snap = Vec::new();
    let init = |c: f64| [c, c];
    let stat = |_: [f64; 2], nw: [f64; 2]| nw[1] - nw[0];
    let mut active: Option<Csr> = None;
    let mut next_elimination = ELIMINATION_PERIOD;
    let mut it = 0u64;
    while gap > 2.0 * cfg.precision && it < cfg.max_iterations {
        let csr = active.as_ref().unwrap_or(&w.csr);
        let rows_of = |s: usize| csr.rows(s);
        gap = kernel::gauss_seidel(csr, &w.blocks, &rows_of, &init, &stat, &mut lu, &mut snap);
        it += 1;
        if it == next_elimination && gap > 2.0 * cfg.precision {
            next_elimination += ELIMINATION_PERIOD;
            if let Some(reduced) = eliminate(csr, &lu) {
                active = Some(reduced);
            }
        }
    }
    let values = lu.iter().map(|e| 0.5 * e[0] + 0.5 * e[1]).collect();
    let half = (gap.max(0.0) * 0.5) * (1.0 + 1e-12);
    Outcome {
        values,
        policy: None,
        iterations: it,
        bound: half,
        converged: gap <= 2.0 * cfg.precision,
        residual: half,
    }
}

/// The rows of `csr` not proven suboptimal by the bounds `lu` (see [`interval`]), or `None`
/// if fewer than a tenth would go (not worth a copy). The row of least Q_L always stays.
fn eliminate(csr: &Csr, lu: &[[f64; 2]]) -> Option<Csr> {
    let lower: Vec<f64> = lu.iter().map(|e| e[0]).collect();
    let keep: Vec<bool> = (0..csr.n_states())
        .into_par_iter()
        .with_min_len(CHUNK)
        .flat_map_iter(|s| {
            let rows = csr.rows(s);
            let q: Vec<(f64, f64)> = rows.clone().map(|r| q_with_error(csr, r, &lower)).collect();
            let best = q
                .iter()
                .enumerate()
                .fold(
                    (f64::INFINITY, 0),
                    |b, (k, &(x, _))| if x < b.0 { (x, k) } else { b },
                )
                .1;
            let u = lu[s][1];
            q.into_iter()
                .enumerate()
                .map(move |(k, (x, e))| k == best || x - e <= u)
        })
        .collect();
    let kept = keep.iter().filter(|&&k| k).count();
    if kept * 10 > csr.n_rows() * 9 {
        return None;
    }
    let mut out = Csr {
        state_row: Vec::with_capacity(csr.n_states() + 1),
        row_nz: Vec::with_capacity(kept + 1),
        cost: Vec::with_capacity(kept),
        col: Vec::new(),
        prob: Vec::new(),
    };
    out.state_row.push(0);
    out.row_nz.push(0);
    for s in 0..csr.n_states() {
        for r in csr.rows(s) {
            if keep[r] {
                let nz = csr.nz(r);
                out.col.extend_from_slice(&csr.col[nz.clone()]);
                out.prob.extend_from_slice(&csr.prob[nz]);
                out.row_nz.push(out.col.len());
                out.cost.push(csr.cost[r]);
            }
        }
        out.state_row.push(out.cost.len());
    }
    Some(out)
}

/// Value iteration (Jacobi or block Gauss–Seidel) from `start` until the residual is ≤ ε,
/// then a bound is proven a posteriori if possible.
pub(crate) fn value_iteration(
    w: &Work,
    cfg: &SolverConfig,
    start: Vec<f64>,
    jacobi: bool,
) -> Outcome {
    let mut v = start;
    let rows_of = |s: usize| w.csr.rows(s);
    let init = |c: f64| c;
    let stat = |a: f64, b: f64| change(a, b);
    let mut res = f64::INFINITY;
    let mut it = 0u64;
    let mut other = if jacobi {
        vec![0.0; v.len()]
    } else {
        Vec::new()
    };
    let mut snap = Vec::new();
    while res > cfg.precision && it < cfg.max_iterations {
        if jacobi {
            res = kernel::jacobi(&w.csr, &rows_of, &init, &stat, &v, &mut other);
            std::mem::swap(&mut v, &mut other);
        } else {
            res =
                kernel::gauss_seidel(&w.csr, &w.blocks, &rows_of, &init, &stat, &mut v, &mut snap);
        }
        it += 1;
    }
    let bound = certify(w, &v);
    Outcome {
        values: v,
        policy: None,
        iterations: it,
        bound,
        converged: res <= cfg.precision,
        residual: res,
    }
}

/// Gauss–Seidel from `v` until the residual is at most `relative`·max(1, max v), or `cap`
/// sweeps: a rough value to take a greedy policy from. Returns it and the sweeps spent.
pub(crate) fn rough_values(w: &Work, mut v: Vec<f64>, relative: f64, cap: u64) -> (Vec<f64>, u64) {
    let rows_of = |s: usize| w.csr.rows(s);
    let init = |c: f64| c;
    let stat = |a: f64, b: f64| change(a, b);
    let mut snap = Vec::new();
    let scale = v.iter().copied().fold(1.0f64, f64::max);
    let mut sweeps = 0;
    while sweeps < cap {
        let res =
            kernel::gauss_seidel(&w.csr, &w.blocks, &rows_of, &init, &stat, &mut v, &mut snap);
        sweeps += 1;
        if res <= relative * scale {
            break;
        }
    }
    (v, sweeps)
}

/// The envelope Σ_s max_t |s − t| of the policy matrix (diagonal included): an upper bound on
/// the fill of its LU factors without reordering, cheap to compute.
fn profile(w: &Work, pol: &[u32]) -> usize {
    pol.iter()
        .enumerate()
        .map(|(s, &r)| {
            1 + w.csr.col[w.csr.nz(r as usize)]
                .iter()
                .map(|&t| (t as usize).abs_diff(s))
                .max()
                .unwrap_or(0)
        })
        .sum()
}

/// Evaluates `pol`: exactly by sparse LU when it fits, else by Gauss–Seidel from `start`
/// (which, for a policy greedy for `start`, decreases monotonically) to residual `eta`, over
/// `rows` (the rows of `pol`, built here if `None`).
fn evaluate(
    w: &Work,
    cfg: &SolverConfig,
    pol: &[u32],
    start: Option<&[f64]>,
    eta: f64,
    stats: &mut Stats,
    rows: &mut Option<PolicyRows>,
) -> Result<(Vec<f64>, bool), SolveError> {
    let n = w.n();
    if n <= cfg.lu_max_states && profile(w, pol) <= cfg.lu_max_profile {
        stats.lu_evaluations += 1;
        return lu::evaluate(&w.csr, pol).map(|v| (v, true));
    }
    stats.iterative_evaluations += 1;
    let mut v = start.map_or_else(|| vec![0.0; n], <[f64]>::to_vec);
    // Sweeps over the policy's rows copied out once read a third of the bytes of sweeps that
    // pick the row out of the full matrix. Forward only: on a grid, alternating directions
    // took about twice the sweeps to the same change.
    if rows.is_none() {
        *rows = PolicyRows::new(w, pol);
    }
    if let Some(pr) = rows {
        let mut snap = Vec::new();
        let mut sweeps = 0u64;
        loop {
            let res = policy_sweep(pr, &w.blocks.bounds, &mut v, &mut snap);
            sweeps += 1;
            if res <= eta || sweeps >= cfg.max_iterations {
                break;
            }
        }
        stats.evaluation_sweeps += sweeps;
        return Ok((v, false));
    }
    let rows_of = |s: usize| pol[s] as usize..pol[s] as usize + 1;
    let init = |c: f64| c;
    let stat = |a: f64, b: f64| change(a, b);
    let mut snap = Vec::new();
    let mut sweeps = 0u64;
    loop {
        let res =
            kernel::gauss_seidel(&w.csr, &w.blocks, &rows_of, &init, &stat, &mut v, &mut snap);
        sweeps += 1;
        if res <= eta || sweeps >= cfg.max_iterations {
            break;
        }
    }
    stats.evaluation_sweeps += sweeps;
    Ok((v, false))
}

/// Policy iteration from the proper policy `pol` and, for iterative evaluations, the start
/// values `start` (e.g. a rough value-iteration result that `pol` is greedy for).
///
/// Iterative evaluations follow an optimistic schedule: each is only as tight as a thousandth
/// of the largest gain the previous improvement step found (the values need only be good
/// enough to pick the next policy), down to the final tolerance once the policy is stable;
/// a stable policy whose values cannot yet be certified to ε is evaluated tighter, down to
/// rounding, before PI gives up on ε.
pub(crate) fn policy_iteration(
    w: &Work,
    cfg: &SolverConfig,
    mut pol: Vec<u32>,
    start: Option<Vec<f64>>,
    stats: &mut Stats,
) -> Result<Outcome, SolveError> {
    let c_min = min_cost(w);
    let c_min = if c_min.is_finite() { c_min } else { 0.0 };
    let scale_of = |v: &[f64]| v.iter().copied().fold(1.0f64, f64::max);
    // Iterative evaluations must end as tight as the improvement threshold below, or the final
    // bound cannot reach ε; never below rounding of the values, so they end.
    let final_eta = |scale: f64| (cfg.precision * c_min / (16.0 * scale)).max(1e-14 * scale);
    let mut eta = match &start {
        Some(v) => final_eta(scale_of(v)).max(1e-4 * scale_of(v)),
        None => cfg.precision * 1e-3,
    };
    let mut v: Option<Vec<f64>> = start;
    let mut rows = None;
    let mut last_bound = f64::INFINITY;
    let mut it = 0u64;
    loop {
        let (vals, exact) = evaluate(w, cfg, &pol, v.as_deref(), eta, stats, &mut rows)?;
        it += 1;
        // Switch only on a clear improvement, so evaluation noise cannot make PI cycle: LU
        // solutions carry rounding of about cond·u, visible as the evaluation's own residual
        // max |C + P_π·v − v|, and near-tied rows (symmetric moves on a grid) would otherwise
        // flip back and forth on that noise.
        let noise = if exact {
            (0..w.n())
                .into_par_iter()
                .with_min_len(CHUNK)
                .map(|s| change(vals[s], q_row(w, pol[s] as usize, &vals)))
                .reduce(|| 0.0, f64::max)
        } else {
            // Gauss–Seidel stopped at a change of at most η per sweep.
            eta / 32.0
        };
        // Gains below τ = ε·c_min / (16·max V) are invisible at precision ε: stopping when every
        // gain is ≤ τ leaves V_π − B·V_π in [0, τ], which `certify` turns into a bound of
        // about a few τ·max V / c_min ≤ ε. Without this PI crawls for dozens of rounds on grids,
        // fixing a handful of states by 1e-13 each round.
        let max_v = max_value(&vals);
        let visible = cfg.precision * c_min / (16.0 * max_v.max(1.0));
        let floor = (64.0 * noise).max(visible);
        // A relative guard against rounding noise; for LU solutions generous. For iterative
        // ones η already covers the noise, and a guard of 1e-12·V would exceed τ once
        // V ≳ 10³ (the 10⁶ grid: 2.2e-9 against τ = 2.8e-11), so a stable policy could
        // never be certified to ε.
        let rel = if exact { 1e-12 } else { 1e-14 };
        let tol = |x: f64| (rel * x.abs().max(1.0)).max(floor);
        let per: Vec<(u32, f64)> = (0..w.n())
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|s| {
                let cur = pol[s] as usize;
                let q_cur = q_row(w, cur, &vals);
                let mut best = (q_cur, cur as u32);
                for r in w.csr.rows(s) {
                    let q = q_row(w, r, &vals);
                    if q < best.0 {
                        best = (q, r as u32);
                    }
                }
                let r = if best.0 < q_cur - tol(vals[s]) {
                    best.1
                } else {
                    cur as u32
                };
                (r, q_cur - best.0)
            })
            .collect();
        let gain = per.iter().fold(0.0f64, |m, e| m.max(e.1));
        let next: Vec<u32> = per.into_iter().map(|e| e.0).collect();
        let stable = next == pol;
        let scale = scale_of(&vals);
        let tight = final_eta(scale);
        let mut bound = None;
        if !exact && it < cfg.max_iterations {
            // (A margin of 2, as the tolerance moves with max V.)
            if stable && eta > 2.0 * tight {
                // Confirm the policy with a tight evaluation.
                eta = tight;
                v = Some(vals);
                continue;
            }
            if stable {
                let b = certify(w, &vals);
                // Tighter only while that still helps: near rounding, the bound stalls.
                if b > cfg.precision && eta > 1e-15 * scale && b < 0.5 * last_bound {
                    eta = (eta / 16.0).max(1e-15 * scale);
                    last_bound = b;
                    v = Some(vals);
                    continue;
                }
                bound = Some(b);
            } else {
                eta = (1e-3 * gain).min(eta).max(tight);
            }
        }
        v = Some(vals);
        if stable || it >= cfg.max_iterations {
            let values = v.unwrap_or_default();
            let bound = bound.unwrap_or_else(|| certify(w, &values));
            return Ok(Outcome {
                values,
                policy: Some(pol),
                iterations: it,
                bound,
                converged: stable,
                residual: if stable { 0.0 } else { f64::INFINITY },
            });
        }
        if let Some(pr) = &mut rows {
            for (s, (&a, &b)) in pol.iter().zip(&next).enumerate() {
                if a != b && !pr.set(w, s, b as usize) {
                    rows = None;
                    break;
                }
            }
        }
        pol = next;
    }
}

/// A cold upper bound: the sound bound of the attractor policy.
pub(crate) fn cold_upper(w: &Work, cfg: &SolverConfig, stats: &mut Stats) -> Option<Vec<f64>> {
    let cap = cfg.max_iterations.min(1_000_000);
    let (u, sweeps) = policy_upper(w, w.attractor(), cap)?;
    stats.bound_sweeps += sweeps;
    Some(u)
}

/// Clamps a warm vector to finite non-negative entries, `None` if any entry is unusable.
pub(crate) fn usable(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite() && *x >= 0.0)
}

/// Element-wise minimum (both are upper bounds, so is their minimum).
pub(crate) fn min_into(a: &mut [f64], b: &[f64]) {
    for (x, &y) in a.iter_mut().zip(b) {
        *x = x.min(y);
    }
}

/// Value of the greedy rows for `pol` (for tests and repair scoring).
pub(crate) fn q_of(w: &Work, r: usize, v: &[f64]) -> f64 {
    q_row(w, r, v)
}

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

/// The evaluation order of a policy: its states grouped by strongly connected component of
/// the policy graph (self-loops aside), components in reverse topological order (every
/// successor's component comes first). `order[comp[k]..comp[k+1]]` is component k.
struct PolicyOrder {
    order: Vec<u32>,
    comp: Vec<usize>,
}

fn policy_order(w: &Work, pol: &[u32]) -> PolicyOrder {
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
    let id = crate::qual::tarjan(n, &start, &adj);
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
fn row_off_diagonal(w: &Work, r: usize, s: usize, v: &[f64]) -> (f64, f64) {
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
    w: &Work,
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

/// κ of [`certify`]: only zero-cost rows need slack from goal mass.
fn certify_kappa(c_min: f64, max_v: f64) -> f64 {
    if c_min > 0.0 {
        0.0
    } else if max_v > 0.0 {
        max_v
    } else {
        1.0
    }
}

/// Whether U = v + δ·(v + κ) satisfies B·U ≤ U and L = v − δ·(v + κ) satisfies B·L ≥ L,
/// provably (allowing for rounding in the backups). U and L are formed on the fly, each entry
/// by the same expression wherever it is read, so this checks fixed vectors.
fn check_around(w: &Work, v: &[f64], delta: f64, kappa: f64) -> bool {
    let up = |x: f64| x + delta * (x + kappa);
    let lo = |x: f64| x - delta * (x + kappa);
    (0..w.n()).into_par_iter().with_min_len(CHUNK).all(|s| {
        let (us, ls) = (up(v[s]), lo(v[s]));
        let mut sup = false;
        for r in w.csr.rows(s) {
            let nz = w.csr.nz(r);
            let c = w.csr.cost[r];
            let (mut qu, mut qa, mut ql, mut la) = (c, c, c, c);
            for (&j, &p) in w.csr.col[nz.clone()].iter().zip(&w.csr.prob[nz.clone()]) {
                let x = v[j as usize];
                let (u, l) = (up(x), lo(x));
                qu += p * u;
                qa += p * u.abs();
                ql += p * l;
                la += p * l.abs();
            }
            let k = (nz.len() + 2) as f64;
            let g = 2.0 * k * U / (1.0 - k * U);
            if ql - g * la < ls {
                return false;
            }
            sup |= qu + g * qa <= us;
        }
        sup
    })
}

/// The certified bound for `v` once δ₀ is known (see [`certify`]): tries δ = 2δ₀, ×8 up to
/// four times. Returns the bound and the verified δ, or `None`.
fn certify_with(w: &Work, v: &[f64], delta0: f64, kappa: f64) -> Option<(f64, f64)> {
    let mut delta = (2.0 * delta0).max(1e-13);
    for _ in 0..4 {
        if delta.is_nan() || delta >= 0.5 {
            return None;
        }
        if check_around(w, v, delta, kappa) {
            let b = v
                .par_iter()
                .with_min_len(CHUNK)
                .map(|&x| {
                    let (u, l) = (x + delta * (x + kappa), x - delta * (x + kappa));
                    (u - x).max(x - l)
                })
                .reduce(|| 0.0, f64::max);
            return Some((b * (1.0 + 1e-12), delta));
        }
        delta *= 8.0;
    }
    None
}

/// Size of the largest cyclic component of a policy graph from which [`warm_policy`] sweeps
/// over [`PolicyRows`].
const COMPACT_COMPONENT: usize = 256;

/// Policy iterations before [`warm_policy`] gives up on reaching ε.
const WARM_POLICY_ROUNDS: u64 = 16;

/// The Gauss–Seidel sweeps [`warm_policy`] may spend in cyclic components, in all.
const WARM_POLICY_SWEEPS: u64 = 1000;

/// A warm start for interval iteration from a proper policy `pol` (the previous solution's)
/// and values `v`: policy iteration whose evaluations follow the policy graph in reverse
/// topological order, so a policy whose graph is acyclic apart from self-loops (the usual CAS
/// plan) is evaluated exactly in one pass over its rows; then the result is certified a
/// posteriori as in [`certify`] (U = v + δ(v + κ) with B·U ≤ U, L = v − δ(v + κ) with
/// B·L ≥ L, checked allowing for rounding). The bound is a proof whatever the evaluation's
/// accuracy; if it is above ε the proven L and U are handed back for interval iteration.
pub(crate) fn warm_policy(
    w: &Work,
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

/// The rows of a policy copied out of the full matrix, `k` slots per state, with the
/// self-loop divided out: x(s) = cost[s] + Σ prob·x(col) over slots `s·k..(s + 1)·k`, whose
/// fixed point is V_π. Unused slots hold probability 0 and point at `s` itself (adding
/// 0·x(s) is exact for finite x). A sweep reads one compact row per state instead of picking
/// it out among all of the state's rows (on a grid a third of the bytes), and when the
/// policy changes only the changed states are rewritten.
struct PolicyRows {
    k: usize,
    col: Vec<u32>,
    prob: Vec<f64>,
    cost: Vec<f64>,
}

/// Slots per state beyond which [`PolicyRows`] are not worth building (a state with many
/// successors would pad every other one).
const POLICY_ROW_SLOTS: usize = 8;

impl PolicyRows {
    /// The rows of `pol`, or `None` if some row stays put with probability 1 (an improper
    /// policy) or has more than [`POLICY_ROW_SLOTS`] successors.
    fn new(w: &Work, pol: &[u32]) -> Option<PolicyRows> {
        let k = pol
            .par_iter()
            .with_min_len(CHUNK)
            .enumerate()
            .map(|(s, &r)| {
                w.csr.col[w.csr.nz(r as usize)]
                    .iter()
                    .filter(|&&t| t as usize != s)
                    .count()
            })
            .reduce(|| 0, usize::max)
            .max(1);
        if k > POLICY_ROW_SLOTS {
            return None;
        }
        let n = w.n();
        let mut pr = PolicyRows {
            k,
            col: vec![0; n * k],
            prob: vec![0.0; n * k],
            cost: vec![0.0; n],
        };
        let ok = (pr.col.par_chunks_mut(CHUNK * k))
            .zip(pr.prob.par_chunks_mut(CHUNK * k))
            .zip(pr.cost.par_chunks_mut(CHUNK))
            .enumerate()
            .all(|(ci, ((col, prob), cost))| {
                (0..cost.len()).all(|i| {
                    let s = ci * CHUNK + i;
                    let slots = i * k..(i + 1) * k;
                    fill_row(
                        w,
                        s,
                        pol[s] as usize,
                        &mut col[slots.clone()],
                        &mut prob[slots],
                    )
                    .map(|c| cost[i] = c)
                    .is_some()
                })
            });
        ok.then_some(pr)
    }

    /// x(s) for `v`: one Gauss–Seidel update of state `s`.
    #[inline]
    fn update(&self, s: usize, v: &[f64]) -> f64 {
        let slots = s * self.k..(s + 1) * self.k;
        let mut x = self.cost[s];
        for (&t, &p) in self.col[slots.clone()].iter().zip(&self.prob[slots]) {
            x += p * v[t as usize];
        }
        x
    }

    /// Rewrites the row of `s` for work row `r`; `false` if it does not fit or stays put.
    fn set(&mut self, w: &Work, s: usize, r: usize) -> bool {
        let slots = s * self.k..(s + 1) * self.k;
        match fill_row(w, s, r, &mut self.col[slots.clone()], &mut self.prob[slots]) {
            Some(c) => {
                self.cost[s] = c;
                true
            }
            None => false,
        }
    }
}

/// Writes row `r` of state `s` into `col`/`prob` (padded), returns its scaled cost, or
/// `None` if it does not fit or stays at `s` with probability 1.
fn fill_row(w: &Work, s: usize, r: usize, col: &mut [u32], prob: &mut [f64]) -> Option<f64> {
    let nz = w.csr.nz(r);
    let mut stay = 0.0;
    let mut len = 0;
    for (&t, &p) in w.csr.col[nz.clone()].iter().zip(&w.csr.prob[nz.clone()]) {
        if t as usize == s {
            stay += p;
        } else {
            len += 1;
        }
    }
    if stay >= 1.0 || len > col.len() {
        return None;
    }
    let scale = 1.0 / (1.0 - stay);
    let mut j = 0;
    for (&t, &p) in w.csr.col[nz.clone()].iter().zip(&w.csr.prob[nz]) {
        if t as usize != s {
            col[j] = t;
            prob[j] = p * scale;
            j += 1;
        }
    }
    for k in j..col.len() {
        col[k] = s as u32;
        prob[k] = 0.0;
    }
    Some(w.csr.cost[r] * scale)
}

/// One forward Gauss–Seidel sweep of `pr` over `v` in place, block by block as
/// [`kernel::gauss_seidel`] (other blocks are read from a snapshot taken at the start, so
/// the result does not depend on the thread count). Returns the largest change.
fn policy_sweep(pr: &PolicyRows, bounds: &[usize], v: &mut [f64], snap: &mut Vec<f64>) -> f64 {
    let k = pr.k;
    let run = |lo: usize, blk: &mut [f64], other: &dyn Fn(usize) -> f64| {
        let len = blk.len();
        let mut acc = 0.0f64;
        for i in 0..len {
            let s = lo + i;
            let mut x = pr.cost[s];
            for (&t, &p) in pr.col[s * k..(s + 1) * k]
                .iter()
                .zip(&pr.prob[s * k..(s + 1) * k])
            {
                let j = (t as usize).wrapping_sub(lo);
                x += p * if j < len { blk[j] } else { other(t as usize) };
            }
            acc = acc.max(change(blk[i], x));
            blk[i] = x;
        }
        acc
    };
    if bounds.len() <= 2 {
        return run(0, v, &|_| unreachable!("one block covers every state"));
    }
    snap.clear();
    snap.extend_from_slice(v);
    let snap: &[f64] = snap;
    let mut parts = Vec::with_capacity(bounds.len() - 1);
    let mut rest = v;
    for b in bounds.windows(2) {
        let (head, tail) = rest.split_at_mut(b[1] - b[0]);
        parts.push((b[0], head));
        rest = tail;
    }
    parts
        .into_par_iter()
        .map(|(lo, blk)| run(lo, blk, &|j| snap[j]))
        .reduce(|| 0.0, f64::max)
}
