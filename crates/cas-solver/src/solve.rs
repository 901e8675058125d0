//! `solve` and `solve_warm`: validation, qualitative precomputation, reduction, the method,
//! and the expansion of the reduced result back to the compiled model.

use std::fmt;
use std::sync::{Mutex, TryLockError};

use cas_ssp::StateId;

use crate::envelope;
use crate::methods::{self, Outcome, WarmPolicy};
use crate::model::SparseSsp;
use crate::qual::{self, NONE, Qualitative};
use crate::solution::Stats;
use crate::work::Work;
use crate::{Envelope, Method, Solution, SolveError, SolverConfig, Unreachable, WarmStart};

/// Solves `m` from scratch. See [`solve_warm`].
pub fn solve(m: &SparseSsp, cfg: &SolverConfig) -> Result<Solution, SolveError> {
    solve_warm(m, cfg, &WarmStart::default())
}

/// Solves `m` with `cfg`, starting from the hints in `warm`.
///
/// Steps: (1) the qualitative precomputation finds the states with a proper policy (Prob1E)
/// and the rows that keep the goal reachable with probability 1; other states are an error or
/// +∞ as `cfg.unreachable` says; (2) zero-cost end components are collapsed, goal columns
/// dropped and states renumbered backward from the goal; (3) the method runs on that reduced
/// model; (4) values, Q-values and a proper greedy policy are mapped back.
///
/// Runs on the current rayon pool (install a pool to choose the thread count); the result is
/// bit-identical for any number of threads.
pub fn solve_warm(
    m: &SparseSsp,
    cfg: &SolverConfig,
    warm: &WarmStart<'_>,
) -> Result<Solution, SolveError> {
    // Called from outside the pool, every parallel loop would be injected into it and waited
    // for; moving the whole solve onto a worker once makes that one round trip (it matters on
    // small models such as a CAS, whose loops are mostly a single chunk).
    if rayon::current_thread_index().is_none() {
        return rayon::scope(|_| solve_in_pool(m, cfg, warm));
    }
    solve_in_pool(m, cfg, warm)
}

fn solve_in_pool(
    m: &SparseSsp,
    cfg: &SolverConfig,
    warm: &WarmStart<'_>,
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
        return envelope::solve_greedy(m, cfg, warm);
    }
    let mut local = None;
    let mut guard = match m.cache.0.try_lock() {
        Ok(g) => Some(g),
        Err(TryLockError::Poisoned(e)) => Some(e.into_inner()),
        // Another thread is solving this model: work without the cache.
        Err(TryLockError::WouldBlock) => None,
    };
    let prep: &mut Prepared = match guard.as_deref_mut() {
        Some(slot) => {
            let usable = slot.as_deref_mut().is_some_and(|p| p.refresh(m, cfg));
            if !usable {
                *slot = Some(Box::new(Prepared::new(m, cfg)));
            }
            slot.as_deref_mut().expect("filled above")
        }
        None => local.insert(Prepared::new(m, cfg)),
    };
    let Prepared {
        scope,
        q,
        w,
        row_work,
        sp_lower,
        ..
    } = prep;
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
        work_states: w.n(),
        work_rows: w.csr.n_rows(),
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
        let row_work = row_work.get_or_insert_with(|| {
            let mut row_work = vec![NONE; m.n_choices()];
            for (k, &r) in w.row_orig.iter().enumerate() {
                row_work[r as usize] = k as u32;
            }
            row_work
        });
        (0..w.n())
            .map(|c| {
                w.members[w.member_start[c]..w.member_start[c + 1]]
                    .iter()
                    .find_map(|&s| {
                        let s = StateId::new(s as usize);
                        let r = m.find_row(s, p[s.index()]?)?;
                        (row_work[r] != NONE).then_some(row_work[r])
                    })
                    .unwrap_or_else(|| w.attractor()[c])
            })
            .collect()
    });
    let out = run(w, cfg, warm_v, warm_pol, sp_lower, &mut stats)?;

    let policy_work = match out.policy {
        Some(p) => p,
        None => {
            let mut p = methods::greedy(w, &out.values);
            methods::repair(w, &mut p, |r| methods::q_of(w, r, &out.values));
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
        .expand_policy(m, &q.owner, &policy_work)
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
    w: &Work,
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
            Some(v) => methods::repair(w, &mut pol, |r| methods::q_of(w, r, v)),
            None => methods::repair(w, &mut pol, |r| w.csr.cost[r]),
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
                let mut tried = methods::warm_policy(w, cfg, p.clone(), v0.clone());
                if matches!(tried, WarmPolicy::Improper) {
                    let mut pol = p.clone();
                    methods::repair(w, &mut pol, |r| methods::q_of(w, r, &v0));
                    tried = methods::warm_policy(w, cfg, pol, v0);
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
                let (sp, sweeps) =
                    sp_lower.get_or_insert_with(|| methods::shortest_path_lower(w, 64));
                stats.bound_sweeps += *sweeps;
                let lower: Vec<f64> = l.iter().zip(sp.iter()).map(|(&a, &b)| a.max(b)).collect();
                return Ok(methods::interval(w, cfg, &lower, &u));
            }
            let pol = proper_start(stats);
            let Some((mut upper, sweeps)) = methods::policy_upper(w, &pol, cap) else {
                return Ok(no_bound(cap));
            };
            stats.bound_sweeps += sweeps;
            let mut lower = None;
            if let Some(v) = &warm_v {
                if let Some(u) = methods::warm_upper(w, v) {
                    methods::min_into(&mut upper, &u);
                    stats.warm_bounds.1 = true;
                }
                lower = methods::warm_lower(w, v);
                stats.warm_bounds.0 = lower.is_some();
            }
            // It depends on the pattern and the costs only, so it is kept across refills that
            // leave the costs alone (the sweep count is reported as if it had been rerun).
            let (sp, sweeps) = sp_lower.get_or_insert_with(|| methods::shortest_path_lower(w, 64));
            let mut sp = sp.clone();
            stats.bound_sweeps += *sweeps;
            if let Some(l) = &lower {
                // Both are lower bounds, so is their maximum.
                for (x, &y) in sp.iter_mut().zip(l) {
                    *x = x.max(y);
                }
            }
            Ok(methods::interval(w, cfg, &sp, &upper))
        }
        Method::ValueIteration | Method::GaussSeidel => {
            let start = match warm_v {
                Some(v) if methods::usable(&v) => v,
                _ => match methods::cold_upper(w, cfg, stats) {
                    Some(u) => u,
                    None => return Ok(no_bound(cap)),
                },
            };
            Ok(methods::value_iteration(
                w,
                cfg,
                start,
                cfg.method == Method::ValueIteration,
            ))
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
                if let Some((u, sweeps)) = methods::policy_upper(w, w.attractor(), cap) {
                    stats.bound_sweeps += sweeps;
                    let (v, sweeps) = methods::rough_values(w, u, 1e-3, cap.min(10_000));
                    stats.bound_sweeps += sweeps;
                    pol = methods::greedy(w, &v);
                    methods::repair(w, &mut pol, |r| methods::q_of(w, r, &v));
                    // Iterative evaluations start there rather than from 0.
                    start = Some(v);
                }
                pol
            };
            methods::policy_iteration(w, cfg, pol, start, stats)
        }
    }
}

/// States reachable from s₀ under some policy.
pub(crate) fn reachable(m: &SparseSsp) -> Vec<bool> {
    let mut seen = vec![false; m.n_states()];
    let s0 = m.initial.index();
    seen[s0] = true;
    let mut stack = vec![s0];
    while let Some(s) = stack.pop() {
        for r in m.csr.rows(s) {
            for &t in &m.csr.col[m.nz(r)] {
                if !seen[t as usize] {
                    seen[t as usize] = true;
                    stack.push(t as usize);
                }
            }
        }
    }
    seen
}

/// What a solve derives from the sparsity pattern, kept in the model across solves and
/// [`SparseSsp::refill`]s: the envelope, the qualitative sets and order (Prob1E, allowed rows,
/// BFS layers), the reduced model's index maps and Gauss–Seidel blocks. The zero-cost end
/// component collapse also depends on which costs are zero, so the structure is rebuilt when
/// that pattern changes. After a refill only the numbers of the reduced model are refreshed
/// (`Work::refill`), in the same order as a fresh build, so results are bit-identical to an
/// uncached solve.
pub(crate) struct Prepared {
    restrict: bool,
    initial: usize,
    blocks: usize,
    scope: Option<Vec<bool>>,
    q: Qualitative,
    /// Per compiled row: its cost is 0 (what the collapse depends on).
    zero: Vec<bool>,
    w: Work,
    /// Whether the numbers of `w` are the model's (false after a refill).
    fresh: bool,
    /// Compiled row → work row (or [`NONE`]), for mapping warm policies.
    row_work: Option<Vec<u32>>,
    /// The shortest-path lower bound of `w` and its sweeps; depends on the costs of `w`.
    sp_lower: Option<(Vec<f64>, u64)>,
}

impl Prepared {
    fn new(m: &SparseSsp, cfg: &SolverConfig) -> Prepared {
        let restrict = cfg.envelope == Envelope::Reachable;
        let scope = restrict.then(|| reachable(m));
        let q = qual::qualitative(m, scope.as_deref());
        let mecs = qual::zero_cost_mecs(m, &q);
        let w = Work::build(m, &q, mecs.as_ref(), cfg.gauss_seidel_blocks);
        Prepared {
            restrict,
            initial: m.initial.index(),
            blocks: cfg.gauss_seidel_blocks,
            scope,
            q,
            zero: m.csr.cost.iter().map(|&c| c == 0.0).collect(),
            w,
            fresh: true,
            row_work: None,
            sp_lower: None,
        }
    }

    /// Makes this current for `m` and `cfg` if the structure still applies; `false` if it
    /// must be rebuilt (other settings, another initial state for a restricted solve, or a
    /// changed zero pattern of the costs).
    fn refresh(&mut self, m: &SparseSsp, cfg: &SolverConfig) -> bool {
        if self.restrict != (cfg.envelope == Envelope::Reachable)
            || self.blocks != cfg.gauss_seidel_blocks
            || (self.restrict && self.initial != m.initial.index())
        {
            return false;
        }
        if self.fresh {
            return true;
        }
        if self.zero.len() != m.csr.cost.len()
            || self
                .zero
                .iter()
                .zip(&m.csr.cost)
                .any(|(&z, &c)| z != (c == 0.0))
        {
            return false;
        }
        // Decided before anything is rewritten, so a refill cut short cannot leave it stale.
        let same_costs = (self.w.csr.cost.iter().zip(&self.w.row_orig))
            .all(|(&c, &r)| c.to_bits() == m.csr.cost[r as usize].to_bits());
        if !same_costs {
            self.sp_lower = None;
        }
        self.w.refill(m);
        self.initial = m.initial.index();
        self.fresh = true;
        true
    }
}

/// The per-model cache of [`Prepared`] structure. Cloning a model gives an empty cache.
#[derive(Default)]
pub(crate) struct Cache(Mutex<Option<Box<Prepared>>>);

impl Cache {
    /// Called by `refill`: the numbers changed, the pattern did not.
    pub(crate) fn numbers_changed(&mut self) {
        let slot = self
            .0
            .get_mut()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        if let Some(p) = slot.as_deref_mut() {
            p.fresh = false;
        }
    }

    /// Whether a structure is cached (for tests).
    #[cfg(test)]
    pub(crate) fn is_filled(&self) -> bool {
        self.0.lock().is_ok_and(|g| g.is_some())
    }
}

impl Clone for Cache {
    fn clone(&self) -> Cache {
        Cache::default()
    }
}

impl fmt::Debug for Cache {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Cache")
    }
}
