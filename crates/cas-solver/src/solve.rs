//! Solving through the quotient: the qualitative analysis and the quotient (from the
//! [`SolveCache`]), the method, and the expansion of its result back to the compiled model.
//! [`crate::Envelope::All`] and [`crate::Envelope::Reachable`] solves end here; the greedy
//! envelope (above this layer) uses it for every envelope it solves.

use cas_ssp::StateId;

use crate::cache::{SolveCache, Structure};
use crate::kernel::NONE;
use crate::methods::bounds::{
    cold_upper, policy_upper, shortest_path_lower, warm_lower, warm_upper,
};
use crate::methods::interval::interval;
use crate::methods::policy::policy_iteration;
use crate::methods::proper::repair;
use crate::methods::shared::{Outcome, greedy, min_into, q_row, usable};
use crate::methods::value::{rough_values, value_iteration};
use crate::methods::warm_policy::{WarmPolicy, warm_policy};
use crate::model::SparseSsp;
use crate::reduction::quotient::Quotient;
use crate::solution::{Solution, SolveError, Stats};
use crate::{Method, SolverConfig, Unreachable, WarmStart};

/// Solves `m` under [`crate::Envelope::All`] or [`crate::Envelope::Reachable`] with the
/// structure from `cache`; `cfg` and `warm` were validated by the caller.
pub(crate) fn solve_quotient(
    m: &SparseSsp,
    cfg: &SolverConfig,
    warm: &WarmStart<'_>,
    cache: &mut SolveCache,
) -> Result<Solution, SolveError> {
    let n = m.n_states();
    let Structure {
        scope,
        q,
        quotient: w,
        row_quotient,
        sp_lower,
        ..
    } = cache.structure(m, cfg);
    let (scope, q, w) = (&*scope, &*q, &*w);
    let in_scope = |s: usize| scope.as_ref().is_none_or(|sc| sc[s]);
    let bad: Vec<StateId> = (0..n)
        .filter(|&s| in_scope(s) && !m.goal[s] && !q.proper[s])
        .map(StateId::new)
        .collect();
    if cfg.unreachable == Unreachable::Error && !bad.is_empty() {
        return Err(SolveError::GoalUnreachable { states: bad });
    }
    let mut stats = Stats {
        quotient_states: w.n(),
        quotient_rows: w.csr.n_rows(),
        collapsed_states: w.collapsed,
        ..Stats::default()
    };

    let warm_v: Option<Vec<f64>> = warm.values.map(|vals| {
        (0..w.n())
            .map(|c| {
                let x = vals[w.members[w.member_start[c]] as usize];
                if x.is_finite() && x >= 0.0 { x } else { 0.0 }
            })
            .collect()
    });
    let warm_pol: Option<Vec<u32>> = warm.policy.map(|p| {
        let row_quotient = row_quotient.get_or_insert_with(|| {
            let mut row_quotient = vec![NONE; m.n_rows()];
            for (k, &r) in w.row_orig.iter().enumerate() {
                row_quotient[r as usize] = k as u32;
            }
            row_quotient
        });
        (0..w.n())
            .map(|c| {
                w.members[w.member_start[c]..w.member_start[c + 1]]
                    .iter()
                    .find_map(|&s| {
                        let s = StateId::new(s as usize);
                        let r = m.find_row(s, p[s.index()]?)?;
                        (row_quotient[r] != NONE).then_some(row_quotient[r])
                    })
                    .unwrap_or_else(|| w.attractor()[c])
            })
            .collect()
    });
    let out = run(w, cfg, warm_v, warm_pol, sp_lower, &mut stats)?;

    let policy_quotient = match out.policy {
        Some(p) => p,
        None => {
            let mut p = greedy(w, &out.values);
            repair(w, &mut p, |r| q_row(w, r, &out.values));
            p
        }
    };
    let values = w.expand_values(&out.values, |s| {
        if m.goal[s] {
            0.0
        } else if in_scope(s) {
            f64::INFINITY
        } else {
            f64::NAN
        }
    });
    let mut q_vals = m.q_values(&values);
    if let Some(sc) = scope {
        for (r, &o) in q.owner.iter().enumerate() {
            if !sc[o as usize] {
                q_vals[r] = f64::NAN;
            }
        }
    }
    let policy = w
        .expand_policy(m, &q.owner, &policy_quotient)
        .into_iter()
        .map(|r| r.map(|r| m.row_action[r]))
        .collect();
    let sol = Solution {
        values,
        q: q_vals,
        policy,
        iterations: out.iterations,
        precision_bound: out.bound,
        method: cfg.method,
        envelope: scope.clone(),
        stats,
    };
    if out.converged {
        Ok(sol)
    } else {
        Err(SolveError::NotConverged {
            iterations: out.iterations,
            residual: out.residual,
            partial: Box::new(sol),
        })
    }
}

fn run(
    w: &Quotient,
    cfg: &SolverConfig,
    warm_v: Option<Vec<f64>>,
    warm_pol: Option<Vec<u32>>,
    sp_lower: &mut Option<(Vec<f64>, u64)>,
    stats: &mut Stats,
) -> Result<Outcome, SolveError> {
    let proper_start = |stats: &mut Stats| {
        let _ = stats;
        let mut pol = warm_pol.clone().unwrap_or_else(|| w.attractor().to_vec());
        match &warm_v {
            Some(v) => repair(w, &mut pol, |r| q_row(w, r, v)),
            None => repair(w, &mut pol, |r| w.csr.cost[r]),
        };
        pol
    };
    let no_bound = |sweeps: u64| Outcome {
        values: vec![0.0; w.n()],
        policy: None,
        iterations: sweeps,
        bound: f64::INFINITY,
        converged: false,
        residual: f64::INFINITY,
    };
    let cap = cfg.max_iterations.min(1_000_000);
    match cfg.method {
        Method::IntervalIteration => {
            // With a policy hint (a re-solve), first try to finish by certified policy
            // iteration: a previous plan is usually optimal or nearly so after a small change,
            // and evaluating it costs about one pass over its rows.
            let mut from_warm = None;
            if let Some(p) = &warm_pol {
                let v0 = warm_v.clone().unwrap_or_else(|| vec![0.0; w.n()]);
                // The evaluation detects an improper policy itself; repairing costs a pass
                // and is rarely needed, so it is done only then.
                let mut tried = warm_policy(w, cfg, p.clone(), v0.clone());
                if matches!(tried, WarmPolicy::Improper) {
                    let mut pol = p.clone();
                    repair(w, &mut pol, |r| q_row(w, r, &v0));
                    tried = warm_policy(w, cfg, pol, v0);
                }
                match tried {
                    WarmPolicy::Done(o) => {
                        stats.warm_policy_rounds = o.iterations;
                        return Ok(o);
                    }
                    WarmPolicy::Bounds(l, u, rounds) => {
                        stats.warm_policy_rounds = rounds;
                        from_warm = Some((l, u));
                    }
                    WarmPolicy::Failed | WarmPolicy::Improper => {}
                }
            }
            if let Some((l, u)) = from_warm {
                let (sp, sweeps) = sp_lower.get_or_insert_with(|| shortest_path_lower(w, 64));
                stats.bound_sweeps += *sweeps;
                let lower: Vec<f64> = l.iter().zip(sp.iter()).map(|(&a, &b)| a.max(b)).collect();
                return interval(w, cfg, &lower, &u);
            }
            let pol = proper_start(stats);
            let Some((mut upper, sweeps)) = policy_upper(w, &pol, cap)? else {
                return Ok(no_bound(cap));
            };
            stats.bound_sweeps += sweeps;
            let mut lower = None;
            if let Some(v) = &warm_v {
                if let Some(u) = warm_upper(w, v) {
                    min_into(&mut upper, &u);
                    stats.warm_bounds.1 = true;
                }
                lower = warm_lower(w, v);
                stats.warm_bounds.0 = lower.is_some();
            }
            // It depends on the pattern and the costs only, so it is kept across refills that
            // leave the costs alone (the sweep count is reported as if it had been rerun).
            let (sp, sweeps) = sp_lower.get_or_insert_with(|| shortest_path_lower(w, 64));
            let mut sp = sp.clone();
            stats.bound_sweeps += *sweeps;
            if let Some(l) = &lower {
                // Both are lower bounds, so is their maximum.
                for (x, &y) in sp.iter_mut().zip(l) {
                    *x = x.max(y);
                }
            }
            interval(w, cfg, &sp, &upper)
        }
        Method::ValueIteration | Method::GaussSeidel => {
            let start = match warm_v {
                Some(v) if usable(&v) => v,
                _ => match cold_upper(w, cfg, stats)? {
                    Some(u) => u,
                    None => return Ok(no_bound(cap)),
                },
            };
            value_iteration(w, cfg, start, cfg.method == Method::ValueIteration)
        }
        Method::PolicyIteration => {
            // Iterative evaluations start from the warm values (usually close to the new
            // ones) rather than from 0.
            let mut start = warm_v.clone();
            let pol = if warm_pol.is_some() || warm_v.is_some() {
                proper_start(stats)
            } else {
                // The attractor policy is proper but poor: on a 10^5-state grid PI needs ~180
                // LU evaluations from it. A short Gauss–Seidel run from the sound upper bound
                // (to a residual of 1e-3·max V) gives a greedy policy that PI finishes in a
                // few evaluations.
                let mut pol = w.attractor().to_vec();
                if let Some((u, sweeps)) = policy_upper(w, w.attractor(), cap)? {
                    stats.bound_sweeps += sweeps;
                    let (v, sweeps) = rough_values(w, u, 1e-3, cap.min(10_000))?;
                    stats.bound_sweeps += sweeps;
                    pol = greedy(w, &v);
                    repair(w, &mut pol, |r| q_row(w, r, &v));
                    // Iterative evaluations start there rather than from 0.
                    start = Some(v);
                }
                pol
            };
            policy_iteration(w, cfg, pol, start, stats)
        }
    }
}
