//! Interval iteration (sound value iteration): lower and upper bounds swept together.

use rayon::prelude::*;

use crate::SolverConfig;
use crate::kernel::{self, CHUNK, Csr};
use crate::methods::certify::q_with_error;
use crate::methods::shared::{Outcome, overflow};
use crate::reduction::quotient::Quotient;
use crate::solution::SolveError;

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
    let mut snap = Vec::new();
    let init = |c: f64| [c, c];
    let stat = |_: [f64; 2], nw: [f64; 2]| spread(nw);
    let mut active: Option<Csr> = None;
    let mut next_elimination = ELIMINATION_PERIOD;
    let mut it = 0u64;
    while gap > 2.0 * cfg.precision && it < cfg.max_iterations {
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
        if it == next_elimination && gap > 2.0 * cfg.precision {
            next_elimination += ELIMINATION_PERIOD;
            if let Some(reduced) = eliminate(csr, &bounds) {
                active = Some(reduced);
            }
        }
    }
    let values = bounds.iter().map(|e| 0.5 * e[0] + 0.5 * e[1]).collect();
    let half = (gap.max(0.0) * 0.5) * (1.0 + 1e-12);
    Ok(Outcome {
        values,
        policy: None,
        iterations: it,
        bound: half,
        converged: gap <= 2.0 * cfg.precision,
        residual: half,
    })
}

/// upper − lower of one state's bounds, +∞ if either is NaN or both are +∞ (the exact `max`
/// reductions ignore NaN, so an overflow must not be reported as a gap of NaN).
#[inline(always)]
fn spread(e: [f64; 2]) -> f64 {
    let d = e[1] - e[0];
    if d.is_nan() { f64::INFINITY } else { d }
}

/// The rows of `csr` not proven suboptimal by `bounds` ([lower, upper] per state, see
/// [`interval`]), or `None` if fewer than a tenth would go (not worth a copy). The row of
/// least Q_L always stays.
fn eliminate(csr: &Csr, bounds: &[[f64; 2]]) -> Option<Csr> {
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
