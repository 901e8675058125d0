//! Starting bounds for interval iteration: an upper bound from a proper policy (sound value
//! iteration), the shortest-path lower bound, and warm values proven to be bounds.

use rayon::prelude::*;

use crate::SolverConfig;
use crate::kernel::{self, CHUNK};
use crate::methods::certify::{is_sub_solution, is_super_solution};
use crate::methods::shared::{overflow, q_row};
use crate::reduction::quotient::Quotient;
use crate::solution::{SolveError, Stats};

/// An upper bound on V* from the proper policy `pol`, in the style of sound value iteration
/// (Quatmann & Katoen 2018) but with Gauss–Seidel sweeps: iterate x (cost so far, from 0) and
/// y (probability of not having reached the goal, from 1) together. Each iterate is the
/// expectation up to one common stopping time, so V_π(s) ≤ x(s) + y(s)·M with
/// M = max_s x(s) / (1 − y(s)) once every y < 1; and V* ≤ V_π. Sweeps stop when every y ≤ ½
/// or M stops improving by 2% a sweep. Returns the bound and the sweeps spent, `None` after
/// `cap` sweeps, or [`SolveError::Overflow`] once an x is not finite (V_π beyond the range
/// of f64).
pub(crate) fn policy_upper(
    w: &Quotient,
    pol: &[u32],
    cap: u64,
) -> Result<Option<(Vec<f64>, u64)>, SolveError> {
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
            if !m.is_finite() {
                // x ≤ V_π: once an x is not finite, M never will be. (M alone may overflow
                // while some 1 − y is tiny; it shrinks as the sweeps go on.)
                if xy.iter().any(|e| !e[0].is_finite()) {
                    return Err(overflow(w, |c| !xy[c][0].is_finite()));
                }
            } else if max_y <= 0.5 || m >= 0.98 * prev_m || sweeps >= cap {
                let u = xy.iter().map(|e| e[0] + e[1] * m).collect();
                return Ok(Some((u, sweeps)));
            }
            prev_m = m;
        }
        if sweeps >= cap {
            return Ok(None);
        }
    }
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
pub(crate) fn shortest_path_lower(w: &Quotient, cap: u64) -> (Vec<f64>, u64) {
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
pub(crate) fn warm_lower(w: &Quotient, v: &[f64]) -> Option<Vec<f64>> {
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
pub(crate) fn warm_upper(w: &Quotient, v: &[f64]) -> Option<Vec<f64>> {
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

/// A cold upper bound: the sound bound of the attractor policy.
pub(crate) fn cold_upper(
    w: &Quotient,
    cfg: &SolverConfig,
    stats: &mut Stats,
) -> Result<Option<Vec<f64>>, SolveError> {
    let cap = cfg.max_iterations.min(1_000_000);
    let Some((u, sweeps)) = policy_upper(w, w.attractor(), cap)? else {
        return Ok(None);
    };
    stats.bound_sweeps += sweeps;
    Ok(Some(u))
}
