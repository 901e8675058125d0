//! The hot loops: Bellman backups over CSR, Jacobi (parallel over states) and block
//! Gauss–Seidel (parallel over a fixed block partition).
//!
//! Determinism: every backup is a sequential sum in storage order, and the only cross-thread
//! reduction is an exact `max`. Jacobi results therefore do not depend on how states are
//! chunked; block Gauss–Seidel results depend on the block partition, which is a function of
//! the model only (never of the thread count).

use std::ops::Range;

use rayon::prelude::*;

/// The "no index" sentinel of the `u32` index arrays of every layer above (no layer, no
/// class, no row, not expanded, unvisited). `u32::MAX` is never a valid index: compiled
/// models have fewer than 2³² − 1 rows and states.
pub(crate) const NONE: u32 = u32::MAX;

/// States per parallel task in Jacobi sweeps: big enough to amortise scheduling, small enough
/// to balance two to a few dozen threads.
pub(crate) const CHUNK: usize = 4096;

/// Compressed sparse rows over state-action rows.
///
/// `state_row[s]..state_row[s+1]` are the rows of state `s`; `row_nz[r]..row_nz[r+1]` the
/// entries of row `r` in `col` (u32 successor ids) and `prob`.
#[derive(Clone, Debug, Default)]
pub(crate) struct Csr {
    pub state_row: Vec<usize>,
    pub row_nz: Vec<usize>,
    pub cost: Vec<f64>,
    pub col: Vec<u32>,
    pub prob: Vec<f64>,
}

impl Csr {
    pub fn n_states(&self) -> usize {
        self.state_row.len() - 1
    }
    pub fn n_rows(&self) -> usize {
        self.cost.len()
    }
    #[inline]
    pub fn rows(&self, s: usize) -> Range<usize> {
        self.state_row[s]..self.state_row[s + 1]
    }
    #[inline]
    pub fn nz(&self, r: usize) -> Range<usize> {
        self.row_nz[r]..self.row_nz[r + 1]
    }
}

/// A value type swept by the kernels: one lane (`f64`) or two lanes evaluated together so the
/// matrix is read once for both (interval iteration, sound policy bounds).
pub(crate) trait Lanes: Copy + Send + Sync + 'static {
    /// `self + p · v`, lane-wise.
    fn axpy(self, p: f64, v: Self) -> Self;
    /// Lane-wise minimum.
    fn min(self, o: Self) -> Self;
    /// +∞ in every lane.
    const INF: Self;
}

impl Lanes for f64 {
    #[inline(always)]
    fn axpy(self, p: f64, v: f64) -> f64 {
        self + p * v
    }
    #[inline(always)]
    fn min(self, o: f64) -> f64 {
        f64::min(self, o)
    }
    const INF: f64 = f64::INFINITY;
}

impl Lanes for [f64; 2] {
    #[inline(always)]
    fn axpy(self, p: f64, v: [f64; 2]) -> [f64; 2] {
        [self[0] + p * v[0], self[1] + p * v[1]]
    }
    #[inline(always)]
    fn min(self, o: [f64; 2]) -> [f64; 2] {
        [f64::min(self[0], o[0]), f64::min(self[1], o[1])]
    }
    const INF: [f64; 2] = [f64::INFINITY; 2];
}

/// `init(cost) + Σ p · read(col)` in storage order.
#[inline(always)]
pub(crate) fn row_value<T: Lanes>(
    init: T,
    cols: &[u32],
    probs: &[f64],
    read: impl Fn(usize) -> T,
) -> T {
    let mut acc = init;
    for (&j, &p) in cols.iter().zip(probs) {
        acc = acc.axpy(p, read(j as usize));
    }
    acc
}

/// The Bellman backup of one state over `rows`: the minimum of the row values.
#[inline(always)]
pub(crate) fn backup<T: Lanes>(
    csr: &Csr,
    rows: Range<usize>,
    init: impl Fn(f64) -> T,
    read: impl Fn(usize) -> T,
) -> T {
    let mut best = T::INF;
    for r in rows {
        let nz = csr.row_nz[r]..csr.row_nz[r + 1];
        let q = row_value(
            init(csr.cost[r]),
            &csr.col[nz.clone()],
            &csr.prob[nz],
            &read,
        );
        best = best.min(q);
    }
    best
}

/// One parallel Jacobi sweep: `out[s] = backup(rows_of(s))` reading `v`; returns the max of
/// `stat(old, new)` over states.
pub(crate) fn jacobi<T: Lanes>(
    csr: &Csr,
    rows_of: &(impl Fn(usize) -> Range<usize> + Sync),
    init: &(impl Fn(f64) -> T + Sync),
    stat: &(impl Fn(T, T) -> f64 + Sync),
    v: &[T],
    out: &mut [T],
) -> f64 {
    out.par_chunks_mut(CHUNK)
        .enumerate()
        .map(|(ci, chunk)| {
            let base = ci * CHUNK;
            let mut acc = 0.0f64;
            for (k, o) in chunk.iter_mut().enumerate() {
                let s = base + k;
                let nv = backup(csr, rows_of(s), init, |j| v[j]);
                acc = acc.max(stat(v[s], nv));
                *o = nv;
            }
            acc
        })
        .reduce(|| 0.0, f64::max)
}

/// A fixed partition of `0..n` into contiguous blocks for block Gauss–Seidel.
#[derive(Clone, Debug)]
pub(crate) struct Blocks {
    /// Block `b` is `bounds[b]..bounds[b+1]`.
    pub bounds: Vec<usize>,
}

impl Blocks {
    /// About `k` blocks with balanced numbers of stored entries (at least one block).
    pub fn balanced(csr: &Csr, k: usize) -> Blocks {
        let n = csr.n_states();
        let k = k.clamp(1, n.max(1));
        let total = csr.col.len() + csr.n_rows() + n;
        let mut bounds = vec![0];
        let mut next = 1;
        for s in 0..n {
            if next >= k {
                break;
            }
            let done = csr.row_nz[csr.state_row[s + 1]] + csr.state_row[s + 1] + s + 1;
            if done * k >= next * total && s + 1 < n {
                bounds.push(s + 1);
                next += 1;
            }
        }
        bounds.push(n);
        bounds.dedup();
        Blocks { bounds }
    }

    pub fn len(&self) -> usize {
        self.bounds.len() - 1
    }
}

/// Splits `v` into one mutable slice per block.
fn split_blocks<'a, T>(mut v: &'a mut [T], blocks: &Blocks) -> Vec<(usize, &'a mut [T])> {
    let mut out = Vec::with_capacity(blocks.len());
    for w in blocks.bounds.windows(2) {
        let (head, tail) = v.split_at_mut(w[1] - w[0]);
        out.push((w[0], head));
        v = tail;
    }
    out
}

/// One block Gauss–Seidel sweep in place over `v`: within a block, states are updated in
/// order reading the newest values of the block; values of other blocks are read from the
/// snapshot taken at the start of the sweep (so blocks run in parallel and the result does not
/// depend on the thread count). With one block this is plain sequential Gauss–Seidel.
///
/// `snap` is scratch of the same length (unused with one block). Returns the max of
/// `stat(old, new)`.
pub(crate) fn gauss_seidel<T: Lanes>(
    csr: &Csr,
    blocks: &Blocks,
    rows_of: &(impl Fn(usize) -> Range<usize> + Sync),
    init: &(impl Fn(f64) -> T + Sync),
    stat: &(impl Fn(T, T) -> f64 + Sync),
    v: &mut [T],
    snap: &mut Vec<T>,
) -> f64 {
    if blocks.len() <= 1 {
        let mut acc = 0.0f64;
        for s in 0..v.len() {
            let nv = backup(csr, rows_of(s), init, |j| v[j]);
            acc = acc.max(stat(v[s], nv));
            v[s] = nv;
        }
        return acc;
    }
    snap.clear();
    snap.extend_from_slice(v);
    let snap: &[T] = snap;
    split_blocks(v, blocks)
        .into_par_iter()
        .map(|(lo, blk)| {
            let len = blk.len();
            let mut acc = 0.0f64;
            for i in 0..len {
                let nv = {
                    let cur: &[T] = blk;
                    backup(csr, rows_of(lo + i), init, |j| {
                        let k = j.wrapping_sub(lo);
                        if k < len { cur[k] } else { snap[j] }
                    })
                };
                acc = acc.max(stat(blk[i], nv));
                blk[i] = nv;
            }
            acc
        })
        .reduce(|| 0.0, f64::max)
}

/// |new − old| for one lane, 0 when both are equal (including equal infinities).
#[inline(always)]
pub(crate) fn change(old: f64, new: f64) -> f64 {
    if old == new { 0.0 } else { (new - old).abs() }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three states in a line; state s has one row: cost 1, to s+1 w.p. 1/2, stay w.p. 1/2,
    /// the last state's row leaves the model (goal mass dropped).
    fn line(n: usize) -> Csr {
        let mut c = Csr {
            state_row: (0..=n).collect(),
            row_nz: vec![0],
            ..Csr::default()
        };
        for s in 0..n {
            c.col.push(s as u32);
            c.prob.push(0.5);
            if s + 1 < n {
                c.col.push(s as u32 + 1);
                c.prob.push(0.5);
            }
            c.row_nz.push(c.col.len());
            c.cost.push(1.0);
        }
        c
    }

    #[test]
    fn block_partition_covers_and_balances() {
        let c = line(1000);
        let b = Blocks::balanced(&c, 4);
        assert_eq!(b.len(), 4);
        assert_eq!(b.bounds[0], 0);
        assert_eq!(*b.bounds.last().unwrap(), 1000);
        for w in b.bounds.windows(2) {
            assert!((200..300).contains(&(w[1] - w[0])), "{:?}", b.bounds);
        }
        assert_eq!(Blocks::balanced(&line(1), 8).bounds, vec![0, 1]);
    }

    #[test]
    fn gauss_seidel_and_jacobi_reach_the_same_fixed_point() {
        let c = line(50);
        let rows = |s: usize| c.rows(s);
        let init = |x: f64| x;
        let stat = |a: f64, b: f64| change(a, b);
        let mut j = vec![0.0; 50];
        let mut out = vec![0.0; 50];
        for _ in 0..2000 {
            jacobi(&c, &rows, &init, &stat, &j, &mut out);
            std::mem::swap(&mut j, &mut out);
        }
        for k in [1, 3, 7] {
            let blocks = Blocks::balanced(&c, k);
            let mut g = vec![0.0; 50];
            let mut snap = Vec::new();
            for _ in 0..2000 {
                gauss_seidel(&c, &blocks, &rows, &init, &stat, &mut g, &mut snap);
            }
            for (a, b) in g.iter().zip(&j) {
                assert!((a - b).abs() < 1e-9);
            }
        }
        // V(s) = 2·(n − s): two expected steps per cell.
        assert!((j[0] - 100.0).abs() < 1e-9);
    }
}
