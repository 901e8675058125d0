//! A policy's rows copied out of the model, for fast Gauss–Seidel evaluation sweeps.

use rayon::prelude::*;

use crate::kernel::{CHUNK, change};
use crate::reduction::quotient::Quotient;

/// The rows of a policy copied out of the full matrix, `k` slots per state, with the
/// self-loop divided out: x(s) = cost[s] + Σ prob·x(col) over slots `s·k..(s + 1)·k`, whose
/// fixed point is V_π. Unused slots hold probability 0 and point at `s` itself (adding
/// 0·x(s) is exact for finite x). A sweep reads one compact row per state instead of picking
/// it out among all of the state's rows (on a grid a third of the bytes), and when the
/// policy changes only the changed states are rewritten.
pub(crate) struct PolicyRows {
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
    pub(crate) fn new(w: &Quotient, pol: &[u32]) -> Option<PolicyRows> {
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
    pub(crate) fn update(&self, s: usize, v: &[f64]) -> f64 {
        let slots = s * self.k..(s + 1) * self.k;
        let mut x = self.cost[s];
        for (&t, &p) in self.col[slots.clone()].iter().zip(&self.prob[slots]) {
            x += p * v[t as usize];
        }
        x
    }

    /// Rewrites the row of `s` for quotient row `r`; `false` if it does not fit or stays put.
    pub(crate) fn set(&mut self, w: &Quotient, s: usize, r: usize) -> bool {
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
fn fill_row(w: &Quotient, s: usize, r: usize, col: &mut [u32], prob: &mut [f64]) -> Option<f64> {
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
pub(crate) fn policy_sweep(
    pr: &PolicyRows,
    bounds: &[usize],
    v: &mut [f64],
    snap: &mut Vec<f64>,
) -> f64 {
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
