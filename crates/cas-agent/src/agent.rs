//! The learning loop: plan, act (Eq. 1), ask the human, learn λ̂, explore.

use std::collections::BTreeSet;

use cas_autonomy::{AutonomyProfile, KappaClasses, Level, LevelSet, Mode};
use cas_compose::OverrideEffect;
use cas_domain::{ActionId, Ssp, StateId, Successor};
use cas_feedback::{FeedbackEstimator, Human, Signal, Takeover};
use rand::{Rng, RngExt};

use crate::episode::{EpisodeLog, Step};
use crate::explore::sample_index;
use crate::observe::{EpisodeStart, ObservedHuman, StepStart, Unobserved};
use crate::plan::{Plan, Planner, SolveTimes};
use crate::{AgentConfig, AgentError, Exploration, World};

/// A competence-aware agent: owns κ, the λ̂ estimator, the exploration state and the warm-start
/// data, and runs episodes.
pub struct Agent {
    kappa: AutonomyProfile,
    estimator: Box<dyn FeedbackEstimator + Send>,
    config: AgentConfig,
    planner: Planner,
    /// The authors' potential per (domain row, level), kept across episodes when it
    /// accumulates.
    potential: Vec<f64>,
    /// The rows whose κ₀ had an interior maximum (the authors' "flagged" actions): the only
    /// rows their update may move.
    flagged: Vec<bool>,
    /// (κ class, level) pairs the human refused to grant or withdrew during the agent's
    /// lifetime (the trial), under [`GatedScope::Stationary`] and [`GatedScope::NewLevels`]:
    /// never asked for again.
    ///
    /// [`GatedScope::Stationary`]: crate::GatedScope::Stationary
    /// [`GatedScope::NewLevels`]: crate::GatedScope::NewLevels
    refused: BTreeSet<(usize, Level)>,
    /// Which rows a grant or withdrawal applies to together.
    classes: KappaClasses,
}

impl std::fmt::Debug for Agent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Agent")
            .field("config", &self.config)
            .field("n_observations", &self.estimator.n_observations())
            .finish_non_exhaustive()
    }
}

/// The episode-local state of execution.
struct Execution {
    values: Vec<f64>,
    policy: Vec<Option<ActionId>>,
    /// (domain row, level) pairs the human stopped (⊖ or ⊘) in this episode.
    forbidden: BTreeSet<(usize, Level)>,
    /// (domain row, level) pairs the human refused to grant in this episode
    /// ([`GatedScope::AllAdjacent`]).
    ///
    /// [`GatedScope::AllAdjacent`]: crate::GatedScope::AllAdjacent
    refused: BTreeSet<(usize, Level)>,
}

/// Samples a successor from `succ` with the uniform draw `u`.
fn pick(succ: &[Successor], u: f64) -> StateId {
    let probs: Vec<f64> = succ.iter().map(|x| x.prob).collect();
    let i = sample_index(&probs, u).expect("a distribution has a positive probability");
    succ[i].state
}

impl Agent {
    /// An agent with initial autonomy profile `kappa0`, an untrained (or pre-trained) λ̂
    /// estimator, and `config`.
    pub fn new(
        kappa0: AutonomyProfile,
        estimator: Box<dyn FeedbackEstimator + Send>,
        config: AgentConfig,
    ) -> Agent {
        let top = kappa0.n_levels().saturating_sub(1);
        let flagged = kappa0
            .rows()
            .iter()
            .map(|&set| set.max().is_some_and(|k| k.index() > 0 && k.index() < top))
            .collect();
        let classes = KappaClasses::singletons(kappa0.row_index().n_rows());
        Agent {
            kappa: kappa0,
            estimator,
            config,
            planner: Planner::default(),
            potential: Vec::new(),
            flagged,
            refused: BTreeSet::new(),
            classes,
        }
    }

    /// The same agent with κ updates (grants, withdrawals, and the refusals it remembers)
    /// applied to whole classes of rows instead of single (s, a) pairs
    /// ([`cas_autonomy::KappaRules::classes`]: the `generalize` features of `kappa.ron`).
    ///
    /// # Errors
    /// [`AgentError::InvalidConfig`] if `classes` was made for another number of rows than κ.
    pub fn with_classes(mut self, classes: KappaClasses) -> Result<Agent, AgentError> {
        if classes.n_rows() != self.kappa.row_index().n_rows() {
            return Err(AgentError::InvalidConfig {
                reason: format!(
                    "the κ classes cover {} rows, κ has {}",
                    classes.n_rows(),
                    self.kappa.row_index().n_rows()
                ),
            });
        }
        self.classes = classes;
        Ok(self)
    }

    /// Which rows κ updates apply to together.
    pub fn classes(&self) -> &KappaClasses {
        &self.classes
    }

    /// Wall-clock time of every solve so far, by kind (for speed reports; not reproducible).
    pub fn solve_times(&self) -> &SolveTimes {
        &self.planner.times
    }

    /// The current κ.
    pub fn kappa(&self) -> &AutonomyProfile {
        &self.kappa
    }

    /// The λ̂ estimator (with every observation so far).
    pub fn estimator(&self) -> &dyn FeedbackEstimator {
        &*self.estimator
    }

    /// The configuration.
    pub fn config(&self) -> &AgentConfig {
        &self.config
    }

    /// The levels the human refused to grant or withdrew for (s, a) (or any row of its class)
    /// during this agent's lifetime under [`GatedScope::Stationary`] or
    /// [`GatedScope::NewLevels`] (never asked for again); empty for an (s, a) that does not
    /// exist and under the other strategies.
    ///
    /// [`GatedScope::Stationary`]: crate::GatedScope::Stationary
    /// [`GatedScope::NewLevels`]: crate::GatedScope::NewLevels
    pub fn refused(&self, s: StateId, a: ActionId) -> LevelSet {
        let Some(r) = self.kappa.row_index().row_of(s, a) else {
            return LevelSet::EMPTY;
        };
        self.refused_row(r)
    }

    fn refused_row(&self, r: usize) -> LevelSet {
        let c = self.classes.class(r);
        self.refused
            .range((c, Level::new(0))..=(c, Level::new(LevelSet::CAPACITY - 1)))
            .map(|&(_, l)| l)
            .collect()
    }

    /// The authors' exploration potential of level `l` for (s, a) after the last update
    /// ([`Exploration::Authors`]); `None` before the first update or for an (s, a) that does
    /// not exist.
    pub fn potential(&self, s: StateId, a: ActionId, l: Level) -> Option<f64> {
        let r = self.kappa.row_index().row_of(s, a)?;
        self.potential
            .get(r * self.kappa.n_levels() + l.index())
            .copied()
    }

    /// Runs one episode in `world`: fits λ̂ from all feedback so far, plans with the current κ,
    /// executes from s̄₀ = (s₀, start level) following Eq. 1 (asking `human` at verified and
    /// supervised levels and learning from the answers), re-plans after ⊖ and ⊘, explores as
    /// configured, and stops at a goal or after `max_steps` steps. Every random draw comes from
    /// `rng`.
    ///
    /// # Errors
    /// An invalid configuration, a world whose layout does not fit κ or λ̂, a solver failure
    /// (e.g. the goal is unreachable under `SolverConfig::unreachable` = error), a signal the
    /// estimator refuses, or a state without a plan action. κ and λ̂ keep what was learned
    /// before the error.
    pub fn run_episode(
        &mut self,
        world: &World,
        human: &mut dyn Human,
        rng: &mut dyn Rng,
    ) -> Result<EpisodeLog, AgentError> {
        self.run_episode_observed(world, &mut Unobserved(human), rng)
    }

    /// [`Agent::run_episode`] with a human that also watches the episode
    /// ([`crate::Observer`]: the episode-start plan, every step before and after acting) and
    /// may halt it. The same seed gives the same log as `run_episode` with the same answers:
    /// the hooks draw nothing.
    ///
    /// # Errors
    /// As [`Agent::run_episode`], and [`AgentError::Halted`] as soon as
    /// [`crate::Observer::halt`] returns a reason (checked after every hook and every answer;
    /// an answer given together with a halt is not learned from).
    pub fn run_episode_observed(
        &mut self,
        world: &World,
        human: &mut dyn ObservedHuman,
        rng: &mut dyn Rng,
    ) -> Result<EpisodeLog, AgentError> {
        self.config.validate()?;
        let dm = world.domain;
        let lambda = self.estimator.profile(dm);
        let kappa_start = self.kappa.clone();
        let cas = compose(world, &kappa_start, &lambda, "episode start")?;
        let (solution, compilation) = self.planner.plan_episode(&cas, &self.config.solver)?;
        let plan = Plan::new(&cas, &solution, kappa_start.clone());
        let mut log = EpisodeLog {
            expected_cost: plan.expected_cost(),
            realised_cost: 0.0,
            steps: Vec::new(),
            truncated: false,
            plan,
            solves: 1,
            compilation,
            kappa_changes: Vec::new(),
            permission_requests: Vec::new(),
        };
        human.episode_started(&EpisodeStart {
            lambda: &lambda,
            kappa: &kappa_start,
            plan: &log.plan,
        });
        halted(human)?;
        let mut exec = Execution {
            values: solution.values,
            policy: solution.policy,
            forbidden: BTreeSet::new(),
            refused: BTreeSet::new(),
        };
        let index = cas.index();
        let mut s_bar = cas.initial_state();
        let mut succ: Vec<Successor> = Vec::new();
        loop {
            let (s, level_before) = index.split_state(s_bar);
            if dm.is_goal(s) {
                break;
            }
            if log.steps.len() >= self.config.max_steps as usize {
                log.truncated = true;
                break;
            }
            let planned = exec.policy[s_bar.index()].ok_or(AgentError::NoPolicy {
                state: s_bar,
                domain_state: s,
            })?;
            let (a, planned_level) = index.split_action(planned);
            let r = dm.row_of(s, a).expect("the plan's action is applicable");
            let at = StepStart {
                step: log.steps.len(),
                state: s,
                level_before,
                action: a,
                planned_level,
            };
            human.step_started(&at);
            halted(human)?;
            let site = StepSite {
                s_bar,
                row: r,
                planned: planned_level,
            };
            let (level, permission) = self.explore(&cas, &mut exec, human, rng, site, &mut log)?;
            let mode = world.levels.mode(level);
            human.acting(&at, level);
            halted(human)?;
            // Eq. 1, one sample.
            let mut stopped = false;
            let mut signal = None;
            succ.clear();
            let mut takeover = None;
            match mode {
                Mode::Manual => {
                    let choice = human.take_over(s, a, level, None);
                    halted(human)?;
                    takeover = Some(take_over(world, s, a, r, choice, &mut succ)?);
                }
                Mode::Unsupervised => succ.extend_from_slice(dm.row_successors(r)),
                Mode::Verified | Mode::Supervised => {
                    let draw = rng.random::<f64>();
                    let sigma = human.feedback(s, a, level, draw);
                    halted(human)?;
                    self.estimator
                        .observe(dm, s, a, level, sigma)
                        .map_err(|source| AgentError::Feedback {
                            state: s,
                            action: a,
                            level,
                            signal: sigma,
                            source,
                        })?;
                    signal = Some(sigma);
                    match sigma {
                        Signal::Approve | Signal::None => {
                            succ.extend_from_slice(dm.row_successors(r))
                        }
                        Signal::Disapprove => {
                            stopped = true;
                            succ.push(Successor::new(s, 1.0));
                        }
                        Signal::Override => {
                            stopped = true;
                            match world.cas_config.override_effect {
                                OverrideEffect::HumanTakesOver => {
                                    let choice = human.take_over(s, a, level, Some(sigma));
                                    halted(human)?;
                                    takeover = Some(take_over(world, s, a, r, choice, &mut succ)?);
                                }
                                OverrideEffect::StopInPlace => succ.push(Successor::new(s, 1.0)),
                            }
                        }
                    }
                }
            }
            // What this step cost given the signal actually received (C̄ holds its
            // expectation under λ̂); the same as C̄ when no signal has a cost. When the human
            // did another action b, the step cost what was executed: C(s, b) with μ and ρ of
            // the level acted at, i.e. C̄(s̄, (b, level)) with ρ of the signal received; the
            // realised cost must be that of the world's actual path, not of a plan that was
            // not followed. λ̂ still learns the signal about the agent's action `a`.
            let executed = match takeover {
                Some(Takeover::Act(b)) => b,
                _ => a,
            };
            let cost = cas
                .step_cost(s_bar, executed, level, signal)
                .expect("the executed action is applicable and the executed level is a level");
            let next = pick(&succ, rng.random::<f64>());
            // The human, having stopped the agent, may also take the level away (two-way κ).
            let withdrawn = match signal {
                Some(sigma) if stopped => {
                    let withdrawn = human.withdraw(s, a, level, sigma);
                    halted(human)?;
                    withdrawn
                }
                _ => false,
            };
            if withdrawn {
                self.withdraw(world, r, level, &mut log)?;
            }
            log.steps.push(Step {
                state: s,
                level_before,
                action: a,
                level,
                planned_level,
                signal,
                permission,
                withdrawn,
                takeover,
                cost,
                next_state: next,
            });
            human.step_finished(log.steps.last().expect("pushed above"));
            log.realised_cost += cost;
            s_bar = index.state(next, level);
            if stopped {
                exec.forbidden.insert((r, level));
                if !dm.is_goal(next) {
                    self.replan(world, &lambda, &mut exec, s_bar, s, &mut log)?;
                }
            }
        }
        if let Exploration::Authors(update) = &self.config.exploration {
            let update = update.clone();
            human.kappa_update_started();
            halted(human)?;
            let values = log.plan.values.clone();
            let after = AfterEpisode {
                world,
                cas: &cas,
                values: &values,
                lambda: &lambda,
                update: &update,
            };
            self.authors_update(after, human, rng, &mut log)?;
        }
        Ok(log)
    }
}

/// The successors of the human's takeover `choice` in `s` (row `r` is the agent's planned
/// action `a`) into `succ`: τ(s, a, ·) when the human handles it, T(s, b, ·) when they did
/// action b. Returns the choice, to be logged with the step.
///
/// # Errors
/// [`AgentError::TakeoverAction`] if b is not applicable in `s`.
fn take_over(
    world: &World,
    s: StateId,
    a: ActionId,
    r: usize,
    choice: Takeover,
    succ: &mut Vec<Successor>,
) -> Result<Takeover, AgentError> {
    let dm = world.domain;
    match choice {
        Takeover::HandleIt => world.human_transition.successors(dm, r, succ),
        Takeover::Act(b) => {
            let row = dm.row_of(s, b).ok_or(AgentError::TakeoverAction {
                state: s,
                planned: a,
                chosen: b,
            })?;
            succ.extend_from_slice(dm.row_successors(row));
        }
    }
    Ok(choice)
}

/// [`AgentError::Halted`] if the human asked to halt the episode.
fn halted(human: &mut dyn ObservedHuman) -> Result<(), AgentError> {
    match human.halt() {
        Some(reason) => Err(AgentError::Halted { reason }),
        None => Ok(()),
    }
}

mod authors;
mod deferred;
mod gated;
mod kappa;

pub use kappa::after_withdrawal;
mod replan;

use authors::AfterEpisode;
use gated::StepSite;
#[cfg(test)]
use gated::{LevelAt, draw_belief, gated_distribution};
pub(crate) use replan::compose;

#[cfg(test)]
mod tests;
