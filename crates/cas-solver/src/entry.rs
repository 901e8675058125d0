//! The public entry points [`solve`], [`solve_warm`] and [`solve_cached`]: validation, the
//! move onto the rayon pool, and the choice between the greedy envelope and a solve through
//! the quotient.

use crate::cache::SolveCache;
use crate::envelope::solve_greedy;
use crate::model::SparseSsp;
use crate::solution::{Solution, SolveError};
use crate::solve::solve_quotient;
use crate::{Envelope, SolverConfig, WarmStart};

/// Solves `m` from scratch. See [`solve_warm`].
pub fn solve(m: &SparseSsp, cfg: &SolverConfig) -> Result<Solution, SolveError> {
    solve_cached(m, cfg, &WarmStart::default(), &mut SolveCache::new())
}

/// Solves `m` with `cfg`, starting from the hints in `warm`.
///
/// Steps: (1) the qualitative precomputation finds the states with a proper policy (Prob1E)
/// and the rows that keep the goal reachable with probability 1; other states are an error or
/// +∞ as `cfg.unreachable` says; (2) zero-cost end components are collapsed, goal columns
/// dropped and states renumbered backward from the goal (the quotient); (3) the method runs on
/// the quotient; (4) values, Q-values and a proper greedy policy are mapped back.
///
/// Runs on the current rayon pool (install a pool to choose the thread count); the result is
/// bit-identical for any number of threads. Steps (1) and (2) are redone on every call; to
/// keep them across re-solves of one model, use [`solve_cached`].
pub fn solve_warm(
    m: &SparseSsp,
    cfg: &SolverConfig,
    warm: &WarmStart<'_>,
) -> Result<Solution, SolveError> {
    solve_cached(m, cfg, warm, &mut SolveCache::new())
}

/// [`solve_warm`], keeping the structure of steps (1) and (2) in `cache` for the next solve of
/// the same model (also after [`SparseSsp::refill`]). The result is bit-identical to
/// [`solve_warm`]'s; see [`SolveCache`].
pub fn solve_cached(
    m: &SparseSsp,
    cfg: &SolverConfig,
    warm: &WarmStart<'_>,
    cache: &mut SolveCache,
) -> Result<Solution, SolveError> {
    // Called from outside the pool, every parallel loop would be injected into it and waited
    // for; moving the whole solve onto a worker once makes that one round trip (it matters on
    // small models such as a CAS, whose loops are mostly a single chunk).
    if rayon::current_thread_index().is_none() {
        return rayon::scope(|_| solve_in_pool(m, cfg, warm, cache));
    }
    solve_in_pool(m, cfg, warm, cache)
}

fn solve_in_pool(
    m: &SparseSsp,
    cfg: &SolverConfig,
    warm: &WarmStart<'_>,
    cache: &mut SolveCache,
) -> Result<Solution, SolveError> {
    if !(cfg.precision.is_finite() && cfg.precision > 0.0) {
        return Err(SolveError::InvalidConfig {
            reason: format!(
                "precision must be a positive finite number, got {}",
                cfg.precision
            ),
        });
    }
    if cfg.max_iterations == 0 {
        return Err(SolveError::InvalidConfig {
            reason: "max_iterations must be at least 1".to_string(),
        });
    }
    let n = m.n_states();
    for (what, len) in [
        ("values", warm.values.map(<[f64]>::len)),
        ("policy", warm.policy.map(<[_]>::len)),
    ] {
        if let Some(len) = len.filter(|&l| l != n) {
            return Err(SolveError::InvalidWarmStart {
                reason: format!("the {what} have {len} entries but the model has {n} states"),
            });
        }
    }
    if cfg.envelope == Envelope::Greedy {
        return solve_greedy(m, cfg, warm);
    }
    solve_quotient(m, cfg, warm, cache)
}
