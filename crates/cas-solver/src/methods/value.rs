//! Value iteration: Jacobi (parallel over states) or block Gauss–Seidel.

use crate::SolverConfig;
use crate::kernel::{self, change};
use crate::methods::certify::certify;
use crate::methods::shared::{Outcome, overflow};
use crate::reduction::quotient::Quotient;
use crate::solution::SolveError;

/// Value iteration (Jacobi or block Gauss–Seidel) from `start` until the residual is ≤ ε,
/// then a bound is proven a posteriori if possible. A residual that is not finite (values
/// beyond the range of f64) is [`SolveError::Overflow`].
pub(crate) fn value_iteration(
    w: &Quotient,
    cfg: &SolverConfig,
    start: Vec<f64>,
    jacobi: bool,
) -> Result<Outcome, SolveError> {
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
        if !res.is_finite() {
            return Err(overflow(w, |c| !v[c].is_finite()));
        }
    }
    let bound = certify(w, &v);
    Ok(Outcome {
        values: v,
        policy: None,
        iterations: it,
        bound,
        converged: res <= cfg.precision,
        residual: res,
    })
}

/// Gauss–Seidel from `v` until the residual is at most `relative`·max(1, max v), or `cap`
/// sweeps: a rough value to take a greedy policy from. Returns it and the sweeps spent, or
/// [`SolveError::Overflow`].
pub(crate) fn rough_values(
    w: &Quotient,
    mut v: Vec<f64>,
    relative: f64,
    cap: u64,
) -> Result<(Vec<f64>, u64), SolveError> {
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
        if !res.is_finite() {
            return Err(overflow(w, |c| !v[c].is_finite()));
        }
        if res <= relative * scale {
            break;
        }
    }
    Ok((v, sweeps))
}
