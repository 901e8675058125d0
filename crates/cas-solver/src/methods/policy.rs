//! Policy iteration with exact (sparse LU) or iterative policy evaluation.

use rayon::prelude::*;

use crate::kernel::{self, CHUNK, change};
#[cfg(feature = "lu")]
use crate::lu;
use crate::methods::certify::certify;
use crate::methods::policy_rows::{PolicyRows, policy_sweep};
#[cfg(feature = "lu")]
use crate::methods::proper::improper_states;
use crate::methods::shared::{Outcome, max_value, min_cost, overflow, q_row};
use crate::reduction::quotient::Quotient;
use crate::solution::Stats;
use crate::{SolveError, SolverConfig};

#[cfg(feature = "lu")]
/// The envelope Σ_s max_t |s − t| of the policy matrix (diagonal included): an upper bound on
/// the fill of its LU factors without reordering, cheap to compute.
fn profile(w: &Quotient, pol: &[u32]) -> usize {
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

/// Evaluates `pol`: exactly by sparse LU when it fits (feature `lu`), else by Gauss–Seidel from `start`
/// (which, for a policy greedy for `start`, decreases monotonically) to residual `eta`, over
/// `rows` (the rows of `pol`, built here if `None`).
fn evaluate(
    w: &Quotient,
    cfg: &SolverConfig,
    pol: &[u32],
    start: Option<&[f64]>,
    eta: f64,
    stats: &mut Stats,
    rows: &mut Option<PolicyRows>,
) -> Result<(Vec<f64>, bool), SolveError> {
    let n = w.n();
    #[cfg(feature = "lu")]
    if n <= cfg.lu_max_states && profile(w, pol) <= cfg.lu_max_profile {
        stats.lu_evaluations += 1;
        let v = lu::solve(&w.csr, pol)?;
        // For a proper policy I − P_π is a non-singular M-matrix: +∞ is V_π beyond f64.
        if let Some(c) = v.iter().position(|&x| x == f64::INFINITY)
            && !improper_states(w, pol).contains(&true)
        {
            return Err(overflow(w, |k| k == c));
        }
        return lu::checked(v).map(|v| (v, true));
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
            if !res.is_finite() {
                return Err(overflow(w, |c| !v[c].is_finite()));
            }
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
        if !res.is_finite() {
            return Err(overflow(w, |c| !v[c].is_finite()));
        }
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
    w: &Quotient,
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
