//! The paper's metrics: competence χ (Definition 4.3) and level-optimality of a plan over a
//! subset of the CAS states, with the subsets the experiments use (visited, reachable,
//! obstacle states).

use std::collections::VecDeque;

use cas_autonomy::{AutonomyProfile, KappaRules, Level, LevelSet, Mode, RowIndex};
use cas_compose::{CasIndex, OverrideEffect};
use cas_domain::{DomainModel, Ssp, StateId, Successor};
use cas_feedback::HumanTruth;
use cas_solver::{SolverConfig, SparseSsp, solve};

use crate::agent::compose;
use crate::{AgentError, EpisodeLog, Plan, World};

/// The competence χ(s̄, a) of a CAS (Definition 4.3) for every CAS state s̄ and every domain
/// action a applicable at s: the least-cost level given perfect knowledge of the human's
/// feedback,
///
/// χ(s̄, a) = argmin over l ∈ κᴴ(s, a) of q(s̄, (a, l); λᴴ),
///
/// where q is the one-step backup of the CAS composed with λ = λᴴ and solved exactly. The
/// argmin is over κᴴ (the levels the human would ever allow): a level outside it is never
/// available to the system, whatever it costs (and Eq. 1 prices the unsupervised level
/// without the human, so an argmin over all of ℒ would call every action competent alone).
///
/// # Which κ the continuation follows ([`CompetenceBasis`])
/// Definition 4.3 is the competence *of the CAS S*, given perfect knowledge of λᴴ; S's
/// policies are those of Π_κ, and level-optimality (Definition 4.5) compares S's own π*
/// ∈ Π_κ with χ. So by default ([`CompetenceBasis::AgentKappa`]) the values after the first
/// step are those of the CAS with the agent's current κ and λ = λᴴ: χ says which level the
/// agent should pick for its action if it knew the human's feedback exactly, everything else
/// being as the agent is allowed to do it. [`CompetenceBasis::HumanKappa`] takes them under κᴴ
/// instead (a system that also knew every level the human would ever allow, for every other
/// action): a stricter reading, under which a plan can only be level-optimal once κ holds χ
/// for pairs the plan never executes.
///
/// # Ties
/// Levels whose q is within twice the solver's proven precision bound of the minimum (plus
/// 1e-9 relative) are all optimal: [`Competence::optimal_levels`] returns them and
/// [`level_optimality`] accepts any of them. [`Competence::level`] reports the highest of them,
/// the most autonomy at the same cost (the paper expects χ = sup κᴴ in general).
#[derive(Clone, Debug, PartialEq)]
pub struct Competence {
    index: RowIndex,
    n_levels: usize,
    /// The optimal levels per (domain row, previous level), row-major; empty at goals and where
    /// no level has a finite q.
    optimal: Vec<LevelSet>,
    values: Vec<f64>,
    policy: Vec<Option<(cas_domain::ActionId, Level)>>,
    initial_state: StateId,
}

impl Competence {
    /// Solves the CAS of `world` under the human's truth (λᴴ, κᴴ) with `solver` (always over
    /// every state: `envelope` is ignored) and derives χ ([`CompetenceBasis::HumanKappa`]).
    ///
    /// χ depends on the task: for random tasks compute it per goal.
    ///
    /// # Errors
    /// `truth` made for another domain layout or level set, a CAS that cannot be composed, or a
    /// solver failure.
    pub fn compute(
        world: &World,
        truth: &HumanTruth,
        solver: &SolverConfig,
    ) -> Result<Competence, AgentError> {
        Competence::compute_under(world, truth, None, solver)
    }

    /// χ with the values after the first step taken under `kappa` (the agent's current κ:
    /// [`CompetenceBasis::AgentKappa`]) and λᴴ, or under κᴴ when `kappa` is `None`; the argmin
    /// is over κᴴ(s, a) either way. χ then depends on κ as well as on the task: recompute it
    /// when κ changes.
    ///
    /// # Errors
    /// As [`Competence::compute`], and a `kappa` made for another domain layout.
    pub fn compute_under(
        world: &World,
        truth: &HumanTruth,
        kappa: Option<&AutonomyProfile>,
        solver: &SolverConfig,
    ) -> Result<Competence, AgentError> {
        let context = "competence";
        let dm = world.domain;
        let levels = world.levels;
        let truth_err = |source| AgentError::Truth {
            context: context.to_string(),
            source,
        };
        let lambda_h = truth.profile(dm, levels).map_err(truth_err)?;
        let kappa_h = truth.kappa_profile(dm, levels).map_err(truth_err)?;
        let cas = compose(world, kappa.unwrap_or(&kappa_h), &lambda_h, context)?;
        let model = SparseSsp::compile(&cas).map_err(|source| AgentError::Compile {
            context: context.to_string(),
            source,
        })?;
        let mut cfg = solver.clone();
        cfg.envelope = cas_solver::Envelope::All;
        let solution = solve(&model, &cfg)
            .map_err(|source| AgentError::solve(context.to_string(), source))
            .and_then(|s| AgentError::check_finite(|| context.to_string(), s))?;
        let bound = if solution.precision_bound.is_finite() {
            solution.precision_bound
        } else {
            cfg.precision
        };
        let n_levels = levels.len();
        let index = cas.index();
        let rows = kappa_h.row_index().clone();
        let mut optimal = vec![LevelSet::EMPTY; rows.n_rows() * n_levels];
        let mut q = Vec::with_capacity(n_levels);
        for r in 0..rows.n_rows() {
            let (s, a) = (rows.row_state(r), rows.row_action(r));
            if dm.is_goal(s) {
                continue;
            }
            let allowed = kappa_h.allowed_row(r);
            for previous in levels.iter() {
                let s_bar = index.state(s, previous);
                q.clear();
                q.extend(allowed.iter().filter_map(|l| {
                    cas.q_value(&solution.values, s_bar, a, l)
                        .filter(|v| v.is_finite())
                        .map(|v| (l, v))
                }));
                let Some(min) = q.iter().map(|&(_, v)| v).reduce(f64::min) else {
                    continue;
                };
                let tol = 2.0 * bound + 1e-9 * (1.0 + min.abs());
                optimal[r * n_levels + previous.index()] = q
                    .iter()
                    .filter(|&&(_, v)| v <= min + tol)
                    .map(|&(l, _)| l)
                    .collect();
            }
        }
        Ok(Competence {
            index: rows,
            n_levels,
            optimal,
            policy: solution
                .policy
                .iter()
                .map(|a| a.map(|a| index.split_action(a)))
                .collect(),
            values: solution.values,
            initial_state: cas.initial_state(),
        })
    }

    /// The number of CAS states.
    pub fn n_states(&self) -> usize {
        self.index.n_states() * self.n_levels
    }

    /// The optimal levels for `a` at `s_bar` (ties included); empty at a goal, for an action
    /// not applicable at s, and where no level of κᴴ(s, a) has a finite cost.
    pub fn optimal_levels(&self, s_bar: StateId, a: cas_domain::ActionId) -> LevelSet {
        let (s, previous) = CasIndex::new(self.n_levels).split_state(s_bar);
        match self.index.row_of(s, a) {
            Some(r) => self.optimal[r * self.n_levels + previous.index()],
            None => LevelSet::EMPTY,
        }
    }

    /// χ(s̄, a): the highest of the optimal levels, or `None` where there is none (see
    /// [`Competence::optimal_levels`]).
    pub fn level(&self, s_bar: StateId, a: cas_domain::ActionId) -> Option<Level> {
        self.optimal_levels(s_bar, a).max()
    }

    /// V̄*(s̄) under λᴴ and κᴴ: the least expected cost of the whole human-agent system.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// π*(s̄) under λᴴ and κᴴ: the plan of an agent that knows the human (`None` at goals).
    /// It is level-optimal by construction, up to ties.
    pub fn optimal_action(&self, s_bar: StateId) -> Option<(cas_domain::ActionId, Level)> {
        self.policy.get(s_bar.index()).copied().flatten()
    }

    /// V̄*(s̄₀) under λᴴ and κᴴ: the cost a level-optimal agent with a perfect model expects.
    pub fn optimal_cost(&self) -> f64 {
        self.values[self.initial_state.index()]
    }
}

/// Which κ the values of the competence χ follow after the first step (see [`Competence`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CompetenceBasis {
    /// The agent's current κ: Definition 4.3's competence of the CAS as it is, with perfect
    /// knowledge of λᴴ.
    #[default]
    AgentKappa,
    /// κᴴ: as if the agent also knew every level the human would allow, for every action.
    HumanKappa,
}

/// The level-optimality of `plan` over the CAS states marked in `subset`: the fraction of them
/// (non-goal, with a plan action (a, l)) at which l is optimal for a (l ∈
/// [`Competence::optimal_levels`]; states where χ is undefined count as not optimal), and how
/// many states were counted. `None` if no state was counted.
///
/// # Panics
/// If `subset` or `chi` does not have one entry per CAS state of `plan`.
pub fn level_optimality(plan: &Plan, chi: &Competence, subset: &[bool]) -> (Option<f64>, usize) {
    assert_eq!(
        subset.len(),
        plan.n_states(),
        "the subset must have one entry per CAS state"
    );
    assert_eq!(
        chi.n_states(),
        plan.n_states(),
        "the competence was computed for another CAS"
    );
    let (mut n, mut good) = (0usize, 0usize);
    for (i, _) in subset.iter().enumerate().filter(|&(_, &on)| on) {
        let s_bar = StateId::new(i);
        let Some((a, l)) = plan.action(s_bar) else {
            continue;
        };
        n += 1;
        if chi.optimal_levels(s_bar, a).contains(l) {
            good += 1;
        }
    }
    let fraction = (n > 0).then(|| good as f64 / n as f64);
    (fraction, n)
}

/// The CAS states reachable from s̄₀ under the plan's policy: a breadth-first search with a
/// visited set along T̄ > 0. s̄₀ and reached goal states are marked; goals are not expanded.
///
/// The support of T̄ is taken from the world's T and τ: Manual → τ; Verified → T ∪ {s};
/// Supervised → T ∪ τ (or ∪ {s} under `StopInPlace`); Unsupervised → T. That is exactly the
/// support for every λ̂ strictly inside (0, 1), which the estimators guarantee, so the plan's
/// λ̂ is not needed.
///
/// # Panics
/// If `world` is not the world the plan was made in (another number of CAS states, or a plan
/// action not applicable in its state).
pub fn reachable_under(plan: &Plan, world: &World) -> Vec<bool> {
    let dm = world.domain;
    let n_levels = world.levels.len();
    assert_eq!(
        plan.n_states(),
        dm.n_states() * n_levels,
        "the plan was made for another world"
    );
    let index = CasIndex::new(n_levels);
    let mut seen = vec![false; plan.n_states()];
    let mut queue = VecDeque::from([plan.initial_state]);
    seen[plan.initial_state.index()] = true;
    let mut succ: Vec<Successor> = Vec::new();
    while let Some(s_bar) = queue.pop_front() {
        let (s, _) = index.split_state(s_bar);
        if dm.is_goal(s) {
            continue;
        }
        let Some((a, l)) = plan.action(s_bar) else {
            continue;
        };
        let r = dm
            .row_of(s, a)
            .expect("the plan's action is applicable in its world");
        support(world, dm, r, s, world.levels.mode(l), &mut succ);
        for x in &succ {
            let next = index.state(x.state, l);
            if !seen[next.index()] {
                seen[next.index()] = true;
                queue.push_back(next);
            }
        }
    }
    seen
}

/// The domain successors of Eq. 1's row for mode `mode` (probabilities are not meaningful).
fn support(
    world: &World,
    dm: &DomainModel,
    r: usize,
    s: StateId,
    mode: Mode,
    acc: &mut Vec<Successor>,
) {
    acc.clear();
    let stay = Successor::new(s, 1.0);
    match mode {
        Mode::Manual => world.human_transition.successors(dm, r, acc),
        Mode::Verified => {
            acc.extend_from_slice(dm.row_successors(r));
            acc.push(stay);
        }
        Mode::Supervised => {
            acc.extend_from_slice(dm.row_successors(r));
            match world.cas_config.override_effect {
                OverrideEffect::HumanTakesOver => world.human_transition.successors(dm, r, acc),
                OverrideEffect::StopInPlace => acc.push(stay),
            }
        }
        Mode::Unsupervised => acc.extend_from_slice(dm.row_successors(r)),
    }
}

/// The domain states where some κ₀ rule (not the default) decides some action: the authors'
/// "all states" denominator (closed doors and crosswalks; 224 states on the campus map).
pub fn obstacle_states(dm: &DomainModel, rules: &KappaRules) -> Vec<bool> {
    (0..dm.n_states())
        .map(|i| {
            let s = StateId::new(i);
            dm.rows(s)
                .any(|r| rules.decide(dm, s, dm.row_action(r)).1.is_some())
        })
        .collect()
}

/// A mask over domain states lifted to the CAS states (s, l) for every level l.
pub fn cas_states(domain_mask: &[bool], n_levels: usize) -> Vec<bool> {
    domain_mask
        .iter()
        .flat_map(|&on| std::iter::repeat_n(on, n_levels))
        .collect()
}

/// The elementwise "and" of two masks (e.g. reachable ∧ obstacle).
///
/// # Panics
/// If the lengths differ.
pub fn both(a: &[bool], b: &[bool]) -> Vec<bool> {
    assert_eq!(a.len(), b.len(), "masks of different lengths");
    a.iter().zip(b).map(|(&x, &y)| x && y).collect()
}

/// Marks in `visited` (one entry per CAS state) every CAS state (s, l_prev) the episode took a
/// step in, plus the state it ended in.
///
/// # Panics
/// If a state of the log is out of range for `visited` with `n_levels` levels.
pub fn mark_visited(log: &EpisodeLog, n_levels: usize, visited: &mut [bool]) {
    let index = CasIndex::new(n_levels);
    for step in &log.steps {
        visited[index.state(step.state, step.level_before).index()] = true;
    }
    match log.steps.last() {
        Some(last) => visited[index.state(last.next_state, last.level).index()] = true,
        None => visited[log.plan.initial_state.index()] = true,
    }
}

#[cfg(test)]
mod tests;
