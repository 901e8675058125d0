//! The trial loop: one seeded agent over a spec's episodes, its rows handed to a
//! [`TrialSink`]. Pure of the file system; the runner owns the trial's directory.

use std::time::Instant;

use cas_agent::{Agent, AgentConfig, FeedbackLog, SolveTimes, warm_start};
use cas_autonomy::Level;
use cas_domain::{ActionId, DomainModel, StateId};
use cas_feedback::{Human, HumanTruth};
use cas_report::PolicyRow;
use rand::RngExt;
use rand::rngs::ChaCha8Rng;

use super::judge::{AgentCompetence, CompetenceCache, EpisodeVerdict, Judge};
use super::options::RunError;
use super::rows::{TrialSink, episode_rows, policy_rows};
use super::seeds::TrialSeeds;
use crate::progress::Progress;
use cas_bundle::bundle::DomainBundle;
use cas_bundle::spec::{CompetenceSpec, ExperimentSpec};

/// The simulated human: the truth of `human.ron`, answering with its own random stream (the
/// draw the agent passes is ignored, so the human's noise does not depend on how many draws
/// the agent makes).
pub struct SimulatedHuman {
    truth: HumanTruth,
    rng: ChaCha8Rng,
}

impl SimulatedHuman {
    /// The human of `truth`, drawing its noise from `rng` (a trial's
    /// [`TrialSeeds::human_stream`](super::TrialSeeds::human_stream)).
    pub fn new(truth: HumanTruth, rng: ChaCha8Rng) -> SimulatedHuman {
        SimulatedHuman { truth, rng }
    }
}

impl Human for SimulatedHuman {
    fn feedback(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        _agent_draw: f64,
    ) -> cas_feedback::Signal {
        let draw = self.rng.random::<f64>();
        self.truth.feedback(s, a, level, draw)
    }

    fn permit(&mut self, s: StateId, a: ActionId, level: Level) -> bool {
        self.truth.permit(s, a, level)
    }

    fn withdraw(
        &mut self,
        s: StateId,
        a: ActionId,
        level: Level,
        signal: cas_feedback::Signal,
    ) -> bool {
        self.truth.withdraw(s, a, level, signal)
    }
}

/// Everything the trials of a run share.
pub(super) struct TrialContext<'a> {
    /// The resolved spec.
    pub(super) spec: &'a ExperimentSpec,
    /// The domain directory.
    pub(super) bundle: &'a DomainBundle,
    /// χ per goal set (`CompetenceSpec::HumanKappa`).
    pub(super) competence: CompetenceCache,
    /// Where progress is shown.
    pub(super) progress: Progress,
    /// Obstacle states, lifted to CAS states.
    pub(super) obstacles: Vec<bool>,
    /// The log every trial's agent is warm-started from.
    pub(super) feedback_log: Option<&'a FeedbackLog>,
}

/// What a finished trial reports to the runner.
pub(super) struct TrialOutcome {
    /// Wall-clock seconds of the trial.
    pub(super) seconds: f64,
    /// Wall-clock seconds of its episodes (planning, acting, metrics).
    pub(super) episode_seconds: f64,
    /// Its agent's solve times.
    pub(super) solve_times: SolveTimes,
    /// The feedback signals of all its episodes.
    pub(super) signals: u64,
}

/// The agent's configuration from the spec: its exploration rule, step cap and solver.
pub fn agent_config(spec: &ExperimentSpec) -> AgentConfig {
    let exploration = spec.exploration.exploration();
    AgentConfig {
        exploration,
        max_steps: spec.max_steps,
        solver: spec.solver.config(),
    }
}

/// Trial `trial`: a fresh agent (warm-started from the context's feedback log, if any) over the
/// spec's episodes, each a drawn task; its rows go to `sink` in each file's order. Touches no
/// file: the caller owns the trial's directory.
pub(super) fn run_trial(
    ctx: &TrialContext<'_>,
    trial: u32,
    sink: &mut dyn TrialSink,
) -> Result<TrialOutcome, RunError> {
    let t0 = Instant::now();
    let spec = ctx.spec;
    let bundle = ctx.bundle;
    let seeds = TrialSeeds::of(spec.seed, trial);
    let base = bundle.base_model();
    let levels = bundle.levels();
    let n_levels = levels.len();
    let task_err = |episode: u32, message: String| RunError::Task {
        trial,
        episode,
        message,
    };
    let mut estimator = bundle
        .estimator(base)
        .map_err(|e| task_err(0, e.to_string()))?;
    let mut kappa0 = bundle.kappa0(base);
    let classes = bundle.kappa.classes(base);
    if let Some(log) = ctx.feedback_log {
        warm_start(log, base, levels, &mut kappa0, &classes, &mut *estimator)?;
    }
    let mut agent = Agent::new(kappa0, estimator, agent_config(spec))
        .with_classes(classes)
        .map_err(|e| task_err(0, e.to_string()))?;
    let mut agent_rng = seeds.rng(seeds.agent_stream);
    let mut task_rng = seeds.rng(seeds.task_stream);
    let mut human = SimulatedHuman::new(bundle.truth.clone(), seeds.rng(seeds.human_stream));
    let mut judge = Judge::new(trial, n_levels, ctx.obstacles.clone());
    let mut policy: Vec<PolicyRow> = Vec::new();
    let mut model: Option<((usize, usize), DomainModel)> = None;
    let mut signals = 0u64;
    let mut episode_seconds = 0.0;
    let mut own_chi = AgentCompetence::default();
    for episode in 0..spec.episodes {
        let task = bundle
            .domain
            .draw_task(&spec.task, &mut task_rng)
            .map_err(|m| task_err(episode, m))?;
        if model.as_ref().is_none_or(|(k, _)| *k != task.key) {
            let dm = bundle
                .domain
                .task_model(&task)
                .map_err(|m| task_err(episode, m))?;
            model = Some((task.key, dm));
        }
        let dm = &model.as_ref().expect("set above").1;
        let world = bundle.world(dm);
        let te = Instant::now();
        let log = agent
            .run_episode(&world, &mut human, &mut agent_rng)
            .map_err(|source| RunError::Agent {
                trial,
                episode,
                source,
            })?;
        let chi = match spec.competence {
            CompetenceSpec::HumanKappa => {
                ctx.competence
                    .get(&world, &bundle.truth, &agent.config().solver)
            }
            CompetenceSpec::AgentKappa => own_chi.get(
                &world,
                &bundle.truth,
                &log.plan.kappa,
                &agent.config().solver,
            ),
        }
        .map_err(|m| task_err(episode, format!("competence: {m}")))?;
        judge.episode(episode, &world, &log, &chi);
        if episode == 0 || episode + 1 == spec.episodes {
            policy_rows(bundle, dm, &log.plan, trial, episode, &mut policy);
        }
        let verdict = EpisodeVerdict::of(&log, &chi, levels.len());
        signals += episode_rows(levels, dm, &task, &log, verdict, (trial, episode), sink)?;
        episode_seconds += te.elapsed().as_secs_f64();
        ctx.progress
            .episode(trial, episode, log.expected_cost, signals);
    }
    for row in judge.finish() {
        sink.level_optimality(&row)?;
    }
    for row in &policy {
        sink.policy(row)?;
    }
    Ok(TrialOutcome {
        seconds: t0.elapsed().as_secs_f64(),
        episode_seconds,
        solve_times: agent.solve_times().clone(),
        signals,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::judge::{fraction, verdicts};
    use cas_agent::metrics::{Competence, level_optimality, reachable_under};
    use cas_bundle::spec::LoadedSpec;

    #[test]
    fn verdict_fractions_equal_level_optimality() {
        let bundle = DomainBundle::bundled_campus().unwrap();
        let dm = bundle.base_model();
        let world = bundle.world(dm);
        let spec = LoadedSpec::resolve("campus-single").unwrap().spec;
        let cfg = agent_config(&spec);
        let chi = Competence::compute(&world, &bundle.truth, &cfg.solver).unwrap();
        let mut agent = Agent::new(bundle.kappa0(dm), bundle.estimator(dm).unwrap(), cfg);
        let mut human = SimulatedHuman::new(bundle.truth.clone(), TrialSeeds::of(3, 0).rng(1));
        let log = agent
            .run_episode(&world, &mut human, &mut TrialSeeds::of(3, 0).rng(0))
            .unwrap();
        let v = verdicts(&log.plan, &chi);
        let reach = reachable_under(&log.plan, &world);
        for subset in [vec![true; v.len()], reach] {
            assert_eq!(
                fraction(&v, &subset),
                level_optimality(&log.plan, &chi, &subset)
            );
        }
    }
}
