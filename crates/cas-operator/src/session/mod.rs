//! [`Session`]: one agent, set up from an experiment spec or a domain directory, run for a few
//! episodes with any human, every answer logged, the outcome saved in `session.json`.

mod human;
mod record;

use std::path::Path;

use cas_agent::feedback_log::LoggedTakeover;
use cas_agent::{
    Agent, AgentConfig, AgentError, Exploration, FeedbackLog, GatedScope, LogError, Step,
    WarmStart, World, estimator_for, warm_start,
};
use cas_autonomy::{AutonomyProfile, Level};
use cas_bundle::spec::TaskSpec;
use cas_bundle::{BundleError, DomainBundle, LoadedSpec, SpecError, TaskChoice};
use cas_domain::{DomainModel, Ssp};
use cas_feedback::Takeover;
use cas_solver::SolverConfig;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

use crate::OperatorError;

use human::Tracker;
pub use human::{Deferred, ReviewHuman, SessionHuman};
pub use record::{
    EpisodeRecord, KappaRecord, PermissionRecord, ReviewRecord, SessionFile, SessionOutcome,
    StepRecord, WarmStartRecord, write_session,
};

/// What a session changes from its spec.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SessionOptions {
    /// Episodes to run (default 1).
    pub episodes: Option<u32>,
    /// The agent's seed (default: the spec's seed; 0 for a domain directory).
    pub seed: Option<u64>,
    /// The step cap of one episode (default: the spec's, or 2000).
    pub max_steps: Option<u32>,
    /// Campus: the start room (default: the spec's task, else the domain's).
    pub start: Option<String>,
    /// Campus: the goal room.
    pub goal: Option<String>,
    /// AV: the location.
    pub location: Option<String>,
    /// Defer the permission questions of gated exploration to one review at the end of each
    /// episode ([`Session::batch_permissions`]).
    pub batch_permissions: bool,
}

/// One agent and its world, ready to run episodes.
#[derive(Debug)]
pub struct Session {
    /// What the session was made from (a spec name or path, or a domain directory).
    pub source: String,
    /// The domain directory, loaded.
    pub bundle: DomainBundle,
    /// The task's domain model (same states and rows as the base model).
    pub dm: DomainModel,
    /// The task, for people: `d → s` or the AV location.
    pub task: String,
    /// How the agent learns and plans.
    pub config: AgentConfig,
    /// The agent's seed.
    pub seed: u64,
    /// Episodes to run.
    pub episodes: u32,
    /// Whether gated exploration's permission questions wait for a review at the episode's
    /// end: during the episode the agent acts at its planned level where it would have asked
    /// (as after a refusal), and the person then answers every request in one list; a grant
    /// joins κ before the next episode ([`Agent::answer_deferred_permission`]).
    pub batch_permissions: bool,
}

impl Session {
    /// A session from `source`: a domain directory (λ-stationary gated exploration with
    /// temperature 1, interval iteration to 1e-6, the domain's default task), or an
    /// experiment spec, bundled by name or a file (its domain, task, exploration, solver,
    /// seed and step cap; a random task is replaced by the domain's default task, since a
    /// person operates one task at a time).
    ///
    /// # Errors
    /// The spec's or the domain's problems (each with file:line), or a task that does not
    /// exist in the domain.
    pub fn load(source: &str, options: &SessionOptions) -> Result<Session, OperatorError> {
        let (bundle, task, config, seed) = if Path::new(source).is_dir() {
            let bundle = DomainBundle::load_dir(source).map_err(OperatorError::Bundle)?;
            let config = AgentConfig {
                exploration: Exploration::Gated {
                    temperature: 1.0,
                    scope: GatedScope::Stationary,
                },
                max_steps: 2000,
                solver: SolverConfig::default(),
            };
            (bundle, None, config, 0)
        } else {
            let loaded = LoadedSpec::resolve(source).map_err(OperatorError::Spec)?;
            let bundle = loaded.load_domain().map_err(OperatorError::Spec)?;
            let spec = &loaded.spec;
            let config = AgentConfig {
                exploration: spec.exploration.exploration(),
                max_steps: spec.max_steps,
                solver: spec.solver.config(),
            };
            (bundle, Some(spec.task.clone()), config, spec.seed)
        };
        let mut config = config;
        if let Some(m) = options.max_steps {
            config.max_steps = m;
        }
        config
            .validate()
            .map_err(|e| OperatorError::Agent(Box::new(e)))?;
        let (dm, task) = task_model(&bundle, task.as_ref(), options)?;
        Ok(Session {
            source: source.to_string(),
            bundle,
            dm,
            task,
            config,
            seed: options.seed.unwrap_or(seed),
            episodes: options.episodes.unwrap_or(1),
            batch_permissions: options.batch_permissions,
        })
    }

    /// A fresh agent (κ₀, an untrained estimator), warm-started from `log` if given.
    ///
    /// # Errors
    /// A log record that does not fit the domain ([`LogError`] with file:line).
    pub fn agent(
        &self,
        log: Option<&FeedbackLog>,
    ) -> Result<(Agent, Option<WarmStart>), OperatorError> {
        let base = self.bundle.base_model();
        let levels = self.bundle.levels();
        let mut kappa = self.bundle.kappa0(base);
        let classes = self.bundle.kappa.classes(base);
        let mut estimator = estimator_for(&self.bundle.feedback, base, levels)
            .map_err(|e| OperatorError::Task(format!("cannot build the λ̂ estimator: {e}")))?;
        let warm = match log {
            Some(log) => Some(
                warm_start(log, base, levels, &mut kappa, &classes, estimator.as_mut())
                    .map_err(OperatorError::Log)?,
            ),
            None => None,
        };
        let agent = Agent::new(kappa, estimator, self.config.clone())
            .with_classes(classes)
            .map_err(|e| OperatorError::Task(e.to_string()))?;
        Ok((agent, warm))
    }

    /// The world the agent acts in: the task's model and the bundle's ℒ, μ, ρ, τ, `cas.ron`.
    pub fn world(&self) -> World<'_> {
        World {
            domain: &self.dm,
            levels: self.bundle.levels(),
            autonomy_cost: &self.bundle.levels.autonomy_cost,
            human_cost: &self.bundle.feedback.human_cost,
            human_transition: &self.bundle.feedback.human_transition,
            cas_config: &self.bundle.cas,
        }
    }

    /// Runs the session's episodes with `human` (usually a [`cas_agent::LoggingHuman`];
    /// `set_episode` is called before each episode), seeded with [`Session::seed`]. A halt
    /// ([`Observer::halt`](cas_agent::Observer::halt): the operator quit, a replay ran out)
    /// ends the session normally, with the halted episode's steps so far. With
    /// [`Session::batch_permissions`], each episode ends with the review of its deferred
    /// permission requests.
    ///
    /// # Errors
    /// An agent error other than a halt (the outcome so far is in the error's context only).
    pub fn run(
        &self,
        agent: &mut Agent,
        human: &mut dyn SessionHuman,
    ) -> Result<SessionOutcome, OperatorError> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let world = self.world();
        let mut outcome = SessionOutcome::default();
        for episode in 0..self.episodes {
            human.begin_episode(0, episode);
            let mut tracker = Tracker {
                inner: &mut *human,
                steps: Vec::new(),
                defer: self.batch_permissions,
                at: None,
                pending: Vec::new(),
            };
            let result = agent.run_episode_observed(&world, &mut tracker, &mut rng);
            let steps = std::mem::take(&mut tracker.steps);
            let pending = std::mem::take(&mut tracker.pending);
            match result {
                Ok(log) => {
                    let mut record = self.episode_record(episode, &log.steps, log.truncated, None);
                    let halt = self.review(agent, human, episode, &pending, &mut record)?;
                    outcome.episodes.push(record);
                    if let Some(reason) = halt {
                        outcome.halted = Some(reason);
                        break;
                    }
                }
                Err(AgentError::Halted { reason }) => {
                    outcome.episodes.push(self.episode_record(
                        episode,
                        &steps,
                        false,
                        Some(&reason),
                    ));
                    outcome.halted = Some(reason);
                    break;
                }
                Err(e) => return Err(OperatorError::Agent(Box::new(e))),
            }
        }
        outcome.kappa = self.kappa_changes(agent.kappa());
        Ok(outcome)
    }

    /// The review of an episode's deferred permission requests: each asked of `human` in
    /// order (with no step: the review comes after the last one), each answer applied to the
    /// agent and recorded in `record`. Returns the reason of a halt (the answer given with it
    /// is not applied).
    fn review(
        &self,
        agent: &mut Agent,
        human: &mut dyn SessionHuman,
        episode: u32,
        pending: &[Deferred],
        record: &mut EpisodeRecord,
    ) -> Result<Option<String>, OperatorError> {
        if pending.is_empty() {
            return Ok(None);
        }
        let levels = self.bundle.levels();
        // Resets the log's step: the review's answers belong to the episode, after its end.
        human.begin_episode(0, episode);
        human.review_started(pending);
        let mut halt = None;
        for d in pending {
            let granted = human.permit(d.state, d.action, d.level);
            if let Some(reason) = human.halt() {
                halt = Some(reason);
                break;
            }
            agent
                .answer_deferred_permission(d.state, d.action, d.level, granted)
                .map_err(|e| OperatorError::Agent(Box::new(e)))?;
            record.review.push(ReviewRecord {
                step: d.step,
                state: self.dm.state_name(d.state).to_string(),
                action: self.dm.action_name(d.action).to_string(),
                level: levels.name(d.level).to_string(),
                granted,
            });
        }
        human.review_finished();
        Ok(halt)
    }

    fn episode_record(
        &self,
        episode: u32,
        steps: &[Step],
        truncated: bool,
        halted: Option<&str>,
    ) -> EpisodeRecord {
        let dm = &self.dm;
        let levels = self.bundle.levels();
        let level = |l: Level| levels.name(l).to_string();
        EpisodeRecord {
            episode,
            steps: steps
                .iter()
                .map(|s| StepRecord {
                    state: dm.state_name(s.state).to_string(),
                    action: dm.action_name(s.action).to_string(),
                    planned_level: level(s.planned_level),
                    level: level(s.level),
                    signal: s.signal.map(cas_agent::feedback_log::LoggedSignal::from),
                    permission: s.permission.map(|(l, granted)| PermissionRecord {
                        level: level(l),
                        granted,
                        deferred: self.batch_permissions && !granted,
                    }),
                    takeover: s.takeover.map(|t| match t {
                        Takeover::HandleIt => LoggedTakeover::HandleIt,
                        Takeover::Act(b) => LoggedTakeover::Act(dm.action_name(b).to_string()),
                    }),
                    cost: s.cost,
                    next_state: dm.state_name(s.next_state).to_string(),
                })
                .collect(),
            realised_cost: steps.iter().map(|s| s.cost).sum(),
            reached_goal: steps.last().is_some_and(|s| dm.is_goal(s.next_state)),
            truncated,
            halted: halted.map(str::to_string),
            review: Vec::new(),
        }
    }

    /// Every (s, a) whose κ differs from κ₀, in row order.
    fn kappa_changes(&self, kappa: &AutonomyProfile) -> Vec<KappaRecord> {
        let base = self.bundle.base_model();
        let levels = self.bundle.levels();
        let kappa0 = self.bundle.kappa0(base);
        let index = kappa.row_index();
        (0..index.n_rows())
            .filter(|&r| kappa.allowed_row(r) != kappa0.allowed_row(r))
            .map(|r| KappaRecord {
                state: base.state_name(index.row_state(r)).to_string(),
                action: base.action_name(index.row_action(r)).to_string(),
                kappa0: kappa0
                    .allowed_row(r)
                    .iter()
                    .map(|l| levels.name(l).to_string())
                    .collect(),
                kappa: kappa
                    .allowed_row(r)
                    .iter()
                    .map(|l| levels.name(l).to_string())
                    .collect(),
            })
            .collect()
    }
}

fn task_model(
    bundle: &DomainBundle,
    task: Option<&TaskSpec>,
    options: &SessionOptions,
) -> Result<(DomainModel, String), OperatorError> {
    let choice = TaskChoice {
        start: options.start.as_deref(),
        goal: options.goal.as_deref(),
        location: options.location.as_deref(),
    };
    bundle
        .domain
        .session_task(task, &choice)
        .map_err(OperatorError::Task)
}

impl From<LogError> for OperatorError {
    fn from(e: LogError) -> OperatorError {
        OperatorError::Log(e)
    }
}

impl From<SpecError> for OperatorError {
    fn from(e: SpecError) -> OperatorError {
        OperatorError::Spec(e)
    }
}

impl From<BundleError> for OperatorError {
    fn from(e: BundleError) -> OperatorError {
        OperatorError::Bundle(e)
    }
}
