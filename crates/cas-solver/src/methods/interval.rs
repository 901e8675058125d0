//! Interval iteration (sound value iteration): lower and upper bounds swept together.

use rayon::prelude::*;

use crate::SolverConfig;
use crate::kernel::{self, CHUNK, Csr};
use crate::methods::certify::q_with_error;
use crate::methods::shared::{Outcome, U, overflow};
use crate::reduction::quotient::Quotient;
use crate::solution::SolveError;

/// Sweeps between two action-elimination passes of interval iteration (a pass costs about
/// one sweep).
const ELIMINATION_PERIOD: u64 = 16;

/// Interval iteration from `lower ≤ V* ≤ upper`: both swept together by block Gauss–Seidel
/// (the matrix is read once per sweep for both) until half the gap plus the rounding
/// allowance of the sweeps ([`Rounding`]) is at most ε; the values are the midpoints and the
/// bound that sum.
///
/// Rows proven suboptimal are dropped along the way (every [`ELIMINATION_PERIOD`] sweeps): if
/// Q_L(s, a) > U(s) then Q*(s, a) ≥ Q_L(s, a) > U(s) ≥ V*(s), so a is optimal nowhere, every
/// optimal row survives, V* stays the fixed point of the reduced operator, and both sequences
/// stay bounds (the test allows for the rounding of Q_L and, by a margin of twice the
/// allowance, for that of the bounds). On grids this leaves one or two of the four moves
/// after a few dozen sweeps.
///
/// A bound that is not finite, at the start or after a sweep (the largest gap, which every
/// sweep computes, is then not finite), is [`SolveError::Overflow`].
pub(crate) fn interval(
    w: &Quotient,
    cfg: &SolverConfig,
    lower: &[f64],
    upper: &[f64],
) -> Result<Outcome, SolveError> {
    let mut bounds: Vec<[f64; 2]> = lower
        .iter()
        .zip(upper)
        .map(|(&l, &u)| [l, u.max(l)])
        .collect();
    let mut gap = bounds
        .par_iter()
        .with_min_len(CHUNK)
        .map(|&e| spread(e))
        .reduce(|| 0.0, f64::max);
    let not_finite = |bounds: &[[f64; 2]]| {
        overflow(w, |c| {
            !(bounds[c][0].is_finite() && bounds[c][1].is_finite())
        })
    };
    if !gap.is_finite() {
        return Err(not_finite(&bounds));
    }
    let max_upper = |bounds: &[[f64; 2]]| {
        bounds
            .par_iter()
            .with_min_len(CHUNK)
            .map(|e| e[1])
            .reduce(|| 0.0, f64::max)
    };
    let max_lower = |bounds: &[[f64; 2]]| {
        bounds
            .par_iter()
            .with_min_len(CHUNK)
            .map(|e| e[0])
            .reduce(|| 0.0, f64::max)
    };
    let rounding = Rounding::new(w, max_upper(&bounds));
    let eps = cfg.precision;
    let mut snap = Vec::new();
    let init = |c: f64| [c, c];
    let stat = |_: [f64; 2], nw: [f64; 2]| spread(nw);
    let mut active: Option<Csr> = None;
    let mut next_elimination = ELIMINATION_PERIOD;
    let mut it = 0u64;
    // The allowance for the current bounds, computed once the gap alone would do.
    let mut allowance = f64::INFINITY;
    loop {
        if gap <= 2.0 * eps {
            allowance = rounding.allowance(max_upper(&bounds));
            // Done, or the allowance alone exceeds ε (then ε cannot be proven: stop, with the
            // gap at 2ε).
            if 0.5 * gap + allowance <= eps || allowance >= eps {
                break;
            }
        }
        // The allowance only grows with the bounds and every upper bound stays above the
        // lower ones, so once the lower bounds alone give an allowance of ε, ε is out of
        // reach (a precision below what rounding lets the sweeps prove): stop.
        if it.is_multiple_of(ELIMINATION_PERIOD) && rounding.allowance(max_lower(&bounds)) >= eps {
            break;
        }
        if it >= cfg.max_iterations {
            break;
        }
        let csr = active.as_ref().unwrap_or(&w.csr);
        let rows_of = |s: usize| csr.rows(s);
        gap = kernel::gauss_seidel(
            csr,
            &w.blocks,
            &rows_of,
            &init,
            &stat,
            &mut bounds,
            &mut snap,
        );
        it += 1;
        if !gap.is_finite() {
            return Err(not_finite(&bounds));
        }
        if it == next_elimination && gap > 2.0 * eps {
            next_elimination += ELIMINATION_PERIOD;
            let margin = 2.0 * rounding.allowance(max_upper(&bounds));
            if let Some(reduced) = eliminate(csr, &bounds, margin) {
                active = Some(reduced);
            }
        }
    }
    if !allowance.is_finite() {
        allowance = rounding.allowance(max_upper(&bounds));
    }
    let values = bounds.iter().map(|e| 0.5 * e[0] + 0.5 * e[1]).collect();
    let proven = 0.5 * gap.max(0.0) + allowance;
    // (1 + 1e-12): the rounding of the midpoints and of this sum.
    let bound = proven * (1.0 + 1e-12);
    Ok(Outcome {
        values,
        policy: None,
        iterations: it,
        bound,
        converged: proven <= eps,
        residual: bound,
    })
}

/// How far rounding in interval iteration's sweeps can move the bounds: if U ≥ V* and L ≤ V*
/// at the start, the computed bounds satisfy Û ≥ V* − r and L̂ ≤ V* + r after any number of
/// sweeps, with r the [`Rounding::allowance`].
///
/// Why. Every backup sums non-negative terms (costs, probabilities, bounds ≥ 0), so its
/// computed value is within a factor 1 ± γ of the exact one, γ = k·u/(1 − k·u) for rows of
/// at most k − 2 entries (u = 2⁻⁵³; the cost, k − 2 products and sums, and slack). With the
/// weight w = V* + κ and the slack m = min over rows of C(s, a) + κ·P(s, a, goal) > 0,
/// B(V* − t·w) ≥ V* − t·w + t·m (every Q*(s, a) ≥ V*(s)) and, on an optimal row,
/// B(V* + t·w) ≤ V* + t·w − t·m. A backup loses at most γ·V*(s) + O(γ·t·w) to rounding,
/// which t·m covers once t ≥ 2γ·(V_max + κ)/m; so Û ≥ V* − t·w and L̂ ≤ V* + t·w hold from the
/// start (where they hold with t = 0) through every Gauss–Seidel update, whatever the order,
/// and also over the rows action elimination keeps (it keeps every optimal row, its test
/// having the margin 2r). Hence r = t·(V_max + κ) ≤ t·(M + κ)/(1 − t) with M the largest
/// upper bound. κ = 0 when every cost is positive; otherwise κ = max U at the start, which
/// rows with cost 0 need, taking their slack from their goal probability.
///
/// This is the rounding of all the sweeps, not only of the last one: a single sweep's error
/// γ·V can be amplified by up to V/m through the iterations (the fixed point of the rounded
/// operator differs from V* by about that), which is what the allowance covers. It assumes the
/// starting bounds are bounds (the proven ones handed in are computed with error terms or with
/// slack far above rounding; the stored probabilities are taken as exact). Where some row has
/// neither a cost nor a goal probability (m = 0; not so in any bundled domain) no such t
/// exists: the allowance is then that of one sweep, γ·(M + κ), and the bound is not a proof
/// against rounding there.
struct Rounding {
    gamma: f64,
    kappa: f64,
    slack: f64,
}

impl Rounding {
    /// For the quotient `w` and the largest starting upper bound `max_upper`.
    fn new(w: &Quotient, max_upper: f64) -> Rounding {
        let csr = &w.csr;
        let (longest, c_min) = (0..csr.n_rows())
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|r| (csr.nz(r).len(), csr.cost[r]))
            .reduce(|| (0, f64::INFINITY), |a, b| (a.0.max(b.0), a.1.min(b.1)));
        let k = (longest + 2) as f64;
        let gamma = k * U / (1.0 - k * U);
        let kappa = if c_min > 0.0 { 0.0 } else { max_upper.max(1.0) };
        let slack = (0..csr.n_rows())
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|r| csr.cost[r] + kappa * w.goal_mass[r])
            .reduce(|| f64::INFINITY, f64::min);
        Rounding {
            gamma,
            kappa,
            slack,
        }
    }

    /// r for bounds whose largest upper bound is `max_upper` (+∞ if t would exceed 1/8, where
    /// the argument above needs more care than it is worth: values 10¹⁴ times the cheapest
    /// cost).
    fn allowance(&self, max_upper: f64) -> f64 {
        let scale = max_upper.max(0.0) + self.kappa;
        if self.slack <= 0.0 {
            return self.gamma * scale;
        }
        let t = 2.0 * self.gamma * scale / self.slack;
        if t <= 0.125 {
            t * scale / (1.0 - t)
        } else {
            f64::INFINITY
        }
    }
}

/// upper − lower of one state's bounds, +∞ if either is NaN or both are +∞ (the exact `max`
/// reductions ignore NaN, so an overflow must not be reported as a gap of NaN).
#[inline(always)]
fn spread(e: [f64; 2]) -> f64 {
    let d = e[1] - e[0];
    if d.is_nan() { f64::INFINITY } else { d }
}

/// The rows of `csr` not proven suboptimal by `bounds` ([lower, upper] per state, see
/// [`interval`]) with rounding `margin`, or `None` if fewer than a tenth would go (not worth a
/// copy). The row of least Q_L always stays.
fn eliminate(csr: &Csr, bounds: &[[f64; 2]], margin: f64) -> Option<Csr> {
    let lower: Vec<f64> = bounds.iter().map(|e| e[0]).collect();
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
            let u = bounds[s][1];
            q.into_iter()
                .enumerate()
                .map(move |(k, (x, e))| k == best || x - e - margin <= u)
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
