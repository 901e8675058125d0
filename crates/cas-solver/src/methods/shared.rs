//! What every method shares: the outcome type, one row's Q-value, the greedy policy, and
//! exact (hence thread-independent) reductions.

use cas_ssp::StateId;
use rayon::prelude::*;

use crate::kernel::{self, CHUNK, NONE};
use crate::reduction::quotient::Quotient;
use crate::solution::SolveError;

/// Unit roundoff of f64.
pub(crate) const U: f64 = f64::EPSILON / 2.0;

/// The result of a method on the quotient model.
pub(crate) struct Outcome {
    pub values: Vec<f64>,
    /// A proper policy (quotient rows), if the method produced one.
    pub policy: Option<Vec<u32>>,
    pub iterations: u64,
    /// Proven bound, or +∞.
    pub bound: f64,
    pub converged: bool,
    /// Last residual or half-gap.
    pub residual: f64,
}

pub(crate) fn q_row(w: &Quotient, r: usize, v: &[f64]) -> f64 {
    let nz = w.csr.nz(r);
    kernel::row_value(
        w.csr.cost[r],
        &w.csr.col[nz.clone()],
        &w.csr.prob[nz],
        |j| v[j],
    )
}

/// The greedy policy for `v`: per class the first row of minimal Q.
pub(crate) fn greedy(w: &Quotient, v: &[f64]) -> Vec<u32> {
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

/// The largest entry of `v`, at least 0 (an exact reduction, so thread-independent).
pub(crate) fn max_value(v: &[f64]) -> f64 {
    v.par_iter()
        .with_min_len(CHUNK)
        .copied()
        .reduce(|| 0.0, f64::max)
}

/// The cheapest row cost, +∞ for a model without rows (exact, so thread-independent).
pub(crate) fn min_cost(w: &Quotient) -> f64 {
    w.csr
        .cost
        .par_iter()
        .with_min_len(CHUNK)
        .copied()
        .reduce(|| f64::INFINITY, f64::min)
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

/// [`SolveError::Overflow`] at the first class (in quotient order) for which `bad` holds,
/// named by its first member. Called once a reduction was found not finite.
pub(crate) fn overflow(w: &Quotient, bad: impl Fn(usize) -> bool) -> SolveError {
    let c = (0..w.n()).find(|&c| bad(c)).unwrap_or(0);
    let state = w.members.get(w.member_start[c]).map_or(0, |&s| s as usize);
    SolveError::Overflow {
        state: StateId::new(state),
    }
}
