//! Plans: compiling the CAS (or re-reading only where κ or λ̂ changed) and solving it, with
//! warm starts.

use std::time::Instant;

use cas_autonomy::{AutonomyProfile, Level, Levels};
use cas_compose::{Cas, CasConfig};
use cas_domain::{ActionId, DomainModel, Ssp, StateId, Successor};
use cas_feedback::{FeedbackProfile, HumanCost, HumanTransition};
use cas_solver::{
    Solution, SolveCache, SolverConfig, SparseSsp, WarmStart, solve_cached, solve_warm,
};
use serde::Serialize;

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

/// The compiled episode-start model, kept so the next episode (and this episode's re-plans)
/// can start from it.
#[derive(Clone, Debug)]
struct Compiled {
    model: SparseSsp,
    /// The solver's structure for `model`, kept across refills.
    cache: SolveCache,
    /// κ the model was compiled for (its action sets).
    kappa: AutonomyProfile,
    /// The goal mask over domain states (the pattern of goal rows).
    goals: Vec<bool>,
    /// λ̂ the model's numbers were read under.
    feedback: FeedbackProfile,
    /// The rest of what the model's rows were read from; `None` when μ cannot tell whether it
    /// changed ([`cas_autonomy::AutonomyCost::fingerprint`]), and then every row is re-read.
    world: Option<WorldKey>,
}

/// What the rows of a composed CAS depend on besides κ and λ̂: the domain's dynamics and
/// goals, ℒ, μ (by its fingerprint), ρ, τ and `cas.ron`. While they are equal, a kept model
/// needs only the rows of the states where κ or λ̂ changed.
#[derive(Clone, Debug)]
struct WorldKey {
    domain: DomainModel,
    levels: Levels,
    autonomy_cost: String,
    human_cost: HumanCost,
    human_transition: HumanTransition,
    config: CasConfig,
}

impl WorldKey {
    fn of(cas: &Cas<'_>) -> Option<WorldKey> {
        let p = cas.world();
        Some(WorldKey {
            autonomy_cost: p.autonomy_cost.fingerprint()?,
            domain: p.domain.clone(),
            levels: p.levels.clone(),
            human_cost: p.human_cost.clone(),
            human_transition: p.human_transition.clone(),
            config: *p.cas_config,
        })
    }

    /// The domain states where `cas`'s domain differs from this one's (goals, rows' costs
    /// and successors); `None` if anything else differs, or the row layouts do.
    fn changes(&self, cas: &Cas<'_>) -> Option<Vec<StateId>> {
        let p = cas.world();
        let same = p.autonomy_cost.fingerprint().as_deref() == Some(self.autonomy_cost.as_str())
            && *p.levels == self.levels
            && *p.human_cost == self.human_cost
            && *p.human_transition == self.human_transition
            && *p.cas_config == self.config;
        if same {
            dynamics_changes(&self.domain, p.domain)
        } else {
            None
        }
    }
}

/// The states where `b`'s goal flag, or the cost or successors of a row, differ from `a`'s
/// (names, features and initial states aside: a CAS row is made of none of them); `None` if
/// the two have other row layouts (state count, actions per state).
fn dynamics_changes(a: &DomainModel, b: &DomainModel) -> Option<Vec<StateId>> {
    if a.n_states() != b.n_states() || a.n_rows() != b.n_rows() {
        return None;
    }
    let mut changed = Vec::new();
    for s in (0..a.n_states()).map(StateId::new) {
        let rows = a.rows(s);
        if rows != b.rows(s) || rows.clone().any(|r| a.row_action(r) != b.row_action(r)) {
            return None;
        }
        let differs = a.is_goal(s) != b.is_goal(s)
            || rows.into_iter().any(|r| {
                a.row_cost(r).to_bits() != b.row_cost(r).to_bits()
                    || a.row_successors(r) != b.row_successors(r)
            });
        if differs {
            changed.push(s);
        }
    }
    Some(changed)
}

/// The CAS states (s, l), every level l, of the domain states `domain` and of those owning
/// `rows` (domain rows in κ's layout), ascending and without repeats.
fn cas_states_of(
    cas: &Cas<'_>,
    domain: Vec<StateId>,
    rows: impl IntoIterator<Item = usize>,
) -> Vec<StateId> {
    let p = cas.world();
    let index = cas.kappa().row_index();
    let mut domain = domain;
    domain.extend(rows.into_iter().map(|r| index.row_state(r)));
    domain.sort_unstable();
    domain.dedup();
    let cas_index = cas.index();
    domain
        .iter()
        .flat_map(|&s| p.levels.iter().map(move |l| cas_index.state(s, l)))
        .collect()
}

/// In debug builds (the tests), that a reused `model` is what a compile of `m` gives: the
/// invariant every reuse path rests on (release builds trust it).
fn debug_check_reuse(model: &SparseSsp, m: &dyn Ssp) {
    if cfg!(debug_assertions) {
        let fresh = SparseSsp::compile(m);
        assert!(
            fresh.is_ok_and(|fresh| fresh.same_model(model)),
            "a reused model differs from a compile of the same CAS"
        );
    }
}

/// The rows (in κ's layout) where `before` and `after` allow other levels.
fn kappa_changes(before: &AutonomyProfile, after: &AutonomyProfile) -> Vec<usize> {
    before
        .rows()
        .iter()
        .zip(after.rows())
        .enumerate()
        .filter(|(_, (x, y))| x != y)
        .map(|(r, _)| r)
        .collect()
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
    /// Compiled anew: the first episode, or a world that differs from the last episode's in
    /// more than κ, λ̂ and the domain's goals and rows (another ℒ, μ, ρ, τ or `cas.ron`, a μ
    /// without a fingerprint, another row layout).
    Compiled,
    /// The previous model refilled with the new λ̂ (same sparsity pattern): the rows of the
    /// states where λ̂ changed, or every row when the rest of the world cannot be compared.
    Refilled,
    /// The previous model with the rows of the states where κ, λ̂ or the domain (a new goal)
    /// changed compiled anew and every other row kept.
    Updated,
}

/// The solves an agent ran, by kind: for each kind a `T`, by default the wall-clock seconds of
/// every such solve (what [`crate::Agent::solve_times`] measures); a report summarises each kind
/// into another `T` with [`SolveTimes::map`]. For speed reports only: timings never enter an
/// [`crate::EpisodeLog`], so logs stay reproducible.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SolveTimes<T = Vec<f64>> {
    /// Episode-start solves warm-started from the last solution for the same goals: the
    /// per-episode re-solve.
    pub warm: T,
    /// Episode-start solves without a usable hint (the first episode for a goal).
    pub cold: T,
    /// Re-plans within an episode after a ⊖ or ⊘ (warm-started; the episode's model with the
    /// changed states' rows compiled anew).
    pub replan: T,
}

impl SolveTimes {
    /// Appends every timing of `other`.
    pub fn extend(&mut self, other: &SolveTimes) {
        self.warm.extend_from_slice(&other.warm);
        self.cold.extend_from_slice(&other.cold);
        self.replan.extend_from_slice(&other.replan);
    }
}

impl<T> SolveTimes<T> {
    /// `f` of each kind, kinds kept apart.
    pub fn map<U>(&self, mut f: impl FnMut(&T) -> U) -> SolveTimes<U> {
        SolveTimes {
            warm: f(&self.warm),
            cold: f(&self.cold),
            replan: f(&self.replan),
        }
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
    let dm = cas.world().domain;
    (0..dm.n_states())
        .map(|i| dm.is_goal(StateId::new(i)))
        .collect()
}

impl Planner {
    /// Plans an episode from the last episode's model when it can: while the rest of the world
    /// is the same ([`WorldKey`]), only the rows of the states where κ, λ̂ or the domain's
    /// goals and rows changed are read (refilled in place when only λ̂ changed, compiled into
    /// a copy otherwise); with the same goals and κ, every row is refilled (the sparsity
    /// pattern is then the same, since estimators keep λ̂ strictly inside (0, 1)); else it
    /// compiles.
    /// Either way the model is the one a compile would give. It solves warm from the last
    /// episode-start solution for the same goals (values for other goals are no hint), cold
    /// for a goal not seen among the last [`WARM_GOALS`].
    pub fn plan_episode(
        &mut self,
        cas: &Cas<'_>,
        cfg: &SolverConfig,
    ) -> Result<(Solution, Compilation), AgentError> {
        let context = "episode start";
        let goals = goal_mask(cas);
        let how = self.compiled.as_mut().and_then(|c| c.reuse(cas, &goals));
        let how = match how {
            Some(how) => how,
            None => {
                let model = SparseSsp::compile(cas).map_err(|source| AgentError::Compile {
                    context: context.to_string(),
                    source,
                })?;
                self.compiled = Some(Compiled {
                    model,
                    cache: SolveCache::new(),
                    kappa: cas.kappa().clone(),
                    goals: goals.clone(),
                    feedback: cas.feedback().clone(),
                    world: WorldKey::of(cas),
                });
                Compilation::Compiled
            }
        };
        let compiled = self
            .compiled
            .as_mut()
            .expect("both branches above leave `self.compiled` set");
        if how != Compilation::Compiled {
            debug_check_reuse(&compiled.model, cas);
        }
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

    /// Solves `cas` from the CAS state `start` (a re-plan: κ changed, or a level was stopped),
    /// warm-started from `values` and `policy`. The model is this episode's, with the rows of
    /// the states where κ changed since the episode start compiled anew, when the rest is the
    /// same as at the episode start; else it is compiled. Returns the solve's wall seconds.
    pub(crate) fn replan(
        &self,
        cas: &Cas<'_>,
        start: StateId,
        cfg: &SolverConfig,
        values: &[f64],
        policy: &[Option<ActionId>],
        context: impl Fn() -> String,
    ) -> Result<(Solution, f64), AgentError> {
        let rooted = Rooted { cas, start };
        let kept = self
            .compiled
            .as_ref()
            .and_then(|c| c.updated_for(cas, &rooted));
        let model = match kept {
            Some(model) => {
                debug_check_reuse(&model, &rooted);
                model
            }
            None => SparseSsp::compile(&rooted).map_err(|source| AgentError::Compile {
                context: context(),
                source,
            })?,
        };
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
}

/// Where a CAS differs from a kept model.
struct Changes {
    /// κ changed at some row.
    kappa: bool,
    /// The domain's goals or rows changed at some state.
    domain: bool,
    /// The CAS states whose rows must be read again: of the domain states that changed, and
    /// of those owning a row where κ or λ̂ changed.
    states: Vec<StateId>,
}

impl Compiled {
    /// Where `cas` differs from the kept model; `None` if anything but κ, λ̂ and the
    /// domain's goals and rows differs, or λ̂ has another layout.
    fn changes(&self, cas: &Cas<'_>) -> Option<Changes> {
        let domain = self.world.as_ref()?.changes(cas)?;
        let lambda = self.feedback.changed_rows(cas.feedback())?;
        let kappa = kappa_changes(&self.kappa, cas.kappa());
        Some(Changes {
            kappa: !kappa.is_empty(),
            domain: !domain.is_empty(),
            states: cas_states_of(cas, domain, lambda.into_iter().chain(kappa)),
        })
    }

    /// Brings the kept model up to `cas` (a new episode) by the cheapest way that gives what
    /// a compile would: re-reading the changed states (in place when their pattern is the
    /// same), or refilling every row when the goals and κ are the same but the rest of the
    /// world cannot be compared. `None`: compile.
    fn reuse(&mut self, cas: &Cas<'_>, goals: &[bool]) -> Option<Compilation> {
        let p = cas.world();
        let how = match self.changes(cas) {
            Some(c) if !c.kappa && !c.domain => {
                self.model.refill_states(cas, &c.states).ok()?;
                Compilation::Refilled
            }
            Some(c) => {
                self.model = self.model.updated(cas, &c.states).ok()?;
                self.cache = SolveCache::new();
                if c.kappa {
                    self.kappa = cas.kappa().clone();
                }
                if let Some(world) = self.world.as_mut()
                    && c.domain
                {
                    world.domain = p.domain.clone();
                }
                Compilation::Updated
            }
            None if self.kappa == *cas.kappa() && self.goals == goals => {
                self.model.refill(cas).ok()?;
                self.world = WorldKey::of(cas);
                Compilation::Refilled
            }
            None => return None,
        };
        if self.goals != goals {
            self.goals = goals.to_vec();
        }
        if self.feedback != *cas.feedback() {
            self.feedback = cas.feedback().clone();
        }
        Some(how)
    }

    /// The kept model with the rows of the states where `rooted` differs compiled anew (a
    /// re-plan within the episode the model was made for); `None` if it cannot be told
    /// where they differ.
    fn updated_for(&self, cas: &Cas<'_>, rooted: &Rooted<'_, '_>) -> Option<SparseSsp> {
        let changes = self.changes(cas)?;
        self.model.updated(rooted, &changes.states).ok()
    }
}
