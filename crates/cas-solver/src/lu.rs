//! Exact policy evaluation by faer's sparse LU. faer stays private to this module.
//!
//! faer is called with `Par::Seq` explicitly (not its global parallelism setting) so the
//! factorisation, and hence the result, is the same for every thread count.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::linalg::lu::{NumericLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Par};

use crate::SolveError;
use crate::kernel::Csr;

fn singular(n: usize, reason: impl Into<String>) -> SolveError {
    SolveError::Singular {
        dimension: n,
        reason: reason.into(),
    }
}

/// Builds I − P_π (rows of `pol`, goal columns already dropped) as triplets with the diagonal
/// merged here: faer silently sums duplicate triplets, so none are produced.
fn system(csr: &Csr, pol: &[u32]) -> (Vec<Triplet<usize, usize, f64>>, Vec<f64>) {
    let mut trip = Vec::with_capacity(pol.len() + csr.col.len() / 2);
    let mut rhs = Vec::with_capacity(pol.len());
    for (s, &r) in pol.iter().enumerate() {
        let r = r as usize;
        let nz = csr.nz(r);
        let mut diag = 1.0;
        for (&t, &p) in csr.col[nz.clone()].iter().zip(&csr.prob[nz]) {
            if t as usize == s {
                diag -= p;
            } else {
                trip.push(Triplet::new(s, t as usize, -p));
            }
        }
        trip.push(Triplet::new(s, s, diag));
        rhs.push(csr.cost[r]);
    }
    (trip, rhs)
}

/// Solves (I − P_π)·v = c_π. Fails with `Singular` where faer fails (a structurally or
/// numerically singular system: an improper policy); the result is unchecked: [`checked`]
/// rejects the non-finite or negative results that faer's LU returns without complaint.
pub(crate) fn solve(csr: &Csr, pol: &[u32]) -> Result<Vec<f64>, SolveError> {
    let n = pol.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    let (trip, mut rhs) = system(csr, pol);
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip)
        .map_err(|e| singular(n, format!("building the matrix failed: {e:?}")))?;
    let symbolic = factorize_symbolic_lu(a.symbolic(), Default::default())
        .map_err(|e| singular(n, format!("symbolic factorisation failed: {e:?}")))?;
    let par = Par::Seq;
    let req = StackReq::any_of(&[
        symbolic.factorize_numeric_lu_scratch::<f64>(par, Default::default()),
        symbolic.solve_in_place_scratch::<f64>(1, par),
    ]);
    let mut mem = MemBuffer::try_new(req).map_err(|_| singular(n, "out of memory"))?;
    let stack = MemStack::new(&mut mem);
    let mut numeric = NumericLu::<usize, f64>::new();
    let lu = symbolic
        .factorize_numeric_lu(&mut numeric, a.as_ref(), par, stack, Default::default())
        .map_err(|e| {
            singular(
                n,
                format!("the matrix is singular ({e:?}); is the policy improper?"),
            )
        })?;
    lu.solve_in_place_with_conj(
        Conj::No,
        MatMut::from_column_major_slice_mut(&mut rhs, n, 1),
        par,
        stack,
    );
    Ok(rhs)
}

/// `v` if it is a usable value vector: `Singular` on a non-finite or clearly negative entry.
pub(crate) fn checked(mut rhs: Vec<f64>) -> Result<Vec<f64>, SolveError> {
    let n = rhs.len();
    // Values of a proper policy with non-negative costs are finite and non-negative; allow
    // rounding noise below zero.
    let scale = rhs.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if let Some(bad) = rhs
        .iter()
        .position(|x| !x.is_finite() || *x < -1e-9 * scale.max(1.0))
    {
        return Err(singular(
            n,
            format!(
                "the solution is unusable (value {} at reduced state {bad}); the system is numerically singular",
                rhs[bad]
            ),
        ));
    }
    for x in &mut rhs {
        *x = x.max(0.0);
    }
    Ok(rhs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn evaluate(csr: &Csr, pol: &[u32]) -> Result<Vec<f64>, SolveError> {
        checked(solve(csr, pol)?)
    }

    fn csr(rows: &[(f64, Vec<(u32, f64)>)]) -> Csr {
        let mut c = Csr {
            state_row: (0..=rows.len()).collect(),
            row_nz: vec![0],
            ..Csr::default()
        };
        for (cost, succ) in rows {
            for &(t, p) in succ {
                c.col.push(t);
                c.prob.push(p);
            }
            c.row_nz.push(c.col.len());
            c.cost.push(*cost);
        }
        c
    }

    #[test]
    fn evaluates_a_chain_exactly() {
        // s0 → s0 w.p. ½ (rest to goal), cost 1: V = 2. s1 → s0, cost 3: V = 5.
        let c = csr(&[(1.0, vec![(0, 0.5)]), (3.0, vec![(0, 1.0)])]);
        let v = evaluate(&c, &[0, 1]).unwrap();
        assert!((v[0] - 2.0).abs() < 1e-14 && (v[1] - 5.0).abs() < 1e-14);
    }

    #[test]
    fn improper_policy_is_reported_singular() {
        // A self-loop of probability 1 never reaches the goal: I − P has a zero row.
        let c = csr(&[(1.0, vec![(0, 1.0)]), (1.0, vec![(0, 0.5)])]);
        let e = evaluate(&c, &[0, 1]).unwrap_err();
        assert!(
            matches!(e, SolveError::Singular { dimension: 2, .. }),
            "{e:?}"
        );
        assert!(
            e.to_string()
                .starts_with("policy evaluation failed on a 2-state linear system")
        );
    }
}
