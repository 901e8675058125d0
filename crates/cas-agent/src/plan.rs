//! Plans: composing, compiling (or refilling) and solving the CAS, with warm starts.

use std::time::Instant;

use cas_autonomy::{AutonomyProfile, Level};
use cas_compose::Cas;
use cas_domain::{ActionId, Ssp, StateId, Successor};
use cas_solver::{
    Solution, SolveCache, SolverConfig, SparseSsp, WarmStart, solve_cached, solve_warm,
};

use crate::AgentError;

/// A solved plan over the CAS states S̄ = S × ℒ (ids as `cas_compose::CasIndex` encodes them).
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// π(s̄) = (a, l) per CAS state: `None` at goals (and at states the solver could not solve).
    pub policy: Vec<Option<(ActionId, Level)>>,
    /// V̄(s̄) per CAS state.
    pub values: Vec<f64>,
    /// κ the plan was made under.
    pub kappa: AutonomyProfile,
    /// s̄₀, the CAS state the plan starts from.
    pub initial_state: StateId,
    /// |ℒ|.
    pub n_levels: usize,
    /// The solver's proven bound on the error of `values`.
    pub precision_bound: f64,
}

impl Plan {
    /// Decodes a solution of `cas` made under `kappa`.
    pub(crate) fn new(cas: &Cas<'_>, solution: &Solution, kappa: AutonomyProfile) -> Plan {
        let index = cas.index();
        Plan {
            policy: solution
                .policy
                .iter()
                .map(|a| a.map(|a| index.split_action(a)))
                .collect(),
            values: solution.values.clone(),
            kappa,
            initial_state: cas.initial_state(),
            n_levels: index.n_levels(),
            precision_bound: solution.precision_bound,
        }
    }

    /// The number of CAS states.
    pub fn n_states(&self) -> usize {
        self.policy.len()
    }

    /// π(s̄), or `None` at a goal or an unsolved state (or out of range).
    pub fn action(&self, s_bar: StateId) -> Option<(ActionId, Level)> {
        self.policy.get(s_bar.index()).copied().flatten()
    }

    /// V̄(s̄₀): the expected cost the plan predicts.
    pub fn expected_cost(&self) -> f64 {
        self.values[self.initial_state.index()]
    }
}

/// A CAS seen from another initial state (re-plans start where the agent is, which matters
/// when the solver is restricted to the states reachable from s₀).
pub(crate) struct Rooted<'c, 'a> {
    pub cas: &'c Cas<'a>,
    pub start: StateId,
}

impl Ssp for Rooted<'_, '_> {
    fn n_states(&self) -> usize {
        self.cas.n_states()
    }
    fn initial_state(&self) -> StateId {
        self.start
    }
    fn is_goal(&self, s: StateId) -> bool {
        self.cas.is_goal(s)
    }
    fn actions(&self, s: StateId, acc: &mut Vec<ActionId>) {
        self.cas.actions(s, acc)
    }
    fn successors(&self, s: StateId, a: ActionId, acc: &mut Vec<Successor>) {
        self.cas.successors(s, a, acc)
    }
    fn cost(&self, s: StateId, a: ActionId) -> f64 {
        self.cas.cost(s, a)
    }
}

/// The compiled episode-start model, kept so the next episode can refill it.
#[derive(Clone, Debug)]
struct Compiled {
    model: SparseSsp,
    /// The solver's structure for `model`, kept across refills.
    cache: SolveCache,
    /// κ the model was compiled for (its action sets).
    kappa: AutonomyProfile,
    /// The goal mask over domain states (the pattern of goal rows).
    goals: Vec<bool>,
}

/// The last episode-start solution, the warm start of the next one.
#[derive(Clone, Debug)]
struct Warm {
    goals: Vec<bool>,
    values: Vec<f64>,
    policy: Vec<Option<ActionId>>,
}

/// How an episode-start plan was obtained.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compilation {
    /// Compiled anew (first episode, κ changed, new goal, or a refill was refused).
    Compiled,
    /// The previous model refilled with the new λ̂ (same sparsity pattern).
    Refilled,
}

/// Wall-clock seconds of every solve an agent ran, by kind. For speed reports only: timings
/// never enter an [`crate::EpisodeLog`], so logs stay reproducible.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SolveTimes {
    /// Episode-start solves warm-started from the last solution for the same goals: the
    /// per-episode re-solve.
    pub warm: Vec<f64>,
    /// Episode-start solves without a usable hint (the first episode for a goal).
    pub cold: Vec<f64>,
    /// Re-plans within an episode after a ⊖ or ⊘ (always compiled anew, warm-started).
    pub replan: Vec<f64>,
}

impl SolveTimes {
    /// Appends every timing of `other`.
    pub fn extend(&mut self, other: &SolveTimes) {
        self.warm.extend_from_slice(&other.warm);
        self.cold.extend_from_slice(&other.cold);
        self.replan.extend_from_slice(&other.replan);
    }
}

/// How many goals' last solutions a planner keeps as warm starts (each is two vectors over the
/// CAS states, ≈ 56 KB on the campus).
pub(crate) const WARM_GOALS: usize = 32;

/// Keeps the compiled model and the warm-start data across episodes.
#[derive(Clone, Debug, Default)]
pub(crate) struct Planner {
    compiled: Option<Compiled>,
    /// The last episode-start solution for each of the most recent goals, newest first (at
    /// most [`WARM_GOALS`]): tasks that come back to a goal (campus-random) start warm.
    warm: Vec<Warm>,
    /// Every solve's wall time.
    pub(crate) times: SolveTimes,
}

fn goal_mask(cas: &Cas<'_>) -> Vec<bool> {
    let dm = cas.parts().domain;
    (0..dm.n_states())
        .map(|i| dm.is_goal(StateId::new(i)))
        .collect()
}

impl Planner {
    /// Plans an episode: refills the last model when κ and the goals are unchanged (the
    /// sparsity pattern is then the same, since estimators keep λ̂ strictly inside (0, 1)),
    /// else compiles; solves warm from the last episode-start solution for the same goals (values
    /// for other goals are no hint), cold for a goal not seen among the last [`WARM_GOALS`].
    pub fn plan_episode(
        &mut self,
        cas: &Cas<'_>,
        cfg: &SolverConfig,
    ) -> Result<(Solution, Compilation), AgentError> {
        let context = "episode start";
        let kappa = cas.parts().kappa;
        let goals = goal_mask(cas);
        let mut how = Compilation::Compiled;
        let refilled = match self.compiled.as_mut() {
            Some(c) if c.kappa == *kappa && c.goals == goals => c.model.refill(cas).is_ok(),
            _ => false,
        };
        if refilled {
            how = Compilation::Refilled;
        } else {
            let model = SparseSsp::compile(cas).map_err(|source| AgentError::Compile {
                context: context.to_string(),
                source,
            })?;
            self.compiled = Some(Compiled {
                model,
                cache: SolveCache::new(),
                kappa: kappa.clone(),
                goals: goals.clone(),
            });
        }
        let compiled = self
            .compiled
            .as_mut()
            .expect("both branches above leave `self.compiled` set");
        let hit = self.warm.iter().position(|w| w.goals == goals);
        let hint = hit.map(|k| &self.warm[k]);
        let warm = WarmStart {
            values: hint.map(|w| w.values.as_slice()),
            policy: hint.map(|w| w.policy.as_slice()),
        };
        let started = Instant::now();
        let solution = solve_cached(&compiled.model, cfg, &warm, &mut compiled.cache)
            .map_err(|source| AgentError::solve(context.to_string(), source))
            .and_then(|s| AgentError::check_finite(|| context.to_string(), s))?;
        let seconds = started.elapsed().as_secs_f64();
        match hit {
            Some(k) => {
                self.times.warm.push(seconds);
                self.warm.remove(k);
            }
            None => {
                self.times.cold.push(seconds);
                self.warm.truncate(WARM_GOALS - 1);
            }
        }
        self.warm.insert(
            0,
            Warm {
                goals,
                values: solution.values.clone(),
                policy: solution.policy.clone(),
            },
        );
        Ok((solution, how))
    }
}

/// Solves `cas` from the CAS state `start` (a re-plan), warm-started from `values` and
/// `policy`; always compiles (κ changed).
pub(crate) fn replan(
    cas: &Cas<'_>,
    start: StateId,
    cfg: &SolverConfig,
    values: &[f64],
    policy: &[Option<ActionId>],
    context: impl Fn() -> String,
) -> Result<(Solution, f64), AgentError> {
    let model =
        SparseSsp::compile(&Rooted { cas, start }).map_err(|source| AgentError::Compile {
            context: context(),
            source,
        })?;
    let warm = WarmStart {
        values: Some(values),
        policy: Some(policy),
    };
    let started = Instant::now();
    let solution = solve_warm(&model, cfg, &warm)
        .map_err(|source| AgentError::solve(context(), source))
        .and_then(|s| AgentError::check_finite(&context, s))?;
    Ok((solution, started.elapsed().as_secs_f64()))
}
