//! A-posteriori proofs of a bound: super-/sub-solution checks that allow for the rounding of
//! every backup they compute.

use rayon::prelude::*;

use crate::kernel::{CHUNK, Csr, change};
use crate::methods::shared::{U, max_value, min_cost, q_row};
use crate::reduction::quotient::Quotient;

/// Rounding allowance for a row value computed in floating point: the dot product error
/// bound γ_k·(c + Σ p·|v|), with a safety factor of 2.
pub(crate) fn q_with_error(csr: &Csr, r: usize, v: &[f64]) -> (f64, f64) {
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

fn row_with_error(w: &Quotient, r: usize, v: &[f64]) -> (f64, f64) {
    q_with_error(&w.csr, r, v)
}

/// Whether B·u ≤ u provably (allowing for rounding in computing B·u).
pub(crate) fn is_super_solution(w: &Quotient, u: &[f64]) -> bool {
    (0..w.n()).into_par_iter().with_min_len(CHUNK).all(|s| {
        w.csr.rows(s).any(|r| {
            let (q, e) = row_with_error(w, r, u);
            q + e <= u[s]
        })
    })
}

/// Whether B·l ≥ l provably.
pub(crate) fn is_sub_solution(w: &Quotient, l: &[f64]) -> bool {
    (0..w.n()).into_par_iter().with_min_len(CHUNK).all(|s| {
        w.csr.rows(s).all(|r| {
            let (q, e) = row_with_error(w, r, l);
            q - e >= l[s]
        })
    })
}

/// Proves a bound on |v − V*| a posteriori: finds δ such that U = v + δ·(v + κ) satisfies
/// B·U ≤ U and L = v − δ·(v + κ) satisfies B·L ≥ L, with δ from the residual
/// (δ ≈ max_s |B·v − v|(s) / min_a (C(s, a) + κ·P(s, a, goal))). Returns +∞ if no candidate
/// verifies (e.g. a zero-cost row with positive residual).
pub(crate) fn certify(w: &Quotient, v: &[f64]) -> f64 {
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

/// κ of [`certify`]: only zero-cost rows need slack from goal mass.
pub(crate) fn certify_kappa(c_min: f64, max_v: f64) -> f64 {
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
fn check_around(w: &Quotient, v: &[f64], delta: f64, kappa: f64) -> bool {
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
pub(crate) fn certify_with(w: &Quotient, v: &[f64], delta0: f64, kappa: f64) -> Option<(f64, f64)> {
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
